# SPDX-License-Identifier: BSD-3-Clause
find_package(GTest REQUIRED)
include(GoogleTest)

# One executable per layer; data paths arrive as arguments (--data-dir), never in the source. Those that
# load the bundled models (test::loadCloud) add test_data.cpp and link pcl_io.
function(pcl_ppss_add_test name)
  add_executable(${name} ${ARGN})
  target_link_libraries(${name} PRIVATE pcl_ppss GTest::gtest)
  target_include_directories(${name} PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
  gtest_discover_tests(${name} TEST_PREFIX "${name}." EXTRA_ARGS --data-dir=${PCL_PPSS_DATA_DIR} DISCOVERY_TIMEOUT 60
                       PROPERTIES LABELS unit)
endfunction()

pcl_ppss_add_test(test_common
  common/test_limits.cpp
  common/test_cell_hash.cpp
  common/test_parallel_for.cpp
  test_main.cpp)
pcl_ppss_add_test(test_mls
  mls/test_gaussian_weight.cpp
  mls/test_weight_kernel.cpp
  mls/test_cell_grid.cpp
  mls/test_neighbour_index.cpp
  mls/test_local_frame.cpp
  mls/test_reference_plane.cpp
  mls/test_local_polynomial.cpp
  mls/test_projection_surfaces.cpp
  mls/test_degenerate.cpp
  mls/test_linear_height.cpp
  mls/test_point_spacing.cpp
  test_main.cpp)
pcl_ppss_add_test(test_mls_shells
  test_mls_smoothing.cpp
  test_main.cpp
  test_data.cpp)
target_link_libraries(test_mls_shells PRIVATE pcl_io)
pcl_ppss_add_test(test_eval
  eval/test_triangle_mesh.cpp
  eval/test_error_measures.cpp
  eval/test_attribute_psnr.cpp
  eval/test_point_distortion.cpp
  test_main.cpp)
target_link_libraries(test_eval PRIVATE pcl_io)
pcl_ppss_add_test(test_hierarchy_sampler
  test_ppss_base_sampler.cpp
  test_main.cpp
  test_data.cpp)
target_link_libraries(test_hierarchy_sampler PRIVATE pcl_io)

# The io layer (pcl_ppss_io): the guarded reader, the chunked reader, the attribute writer, the container header.
pcl_ppss_add_test(test_io
  io/test_cloud_reader.cpp
  io/test_io_chunks_and_writers.cpp
  test_main.cpp)
target_link_libraries(test_io PRIVATE pcl_ppss_io pcl_io)

pcl_ppss_add_test(test_shell_conventions
  test_shell_conventions.cpp
  test_main.cpp)

pcl_ppss_add_test(test_refine_parts
  refine/test_refine_parts.cpp
  refine/test_level_attributes.cpp
  test_main.cpp)
pcl_ppss_add_test(test_hierarchy_refiner
  refine/test_ppss_refiner.cpp
  test_main.cpp
  test_data.cpp)
target_link_libraries(test_hierarchy_refiner PRIVATE pcl_io)
pcl_ppss_add_test(test_hierarchy_paths
  test_hierarchy_paths.cpp
  test_main.cpp)
pcl_ppss_add_test(test_refine_stages
  refine/test_band_filter.cpp
  refine/test_adaptive_refinement.cpp
  test_main.cpp
  test_data.cpp)
target_link_libraries(test_refine_stages PRIVATE pcl_io)

pcl_ppss_add_test(test_codec_parts
  codec/test_codec_parts.cpp
  test_main.cpp)
pcl_ppss_add_test(test_point_layer
  codec/point_layer_coder_test.cpp
  test_main.cpp)
pcl_ppss_add_test(test_attribute_codec
  codec/test_attribute_codec.cpp
  test_main.cpp)
pcl_ppss_add_test(test_color_loss
  codec/test_color_loss.cpp
  test_main.cpp)
pcl_ppss_add_test(test_tiles
  codec/test_tiles.cpp
  test_main.cpp)
pcl_ppss_add_test(test_container_checks
  codec/test_container_checks.cpp
  test_main.cpp)
pcl_ppss_add_test(test_depth_image
  codec/test_depth_image.cpp
  test_main.cpp
  test_data.cpp)
target_link_libraries(test_depth_image PRIVATE pcl_io)
pcl_ppss_add_test(test_points_stream
  codec/test_points_stream.cpp
  test_main.cpp
  test_data.cpp)
target_link_libraries(test_points_stream PRIVATE pcl_io)
pcl_ppss_add_test(test_ppss_codec
  codec/test_ppss_codec.cpp
  codec/test_codec_stages.cpp
  codec/test_stream_versions.cpp
  codec/test_fit_normals.cpp
  codec/test_local_schedule.cpp
  codec/test_base_scale_search.cpp
  codec/test_far_parts.cpp
  codec/test_pcl_codec_interface.cpp
  test_main.cpp
  test_data.cpp)
target_link_libraries(test_ppss_codec PRIVATE pcl_io)
pcl_ppss_add_test(test_incremental_decoder
  codec/test_incremental_decoder.cpp
  test_main.cpp
  test_data.cpp)
target_link_libraries(test_incremental_decoder PRIVATE pcl_io)

# One-way layers (common -> mls -> refine -> codec -> PCL shells -> eval and, beside it, io; then
# samples/ and, beside each other, python/src/ and bench/): no include runs upwards or between eval and
# io, nothing outside samples/ includes samples/, no user of the library includes its impl/ or detail/
# headers, but the includes scripts/layers_allowlist.txt still holds (an entry that no longer occurs
# fails: the list only shrinks).
find_program(PCL_PPSS_PYTHON3 NAMES python3 PATHS /usr/bin)
if(PCL_PPSS_PYTHON3)
  set(PCL_PPSS_CHECK_LAYERS ${PCL_PPSS_PYTHON3} ${PROJECT_SOURCE_DIR}/scripts/check_layers.py)
  add_test(NAME check_layers
    COMMAND ${PCL_PPSS_CHECK_LAYERS} ${PROJECT_SOURCE_DIR} --allowlist ${PROJECT_SOURCE_DIR}/scripts/layers_allowlist.txt)
  # ... and the check refuses a tree where one does (tests/layers_fixture): a core including a shell,
  # refine/detail/ including codec/detail/ (a layer's detail/ headers are the layer's), a top-level
  # source (a shell) including eval/, a core including io/, eval/ and io/ including each other, python/
  # and bench/ reaching samples/ through the tools' include directory or a relative path, samples/
  # including impl/, and an allowlist entry that no longer occurs; it lets io/ include impl/ and
  # python/ include io/ (check_layers_io_allowed).
  set(PCL_PPSS_LAYERS_FIXTURE ${CMAKE_CURRENT_SOURCE_DIR}/layers_fixture)
  set(PCL_PPSS_LAYERS_REFUSALS
    refuses "refine/includes_a_shell.h:6: the refine layer includes pcl_ppss/ppss_refiner.h"
    refuses_detail
    "refine/detail/includes_a_codec_detail.h:7: the refine layer includes pcl_ppss/codec/detail/range_coder.h \\(codec"
    refuses_shell "src/shell_includes_eval.cpp:4: the shell layer includes pcl_ppss/eval/error_measures.h \\(eval"
    refuses_samples_header
    "python/src/includes_a_tool_header.cpp:4: the python layer includes tool_common.h \\(samples/tool_common.h: nothing outside samples/"
    refuses_relative_samples_header
    "bench/includes_a_tool_header.cpp:4: the bench layer includes ../samples/tool_common.h \\(samples/tool_common.h"
    refuses_internal "samples/tool_common.h:5: the samples layer includes pcl_ppss/impl/point_fields.hpp \\(a library internal"
    refuses_core_io "src/codec/includes_io.cpp:4: the codec layer includes pcl_ppss/io/cloud_chunks.h \\(io layer, above"
    refuses_eval_io "src/eval/includes_io.cpp:4: the eval layer includes pcl_ppss/io/cloud_reader.h \\(io layer, beside"
    refuses_io_eval "src/io/includes_eval.cpp:5: the io layer includes pcl_ppss/eval/error_measures.h \\(eval layer, beside"
    refuses_stale_allowlist "stale_allowlist.txt:2: bench/gone.cpp no longer includes tool_common.h")
  set(PCL_PPSS_LAYERS_TESTS check_layers)
  while(PCL_PPSS_LAYERS_REFUSALS)
    list(POP_FRONT PCL_PPSS_LAYERS_REFUSALS name expected)
    add_test(NAME check_layers_${name} COMMAND ${PCL_PPSS_CHECK_LAYERS} ${PCL_PPSS_LAYERS_FIXTURE}
      --allowlist ${PCL_PPSS_LAYERS_FIXTURE}/stale_allowlist.txt)
    set_tests_properties(check_layers_${name} PROPERTIES PASS_REGULAR_EXPRESSION "${expected}")
    list(APPEND PCL_PPSS_LAYERS_TESTS check_layers_${name})
  endwhile()
  add_test(NAME check_layers_io_allowed COMMAND ${PCL_PPSS_CHECK_LAYERS} ${PCL_PPSS_LAYERS_FIXTURE})
  set_tests_properties(check_layers_io_allowed PROPERTIES PASS_REGULAR_EXPRESSION "src/io/includes_eval.cpp:5:"
    FAIL_REGULAR_EXPRESSION "reads_with_io.cpp|src/io/includes_eval.cpp:4:")
  list(APPEND PCL_PPSS_LAYERS_TESTS check_layers_io_allowed)
  set_tests_properties(${PCL_PPSS_LAYERS_TESTS} PROPERTIES TIMEOUT 60 LABELS style)
endif()

if(PCL_PPSS_BUILD_SAMPLES)
  add_subdirectory(tools)
endif()
add_subdirectory(packaging)

# Every relative link of every Markdown file resolves (scripts/check_doc_links.py; its self-test
# checks that it finds broken links).
add_test(NAME doc_links
  COMMAND /usr/bin/python3 ${PROJECT_SOURCE_DIR}/scripts/check_doc_links.py ${PROJECT_SOURCE_DIR})
add_test(NAME doc_links.self_test
  COMMAND /usr/bin/python3 ${PROJECT_SOURCE_DIR}/scripts/check_doc_links.py --self-test)
# Every test docs/HOSTILE_INPUT.md names exists (scripts/check_hostile_table.py; its self-test
# checks that it finds a missing one).
add_test(NAME doc_hostile_table
  COMMAND /usr/bin/python3 ${PROJECT_SOURCE_DIR}/scripts/check_hostile_table.py ${PROJECT_SOURCE_DIR})
add_test(NAME doc_hostile_table.self_test
  COMMAND /usr/bin/python3 ${PROJECT_SOURCE_DIR}/scripts/check_hostile_table.py --self-test ${PROJECT_SOURCE_DIR})
set_tests_properties(doc_links doc_links.self_test doc_hostile_table doc_hostile_table.self_test PROPERTIES TIMEOUT 60 LABELS docs)

# The synthetic survey of bench/run_survey_bench.sh: seeded, area-uniform, a roof with a hole.
add_test(NAME scripts.make_survey.self_test
  COMMAND /usr/bin/python3 ${PROJECT_SOURCE_DIR}/scripts/make_survey.py --self-test)
set_tests_properties(scripts.make_survey.self_test PROPERTIES TIMEOUT 120 LABELS scripts)

# No C++ function (library, tools, bindings, benchmarks, fuzzers) and no Python function outside
# tests over 80 lines, no tool, benchmark or fuzzer main and no Python main over 120, but those the
# allowlist still holds; an entry whose function is no longer over its limit fails too (the list
# only shrinks). The check refuses a benchmark's main of 121 lines and a Python function of 81, and
# takes a tool's main and a Python main of 120 (tests/function_size_fixture).
find_program(PCL_PPSS_PYTHON3 python3)
if(PCL_PPSS_PYTHON3)
  add_test(NAME style.function_size
    COMMAND ${PCL_PPSS_PYTHON3} ${PROJECT_SOURCE_DIR}/scripts/check_function_size.py
      --root ${PROJECT_SOURCE_DIR}
      --allowlist ${PROJECT_SOURCE_DIR}/scripts/function_size_allowlist.txt)
  add_test(NAME style.function_size_refuses
    COMMAND ${PCL_PPSS_PYTHON3} ${PROJECT_SOURCE_DIR}/scripts/check_function_size.py
      --root ${CMAKE_CURRENT_SOURCE_DIR}/function_size_fixture)
  set_tests_properties(style.function_size_refuses PROPERTIES PASS_REGULAR_EXPRESSION
    "^bench/long_main.cpp:4: main has 121 lines \\(limit 120\\)\nscripts/long_function.py:5: make_rows has 81 lines \\(limit 80\\)\n$")
  set_tests_properties(style.function_size style.function_size_refuses PROPERTIES TIMEOUT 60 LABELS style)
  # No block of 10 or more lines of real content (C++, Python, shell, CMake) written twice outside
  # tests, but those scripts/repeated_blocks_allowlist.txt holds (an entry that no longer matches
  # fails: the list only shrinks). Its self-test and tests/repeated_blocks_fixture (a block of 12
  # lines in two files, one of 9 let through) show that it finds one.
  add_test(NAME style.repeated_blocks
    COMMAND ${PCL_PPSS_PYTHON3} ${PROJECT_SOURCE_DIR}/scripts/check_repeated_blocks.py
      --root ${PROJECT_SOURCE_DIR}
      --allowlist ${PROJECT_SOURCE_DIR}/scripts/repeated_blocks_allowlist.txt)
  add_test(NAME style.repeated_blocks.self_test
    COMMAND ${PCL_PPSS_PYTHON3} ${PROJECT_SOURCE_DIR}/scripts/check_repeated_blocks.py --self-test)
  add_test(NAME style.repeated_blocks_refuses
    COMMAND ${PCL_PPSS_PYTHON3} ${PROJECT_SOURCE_DIR}/scripts/check_repeated_blocks.py
      --root ${CMAKE_CURRENT_SOURCE_DIR}/repeated_blocks_fixture)
  set_tests_properties(style.repeated_blocks_refuses PROPERTIES PASS_REGULAR_EXPRESSION
    "^bench/copy.cpp:8-19 and samples/original.cpp:8-19: 12 lines repeated \\(key [0-9a-f]+\\)[^\n]*\ncheck_repeated_blocks: 2 files, 1 repeated block")
  set_tests_properties(style.repeated_blocks style.repeated_blocks.self_test style.repeated_blocks_refuses
    PROPERTIES TIMEOUT 60 LABELS style)
else()
  message(STATUS "python3 not found: the function size and repeated block checks (style.*) are not registered")
endif()

# Every C++ file is in .clang-format's layout (scripts/check_format.sh, clang-format 14), and the
# check names a file that is not (tests/format_fixture/src/misformatted.cpp).
add_test(NAME style.clang_format COMMAND bash ${PROJECT_SOURCE_DIR}/scripts/check_format.sh ${PROJECT_SOURCE_DIR})
add_test(NAME style.clang_format_refuses
  COMMAND bash ${PROJECT_SOURCE_DIR}/scripts/check_format.sh ${CMAKE_CURRENT_SOURCE_DIR}/format_fixture)
set_tests_properties(style.clang_format_refuses PROPERTIES
  PASS_REGULAR_EXPRESSION "src/misformatted.cpp\n.*1 of 1 files differ")
set_tests_properties(style.clang_format style.clang_format_refuses PROPERTIES TIMEOUT 120 LABELS style)
