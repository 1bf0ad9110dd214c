// demo_monitor_node: see src/ros/include/unik_search/ros/demo_monitor.hpp.
#include <csignal>

#include <ros/ros.h>

#include "unik_search/ros/demo_monitor.hpp"
#include "unik_search/ros/node_util.hpp"

int main(int argc, char** argv) {
  // Its own handler: on Ctrl-C it still needs ROS to fetch the team's log.
  ros::init(argc, argv, "demo_monitor", ros::init_options::NoSigintHandler);
  std::signal(SIGINT, [](int) { unik::node::DemoMonitor::requestInterrupt(); });
  std::signal(SIGTERM, [](int) { unik::node::DemoMonitor::requestInterrupt(); });
  ros::NodeHandle private_nh("~");
  try {
    unik::node::DemoMonitor monitor(private_nh);
    ros::spin();
    monitor.finalize();
    return monitor.exitCode();
  } catch (const unik::node::ParamError& e) {
    ROS_FATAL("%s: %s", ros::this_node::getName().c_str(), e.what());
    return unik::node::kExitBadParameter;
  }
}
