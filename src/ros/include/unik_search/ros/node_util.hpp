#pragma once
// Small pieces every node uses: typed advertise/subscribe from TopicParams,
// the "no publisher" start-up warning, and the main() wrapper that turns a
// ParamError into ROS_FATAL and a non-zero exit.
#include <exception>
#include <string>
#include <utility>
#include <vector>

#include <ros/ros.h>

#include "unik_search/ros/params.hpp"

namespace unik::node {

// Exit status of a node stopped by a bad parameter.
constexpr int kExitBadParameter = 2;

template <class Message>
ros::Publisher advertise(ros::NodeHandle& nh, const TopicParams& topic) {
  return nh.advertise<Message>(topic.topic, static_cast<uint32_t>(topic.queue_size), topic.latch);
}

// Warns once, `delay_s` after start, for each watched subscriber that still
// has no publisher (a miswired remap is the usual cause).
class PublisherWatch {
 public:
  PublisherWatch(ros::NodeHandle& nh, double delay_s);
  void watch(const ros::Subscriber& subscriber, const std::string& expected_source);

 private:
  void check();
  struct Watched {
    ros::Subscriber subscriber;
    std::string expected_source;
  };
  std::vector<Watched> watched_;
  ros::WallTimer timer_;
};

// Logs parameters set in the node's own groups that it never read (typos).
void warnUnreadParameters(const ParamReader& reader, const std::vector<std::string>& groups);

// A node's parameters: `read(reader)` over its private namespace, then the
// warning for parameters under `groups` that nothing read.
template <class Read>
auto loadNodeParams(const ros::NodeHandle& private_nh, Read read, const std::vector<std::string>& groups) {
  ParamReader reader(private_nh);
  auto params = read(reader);
  warnUnreadParameters(reader, groups);
  return params;
}

// Constructs Node from the private handle (and `args`) and spins; a
// ParamError stops the node with ROS_FATAL naming the parameter and
// kExitBadParameter.
template <class Node, class... Args>
int runNode(ros::NodeHandle& private_nh, Args&&... args) {
  try {
    Node node(private_nh, std::forward<Args>(args)...);
    ros::spin();
  } catch (const ParamError& e) {
    ROS_FATAL("%s: %s", ros::this_node::getName().c_str(), e.what());
    ros::shutdown();
    return kExitBadParameter;
  } catch (const std::exception& e) {
    ROS_FATAL("%s stopped: %s", ros::this_node::getName().c_str(), e.what());
    ros::shutdown();
    return 1;
  }
  return 0;
}

}  // namespace unik::node
