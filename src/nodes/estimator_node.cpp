// estimator_node: see include/unik_search/ros/estimator_node.hpp.
#include <ros/ros.h>

#include "unik_search/ros/node_util.hpp"
#include "unik_search/ros/estimator_node.hpp"

int main(int argc, char** argv) {
  ros::init(argc, argv, "estimator");
  ros::NodeHandle private_nh("~");
  return unik_ros::runNode<unik_ros::EstimatorNode>(private_nh);
}
