#pragma once
// Helpers of the rostest test nodes: wait on conditions (never fixed sleeps).
#include <functional>
#include <string>

#include <ros/ros.h>
#include <unik_search/MeasureRequest.h>
#include <unik_search/SensingAction.h>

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

// A MeasureRequest as executive_node sends it, stamped now in frame map;
// tolerances [m], [rad], timeout [s].
inline unik_search::MeasureRequest measureRequest(int robot_id, uint32_t request_id,
                                                  const unik_search::SensingAction& action, double position_tolerance,
                                                  double yaw_tolerance, double timeout) {
  unik_search::MeasureRequest request;
  request.header.stamp = ros::Time::now();
  request.header.frame_id = "map";
  request.robot_id = robot_id;
  request.request_id = request_id;
  request.action = action;
  request.position_tolerance = position_tolerance;
  request.yaw_tolerance = yaw_tolerance;
  request.timeout = timeout;
  return request;
}

}  // namespace unik_test
