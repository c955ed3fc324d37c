# SPDX-License-Identifier: BSD-3-Clause
# A downstream project of an installed pcl_ppss: what a user's CMakeLists.txt needs, and no more.
cmake_minimum_required(VERSION 3.16)
# C++ only, as a user's project may be: finding pcl_ppss (and PCL through it) must not need C.
project(ppss_downstream VERSION 0.1.0 LANGUAGES CXX)

set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

find_package(pcl_ppss 0.1 REQUIRED)
message(STATUS "pcl_ppss ${pcl_ppss_VERSION} from ${pcl_ppss_DIR}")

# The exported target carries the floating-point options that bit-exact decoding needs, so that
# templates instantiated here (PCL_NO_PRECOMPILE, other point types) compute as the library does.
get_target_property(ppss_options pcl_ppss::pcl_ppss INTERFACE_COMPILE_OPTIONS)
foreach(option IN ITEMS -ffp-contract=off -fno-fast-math)
  if(NOT option IN_LIST ppss_options)
    message(FATAL_ERROR "pcl_ppss::pcl_ppss does not export ${option} (its options: ${ppss_options})")
  endif()
endforeach()

add_executable(ppss_downstream main.cpp)
target_link_libraries(ppss_downstream PRIVATE pcl_ppss::pcl_ppss)

install(TARGETS ppss_downstream RUNTIME DESTINATION bin)
