# SPDX-License-Identifier: BSD-3-Clause
cmake_minimum_required(VERSION 3.16)
# C as well as C++: Debian's PCL 1.13 with the surface or io components does not configure without it.
project(pcl_ppss VERSION 0.1.0 LANGUAGES C CXX)

set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

include(CTest)   # defines BUILD_TESTING (ON by default)
include(GNUInstallDirs)
include(GenerateExportHeader)
include(CMakePackageConfigHelpers)

option(BUILD_SHARED_LIBS "Build pcl_ppss as a shared library" ON)
option(PCL_PPSS_BUILD_SAMPLES "Build the command-line tools under samples/" ON)
option(PCL_PPSS_BUILD_BENCH "Build the benchmarks under bench/" ON)
option(PCL_PPSS_BUILD_PYTHON "Build the Python package under python/ (needs pybind11-dev)" ON)
set(PCL_PPSS_DATA_DIR "${CMAKE_CURRENT_SOURCE_DIR}/data" CACHE PATH "Bundled models used by tests and benchmarks")

# Components the library links (kept in one list: the package config repeats it for users). No
# surface: the public headers use only pcl/surface/processing.h (the CloudSurfaceProcessing template,
# header-only, in the include directory of common) and the library no symbol of libpcl_surface, while
# Debian's PCLConfig finds VTK for surface, which fails in a project without the C language (a user's may be C++ only).
# Keep out every component that finds VTK (surface, io, 2d, features, visualization).
set(PCL_PPSS_PCL_COMPONENTS common search kdtree filters)
# surface, io and features: the tools, tests and benches only.
find_package(PCL 1.13 REQUIRED COMPONENTS ${PCL_PPSS_PCL_COMPONENTS} surface io features)
find_package(Eigen3 REQUIRED NO_MODULE)
find_package(OpenMP REQUIRED COMPONENTS CXX)

# The decoder repeats the encoder's floating-point work bit for bit: no contraction into FMAs, no
# fast-math, on every target of this project; and, as the library's PUBLIC compile options below,
# on every user's target that links pcl_ppss::pcl_ppss (which compiles the templates with
# PCL_NO_PRECOMPILE, or other point types, in its own translation units).
set(PCL_PPSS_FP_OPTIONS -ffp-contract=off -fno-fast-math)
add_compile_options(${PCL_PPSS_FP_OPTIONS} -Wall -Wextra)

# The sanitizer build (scripts/run_sanitizers.sh): the code under test (the library, the tools'
# library and the tools) compiled with AddressSanitizer and UBSan; the tests' own code and GoogleTest
# keep the build type's plain flags, so that ccache hands them over from the normal build. Every
# program links the sanitizers' runtime. See the script for the options' reasons.
option(PCL_PPSS_SANITIZE "Compile the library and the tools with ASan + UBSan (the tests link the runtime)" OFF)
set(PCL_PPSS_SANITIZE_OPTIONS)
if(PCL_PPSS_SANITIZE)
  set(PCL_PPSS_SANITIZE_OPTIONS -fsanitize=address,undefined -fno-sanitize-recover=undefined
      -fno-omit-frame-pointer -fno-sanitize-address-use-after-scope -O2 -g1 -D_GLIBCXX_ASSERTIONS
      -DEIGEN_MALLOC_ALREADY_ALIGNED=1)
  add_link_options(-fsanitize=address,undefined)
endif()

# ---------------------------------------------------------------------------------------------- library
add_library(pcl_ppss
  src/common/limits.cpp
  src/mls/local_frame.cpp
  src/mls/reference_plane.cpp
  src/mls/reference_plane_energy.cpp
  src/mls/reference_plane_start.cpp
  src/mls/fit_residuals.cpp
  src/mls/point_normals.cpp
  src/mls/local_polynomial.cpp
  src/mls/differential_geometry.cpp
  src/mls/mls_projection.cpp
  src/mls/cell_grid.cpp
  src/mls/point_spacing.cpp
  src/mls/linear_height.cpp
  src/mls_surface.cpp
  src/mls_smoothing.cpp
  src/point_spacing.cpp
  src/refine/convex_hull.cpp
  src/refine/grid_hash.cpp
  src/refine/candidates.cpp
  src/refine/level_schedule.cpp
  src/refine/hierarchy_builder.cpp
  src/refine/candidate_acceptance.cpp
  src/refine/candidate_insertion.cpp
  src/refine/surface_geometry.cpp
  src/refine/target_spacing.cpp
  src/refine/spacing_map.cpp
  src/refine/coverage.cpp
  src/refine/band_filter.cpp
  src/refine/adaptive_refinement.cpp
  src/refine/base_selection.cpp
  src/refine/refinement.cpp
  src/refine/level_attributes.cpp
  src/ppss_refiner.cpp
  src/ppss_base_sampler.cpp
  src/eval/triangle_mesh.cpp
  src/eval/error_measures.cpp
  src/eval/spacing_field.cpp
  src/eval/attribute_psnr.cpp
  src/eval/point_distortion.cpp
  src/codec/range_coder.cpp
  src/codec/base_set_coder.cpp
  src/codec/point_layer_coder.cpp
  src/codec/point_layer_contexts.cpp
  src/codec/spacing_coder.cpp
  src/codec/depth_image_coder.cpp
  src/codec/depth_image_pixels.cpp
  src/codec/displacement_coder.cpp
  src/codec/displacement_predictor.cpp
  src/codec/attribute_coder.cpp
  src/codec/stream_format_write.cpp
  src/codec/stream_format_read.cpp
  src/codec/stream_header_checks.cpp
  src/codec/stream_codec.cpp
  src/codec/base_scale.cpp
  src/codec/stream_common.cpp
  src/codec/local_schedule.cpp
  src/codec/local_hierarchy.cpp
  src/codec/stream_parts.cpp
  src/codec/stream_encoder.cpp
  src/codec/stream_decoder.cpp
  src/codec/incremental_decoder.cpp
  src/codec/stream_attributes.cpp
  src/codec/points_chunk.cpp
  src/codec/tiling.cpp
  src/codec/tile_container.cpp
  src/codec/container_reader.cpp
  src/codec/container_index_write.cpp
  src/codec/container_index_read.cpp
  src/codec/container_checks.cpp
  src/codec/tile_binning.cpp
)
add_library(pcl_ppss::pcl_ppss ALIAS pcl_ppss)
generate_export_header(pcl_ppss
  BASE_NAME PCL_PPSS
  EXPORT_FILE_NAME "${CMAKE_CURRENT_BINARY_DIR}/include/pcl_ppss/pcl_ppss_export.h")
target_include_directories(pcl_ppss PUBLIC
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
  $<BUILD_INTERFACE:${CMAKE_CURRENT_BINARY_DIR}/include>
  $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
target_include_directories(pcl_ppss SYSTEM PUBLIC "$<BUILD_INTERFACE:${PCL_INCLUDE_DIRS}>")
target_compile_definitions(pcl_ppss PUBLIC ${PCL_DEFINITIONS})
target_compile_options(pcl_ppss INTERFACE ${PCL_PPSS_FP_OPTIONS})
set(PCL_PPSS_PCL_TARGETS)
foreach(component IN LISTS PCL_PPSS_PCL_COMPONENTS)
  list(APPEND PCL_PPSS_PCL_TARGETS pcl_${component})
endforeach()
target_link_libraries(pcl_ppss PUBLIC ${PCL_PPSS_PCL_TARGETS} Eigen3::Eigen OpenMP::OpenMP_CXX)
target_compile_options(pcl_ppss PRIVATE ${PCL_PPSS_SANITIZE_OPTIONS})
set_target_properties(pcl_ppss PROPERTIES
  VERSION ${PROJECT_VERSION}
  SOVERSION ${PROJECT_VERSION_MAJOR}.${PROJECT_VERSION_MINOR}
  POSITION_INDEPENDENT_CODE ON)

# ---------------------------------------------------------------------------------------------- io
# pcl_ppss_io (pcl_ppss::pcl_ppss_io, include/pcl_ppss/io/): the guarded PCD/PLY reader (header
# promises checked, chunked reading, the field layout), the attribute writer and the container
# header, for the tools, the Python module and the benches. A library of its own because it links
# PCL's io, which finds VTK: pcl_ppss keeps out of it (PCL_PPSS_PCL_COMPONENTS). Installed with its own
# export set; the package config loads it for find_package(pcl_ppss COMPONENTS io) only.
add_library(pcl_ppss_io
  src/io/cloud_header.cpp
  src/io/cloud_fields.cpp
  src/io/cloud_reader.cpp
  src/io/cloud_chunks.cpp
  src/io/container_header.cpp
)
add_library(pcl_ppss::pcl_ppss_io ALIAS pcl_ppss_io)
generate_export_header(pcl_ppss_io
  BASE_NAME PCL_PPSS_IO
  EXPORT_FILE_NAME "${CMAKE_CURRENT_BINARY_DIR}/include/pcl_ppss/io/pcl_ppss_io_export.h")
target_link_libraries(pcl_ppss_io PUBLIC pcl_ppss PRIVATE pcl_io)
target_compile_options(pcl_ppss_io PRIVATE ${PCL_PPSS_SANITIZE_OPTIONS})
# Installed beside libpcl_ppss, it finds it there ($ORIGIN) in any prefix.
set_target_properties(pcl_ppss_io PROPERTIES
  VERSION ${PROJECT_VERSION}
  SOVERSION ${PROJECT_VERSION_MAJOR}.${PROJECT_VERSION_MINOR}
  POSITION_INDEPENDENT_CODE ON
  INSTALL_RPATH "$ORIGIN")
install(TARGETS pcl_ppss_io EXPORT pcl_ppss_ioTargets
  LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR}
  ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR}
  RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR}
  INCLUDES DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
install(FILES "${CMAKE_CURRENT_BINARY_DIR}/include/pcl_ppss/io/pcl_ppss_io_export.h"
  DESTINATION ${CMAKE_INSTALL_INCLUDEDIR}/pcl_ppss/io)
install(EXPORT pcl_ppss_ioTargets NAMESPACE pcl_ppss:: DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/pcl_ppss)

# ---------------------------------------------------------------------------------------------- tools
# samples/ defines the tools' common library even without the tools: the Python package links it.
if(PCL_PPSS_BUILD_SAMPLES OR PCL_PPSS_BUILD_PYTHON)
  add_subdirectory(samples)
endif()
if(BUILD_TESTING)
  enable_testing()
  add_subdirectory(tests)
endif()
if(PCL_PPSS_BUILD_BENCH)
  add_subdirectory(bench)
endif()
if(PCL_PPSS_BUILD_PYTHON)
  add_subdirectory(python)
endif()

# ---------------------------------------------------------------------------------------------- install
install(TARGETS pcl_ppss EXPORT pcl_ppssTargets
  LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR}
  ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR}
  RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR}
  INCLUDES DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
# The <layer>/detail/ headers are the library's internals, not API: not installed, except those that
# installed headers include: the range coder (displacement_coder.h, stream_header.h, spacing_coder.h,
# base_set_coder.h, attribute_coder.h, point_layer_coder.h: their models and coders), the spatial hash
# (cell_grid.h, spacing_map.h, displacement_predictor.h: their tables) and the parallel loop (the PCL
# shells' templates, impl/mls_surface.hpp).
install(DIRECTORY include/pcl_ppss DESTINATION ${CMAKE_INSTALL_INCLUDEDIR} PATTERN detail EXCLUDE)
install(FILES include/pcl_ppss/codec/detail/range_coder.h DESTINATION ${CMAKE_INSTALL_INCLUDEDIR}/pcl_ppss/codec/detail)
install(FILES include/pcl_ppss/common/detail/cell_hash.h include/pcl_ppss/common/detail/parallel_for.h
  DESTINATION ${CMAKE_INSTALL_INCLUDEDIR}/pcl_ppss/common/detail)
install(FILES "${CMAKE_CURRENT_BINARY_DIR}/include/pcl_ppss/pcl_ppss_export.h"
  DESTINATION ${CMAKE_INSTALL_INCLUDEDIR}/pcl_ppss)
set(PCL_PPSS_CMAKE_DIR ${CMAKE_INSTALL_LIBDIR}/cmake/pcl_ppss)
install(EXPORT pcl_ppssTargets NAMESPACE pcl_ppss:: DESTINATION ${PCL_PPSS_CMAKE_DIR})
configure_package_config_file(cmake/pcl_ppssConfig.cmake.in
  "${CMAKE_CURRENT_BINARY_DIR}/pcl_ppssConfig.cmake"
  INSTALL_DESTINATION ${PCL_PPSS_CMAKE_DIR})
write_basic_package_version_file("${CMAKE_CURRENT_BINARY_DIR}/pcl_ppssConfigVersion.cmake"
  COMPATIBILITY SameMinorVersion)
install(FILES "${CMAKE_CURRENT_BINARY_DIR}/pcl_ppssConfig.cmake" "${CMAKE_CURRENT_BINARY_DIR}/pcl_ppssConfigVersion.cmake"
  DESTINATION ${PCL_PPSS_CMAKE_DIR})
install(FILES package.xml DESTINATION ${CMAKE_INSTALL_DATADIR}/pcl_ppss)
