// detector_node: see src/perception/include/unik_search/perception/ros/detector_node.hpp.
#include <ros/ros.h>

#include "unik_search/perception/ros/detector_node.hpp"
#include "unik_search/ros/node_util.hpp"

int main(int argc, char** argv) {
  ros::init(argc, argv, "detector");
  ros::NodeHandle private_nh("~");
  return unik::node::runNode<unik::node::DetectorNode>(private_nh);
}
