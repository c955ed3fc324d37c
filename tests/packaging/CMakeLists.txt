# SPDX-License-Identifier: BSD-3-Clause
# Install this build tree into a temporary prefix, then configure, build and run tests/downstream
# against it, as a user of the installed package would (find_package through CMAKE_PREFIX_PATH).
# The downstream project is C++ only (as a user's may be): it gets a C++ compiler, no C compiler.
add_test(NAME packaging.install_and_downstream
  COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/install_and_build_downstream.sh
    --cmake ${CMAKE_COMMAND}
    --build-dir ${PROJECT_BINARY_DIR}
    --source-dir ${PROJECT_SOURCE_DIR}
    --downstream-dir ${PROJECT_SOURCE_DIR}/tests/downstream
    --config "$<CONFIG>"
    --cxx-compiler ${CMAKE_CXX_COMPILER})
set_tests_properties(packaging.install_and_downstream PROPERTIES
  TIMEOUT 900
  LABELS packaging)
