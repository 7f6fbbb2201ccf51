# One GoogleTest binary per test file, so that modules build and fail independently:
#   tests/<dir>/*_test.cpp links only the library of that folder: engine_<dir> (an engine room),
#   else <dir> (ingest, query, eval), plus what LOST3DSG_TEST_ALSO_<dir> names; tests/*_test.cpp
#   link everything.
# End-to-end tests drive the real `lost3dsg` binary, whose path is passed in.
include(GoogleTest)

function(lost3dsg_test source)
  get_filename_component(name ${source} NAME_WE)
  add_executable(${name} ${source})
  target_link_libraries(${name} PRIVATE ${ARGN} GTest::gtest_main GTest::gmock)
  target_compile_definitions(${name} PRIVATE
    LOST3DSG_SOURCE_DIR="${CMAKE_SOURCE_DIR}"
    LOST3DSG_TEST_DATA_DIR="${CMAKE_CURRENT_SOURCE_DIR}/data"
)
  gtest_discover_tests(${name} DISCOVERY_TIMEOUT 60 PROPERTIES TIMEOUT 300)
endfunction()

# The scene update's tests read what it wrote through the export.
set(LOST3DSG_TEST_ALSO_tracking engine_export)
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
      lost3dsg_test(${source} ${library} ${LOST3DSG_TEST_ALSO_${module}})
    endforeach()
  endif()
endforeach()

file(GLOB sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*_test.cpp)
foreach(source IN LISTS sources)
  lost3dsg_test(${source} engine ingest query eval)
  get_filename_component(name ${source} NAME_WE)
  target_compile_definitions(${name} PRIVATE LOST3DSG_BINARY="$<TARGET_FILE:lost3dsg>")
  add_dependencies(${name} lost3dsg)
endforeach()
target_compile_definitions(cli_test PRIVATE LOST3DSG_VERSION="${PROJECT_VERSION}")
# Frames with masks load the perception module from the build folder.
add_dependencies(masks_test lost3dsg_perception)

# The query parser under libFuzzer (fuzz/query_parser_fuzz.cpp): built with clang when clang++
# links -fsanitize=fuzzer (setup.sh installs clang and its runtime), then fuzzed for 30 s from the
# golden queries; without it the test reports itself skipped. By hand: docs/query-language.md.
find_program(LOST3DSG_CLANGXX NAMES clang++ clang++-14)
if(LOST3DSG_CLANGXX AND NOT LOST3DSG_FUZZER_LINKS)  # a failed probe runs again next time
  set(probe ${CMAKE_CURRENT_BINARY_DIR}/fuzzer_probe)
  file(WRITE ${probe}.cpp "#include <cstddef>\n#include <cstdint>\nextern \"C\" int "
                          "LLVMFuzzerTestOneInput(const std::uint8_t*, std::size_t) { return 0; }\n")
  execute_process(COMMAND ${LOST3DSG_CLANGXX} -fsanitize=fuzzer,address,undefined ${probe}.cpp
                          -o ${probe}
                  RESULT_VARIABLE probe_status OUTPUT_QUIET ERROR_QUIET)
  if(probe_status EQUAL 0)
    set(LOST3DSG_FUZZER_LINKS ON CACHE BOOL "clang++ links libFuzzer programs" FORCE)
  endif()
endif()
set(fuzzer "")
if(LOST3DSG_CLANGXX AND LOST3DSG_FUZZER_LINKS)
  set(fuzzer ${CMAKE_BINARY_DIR}/fuzz/query_parser_fuzz)
  set(fuzz_sources ${CMAKE_SOURCE_DIR}/fuzz/query_parser_fuzz.cpp ${CMAKE_SOURCE_DIR}/query/lexer.cpp
                   ${CMAKE_SOURCE_DIR}/query/ast.cpp ${CMAKE_SOURCE_DIR}/query/parser.cpp)
  file(GLOB fuzz_headers CONFIGURE_DEPENDS ${CMAKE_SOURCE_DIR}/query/*.h)
  add_custom_command(
    OUTPUT ${fuzzer}
    COMMAND ${CMAKE_COMMAND} -E make_directory ${CMAKE_BINARY_DIR}/fuzz
    COMMAND ${LOST3DSG_CLANGXX} -std=c++20 -g -O1 -fsanitize=fuzzer,address,undefined
            -fno-sanitize-recover=undefined -I${CMAKE_SOURCE_DIR} ${fuzz_sources} -o ${fuzzer}
    DEPENDS ${fuzz_sources} ${fuzz_headers}
    COMMENT "Building the query parser fuzz target with clang (libFuzzer)"
    VERBATIM)
  add_custom_target(query_parser_fuzz ALL DEPENDS ${fuzzer})
endif()
add_test(NAME fuzz_query_parser
         COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/fuzz_query_parser.sh "${fuzzer}"
                 ${CMAKE_SOURCE_DIR}/fuzz/query_parser.dict ${CMAKE_CURRENT_SOURCE_DIR}/golden/query
                 ${CMAKE_SOURCE_DIR}/fuzz/query_parser_findings.txt 300000)
set_tests_properties(fuzz_query_parser PROPERTIES SKIP_RETURN_CODE 77 TIMEOUT 120)

# The ingest under libFuzzer with ASan and UBSan (fuzz/ingest_fuzz.cpp), in its own clang build
# (BUILD/fuzz-ingest, made by `LOST3DSG_FUZZ_BUILD=1 ./setup.sh`: CI does); skipped where it is not
# built, required in CI (LOST3DSG_REQUIRE_FUZZ=1). By hand: docs/ingest-format.md, "Fuzzing".
add_test(NAME fuzz_ingest COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/fuzz_ingest.sh
                                  ${CMAKE_BINARY_DIR}/fuzz-ingest/ingest_fuzz ${CMAKE_SOURCE_DIR} 3000)
set_tests_properties(fuzz_ingest PROPERTIES SKIP_RETURN_CODE 77 TIMEOUT 600)

# The walls between rooms (docs/architecture.md): no include crosses one.
add_test(NAME architecture COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/architecture_test.sh ${CMAKE_SOURCE_DIR})

# The package (docs/install.md): the build installed into a temporary prefix, a client of it built
# with find_package(lost3dsg) and with pkg-config, and run. `ctest -L install` runs it alone.
add_test(NAME install_consumer COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/install/run.sh ${CMAKE_BINARY_DIR})
set_tests_properties(install_consumer PROPERTIES TIMEOUT 900 LABELS install)

# #17: `lost3dsg` loads no OpenCV; lost3dsg-images draws its maps and charts (cli/images.h).
add_test(NAME linked_libraries
         COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/linked_libraries_test.sh ${CMAKE_BINARY_DIR})

# Formatting (docs/architecture.md, "Gates"): every C++ file is as clang-format writes it.
add_test(NAME format COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/format_test.sh ${CMAKE_SOURCE_DIR})

# clang-tidy (docs/architecture.md, "Gates"): .clang-tidy's short list over the rooms; skipped
# where clang-tidy is not installed, required in CI (.ci/run). The longest test: it starts first.
add_test(NAME clang_tidy COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/tidy_test.sh ${CMAKE_SOURCE_DIR}
                                 ${CMAKE_BINARY_DIR}/tidy)
set_tests_properties(clang_tidy PROPERTIES SKIP_RETURN_CODE 77 TIMEOUT 1800 COST 10000)
