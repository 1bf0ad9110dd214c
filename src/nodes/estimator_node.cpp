// estimator_node: see src/ros/include/unik_search/ros/estimator_node.hpp. The
// executable joins the layers: the ROS node with the LCM layer's durable log.
#include <ros/ros.h>

#include "unik_search/lcm/ros/durable_log_journal.hpp"
#include "unik_search/ros/estimator_node.hpp"
#include "unik_search/ros/node_util.hpp"

int main(int argc, char** argv) {
  ros::init(argc, argv, "estimator");
  ros::NodeHandle private_nh("~");
  return unik::node::runNode<unik::node::EstimatorNode>(private_nh, unik::node::JournalOpener(unik::node::openDurableLogJournal));
}
