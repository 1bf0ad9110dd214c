#pragma once
// world_node's camera mode (world/sensor: camera): when a robot has reached
// its action cell, render the RGB-D view of its camera with the perception
// renderer (people cut from a pedestrian video standing at the world's true
// target cells, perspective-scaled and occluded by depth) and publish the
// colour image, the depth image registered to it and the CameraInfo on
// robot_<i>/camera/... in the robot's optical frame, so that the robot's
// detector_node measures what the world shows. The world then publishes no
// measurement of its own.
#include <memory>
#include <string>
#include <vector>

#include <ros/ros.h>
#include <sensor_msgs/CameraInfo.h>
#include <sensor_msgs/Image.h>

#include "unik_search/ros/params.hpp"
#include "unik_search/ros/sim_world.hpp"

namespace unik::perception {
class CameraRenderer;
}

namespace unik_ros {

class CameraWorld {
 public:
  // Cuts the people out of world/camera/video (with check_sprites, keeps the
  // cut-outs YOLO sees as a person 15 m away) and advertises each robot's
  // camera topics under robot_namespaces[i]. Throws ParamError naming the
  // world/camera parameter at fault (video or model files missing, ...).
  CameraWorld(ros::NodeHandle& nh, const ros::NodeHandle& private_nh, const WorldParams& params,
              const std::vector<std::string>& robot_namespaces);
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
  WorldParams params_;
  std::unique_ptr<unik::perception::CameraRenderer> renderer_;
  std::vector<Publishers> publishers_;
  int last_robot_ = -1;
  sensor_msgs::ImagePtr last_image_;
  sensor_msgs::ImagePtr last_depth_;
  sensor_msgs::CameraInfoPtr last_info_;
  uint64_t frames_ = 0;
  double render_s_ = 0.0;  // [s] wall time rendering and converting
};

}  // namespace unik_ros
