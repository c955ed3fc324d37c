<?xml version="1.0"?>
<package format="3">
  <name>ppss_downstream</name>
  <version>0.1.0</version>
  <description>A downstream package of pcl_ppss, used to check that the installed package works.</description>
  <maintainer email="maintainers@example.org">pcl_ppss maintainers</maintainer>
  <license>BSD-3-Clause</license>

  <buildtool_depend>cmake</buildtool_depend>

  <depend>pcl_ppss</depend>

  <export>
    <build_type>cmake</build_type>
  </export>
</package>
