#pragma once
// team_relay_node: in a single-master simulation, copies this robot's own
// measurements to the topic the team shares (what lcm_bridge_node does
// between real robots). Unlike topic_tools/relay it advertises at start-up,
// so the first measurement is not lost while subscribers connect.
#include <cstdint>

#include <ros/ros.h>
#include <unik_search/Measurement.h>

#include "unik_search/ros/node_util.hpp"
#include "unik_search/ros/params.hpp"

namespace unik::node {

struct RelayParams {
  TopicParams input{topics::kMeasurements, 100, false};
  TopicParams output{"/team_measurements", 1000, false};
  double no_publisher_warning_s = 5.0;  // [s]
};
// subscribers/measurements/*, publishers/team/*, no_publisher_warning.
RelayParams loadRelayParams(ParamReader& reader);

class TeamRelayNode {
 public:
  explicit TeamRelayNode(ros::NodeHandle& private_nh);
  uint64_t relayed() const { return relayed_; }

 private:
  ros::NodeHandle nh_;
  RelayParams params_;
  ros::Publisher pub_;
  ros::Subscriber sub_;
  uint64_t relayed_ = 0;
  PublisherWatch watch_;
};

}  // namespace unik::node
