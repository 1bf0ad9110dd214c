// lcm_bridge_node: see src/lcm/include/unik_search/lcm/ros/lcm_bridge_node.hpp.
#include <ros/ros.h>

#include "unik_search/lcm/ros/lcm_bridge_node.hpp"
#include "unik_search/ros/node_util.hpp"

int main(int argc, char** argv) {
  ros::init(argc, argv, "lcm_bridge");
  ros::NodeHandle private_nh("~");
  return unik::node::runNode<unik::node::LcmBridgeNode>(private_nh);
}
