cmake_minimum_required(VERSION 3.25)
# C only for find_package(MPI), which PCL's configuration needs (see "Perception" below).
project(lost3dsg VERSION 0.1.0 LANGUAGES C CXX)

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_POSITION_INDEPENDENT_CODE ON)
if(NOT CMAKE_BUILD_TYPE)
  set(CMAKE_BUILD_TYPE RelWithDebInfo)
endif()
add_compile_options(-Wall -Wextra -Wpedantic)
# A gate (docs/architecture.md, "Gates"): our code builds without a warning. Off for a build with
# a newer compiler whose new warnings should not stop a user: -DLOST3DSG_WERROR=OFF.
option(LOST3DSG_WERROR "treat compiler warnings as errors" ON)
if(LOST3DSG_WERROR)
  add_compile_options(-Werror)
endif()
# The ingest fuzzer's own build (tests/fuzz_ingest.sh configures it with clang++): every module
# instrumented for libFuzzer's coverage, AddressSanitizer and UndefinedBehaviorSanitizer, and only
# the target ingest_fuzz built (fuzz/ingest_fuzz.cpp).
option(LOST3DSG_FUZZ "a clang build for the ingest fuzz target, with sanitizers" OFF)
if(LOST3DSG_FUZZ)
  add_compile_options(-fsanitize=address,undefined,fuzzer-no-link -fno-sanitize-recover=undefined)
  add_link_options(-fsanitize=address,undefined)
endif()
# Link only the shared libraries actually used: OpenCV (and PCL) pull in ~140 libraries whose
# loading alone took 0.25 s at every start of the CLI.
add_link_options(-Wl,--as-needed)

include(GNUInstallDirs)
find_package(SQLite3 REQUIRED)
find_package(Eigen3 3.4 REQUIRED NO_MODULE)
find_package(nlohmann_json 3 REQUIRED)
find_package(CURL REQUIRED)
find_package(CLI11 REQUIRED)
find_package(OpenCV REQUIRED COMPONENTS core imgproc)
find_package(PNG REQUIRED)
find_package(GTest REQUIRED)
find_package(Threads REQUIRED)

# Schema migrations (schema/NNN_name.sql) are embedded into the binary at build time.
file(GLOB LOST3DSG_MIGRATIONS CONFIGURE_DEPENDS ${CMAKE_SOURCE_DIR}/schema/*.sql)
list(SORT LOST3DSG_MIGRATIONS)
string(REPLACE ";" "|" LOST3DSG_MIGRATION_LIST "${LOST3DSG_MIGRATIONS}")  # one argument
set(LOST3DSG_MIGRATIONS_CPP ${CMAKE_BINARY_DIR}/generated/migrations_data.cpp)
add_custom_command(
  OUTPUT ${LOST3DSG_MIGRATIONS_CPP}
  COMMAND ${CMAKE_COMMAND} -DOUT=${LOST3DSG_MIGRATIONS_CPP} "-DFILES=${LOST3DSG_MIGRATION_LIST}"
          -P ${CMAKE_SOURCE_DIR}/cmake/embed_migrations.cmake
  DEPENDS ${LOST3DSG_MIGRATIONS} ${CMAKE_SOURCE_DIR}/cmake/embed_migrations.cmake
  COMMENT "Embedding schema migrations"
  VERBATIM)
# Generated code is not ours to lint: the clang-tidy gate's unity files leave it out.
set_source_files_properties(${LOST3DSG_MIGRATIONS_CPP} PROPERTIES SKIP_UNITY_BUILD_INCLUSION ON)

# engine: the one library, built from rooms (engine/<room>/, docs/architecture.md) so that each
# builds and tests on its own and links only what it uses. engine/<room>/*.cpp becomes
# engine_<room>; a room lists the rooms and libraries it uses. `engine` is all of them.
function(lost3dsg_module name)
  file(GLOB sources CONFIGURE_DEPENDS ${CMAKE_SOURCE_DIR}/engine/${name}/*.cpp)
  add_library(engine_${name} STATIC ${sources} ${LOST3DSG_MODULE_EXTRA_SOURCES})
  target_include_directories(engine_${name} PUBLIC ${CMAKE_SOURCE_DIR})
  target_link_libraries(engine_${name} PUBLIC ${ARGN})
  set_property(GLOBAL APPEND PROPERTY LOST3DSG_MODULES engine_${name})
endfunction()
lost3dsg_module(base Eigen3::Eigen)
lost3dsg_module(image PNG::PNG)
# libcurl is loaded by the HTTP encoder on first use (engine/embedding/curl_library.h), not
# linked: loading it cost every start of lost3dsg about 13 ms. Its headers are used.
lost3dsg_module(embedding engine_base Threads::Threads ${CMAKE_DL_LIBS})
target_include_directories(engine_embedding SYSTEM PRIVATE ${CURL_INCLUDE_DIRS})
lost3dsg_module(similarity engine_embedding SQLite::SQLite3)
set(LOST3DSG_MODULE_EXTRA_SOURCES ${LOST3DSG_MIGRATIONS_CPP})
lost3dsg_module(store engine_similarity nlohmann_json::nlohmann_json)
set(LOST3DSG_MODULE_EXTRA_SOURCES)
lost3dsg_module(tracking engine_store)
lost3dsg_module(export engine_store engine_similarity)
# Pictures of the scene (docs/planning.md, "Pictures"): maps drawn with OpenCV's core and imgproc
# (imgcodecs, which pulls in GDAL and ~140 libraries, is linked by nothing: engine/image writes the
# PNGs). OpenCV is this room's alone; still, loading core and imgproc and their ~20 libraries
# takes about 10 ms of every start of the CLI (issue #17 wants them out of the main binary).
lost3dsg_module(draw engine_export engine_image)
target_link_libraries(engine_draw PRIVATE opencv_core opencv_imgproc)
target_include_directories(engine_draw SYSTEM PRIVATE ${OpenCV_INCLUDE_DIRS})
# Models live in LOST3DSG_DATA, else in the checkout's data/ folder (filled by setup.sh).
target_compile_definitions(engine_base PUBLIC LOST3DSG_DEFAULT_DATA_DIR="${CMAKE_SOURCE_DIR}/data")
# The similarity SQL functions as a loadable SQLite extension (build/liblost3dsg.so; in the sqlite3
# shell: `.load build/liblost3dsg`). Its own build of sqlite_functions.cpp calls SQLite through the
# host's sqlite3_api table; --as-needed leaves out libsqlite3, --exclude-libs hides our symbols.
add_library(lost3dsg_extension MODULE engine/similarity/extension/lost3dsg_extension.cpp
                                      engine/similarity/sqlite_functions.cpp)
target_compile_definitions(lost3dsg_extension PRIVATE LOST3DSG_SQLITE_EXTENSION)
target_link_libraries(lost3dsg_extension PRIVATE engine_similarity)
target_link_options(lost3dsg_extension PRIVATE -Wl,--as-needed -Wl,--exclude-libs,ALL)
set_target_properties(lost3dsg_extension PROPERTIES OUTPUT_NAME lost3dsg
                                                    CXX_VISIBILITY_PRESET hidden)

# Perception (docs/perception.md): a detection's pixels to its box, with PCL and OpenCV's core and
# imgproc, this room's alone. Not part of `engine`: programs reach it through the module that
# ingest loads on the first frame that carries a mask (ingest/perception_module.h), so that no
# other start of lost3dsg loads PCL, OpenCV and the ~40 libraries they need.
# Debian's PCL configuration finds VTK, whose targets name MPI::MPI_C: MPI's C part first.
find_package(MPI REQUIRED COMPONENTS C)
find_package(PCL 1.13 REQUIRED COMPONENTS common filters segmentation features)
file(GLOB PERCEPTION_SOURCES CONFIGURE_DEPENDS engine/perception/*.cpp)
add_library(engine_perception STATIC ${PERCEPTION_SOURCES})
target_include_directories(engine_perception PUBLIC ${CMAKE_SOURCE_DIR})
target_link_libraries(engine_perception PUBLIC engine_base
                      PRIVATE pcl_common pcl_filters pcl_segmentation pcl_features opencv_core
                              opencv_imgproc)
target_include_directories(engine_perception SYSTEM PRIVATE ${PCL_INCLUDE_DIRS}
                                                            ${OpenCV_INCLUDE_DIRS})
add_library(lost3dsg_perception MODULE engine/perception/module/perception_module.cpp)
target_link_libraries(lost3dsg_perception PRIVATE engine_perception pcl_common)
target_include_directories(lost3dsg_perception SYSTEM PRIVATE ${PCL_INCLUDE_DIRS})
target_link_options(lost3dsg_perception PRIVATE -Wl,--exclude-libs,ALL)
set_target_properties(lost3dsg_perception PROPERTIES CXX_VISIBILITY_PRESET hidden)

get_property(modules GLOBAL PROPERTY LOST3DSG_MODULES)
add_library(engine INTERFACE)
target_link_libraries(engine INTERFACE ${modules})

# ingest and query sit on top of the engine.
foreach(layer ingest query)
  file(GLOB sources CONFIGURE_DEPENDS ${layer}/*.cpp)
  if(sources)
    add_library(${layer} STATIC ${sources})
    target_link_libraries(${layer} PUBLIC engine)
  else()
    add_library(${layer} INTERFACE)
    target_link_libraries(${layer} INTERFACE engine)
  endif()
endforeach()
# The perception module's paths (ingest/perception_module.h): the build folder's, and the installed
# one's relative to the prefix (PREFIX/bin/lost3dsg finds PREFIX/LIBDIR/lost3dsg/).
target_compile_definitions(ingest PRIVATE
  LOST3DSG_PERCEPTION_BUILD_PATH="$<TARGET_FILE:lost3dsg_perception>"
  LOST3DSG_PERCEPTION_INSTALLED="${CMAKE_INSTALL_LIBDIR}/lost3dsg/$<TARGET_FILE_NAME:lost3dsg_perception>")
target_link_libraries(ingest PUBLIC ${CMAKE_DL_LIBS})

# eval: the simulator, the metrics and the evaluation suites (docs/evaluation.md); the engine
# links none of it. It scores runs through the real parser (ingest); its charts are drawn with
# OpenCV's core and imgproc, as engine/draw's maps are, with engine/draw's primitives.
file(GLOB EVAL_SOURCES CONFIGURE_DEPENDS eval/*.cpp)
add_library(eval STATIC ${EVAL_SOURCES})
target_link_libraries(eval PUBLIC engine ingest PRIVATE opencv_core opencv_imgproc)
target_include_directories(eval SYSTEM PRIVATE ${OpenCV_INCLUDE_DIRS})

file(GLOB CLI_SOURCES CONFIGURE_DEPENDS cli/*.cpp)
add_executable(lost3dsg ${CLI_SOURCES})
target_link_libraries(lost3dsg PRIVATE engine ingest query eval CLI11::CLI11)
# The interactive shell (cli/cmd_shell.cpp) edits lines with GNU readline (libreadline-dev).
find_library(READLINE_LIBRARY readline REQUIRED)
target_link_libraries(lost3dsg PRIVATE ${READLINE_LIBRARY})
# lost3dsg-images draws the maps and charts for lost3dsg (cli/images.h): the one program that
# loads OpenCV, whose libraries cost every start about 10 ms. lost3dsg references no OpenCV
# code, so --as-needed leaves OpenCV out of it (ctest linked_libraries).
add_executable(lost3dsg-images cli/images/lost3dsg_images.cpp)
target_link_libraries(lost3dsg-images PRIVATE engine eval)
add_dependencies(lost3dsg lost3dsg_perception)  # loaded by ingest on the first mask

if(LOST3DSG_FUZZ)
  add_executable(ingest_fuzz EXCLUDE_FROM_ALL fuzz/ingest_fuzz.cpp)
  target_link_libraries(ingest_fuzz PRIVATE ingest)
  target_link_options(ingest_fuzz PRIVATE -fsanitize=fuzzer)
  target_compile_definitions(
    ingest_fuzz PRIVATE LOST3DSG_FUZZ_DEPTH_PNG="${CMAKE_SOURCE_DIR}/tests/data/png/depth_4x3_16bit.png")
  return()  # nothing else is built or tested in it
endif()

# Benchmarks (Google Benchmark): build/bench/<name>; never run by the tests.
find_package(benchmark REQUIRED)
foreach(bench embedding:engine_embedding similarity:engine_similarity scene_update:engine_tracking query:query
              draw:engine_draw perception:eval)
  string(REPLACE ":" ";" parts ${bench})
  list(GET parts 0 name)
  list(GET parts 1 library)
  add_executable(${name}_bench bench/${name}_bench.cpp)
  target_link_libraries(${name}_bench PRIVATE ${library} benchmark::benchmark)
  set_target_properties(${name}_bench PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/bench)
endforeach()
add_dependencies(perception_bench lost3dsg_perception)
# The pictures of docs/perception.md: build/bench/perception_pictures docs/perception_steps.png
add_executable(perception_pictures bench/perception_pictures.cpp)
target_link_libraries(perception_pictures PRIVATE eval engine_perception opencv_core opencv_imgproc)
target_include_directories(perception_pictures SYSTEM PRIVATE ${OpenCV_INCLUDE_DIRS})
set_target_properties(perception_pictures PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/bench)

enable_testing()
add_subdirectory(tests)
# The extension tests load build/liblost3dsg.so.
add_dependencies(sqlite_functions_test lost3dsg_extension)
add_dependencies(extension_test lost3dsg_extension)

# Install rules, the CMake and pkg-config packages, and the Debian package (docs/install.md).
include(${CMAKE_SOURCE_DIR}/cmake/install.cmake)
