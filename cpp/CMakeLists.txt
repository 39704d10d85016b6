# Builds the OpenMesh harness and the C error test against an installed shape-terra, the way a
# host application would:
#
#   cpp/install.sh /tmp/st
#   cmake -S cpp -B /tmp/st-build -DCMAKE_PREFIX_PATH=/tmp/st && cmake --build /tmp/st-build
#   /tmp/st-build/shape-terra-harness part.stl > report.json
cmake_minimum_required(VERSION 3.16)
project(shape_terra_hosts LANGUAGES C CXX)

set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_C_STANDARD 11)

find_package(shape-terra 0.1 CONFIG REQUIRED)
find_package(Threads REQUIRED)
# Debian's libopenmesh-dev ships a pkg-config file (and CMake targets OpenMeshCore).
find_package(PkgConfig REQUIRED)
pkg_check_modules(OPENMESH REQUIRED IMPORTED_TARGET openmesh)

add_executable(shape-terra-harness harness.cpp)
target_link_libraries(shape-terra-harness PRIVATE shape-terra::shape-terra PkgConfig::OPENMESH)
target_compile_options(shape-terra-harness PRIVATE -Wall -Wextra)

add_executable(c_error_test c_error_test.c)
target_link_libraries(c_error_test PRIVATE shape-terra::shape-terra Threads::Threads m)
target_compile_options(c_error_test PRIVATE -Wall -Wextra)
