# SPDX-License-Identifier: BSD-3-Clause
add_library(pcl_ppss_tool_common STATIC tool_common.cpp)
target_link_libraries(pcl_ppss_tool_common PUBLIC pcl_ppss pcl_io)
target_include_directories(pcl_ppss_tool_common PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})

foreach(tool ppss_smooth ppss_error)
  add_executable(${tool} ${tool}.cpp)
  target_link_libraries(${tool} PRIVATE pcl_ppss_tool_common)
  install(TARGETS ${tool} RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
endforeach()
