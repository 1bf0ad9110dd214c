#pragma once
// world_node's camera mode (world/sensor: camera): when a robot has reached
// its action cell, render the RGB-D view of its camera with the perception
// renderer (people cut from a pedestrian video standing at the world's true
// target cells, perspective-scaled and occluded by depth) and publish the
// colour image, the depth image registered to it and the CameraInfo on
// robot_<i>/camera/... in the robot's optical frame, so that the robot's
// detector_node measures what the world shows. The world then publishes no
// measurement of its own.
#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include <geometry_msgs/TransformStamped.h>
#include <ros/ros.h>
#include <sensor_msgs/CameraInfo.h>
#include <sensor_msgs/Image.h>

#include "unik_search/ros/params.hpp"
#include "unik_search/core/sim_world.hpp"

namespace unik::perception {
class CameraRenderer;
}

namespace unik::node {

// The static transforms base_frame -> camera_frame (camera_x_m ahead,
// camera_z_m up) -> optical_frame (REP-103 optical: z forward, x right,
// y down) of a camera mount.
std::vector<geometry_msgs::TransformStamped> cameraMountTransforms(const ros::Time& stamp, const std::string& base_frame,
                                                                  const std::string& camera_frame,
                                                                  const std::string& optical_frame, double camera_x_m,
                                                                  double camera_z_m);

class CameraWorld {
 public:
  // The camera of world_node's robots (world/camera/*).
  CameraWorld(ros::NodeHandle& nh, const ros::NodeHandle& private_nh, const WorldParams& params,
              const std::vector<std::string>& robot_namespaces);
  // Cuts the people out of camera.video (with check_sprites, keeps the
  // cut-outs YOLO sees as a person 15 m away) and advertises each robot's
  // camera topics under robot_namespaces[i] ("": relative to nh). The
  // camera is mounted camera_x_m ahead of and camera_z_m above base_link;
  // the scenery is placed by `seed`. Throws ParamError naming the
  // param_ns/camera parameter at fault (video or model files missing, ...).
  CameraWorld(ros::NodeHandle& nh, const ros::NodeHandle& private_nh, const SimCameraParams& camera,
              const unik::GridGeometry& grid, uint64_t seed, double camera_x_m, double camera_z_m,
              const std::vector<std::string>& robot_namespaces, const std::string& param_ns);
  ~CameraWorld();

  // Whether every robot's camera topics have a subscriber (its detector);
  // else *waiting_for names the first that has none.
  bool ready(std::string* waiting_for) const;

  // Renders the view of `robot` standing at `base` (its camera mounted
  // world/camera/x ahead, world/camera/z up) with people in `target_cells`
  // and publishes it stamped `stamp` in `optical_frame`.
  void publishFrame(int robot, const Pose2D& base, const std::vector<int>& target_cells, const ros::Time& stamp,
                    const std::string& optical_frame);
  // Publishes the latest frame again, unchanged: its detector answers a
  // frame it has measured with the same measurement, one it missed with a
  // new one.
  void resendLast();

  size_t personCount() const;
  double meanRenderSeconds() const { return frames_ > 0 ? render_s_ / static_cast<double>(frames_) : 0.0; }

 private:
  struct Publishers {
    ros::Publisher image;
    ros::Publisher depth;
    ros::Publisher info;
  };
  unik::GridGeometry grid_;
  double camera_x_m_;
  std::unique_ptr<unik::perception::CameraRenderer> renderer_;
  std::vector<Publishers> publishers_;
  int last_robot_ = -1;
  sensor_msgs::ImagePtr last_image_;
  sensor_msgs::ImagePtr last_depth_;
  sensor_msgs::CameraInfoPtr last_info_;
  uint64_t frames_ = 0;
  double render_s_ = 0.0;  // [s] wall time rendering and converting
};

}  // namespace unik::node
