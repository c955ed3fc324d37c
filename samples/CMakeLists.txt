# SPDX-License-Identifier: BSD-3-Clause
# The tools are code under test: instrumented in the sanitizer build (PCL_PPSS_SANITIZE).
add_compile_options(${PCL_PPSS_SANITIZE_OPTIONS})
# The tools' common library: command lines, progress, atomic output, the attribute fields; their
# reading goes through pcl_ppss_io (include/pcl_ppss/io/), their writing through PCL's io.
if(NOT PCL_PPSS_BUILD_SAMPLES)
  return()
endif()
add_library(pcl_ppss_tool_common STATIC tool_cloud_io.cpp tool_streams.cpp tool_fields.cpp tool_options.cpp
  tool_progress.cpp tool_files.cpp stage_options.cpp attribute_fields.cpp)
target_link_libraries(pcl_ppss_tool_common PUBLIC pcl_ppss pcl_ppss_io pcl_io)
target_include_directories(pcl_ppss_tool_common PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})

foreach(tool ppss_smooth ppss_error ppss_base ppss_refine ppss_encode ppss_decode ppss_info ppss_filter
             ppss_tile_encode ppss_tile_decode ppss_stream_demo)
  add_executable(${tool} ${tool}.cpp)
  target_link_libraries(${tool} PRIVATE pcl_ppss_tool_common)
  install(TARGETS ${tool} RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
endforeach()

# The PCL pipeline example: PCL's own filters and features around the pcl_ppss classes (not installed).
add_executable(pipeline_example pipeline_example.cpp)
target_link_libraries(pipeline_example PRIVATE pcl_ppss_tool_common pcl_filters pcl_features)

# ppss_view: the viewer, on PCL's visualization module (VTK). Optional: the other tools build without it.
find_package(PCL 1.13 QUIET COMPONENTS visualization)
if(PCL_VISUALIZATION_FOUND)
  add_executable(ppss_view ppss_view.cpp view_common.cpp)
  target_link_libraries(ppss_view PRIVATE pcl_ppss_tool_common pcl_visualization)
  # VTK 9's object factories (OpenGL2 render window, FreeType text) for the VTK classes used directly.
  if(COMMAND vtk_module_autoinit)
    vtk_module_autoinit(TARGETS ppss_view
      MODULES VTK::RenderingOpenGL2 VTK::RenderingFreeType VTK::InteractionStyle VTK::RenderingContextOpenGL2)
  endif()
  install(TARGETS ppss_view RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
else()
  message(STATUS "pcl_visualization not found: ppss_view is not built")
endif()
