// team_relay_node: see src/ros/include/unik_search/ros/team_relay.hpp.
#include <ros/ros.h>

#include "unik_search/ros/node_util.hpp"
#include "unik_search/ros/team_relay.hpp"

int main(int argc, char** argv) {
  ros::init(argc, argv, "team_relay");
  ros::NodeHandle private_nh("~");
  return unik::node::runNode<unik::node::TeamRelayNode>(private_nh);
}
