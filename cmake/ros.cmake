# ROS nodes and their conversion library.
