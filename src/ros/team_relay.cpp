#include "unik_search/ros/team_relay.hpp"

namespace unik::node {

RelayParams loadRelayParams(ParamReader& reader) {
  RelayParams p;
  p.input = readTopic(reader, "subscribers/measurements", p.input);
  p.output = readTopic(reader, "publishers/team", p.output);
  reader.getAtLeast("no_publisher_warning", &p.no_publisher_warning_s, 0.0);
  return p;
}

TeamRelayNode::TeamRelayNode(ros::NodeHandle& private_nh)
    : params_(loadNodeParams(private_nh, loadRelayParams, {"subscribers", "publishers"})),
      watch_(nh_, params_.no_publisher_warning_s) {
  pub_ = advertise<unik_search::Measurement>(nh_, params_.output);
  sub_ = nh_.subscribe<unik_search::Measurement>(
      params_.input.topic, static_cast<uint32_t>(params_.input.queue_size),
      [this](const unik_search::Measurement::ConstPtr& msg) {
        pub_.publish(msg);
        ++relayed_;
      },
      ros::VoidConstPtr(), ros::TransportHints().tcpNoDelay());
  watch_.watch(sub_, "this robot's sensing (world_node or a detector)");
  ROS_INFO("relaying %s to %s", sub_.getTopic().c_str(), pub_.getTopic().c_str());
}

}  // namespace unik::node
