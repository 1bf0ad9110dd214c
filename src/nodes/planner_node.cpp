// planner_node: see src/ros/include/unik_search/ros/planner_node.hpp.
#include <ros/ros.h>

#include "unik_search/ros/node_util.hpp"
#include "unik_search/ros/planner_node.hpp"

int main(int argc, char** argv) {
  ros::init(argc, argv, "planner");
  ros::NodeHandle private_nh("~");
  return unik::node::runNode<unik::node::PlannerNode>(private_nh);
}
