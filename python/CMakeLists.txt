# SPDX-License-Identifier: BSD-3-Clause
# The Python package pcl_ppss: a pybind11 module (_pcl_ppss) over the library's PCL stages, and its
# __init__.py. Built into ${CMAKE_BINARY_DIR}/python/pcl_ppss (importable with PYTHONPATH set to
# ${CMAKE_BINARY_DIR}/python, as the tests do), installed to PCL_PPSS_PYTHON_INSTALL_DIR.
# Debian's own interpreter: its python3-numpy and python3-pytest are the ones installed for it.
set(Python3_EXECUTABLE /usr/bin/python3 CACHE FILEPATH "The Python the package is built for")
find_package(Python3 REQUIRED COMPONENTS Interpreter Development.Module)
find_package(pybind11 2.10 REQUIRED CONFIG)

pybind11_add_module(_pcl_ppss NO_EXTRAS src/module.cpp src/arrays.cpp src/progress.cpp src/stages.cpp src/codec.cpp
  src/tiles.cpp src/checks.cpp src/stream_decoder.cpp)
# pcl_ppss_io: read_cloud's guarded reader, bin_tiles's chunked one, the attribute writer, the container header.
target_link_libraries(_pcl_ppss PRIVATE pcl_ppss pcl_ppss_io)
set(PCL_PPSS_PYTHON_DIR "${CMAKE_BINARY_DIR}/python/pcl_ppss")
# Debian's layout: /usr/lib/python3/dist-packages is on /usr/bin/python3's path.
set(PCL_PPSS_PYTHON_INSTALL_DIR "lib/python3/dist-packages"
  CACHE PATH "Where cmake --install puts the pcl_ppss Python package (relative to the prefix)")
# The installed module finds the installed library relative to itself.
file(RELATIVE_PATH PCL_PPSS_PYTHON_TO_LIB "/${PCL_PPSS_PYTHON_INSTALL_DIR}/pcl_ppss" "/${CMAKE_INSTALL_LIBDIR}")
set_target_properties(_pcl_ppss PROPERTIES
  LIBRARY_OUTPUT_DIRECTORY "${PCL_PPSS_PYTHON_DIR}"
  INSTALL_RPATH "$ORIGIN/${PCL_PPSS_PYTHON_TO_LIB}")
configure_file(pcl_ppss/__init__.py "${PCL_PPSS_PYTHON_DIR}/__init__.py" @ONLY)
configure_file(pcl_ppss/tiles.py "${PCL_PPSS_PYTHON_DIR}/tiles.py" COPYONLY)
install(TARGETS _pcl_ppss LIBRARY DESTINATION "${PCL_PPSS_PYTHON_INSTALL_DIR}/pcl_ppss")
install(FILES "${PCL_PPSS_PYTHON_DIR}/__init__.py" "${PCL_PPSS_PYTHON_DIR}/tiles.py" DESTINATION "${PCL_PPSS_PYTHON_INSTALL_DIR}/pcl_ppss")

if(BUILD_TESTING)
  set(PCL_PPSS_PYTHON_TEST_ENV "PYTHONPATH=${CMAKE_BINARY_DIR}/python" "PCL_PPSS_DATA_DIR=${PCL_PPSS_DATA_DIR}")
  if(TARGET ppss_encode)
    # Tests compare the package's streams with the tools', byte for byte, and its points with ppss_decode's.
    list(APPEND PCL_PPSS_PYTHON_TEST_ENV "PCL_PPSS_ENCODE=$<TARGET_FILE:ppss_encode>"
         "PCL_PPSS_DECODE=$<TARGET_FILE:ppss_decode>" "PCL_PPSS_TILE_ENCODE=$<TARGET_FILE:ppss_tile_encode>")
  endif()
  add_test(NAME python.pytest
    COMMAND ${Python3_EXECUTABLE} -m pytest -q -p no:cacheprovider ${CMAKE_CURRENT_SOURCE_DIR}/tests)
  set_tests_properties(python.pytest PROPERTIES
    ENVIRONMENT "${PCL_PPSS_PYTHON_TEST_ENV}"
    TIMEOUT 600 LABELS python)
endif()
