# ROS message definitions (msg/). Must run before catkin_package().
