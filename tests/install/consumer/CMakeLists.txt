# A client of the installed lost3dsg (tests/install/run.sh):
#   cmake -S tests/install/consumer -B BUILD -DCMAKE_PREFIX_PATH=<where lost3dsg is installed>
cmake_minimum_required(VERSION 3.25)
project(lost3dsg_consumer LANGUAGES CXX)

find_package(lost3dsg REQUIRED)
add_executable(consumer main.cpp)
target_link_libraries(consumer PRIVATE lost3dsg::engine)
