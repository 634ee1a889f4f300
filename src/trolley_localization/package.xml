<?xml version="1.0"?>
<package format="2">
  <name>trolley_localization</name>
  <version>0.1.0</version>
  <description>LiDAR localization of each robot on the 2D map (the paper's AMCL): Monte Carlo
    localization with KLD-sampling, the likelihood-field model and augmented MCL, refined by a
    robust scan-to-map matcher on a signed distance field (shared with trolley_mapping).
    Core library (Eigen only) + nodelet + loc_bench.</description>
  <maintainer email="trolley-dev@example.com">Trolley Transport Team</maintainer>
  <license>BSD-3-Clause</license>
  <buildtool_depend>catkin</buildtool_depend>
  <depend>eigen</depend>
  <depend>trolley_common</depend>
  <test_depend>gtest</test_depend>
</package>
