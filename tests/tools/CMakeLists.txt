# SPDX-License-Identifier: BSD-3-Clause
# Command-line behaviour of the tools: one CTest test per case, each in a fresh temporary directory
# made by the script (tool_test_lib.sh), with its fixtures generated at run time.
set(PCL_PPSS_TOOL_TEST_DIR ${CMAKE_CURRENT_SOURCE_DIR})

foreach(case help missing_input garbage_input empty_cloud bad_width_negative bad_width_text renamed_flags bad_order
             bad_threads bad_output_extension nan_points bunny_small_pcd bunny_small_ply)
  add_test(NAME tools.ppss_smooth.${case}
    COMMAND /bin/bash ${PCL_PPSS_TOOL_TEST_DIR}/ppss_smooth_cases.sh ${case}
            $<TARGET_FILE:ppss_smooth> $<TARGET_FILE:ppss_error> ${PCL_PPSS_DATA_DIR})
  set_tests_properties(tools.ppss_smooth.${case} PROPERTIES TIMEOUT 300 LABELS tools)
endforeach()

foreach(case help missing_input missing_argument garbage_input empty_cloud bad_width_negative bad_width_text
             renamed_flags bad_samples bad_threads bad_extension unknown_option nan_points deterministic
             bunny_self_mesh attribute_psnr distortion_keys no_metro ref_normals bad_distortion_options)
  add_test(NAME tools.ppss_error.${case}
    COMMAND /bin/bash ${PCL_PPSS_TOOL_TEST_DIR}/ppss_error_cases.sh ${case}
            $<TARGET_FILE:ppss_error> ${PCL_PPSS_DATA_DIR})
  set_tests_properties(tools.ppss_error.${case} PROPERTIES TIMEOUT 600 LABELS tools)
endforeach()

# ppss_view (built only when PCL's visualization module is found). The picture cases need an X
# display: the script runs them under xvfb-run when DISPLAY is unset; they share one lock so that
# parallel ctest runs do not race for Xvfb server numbers.
if(TARGET ppss_view)
  foreach(case help missing_input garbage_input ppss_corrupt ppss_levels unknown_color missing_field bad_options
               no_display bunny_screenshot two_inputs level_colors big_cloud interactive_starts)
    add_test(NAME tools.ppss_view.${case}
      COMMAND /bin/bash ${PCL_PPSS_TOOL_TEST_DIR}/ppss_view_cases.sh ${case}
              $<TARGET_FILE:ppss_view> ${PCL_PPSS_DATA_DIR} $<TARGET_FILE:ppss_encode>)
    set_tests_properties(tools.ppss_view.${case} PROPERTIES TIMEOUT 300 LABELS tools)
  endforeach()
  set_tests_properties(tools.ppss_view.bunny_screenshot tools.ppss_view.two_inputs tools.ppss_view.level_colors
                       tools.ppss_view.ppss_levels
                       tools.ppss_view.big_cloud tools.ppss_view.interactive_starts
                       PROPERTIES RESOURCE_LOCK pcl_ppss_xvfb)
endif()

foreach(case help missing_input garbage_input empty_cloud bad_width renamed_flags bad_epsilon bad_seed bad_threads
             unknown_option nan_points bunny_small same_seed different_seed no_coverage)
  add_test(NAME tools.ppss_base.${case}
    COMMAND /bin/bash ${PCL_PPSS_TOOL_TEST_DIR}/ppss_base_cases.sh ${case}
            $<TARGET_FILE:ppss_base> ${PCL_PPSS_DATA_DIR})
  set_tests_properties(tools.ppss_base.${case} PROPERTIES TIMEOUT 300 LABELS tools)
endforeach()

foreach(case help missing_input missing_value garbage_input empty_cloud bad_levels_negative bad_levels_text
             bad_rho_negative bad_rho_text renamed_flags bad_output_extension bad_colors_extension too_few_points
             collinear
             nan_points bunny_upsample bunny_reference deterministic displacement_colors)
  add_test(NAME tools.ppss_refine.${case}
    COMMAND /bin/bash ${PCL_PPSS_TOOL_TEST_DIR}/ppss_refine_cases.sh ${case}
            $<TARGET_FILE:ppss_refine> $<TARGET_FILE:ppss_base> ${PCL_PPSS_DATA_DIR})
  set_tests_properties(tools.ppss_refine.${case} PROPERTIES TIMEOUT 300 LABELS tools)
endforeach()

foreach(case help missing_input garbage_input bad_output_extension bad_options missing_value missing_value_contexts
             unknown_option roundtrip deterministic level_prefix plane_normals truncated corrupt error_bound atomic_output
             nan_points contexts_level local_schedule renamed_flags points_bound depth_image)
  add_test(NAME tools.ppss_codec.${case}
    COMMAND /bin/bash ${PCL_PPSS_TOOL_TEST_DIR}/ppss_codec_cases.sh ${case}
            $<TARGET_FILE:ppss_encode> $<TARGET_FILE:ppss_decode> $<TARGET_FILE:ppss_info> ${PCL_PPSS_DATA_DIR})
  set_tests_properties(tools.ppss_codec.${case} PROPERTIES TIMEOUT 300 LABELS tools)
endforeach()

foreach(case help missing_input garbage_input bad_options levels truncated)
  add_test(NAME tools.ppss_stream_demo.${case}
    COMMAND /bin/bash ${PCL_PPSS_TOOL_TEST_DIR}/ppss_stream_demo_cases.sh ${case} $<TARGET_FILE:ppss_stream_demo>
            $<TARGET_FILE:ppss_encode> $<TARGET_FILE:ppss_decode> ${PCL_PPSS_DATA_DIR})
  set_tests_properties(tools.ppss_stream_demo.${case} PROPERTIES TIMEOUT 300 LABELS tools)
endforeach()

foreach(case color_roundtrip translucent ply_color intensity_roundtrip geometry_only info cut_and_corrupt
             uniform_schedule bad_attribute_options)
  add_test(NAME tools.ppss_attributes.${case}
    COMMAND /bin/bash ${PCL_PPSS_TOOL_TEST_DIR}/ppss_attribute_cases.sh ${case}
            $<TARGET_FILE:ppss_encode> $<TARGET_FILE:ppss_decode> $<TARGET_FILE:ppss_info>)
  set_tests_properties(tools.ppss_attributes.${case} PROPERTIES TIMEOUT 300 LABELS tools)
endforeach()

foreach(case help roundtrip deterministic out_of_core region bad_input forged_index corrupt_tile degenerate bad_lists)
  add_test(NAME tools.ppss_tiles.${case}
    COMMAND /bin/bash ${PCL_PPSS_TOOL_TEST_DIR}/ppss_tile_cases.sh ${case}
            $<TARGET_FILE:ppss_tile_encode> $<TARGET_FILE:ppss_tile_decode> $<TARGET_FILE:ppss_info>
            $<TARGET_FILE:ppss_encode>)
  set_tests_properties(tools.ppss_tiles.${case} PROPERTIES TIMEOUT 300 LABELS tools)
endforeach()

foreach(case help bad_options stream_gains cloud_input decode_adaptive refine_adaptive)
  add_test(NAME tools.stages.${case}
    COMMAND /bin/bash ${PCL_PPSS_TOOL_TEST_DIR}/ppss_filter_cases.sh ${case}
            $<TARGET_FILE:ppss_filter> $<TARGET_FILE:ppss_encode> $<TARGET_FILE:ppss_decode>
            $<TARGET_FILE:ppss_refine> ${PCL_PPSS_DATA_DIR})
  set_tests_properties(tools.stages.${case} PROPERTIES TIMEOUT 300 LABELS tools)
endforeach()

# The PCL pipeline example, built and run on the bunny (tests/tools/pipeline_example_case.sh).
add_test(NAME tools.pipeline_example.bunny
  COMMAND /bin/bash ${PCL_PPSS_TOOL_TEST_DIR}/pipeline_example_case.sh $<TARGET_FILE:pipeline_example>
          ${PCL_PPSS_DATA_DIR})
set_tests_properties(tools.pipeline_example.bunny PROPERTIES TIMEOUT 300 LABELS tools)

# Hostile inputs to every tool (tests/tools/hostile_cases.sh): one test per class of input.
foreach(case not_regular special_files header_promises gains_overflow levels_budget same_file full_disk double_fields
             huge_coordinates unusual_cloud argument_mistakes partial_results pipeline_example noise_progress)
  add_test(NAME tools.hostile.${case}
    COMMAND /bin/bash ${PCL_PPSS_TOOL_TEST_DIR}/hostile_cases.sh ${case} $<TARGET_FILE_DIR:ppss_encode> ${PCL_PPSS_DATA_DIR})
  set_tests_properties(tools.hostile.${case} PROPERTIES TIMEOUT 600 LABELS tools)
endforeach()

# The cases that hand a tool broken or hostile input also carry the label hostile: the sanitizer step
# (scripts/run_sanitizers.sh) runs them, with every unit test, against the instrumented tools.
get_property(PCL_PPSS_TOOL_TESTS DIRECTORY PROPERTY TESTS)
set(PCL_PPSS_HOSTILE_CASE
    "^tools\\.(hostile\\..*|.*\\.(garbage_input|nan_points|empty_cloud|corrupt|truncated|cut_and_corrupt|bad_input|forged_index|corrupt_tile|degenerate|ppss_corrupt|collinear|too_few_points))$")
foreach(test IN LISTS PCL_PPSS_TOOL_TESTS)
  if(test MATCHES "${PCL_PPSS_HOSTILE_CASE}")
    set_property(TEST ${test} APPEND PROPERTY LABELS hostile)
  endif()
endforeach()
