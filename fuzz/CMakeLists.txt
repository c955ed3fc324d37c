# SPDX-License-Identifier: BSD-3-Clause
#
# The libFuzzer target of the .ppss decoder: a standalone project, so that the sanitizer and fuzzer
# instrumentation never reach the main build.
#
#   cmake -S fuzz -B build-fuzz -DCMAKE_CXX_COMPILER=clang++
#   cmake --build build-fuzz -j2
#   build-fuzz/fuzz_decoder fuzz/corpus        (or: bash scripts/fuzz_decoder.sh SECONDS)
#
# The library sources the decoder needs are compiled again here, from ../src, with the fuzzer's flags.
cmake_minimum_required(VERSION 3.16)
# C as well as C++: Debian's PCL 1.13 with the surface component does not configure without it.
project(pcl_ppss_fuzz LANGUAGES C CXX)

if(NOT CMAKE_CXX_COMPILER_ID MATCHES "Clang")
  message(FATAL_ERROR "The fuzz target needs clang (libFuzzer): configure with -DCMAKE_CXX_COMPILER=clang++ "
                      "(found ${CMAKE_CXX_COMPILER_ID})")
endif()

set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
# The flags below set the optimization level: no build type's own -O2/-O3/-DNDEBUG on top of them.
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE None CACHE STRING "Build type (the fuzz flags set -O1 -g themselves)" FORCE)
endif()

get_filename_component(PCL_PPSS_ROOT "${CMAKE_CURRENT_SOURCE_DIR}/.." ABSOLUTE)

include(GenerateExportHeader)

# The PCL components of the main build's library (PCL_PPSS_PCL_COMPONENTS there; io and features,
# which only its tools and tests use, are not needed).
set(PCL_PPSS_FUZZ_PCL_COMPONENTS common search kdtree filters surface)
find_package(PCL 1.13 REQUIRED COMPONENTS ${PCL_PPSS_FUZZ_PCL_COMPONENTS})
find_package(Eigen3 REQUIRED NO_MODULE)
find_package(Boost REQUIRED)   # headers only: Boost.CRC (codec/detail/byte_io.h)

# No OpenMP: every use in the sources (omp.h, omp_get_max_threads, omp_get_thread_num) is under
# #ifdef _OPENMP and the pragmas are ignored without -fopenmp, so the code runs serially and clang
# needs no OpenMP runtime (libomp-dev) here. A single thread also keeps the fuzzer deterministic.
set(PCL_PPSS_FUZZ_FLAGS -fsanitize=fuzzer,address,undefined -fno-sanitize-recover=undefined -g -O1
    -fno-omit-frame-pointer)
# Sanitizer instrumentation without libFuzzer's main, for the library objects.
set(PCL_PPSS_FUZZ_LIBRARY_FLAGS -fsanitize=fuzzer-no-link,address,undefined -fno-sanitize-recover=undefined
    -g -O1 -fno-omit-frame-pointer)
# As in the main build: the decoder repeats the encoder's floating-point work bit for bit.
add_compile_options(-ffp-contract=off -fno-fast-math -Wall -Wextra -Wno-unknown-pragmas)

# ---------------------------------------------------------------------------------------------- library
# The library's sources, read from the main build's add_library(pcl_ppss ...) so that the two lists
# cannot drift apart, without what the decoder never reaches: src/eval (the error measures) and
# src/mls_smoothing.cpp (the MLS smoothing filter).
file(READ "${PCL_PPSS_ROOT}/CMakeLists.txt" PCL_PPSS_TOP_LEVEL)
set_property(DIRECTORY APPEND PROPERTY CMAKE_CONFIGURE_DEPENDS "${PCL_PPSS_ROOT}/CMakeLists.txt")
string(REGEX MATCH "add_library\\(pcl_ppss[ \t\r\n]+[^)]*\\)" PCL_PPSS_LIBRARY_BLOCK "${PCL_PPSS_TOP_LEVEL}")
string(REGEX MATCHALL "src/[A-Za-z0-9_/]+\\.cpp" PCL_PPSS_FUZZ_SOURCES "${PCL_PPSS_LIBRARY_BLOCK}")
list(FILTER PCL_PPSS_FUZZ_SOURCES EXCLUDE REGEX "^src/eval/|^src/mls_smoothing\\.cpp$")
if(NOT PCL_PPSS_FUZZ_SOURCES MATCHES "src/codec/stream_codec\\.cpp")
  message(FATAL_ERROR "Could not read the library's sources from ${PCL_PPSS_ROOT}/CMakeLists.txt")
endif()
list(TRANSFORM PCL_PPSS_FUZZ_SOURCES PREPEND "${PCL_PPSS_ROOT}/")

add_library(pcl_ppss_fuzzlib STATIC ${PCL_PPSS_FUZZ_SOURCES})
# include/pcl_ppss/pcl_ppss_export.h is written by the main build (generate_export_header); the same
# header here, for a static library (PCL_PPSS_STATIC_DEFINE: the export macros are empty).
generate_export_header(pcl_ppss_fuzzlib
  BASE_NAME PCL_PPSS
  EXPORT_FILE_NAME "${CMAKE_CURRENT_BINARY_DIR}/include/pcl_ppss/pcl_ppss_export.h")
target_compile_definitions(pcl_ppss_fuzzlib PUBLIC PCL_PPSS_STATIC_DEFINE ${PCL_DEFINITIONS})
target_include_directories(pcl_ppss_fuzzlib PUBLIC
  "${PCL_PPSS_ROOT}/include"
  "${CMAKE_CURRENT_BINARY_DIR}/include")
target_include_directories(pcl_ppss_fuzzlib SYSTEM PUBLIC ${PCL_INCLUDE_DIRS} ${Boost_INCLUDE_DIRS})
target_compile_options(pcl_ppss_fuzzlib PRIVATE ${PCL_PPSS_FUZZ_LIBRARY_FLAGS})
# The geometry (MLS fits, candidates, refiner) keeps edge coverage and the sanitizers but not the
# comparison tracing: in Eigen's small fixed-size loops at -O1 it took over a third of the time of a
# decode (the seeds decode nearly twice as fast without it), and the stream's bytes are compared in
# the codec sources, which keep it.
set(PCL_PPSS_FUZZ_GEOMETRY_SOURCES ${PCL_PPSS_FUZZ_SOURCES})
list(FILTER PCL_PPSS_FUZZ_GEOMETRY_SOURCES EXCLUDE REGEX "/src/codec/")
set_source_files_properties(${PCL_PPSS_FUZZ_GEOMETRY_SOURCES} PROPERTIES
  COMPILE_OPTIONS "-fno-sanitize-coverage=trace-cmp")
set(PCL_PPSS_FUZZ_PCL_TARGETS)
foreach(component IN LISTS PCL_PPSS_FUZZ_PCL_COMPONENTS)
  list(APPEND PCL_PPSS_FUZZ_PCL_TARGETS pcl_${component})
endforeach()
# FLANN's headers (mls/point_spacing.cpp queries its kd-tree directly) call LZ4, which a static
# library's users must link themselves (the main build's shared library finds it through FLANN's).
find_library(PCL_PPSS_LZ4_LIBRARY lz4 REQUIRED)
target_link_libraries(pcl_ppss_fuzzlib PUBLIC ${PCL_PPSS_FUZZ_PCL_TARGETS} Eigen3::Eigen ${PCL_PPSS_LZ4_LIBRARY})

# ---------------------------------------------------------------------------------------------- fuzz target
add_executable(fuzz_decoder fuzz_decoder.cpp fuzz_points.cpp)
target_compile_options(fuzz_decoder PRIVATE ${PCL_PPSS_FUZZ_FLAGS})
target_link_options(fuzz_decoder PRIVATE ${PCL_PPSS_FUZZ_FLAGS})
target_link_libraries(fuzz_decoder PRIVATE pcl_ppss_fuzzlib)

# The tiled container's reader (fuzz_container.cpp): scripts/fuzz_decoder.sh runs it after the decoder.
add_executable(fuzz_container fuzz_container.cpp)
target_compile_options(fuzz_container PRIVATE ${PCL_PPSS_FUZZ_FLAGS})
target_link_options(fuzz_container PRIVATE ${PCL_PPSS_FUZZ_FLAGS})
target_link_libraries(fuzz_container PRIVATE pcl_ppss_fuzzlib)
