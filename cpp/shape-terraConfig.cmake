# CMake package configuration of shape-terra's C interface, installed by cpp/install.sh as
# PREFIX/lib/cmake/shape-terra/shape-terraConfig.cmake. Relocatable: paths are found from
# this file's location.
#
#   find_package(shape-terra CONFIG REQUIRED)
#   target_link_libraries(app PRIVATE shape-terra::shape-terra)        # shared library
#   target_link_libraries(app PRIVATE shape-terra::shape-terra-static) # static archive
#
# The C++ wrapper (shape_terra.hpp) is installed next to shape_terra.h and needs C++17.

get_filename_component(_st_prefix "${CMAKE_CURRENT_LIST_DIR}/../../.." ABSOLUTE)
set(shape-terra_INCLUDE_DIR "${_st_prefix}/include")

if(NOT TARGET shape-terra::shape-terra)
  add_library(shape-terra::shape-terra SHARED IMPORTED)
  set_target_properties(shape-terra::shape-terra PROPERTIES
    IMPORTED_LOCATION "${_st_prefix}/lib/libshape_terra.so"
    IMPORTED_NO_SONAME TRUE
    INTERFACE_INCLUDE_DIRECTORIES "${shape-terra_INCLUDE_DIR}")
endif()

if(NOT TARGET shape-terra::shape-terra-static AND EXISTS "${_st_prefix}/lib/libshape_terra.a")
  find_package(Threads REQUIRED)
  add_library(shape-terra::shape-terra-static STATIC IMPORTED)
  # What the Rust standard library needs from the system (rustc --print native-static-libs).
  set_target_properties(shape-terra::shape-terra-static PROPERTIES
    IMPORTED_LOCATION "${_st_prefix}/lib/libshape_terra.a"
    INTERFACE_INCLUDE_DIRECTORIES "${shape-terra_INCLUDE_DIR}"
    INTERFACE_LINK_LIBRARIES "Threads::Threads;dl;m;rt;gcc_s;util")
endif()

set(shape-terra_FOUND TRUE)
unset(_st_prefix)
