# ROS nodes and their library (conversions, parameters, node classes).
# unik_ros sees catkin's headers; unik_core never does.
add_library(unik_ros
  src/ros/conversions.cpp
  src/ros/demo_monitor.cpp
  src/ros/estimator_node.cpp
  src/ros/executive_node.cpp
  src/ros/markers.cpp
  src/ros/node_util.cpp
  src/ros/params.cpp
  src/ros/planner_node.cpp
  src/ros/status_board.cpp
  src/ros/team_relay.cpp
  src/ros/team_view.cpp)
target_include_directories(unik_ros PUBLIC ${PROJECT_SOURCE_DIR}/src/ros/include)
target_include_directories(unik_ros SYSTEM PUBLIC ${catkin_INCLUDE_DIRS} ${CATKIN_DEVEL_PREFIX}/include)
# No LCM here: estimator_node's durable log is the LCM layer's
# (lcm/ros/durable_log_journal.cpp in unik_lcm_ros), joined in the executable.
target_link_libraries(unik_ros PUBLIC unik_core ${catkin_LIBRARIES})
add_dependencies(unik_ros ${PROJECT_NAME}_generate_messages_cpp)
unik_layer_include_check(ros unik_ros)
unik_target_options(unik_ros)

set(UNIK_ROS_NODES world_node estimator_node planner_node team_relay_node demo_monitor_node
  executive_node sim_base_node team_view_node)
foreach(node ${UNIK_ROS_NODES})
  add_executable(${node} src/nodes/${node}.cpp)
  target_link_libraries(${node} unik_ros)
  unik_target_options(${node})
endforeach()

# The ROS path's overhead versus the core (Google Benchmark).
find_package(benchmark REQUIRED)
add_executable(unik_ros_bench src/ros/bench/unik_ros_bench.cpp)
target_link_libraries(unik_ros_bench unik_ros benchmark::benchmark)
unik_target_options(unik_ros_bench)

# scripts/run unik_status: the ground station's status board in a terminal.
add_executable(unik_status src/tools/unik_status.cpp)
target_link_libraries(unik_status unik_ros)
unik_target_options(unik_status)
