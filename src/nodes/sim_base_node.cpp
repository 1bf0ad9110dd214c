// sim_base_node: see src/perception/include/unik_search/perception/ros/sim_base_node.hpp.
#include <ros/ros.h>

#include "unik_search/perception/ros/sim_base_node.hpp"
#include "unik_search/ros/node_util.hpp"

int main(int argc, char** argv) {
  ros::init(argc, argv, "sim_base");
  ros::NodeHandle private_nh("~");
  return unik::node::runNode<unik::node::SimBaseNode>(private_nh);
}
