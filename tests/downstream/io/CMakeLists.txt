# SPDX-License-Identifier: BSD-3-Clause
# A downstream project of an installed pcl_ppss that asks for the component io (pcl_ppss::pcl_ppss_io:
# the guarded PCD/PLY reader). PCL's io finds VTK, whose config needs the C language: this project
# enables C, where tests/downstream (pcl_ppss::pcl_ppss alone) stays C++ only.
cmake_minimum_required(VERSION 3.16)
project(ppss_downstream_io VERSION 0.1.0 LANGUAGES C CXX)

set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

find_package(pcl_ppss 0.1 REQUIRED COMPONENTS io)
message(STATUS "pcl_ppss ${pcl_ppss_VERSION} with io from ${pcl_ppss_DIR}")
if(NOT TARGET pcl_ppss::pcl_ppss_io)
  message(FATAL_ERROR "find_package(pcl_ppss COMPONENTS io) defined no pcl_ppss::pcl_ppss_io")
endif()

add_executable(ppss_downstream_io main.cpp)
target_link_libraries(ppss_downstream_io PRIVATE pcl_ppss::pcl_ppss_io)

# A stage written for PCL's octree codec, instantiated with it and with PPSSCodec (PCL's io holds the
# octree codec; the component io found it).
add_executable(ppss_downstream_codecs codecs.cpp)
target_link_libraries(ppss_downstream_codecs PRIVATE pcl_ppss::pcl_ppss pcl_io)
