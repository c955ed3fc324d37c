# SPDX-License-Identifier: BSD-3-Clause
# Command-line behaviour of the tools: one CTest test per case, each in a fresh temporary directory
# made by the script (tool_test_lib.sh), with its fixtures generated at run time.
set(PCL_PPSS_TOOL_TEST_DIR ${CMAKE_CURRENT_SOURCE_DIR})

foreach(case help missing_input garbage_input empty_cloud bad_radius_negative bad_radius_text bad_order
             bad_threads bad_output_extension nan_points bunny_small_pcd bunny_small_ply)
  add_test(NAME tools.ppss_smooth.${case}
    COMMAND /bin/bash ${PCL_PPSS_TOOL_TEST_DIR}/ppss_smooth_cases.sh ${case}
            $<TARGET_FILE:ppss_smooth> $<TARGET_FILE:ppss_error> ${PCL_PPSS_DATA_DIR})
  set_tests_properties(tools.ppss_smooth.${case} PROPERTIES TIMEOUT 300 LABELS tools)
endforeach()

foreach(case help missing_input missing_argument garbage_input empty_cloud bad_radius_negative bad_radius_text
             bad_samples bad_threads bad_extension unknown_option nan_points deterministic bunny_self_mesh)
  add_test(NAME tools.ppss_error.${case}
    COMMAND /bin/bash ${PCL_PPSS_TOOL_TEST_DIR}/ppss_error_cases.sh ${case}
            $<TARGET_FILE:ppss_error> ${PCL_PPSS_DATA_DIR})
  set_tests_properties(tools.ppss_error.${case} PROPERTIES TIMEOUT 600 LABELS tools)
endforeach()
