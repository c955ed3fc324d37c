# SPDX-License-Identifier: BSD-3-Clause
# Benchmarks: programs run on purpose (bench/run_mls_bench.sh, bench/run_hierarchy_bench.sh), not tests.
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
