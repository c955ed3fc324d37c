<?xml version="1.0"?>
<package format="3">
  <name>pcl_ppss</name>
  <version>0.1.0</version>
  <description>
    Progressive Point Set Surfaces as a PCL module: the moving-least-squares projection operator,
    MLS smoothing, and error measures against a reference mesh.
  </description>
  <maintainer email="maintainers@example.org">pcl_ppss maintainers</maintainer>
  <license>BSD-3-Clause</license>

  <buildtool_depend>cmake</buildtool_depend>

  <!-- PCL 1.13 (common, search, kdtree, filters, surface; io and features for tools and tests).
       FLANN and Qhull come with PCL. -->
  <depend>libpcl-all-dev</depend>
  <depend>eigen</depend>
  <depend>boost</depend>

  <test_depend>gtest</test_depend>

  <export>
    <build_type>cmake</build_type>
  </export>
</package>
