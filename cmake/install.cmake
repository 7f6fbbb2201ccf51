# cmake/install.cmake: lost3dsg installed as a program and as a library, and its Debian package
# (docs/install.md). Included at the end of CMakeLists.txt, once every target exists.
# Under the prefix (cmake --install BUILD --prefix P; the .deb: /usr):
#   bin/lost3dsg                                 the command
#   lib/liblost3dsg.so                           the loadable SQLite extension
#   lib/lost3dsg/liblost3dsg_perception.so       the perception module, which ingest loads
#   lib/liblost3dsg_<library>.a                  the engine's static libraries
#   lib/cmake/lost3dsg/, lib/pkgconfig/          find_package(lost3dsg), pkg-config lost3dsg
#   include/lost3dsg/{engine,ingest,query}/      the headers, at their paths in the checkout
#   share/lost3dsg/data/                         the data folder of installed programs, empty
#   share/lost3dsg/examples/, share/lost3dsg/scripts/fetch-models.sh
#   share/doc/lost3dsg/                          docs/, README.md, LICENSE, NOTICE
include(GNUInstallDirs)
include(CMakePackageConfigHelpers)

# `lost3dsg --version` prints the project's version.
target_compile_definitions(lost3dsg PRIVATE LOST3DSG_VERSION="${PROJECT_VERSION}")

# The engine's libraries, each before the libraries it uses (the order of a static link line):
# query and ingest use the engine's rooms (engine is all of them), and a room is registered
# after the rooms it uses (docs/architecture.md).
get_property(modules GLOBAL PROPERTY LOST3DSG_MODULES)
list(REVERSE modules)
set(LOST3DSG_LIBRARIES query ingest engine ${modules})

foreach(library IN LISTS LOST3DSG_LIBRARIES)
  get_target_property(type ${library} TYPE)
  # Installed file names carry the project's name: a libquery.a in /usr/lib would collide.
  if(NOT type STREQUAL INTERFACE_LIBRARY)
    set_target_properties(${library} PROPERTIES OUTPUT_NAME lost3dsg_${library})
  endif()
  # The checkout (and the build folder) are include folders of the build tree only; installed,
  # include/lost3dsg (the headers include each other as "engine/...") and include (for
  # <lost3dsg/engine/store.h>).
  get_target_property(includes ${library} INTERFACE_INCLUDE_DIRECTORIES)
  if(includes)
    set(exported_includes "")
    foreach(dir IN LISTS includes)
      cmake_path(IS_PREFIX CMAKE_SOURCE_DIR "${dir}" in_source)
      cmake_path(IS_PREFIX CMAKE_BINARY_DIR "${dir}" in_build)
      if(in_source OR in_build)
        set(dir "$<BUILD_INTERFACE:${dir}>")
      endif()
      list(APPEND exported_includes "${dir}")
    endforeach()
    list(APPEND exported_includes "$<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}/lost3dsg>"
                                  "$<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>")
    set_property(TARGET ${library} PROPERTY INTERFACE_INCLUDE_DIRECTORIES "${exported_includes}")
  endif()
endforeach()

# lost3dsg::engine: everything a client links, with C++20, which the headers need. The core is
# exported as lost3dsg::engine_core, the other libraries under their own names.
add_library(lost3dsg_engine INTERFACE)
target_link_libraries(lost3dsg_engine INTERFACE ${LOST3DSG_LIBRARIES})
target_compile_features(lost3dsg_engine INTERFACE cxx_std_20)
set_target_properties(lost3dsg_engine PROPERTIES EXPORT_NAME engine)
set_target_properties(engine PROPERTIES EXPORT_NAME engine_core)
add_library(lost3dsg::engine ALIAS lost3dsg_engine)

install(TARGETS lost3dsg lost3dsg-images RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
install(TARGETS lost3dsg_extension LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR})
# Loaded by ingest when a frame carries masks (ingest/perception_module.h).
install(TARGETS lost3dsg_perception LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR}/lost3dsg)
install(TARGETS ${LOST3DSG_LIBRARIES} lost3dsg_engine EXPORT lost3dsgTargets
        ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR})
# Every header of the libraries, wherever it sits in their folders.
install(DIRECTORY engine ingest query DESTINATION ${CMAKE_INSTALL_INCLUDEDIR}/lost3dsg
        FILES_MATCHING PATTERN "*.h")

# find_package(lost3dsg). Before 1.0 a minor version may break the API: only the same minor
# version is compatible.
set(LOST3DSG_CMAKE_DIR ${CMAKE_INSTALL_LIBDIR}/cmake/lost3dsg)
install(EXPORT lost3dsgTargets NAMESPACE lost3dsg:: DESTINATION ${LOST3DSG_CMAKE_DIR})
configure_package_config_file(cmake/lost3dsgConfig.cmake.in
                              ${CMAKE_BINARY_DIR}/package/lost3dsgConfig.cmake
                              INSTALL_DESTINATION ${LOST3DSG_CMAKE_DIR})
write_basic_package_version_file(${CMAKE_BINARY_DIR}/package/lost3dsgConfigVersion.cmake
                                 COMPATIBILITY SameMinorVersion)
install(FILES ${CMAKE_BINARY_DIR}/package/lost3dsgConfig.cmake
              ${CMAKE_BINARY_DIR}/package/lost3dsgConfigVersion.cmake
        DESTINATION ${LOST3DSG_CMAKE_DIR})

# pkg-config lost3dsg: the same static libraries in link order, then what they link, and the
# libraries' compile definitions (the checkout's data folder, engine/base/data_dir.h).
set(LOST3DSG_PC_LIBS "")
set(LOST3DSG_PC_DEFINITIONS "")
foreach(library IN LISTS LOST3DSG_LIBRARIES)
  get_target_property(type ${library} TYPE)
  if(NOT type STREQUAL INTERFACE_LIBRARY)
    string(APPEND LOST3DSG_PC_LIBS " -llost3dsg_${library}")
  endif()
  get_target_property(definitions ${library} INTERFACE_COMPILE_DEFINITIONS)
  foreach(definition IN LISTS definitions)
    if(definition)
      string(REPLACE "\"" "\\\"" definition "${definition}")  # pkg-config reads quotes as a shell
      string(APPEND LOST3DSG_PC_DEFINITIONS " -D${definition}")
    endif()
  endforeach()
endforeach()
# engine/draw's OpenCV, by library: pkg-config's opencv4 would list all of OpenCV, imgcodecs and
# its ~140 libraries included.
string(APPEND LOST3DSG_PC_LIBS " -lopencv_imgproc -lopencv_core")
# ${pcfiledir}/<this>: the prefix, wherever the files were installed (--prefix, cpack).
file(RELATIVE_PATH LOST3DSG_PC_PREFIX /${CMAKE_INSTALL_LIBDIR}/pkgconfig /)
string(REGEX REPLACE "/$" "" LOST3DSG_PC_PREFIX "${LOST3DSG_PC_PREFIX}")
configure_file(cmake/lost3dsg.pc.in ${CMAKE_BINARY_DIR}/package/lost3dsg.pc @ONLY)
install(FILES ${CMAKE_BINARY_DIR}/package/lost3dsg.pc DESTINATION ${CMAKE_INSTALL_LIBDIR}/pkgconfig)

# The data folder of installed programs (engine/base/data_dir.h: bin/../share/lost3dsg/data),
# made empty: the models (~200 MB) are not copied; fetch-models.sh (which fills the folder beside
# its own) and `lost3dsg models convert` make them there.
install(DIRECTORY DESTINATION share/lost3dsg/data)
install(PROGRAMS scripts/fetch-models.sh DESTINATION share/lost3dsg/scripts)
# The example streams; examples/run.sh runs the checkout's build and stays behind.
install(DIRECTORY examples/ DESTINATION share/lost3dsg/examples PATTERN run.sh EXCLUDE)
install(DIRECTORY docs/ DESTINATION ${CMAKE_INSTALL_DOCDIR})
install(FILES README.md LICENSE NOTICE DESTINATION ${CMAKE_INSTALL_DOCDIR})

# cpack -G DEB (in the build folder): lost3dsg_<version>_<arch>.deb, installing under /usr.
set(CPACK_PACKAGE_NAME lost3dsg)
set(CPACK_PACKAGE_VENDOR "the lost3dsg authors")
if(NOT CPACK_PACKAGE_CONTACT)  # the Maintainer field; -DCPACK_PACKAGE_CONTACT="Name <mail>"
  set(CPACK_PACKAGE_CONTACT "the lost3dsg authors")
endif()
set(CPACK_PACKAGE_DESCRIPTION_SUMMARY
    "persistent spatio-semantic scene graph database for robots (LOST-3DSG)")
string(CONCAT CPACK_PACKAGE_DESCRIPTION
       "lost3dsg keeps a 3D scene graph of the objects a robot perceives true while they move,\n"
       "vanish and reappear, in SQLite, and answers questions about it now and at any past\n"
       "revision. The command lost3dsg, the SQLite extension, and the static libraries with\n"
       "their headers, CMake package and pkg-config file. The models are not included:\n"
       "/usr/share/doc/lost3dsg/install.md says how to make them.")
set(CPACK_RESOURCE_FILE_LICENSE ${CMAKE_SOURCE_DIR}/LICENSE)
set(CPACK_PACKAGING_INSTALL_PREFIX /usr)
set(CPACK_STRIP_FILES ON)  # the command and the extension without their debug information
set(CPACK_GENERATOR DEB)
set(CPACK_DEBIAN_FILE_NAME DEB-DEFAULT)
set(CPACK_DEBIAN_PACKAGE_SECTION science)
# Depends: the packages of the shared libraries the command and the extension load, as
# dpkg-shlibdeps (dpkg-dev, from build-essential) finds them, WordNet, read at run time from
# /usr/share/wordnet, and libcurl, loaded by the HTTP encoder when it is first used
# (engine/embedding/curl_library.h), which dpkg-shlibdeps cannot see.
set(CPACK_DEBIAN_PACKAGE_SHLIBDEPS ON)
set(CPACK_DEBIAN_PACKAGE_DEPENDS "wordnet-base, libcurl4")
# Building a client of the static libraries needs the headers and libraries they use.
set(CPACK_DEBIAN_PACKAGE_SUGGESTS
    "libsqlite3-dev, libeigen3-dev, nlohmann-json3-dev, libpng-dev, libopencv-dev")
include(CPack)
