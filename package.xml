<?xml version="1.0"?>
<package format="3">
  <name>pcl_ppss</name>
  <version>0.1.0</version>
  <description>
    Progressive Point Set Surfaces (Fleishman, Cohen-Or, Alexa, Silva, ACM TOG 2003) as a PCL
    module: the moving-least-squares projection operator and MLS smoothing, the progressive
    hierarchy (a base point set refined level by level, one scalar displacement per inserted
    point), a progressive point-cloud codec (.ppss streams decodable to any level), the band
    filter (level gains), adaptive refinement, error measures against a reference mesh, and command-line tools.
  </description>
  <maintainer email="maintainers@example.org">pcl_ppss maintainers</maintainer>
  <license>BSD-3-Clause</license>

  <!-- What CMakeLists.txt finds; scripts/install_deps.sh is the full list of Debian 12 packages
       (it also brings the benchmarks' Draco, pcl-tools, numpy and matplotlib, clang for the fuzz
       target, and colcon). -->
  <buildtool_depend>cmake</buildtool_depend>

  <!-- find_package(PCL 1.13): common, search, kdtree, filters for the library (and its users);
       surface, io, features for the tools and tests; visualization, when found, for ppss_view.
       Debian's libpcl-dev brings FLANN, Qhull and VTK. -->
  <depend>libpcl-all-dev</depend>
  <!-- find_package(Eigen3) -->
  <depend>eigen</depend>
  <!-- Boost headers: Boost.CRC in the installed codec headers -->
  <depend>boost</depend>
  <!-- find_package(OpenMP): the compiler's own runtime (libgomp with g++), no package -->

  <!-- find_package(GTest); python3 for the tool tests' fixtures; Hypothesis for the Python
       package's property tests; a virtual X server for ppss_view's screenshot tests -->
  <test_depend>gtest</test_depend>
  <test_depend>python3</test_depend>
  <test_depend>python3-hypothesis</test_depend>
  <test_depend>xvfb</test_depend>

  <export>
    <build_type>cmake</build_type>
  </export>
</package>
