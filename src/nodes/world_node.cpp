// world_node: see src/perception/include/unik_search/perception/ros/world_node.hpp.
#include <ros/ros.h>

#include "unik_search/ros/node_util.hpp"
#include "unik_search/perception/ros/world_node.hpp"

int main(int argc, char** argv) {
  ros::init(argc, argv, "world");
  ros::NodeHandle private_nh("~");
  return unik::node::runNode<unik::node::WorldNode>(private_nh);
}
