<?xml version="1.0"?>
<package format="2">
  <name>unik_search</name>
  <version>0.1.0</version>
  <description>
    Multi-robot active search with detection and location uncertainty:
    UnIK (Kalman-filter inference over a grid) and TS-UnIK (decentralized
    Thompson-sampling action selection), with ROS 1 nodes and LCM sharing.
  </description>
  <maintainer email="maintainers@users.noreply.uniksearch.example">unik_search maintainers</maintainer>
  <license>MIT</license>

  <buildtool_depend>catkin</buildtool_depend>

  <depend>roscpp</depend>
  <depend>std_msgs</depend>
  <depend>geometry_msgs</depend>
  <depend>sensor_msgs</depend>
  <depend>nav_msgs</depend>
  <depend>visualization_msgs</depend>
  <depend>diagnostic_msgs</depend>
  <depend>diagnostic_updater</depend>
  <depend>tf2</depend>
  <depend>tf2_ros</depend>
  <depend>tf2_geometry_msgs</depend>
  <depend>std_srvs</depend>
  <depend>actionlib</depend>
  <depend>actionlib_msgs</depend>
  <depend>move_base_msgs</depend>
  <exec_depend>rosbag</exec_depend>
  <!-- ground_station.launch -->
  <exec_depend>rviz</exec_depend>
  <depend>eigen</depend>

  <build_depend>message_generation</build_depend>
  <exec_depend>message_runtime</exec_depend>

  <test_depend>rostest</test_depend>
  <test_depend>gtest</test_depend>
</package>
