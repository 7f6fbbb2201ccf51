# One GoogleTest binary per test file, so that modules build and fail independently:
#   tests/<dir>/*_test.cpp links only the library of that folder: engine_<dir> (an engine module),
#   else <dir> (engine, ingest, query); tests/*_test.cpp link everything.
# End-to-end tests drive the real `lost3dsg` binary, whose path is passed in.
include(GoogleTest)

function(lost3dsg_test source)
  get_filename_component(name ${source} NAME_WE)
  add_executable(${name} ${source})
  target_link_libraries(${name} PRIVATE ${ARGN} GTest::gtest_main GTest::gmock)
  target_compile_definitions(${name} PRIVATE
    LOST3DSG_SOURCE_DIR="${CMAKE_SOURCE_DIR}"
    LOST3DSG_SHARED_DIR="${CMAKE_SOURCE_DIR}/../shared"
)
  gtest_discover_tests(${name} DISCOVERY_TIMEOUT 60 PROPERTIES TIMEOUT 300)
endfunction()

file(GLOB module_dirs LIST_DIRECTORIES true CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*)
foreach(dir IN LISTS module_dirs)
  if(IS_DIRECTORY ${dir})
    get_filename_component(module ${dir} NAME)
    if(TARGET engine_${module})
      set(library engine_${module})
    elseif(TARGET ${module})
      set(library ${module})
    else()
      continue()
    endif()
    file(GLOB sources CONFIGURE_DEPENDS ${dir}/*_test.cpp)
    foreach(source IN LISTS sources)
      lost3dsg_test(${source} ${library})
    endforeach()
  endif()
endforeach()

get_property(modules GLOBAL PROPERTY LOST3DSG_MODULES)
file(GLOB sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*_test.cpp)
foreach(source IN LISTS sources)
  lost3dsg_test(${source} engine ingest query ${modules})
  get_filename_component(name ${source} NAME_WE)
  target_compile_definitions(${name} PRIVATE LOST3DSG_BINARY="$<TARGET_FILE:lost3dsg>")
  add_dependencies(${name} lost3dsg)
endforeach()
