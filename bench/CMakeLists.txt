# SPDX-License-Identifier: BSD-3-Clause
# Benchmarks: programs run on purpose (bench/run_*.sh), not tests.
# Not installed.

add_executable(mls_bench mls_bench.cpp)
target_link_libraries(mls_bench PRIVATE pcl_ppss pcl_io pcl_surface)
# The bundled models' directory is only a default: --data-dir overrides it at run time.
target_compile_definitions(mls_bench PRIVATE
  "PCL_PPSS_BENCH_DATA_DIR=\"${PCL_PPSS_DATA_DIR}\""
  "PCL_PPSS_BENCH_BUILD_TYPE=\"${CMAKE_BUILD_TYPE}\"")

add_executable(hierarchy_bench hierarchy_bench.cpp)
target_link_libraries(hierarchy_bench PRIVATE pcl_ppss pcl_io)
target_compile_definitions(hierarchy_bench PRIVATE
  "PCL_PPSS_BENCH_DATA_DIR=\"${PCL_PPSS_DATA_DIR}\""
  "PCL_PPSS_BENCH_BUILD_TYPE=\"${CMAKE_BUILD_TYPE}\"")

# PCL's octree point cloud codec, one round trip (bench/codec_bench.py's baseline).
# OctreePointCloudCompression is compiled into pcl_io; its octree base classes are pcl_octree's.
# It reads its input with the guarded reader (pcl_ppss_io).
add_executable(pcl_octree_codec pcl_octree_codec.cpp)
target_include_directories(pcl_octree_codec SYSTEM PRIVATE ${PCL_INCLUDE_DIRS})
target_compile_definitions(pcl_octree_codec PRIVATE ${PCL_DEFINITIONS})
target_link_libraries(pcl_octree_codec PRIVATE pcl_ppss_io pcl_io pcl_octree pcl_common)

add_executable(adaptive_bench adaptive_bench.cpp)
target_link_libraries(adaptive_bench PRIVATE pcl_ppss pcl_io)
target_compile_definitions(adaptive_bench PRIVATE
  "PCL_PPSS_BENCH_DATA_DIR=\"${PCL_PPSS_DATA_DIR}\""
  "PCL_PPSS_BENCH_BUILD_TYPE=\"${CMAKE_BUILD_TYPE}\"")

# The data helper of bench/speed_bench.py: the synthetic height field as a binary PCD, finite-only
# copies of clouds with NaNs, the mean nearest-neighbour spacing. PCL only (no pcl_ppss).
add_executable(make_height_field make_height_field.cpp)
target_include_directories(make_height_field SYSTEM PRIVATE ${PCL_INCLUDE_DIRS})
target_compile_definitions(make_height_field PRIVATE ${PCL_DEFINITIONS})
target_link_libraries(make_height_field PRIVATE pcl_io pcl_kdtree pcl_common)

# The density measure of bench/density_bench.py: a decoded cloud's spacing against its input's, cell
# by cell (eval::measureSpacingField). It loads clouds as the tools do (pcl_ppss_io's io::loadCloud).
add_executable(spacing_compare spacing_compare.cpp)
target_link_libraries(spacing_compare PRIVATE pcl_ppss_io)

# Colour and intensity in the stream (format 4): PPSS at several bounds against the ceiling, Draco
# and PCL's octree colour coding, a stress case, an intensity cloud and the decode time (one run).
add_executable(attribute_bench attribute_bench.cpp)
target_include_directories(attribute_bench SYSTEM PRIVATE ${PCL_INCLUDE_DIRS})
target_link_libraries(attribute_bench PRIVATE pcl_ppss pcl_io pcl_octree pcl_kdtree pcl_common)
target_compile_definitions(attribute_bench PRIVATE ${PCL_DEFINITIONS}
  "PCL_PPSS_BENCH_DATA_DIR=\"${PCL_PPSS_DATA_DIR}\""
  "PCL_PPSS_BENCH_BUILD_TYPE=\"${CMAKE_BUILD_TYPE}\"")

# The points layer's coder (docs/DESIGN.md 5.6) on a cloud, with a stream's decoded surface as the
# hint, against itself without surface contexts and the plain base-set coder.
add_executable(point_layer_bench point_layer_bench.cpp)
target_link_libraries(point_layer_bench PRIVATE pcl_ppss pcl_io)

# Progressive transmission: a stream fed to codec::IncrementalDecoder in chunks against one whole
# decode (bench/run_stream_decoder_bench.sh).
add_executable(stream_decoder_bench stream_decoder_bench.cpp)
target_link_libraries(stream_decoder_bench PRIVATE pcl_ppss)
