#include "unik_search/ros/node_util.hpp"

namespace unik::node {

PublisherWatch::PublisherWatch(ros::NodeHandle& nh, double delay_s) {
  if (delay_s > 0.0) {
    timer_ = nh.createWallTimer(ros::WallDuration(delay_s), [this](const ros::WallTimerEvent&) { check(); },
                                /*oneshot=*/true);
  }
}

void PublisherWatch::watch(const ros::Subscriber& subscriber, const std::string& expected_source) {
  watched_.push_back({subscriber, expected_source});
}

void PublisherWatch::check() {
  for (const Watched& w : watched_) {
    if (w.subscriber.getNumPublishers() == 0) {
      ROS_WARN("no publisher on %s yet (expected: %s); check the topic parameters and remaps",
               w.subscriber.getTopic().c_str(), w.expected_source.c_str());
    }
  }
}

void warnUnreadParameters(const ParamReader& reader, const std::vector<std::string>& groups) {
  for (const std::string& name : reader.unreadParameters(groups)) {
    ROS_WARN("unknown parameter %s is ignored (a typo?)", name.c_str());
  }
}

}  // namespace unik::node
