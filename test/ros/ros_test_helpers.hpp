#pragma once
// Helpers of the rostest test nodes: wait on conditions (never fixed sleeps).
#include <functional>
#include <string>

#include <ros/ros.h>

namespace unik_test {

// Spins until `done` holds or `timeout_s` [s] of wall time passed; true when it held.
inline bool waitFor(const std::function<bool()>& done, double timeout_s) {
  const ros::WallTime end = ros::WallTime::now() + ros::WallDuration(timeout_s);
  while (ros::ok() && !done()) {
    if (ros::WallTime::now() > end) return false;
    ros::spinOnce();
    ros::WallDuration(0.001).sleep();
  }
  return done();
}

// Waits until `publisher` has at least `count` subscribers connected.
inline bool waitForSubscribers(const ros::Publisher& publisher, uint32_t count, double timeout_s) {
  return waitFor([&] { return publisher.getNumSubscribers() >= count; }, timeout_s);
}

}  // namespace unik_test
