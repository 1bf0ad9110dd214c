// team_view_node: see src/ros/include/unik_search/ros/team_view.hpp.
#include <ros/ros.h>

#include "unik_search/ros/node_util.hpp"
#include "unik_search/ros/team_view.hpp"

int main(int argc, char** argv) {
  ros::init(argc, argv, "team_view");
  ros::NodeHandle private_nh("~");
  return unik::node::runNode<unik::node::TeamViewNode>(private_nh);
}
