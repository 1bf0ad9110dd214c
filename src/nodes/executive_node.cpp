// executive_node: see src/ros/include/unik_search/ros/executive_node.hpp.
#include <ros/ros.h>

#include "unik_search/ros/executive_node.hpp"
#include "unik_search/ros/node_util.hpp"

int main(int argc, char** argv) {
  ros::init(argc, argv, "executive");
  ros::NodeHandle private_nh("~");
  return unik::node::runNode<unik::node::ExecutiveNode>(private_nh);
}
