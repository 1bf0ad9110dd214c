#include "unik_search/perception/ros/camera_world.hpp"

#include <cmath>

#include "unik_search/perception/detector.hpp"
#include "unik_search/perception/error.hpp"
#include "unik_search/perception/renderer.hpp"
#include "unik_search/perception/ros/image_conversions.hpp"
#include "unik_search/ros/node_util.hpp"

namespace unik::node {

using namespace unik::perception;

namespace {

// The calibration's sprite check: a whole person seen at 15 m (unik_calibrate).
constexpr double kSpriteCheckDistanceM = 15.0;
constexpr double kSpriteCheckConfidence = 0.5;

[[noreturn]] void failParam(const ros::NodeHandle& private_nh, const std::string& key, const std::string& why) {
  throw ParamError("parameter " + private_nh.resolveName(key) + ": " + why);
}

}  // namespace

std::vector<geometry_msgs::TransformStamped> cameraMountTransforms(const ros::Time& stamp, const std::string& base_frame,
                                                                  const std::string& camera_frame,
                                                                  const std::string& optical_frame, double camera_x_m,
                                                                  double camera_z_m) {
  geometry_msgs::TransformStamped camera;
  camera.header.stamp = stamp;
  camera.header.frame_id = base_frame;
  camera.child_frame_id = camera_frame;
  camera.transform.translation.x = camera_x_m;
  camera.transform.translation.z = camera_z_m;
  camera.transform.rotation.w = 1.0;
  geometry_msgs::TransformStamped optical;
  optical.header.stamp = stamp;
  optical.header.frame_id = camera_frame;
  optical.child_frame_id = optical_frame;
  optical.transform.rotation.x = -0.5;
  optical.transform.rotation.y = 0.5;
  optical.transform.rotation.z = -0.5;
  optical.transform.rotation.w = 0.5;
  return {camera, optical};
}

CameraWorld::CameraWorld(ros::NodeHandle& nh, const ros::NodeHandle& private_nh, const WorldParams& params,
                         const std::vector<std::string>& robot_namespaces)
    : CameraWorld(nh, private_nh, params.camera, params.grid, static_cast<uint64_t>(params.seed), params.camera_x_m,
                  params.camera_z_m, robot_namespaces, "world") {}

CameraWorld::CameraWorld(ros::NodeHandle& nh, const ros::NodeHandle& private_nh, const SimCameraParams& camera,
                         const unik::GridGeometry& grid, uint64_t seed, double camera_x_m, double camera_z_m,
                         const std::vector<std::string>& robot_namespaces, const std::string& param_ns)
    : grid_(grid), camera_x_m_(camera_x_m) {
  const SimCameraParams& c = camera;
  RendererParams render;
  render.width = c.width_px;
  render.height = c.height_px;
  render.hfov_deg = c.hfov_deg;
  render.camera_height_m = camera_z_m;
  render.tree_density_per_ha = c.trees_per_ha;
  render.lighting_variation = c.lighting_variation;
  render.terrain_amplitude_m = c.terrain_m;
  render.world_seed = seed;
  if (!(2.0 * c.terrain_m < camera_z_m)) {
    failParam(private_nh, param_ns + "/camera/terrain",
              "must be below half the camera's height " + std::to_string(camera_z_m) +
                  " m (the camera rides the ground and must see over every crest), got " + std::to_string(c.terrain_m));
  }
  if (const std::string e = render.validate(); !e.empty()) failParam(private_nh, param_ns + "/camera", e);

  const std::string video = c.video.empty() ? SpriteLibrary::findDefaultVideo() : c.video;
  std::unique_ptr<SpriteLibrary> people;
  try {
    people = std::make_unique<SpriteLibrary>(SpriteLibrary::fromVideo(video));
  } catch (const PerceptionError& e) {
    failParam(private_nh, param_ns + "/camera/video", e.what());
  }
  const size_t cut = people->size();
  if (c.check_sprites) {
    const std::string model_dir = c.model_dir.empty() ? defaultModelDir() : c.model_dir;
    try {
      YoloDetector detector(DetectorParams::yoloV3Tiny(model_dir));
      people = std::make_unique<SpriteLibrary>(
          detectableSprites(*people, detector, render, kSpriteCheckDistanceM, kSpriteCheckConfidence));
    } catch (const PerceptionError& e) {
      failParam(private_nh, param_ns + "/camera/model_dir", std::string(e.what()) +
                                                          " (or set world/camera/check_sprites: false)");
    }
  }
  renderer_ = std::make_unique<CameraRenderer>(render, std::move(*people));
  for (const std::string& ns : robot_namespaces) {
    const std::string prefix = ns.empty() ? "" : ns + "/";
    Publishers p;
    p.image = advertise<sensor_msgs::Image>(nh, {prefix + c.image.topic, c.image.queue_size, c.image.latch});
    p.depth = advertise<sensor_msgs::Image>(nh, {prefix + c.depth.topic, c.depth.queue_size, c.depth.latch});
    p.info = advertise<sensor_msgs::CameraInfo>(nh, {prefix + c.info.topic, c.info.queue_size, c.info.latch});
    publishers_.push_back(p);
  }
  ROS_INFO("world camera: %dx%d px, %.0f deg, %.2f m high, %.0f trees/ha, lighting variation %.2f, terrain +-%.2f m; "
           "%zu of the %zu people cut from %s%s",
           render.width, render.height, render.hfov_deg, render.camera_height_m, render.tree_density_per_ha,
           render.lighting_variation, render.terrain_amplitude_m, renderer_->sprites().size(), cut, video.c_str(),
           c.check_sprites ? " pass the detector check" : "");
}

CameraWorld::~CameraWorld() = default;

size_t CameraWorld::personCount() const { return renderer_->sprites().size(); }

bool CameraWorld::ready(std::string* waiting_for) const {
  for (const Publishers& p : publishers_) {
    for (const ros::Publisher* pub : {&p.image, &p.depth, &p.info}) {
      if (pub->getNumSubscribers() == 0) {
        *waiting_for = "a detector_node subscribed to " + pub->getTopic();
        return false;
      }
    }
  }
  return true;
}

void CameraWorld::publishFrame(int robot, const Pose2D& base, const std::vector<int>& target_cells,
                               const ros::Time& stamp, const std::string& optical_frame) {
  const ros::WallTime start = ros::WallTime::now();
  CameraPose2D camera;
  camera.yaw_rad = base.yaw_rad;
  camera.position_m = Eigen::Vector2d(base.x_m, base.y_m) +
                      camera_x_m_ * Eigen::Vector2d(std::cos(base.yaw_rad), std::sin(base.yaw_rad));
  const RgbdFrame frame = renderer_->render(grid_, target_cells, camera);
  std_msgs::Header header;
  header.stamp = stamp;
  header.frame_id = optical_frame;
  last_image_ = boost::make_shared<sensor_msgs::Image>();
  last_depth_ = boost::make_shared<sensor_msgs::Image>();
  last_info_ = boost::make_shared<sensor_msgs::CameraInfo>();
  toColorMessage(frame.bgr, last_image_.get());
  toDepthMessage(frame.depth_m, last_depth_.get());
  toCameraInfo(frame.intrinsics, last_info_.get());
  last_image_->header = last_depth_->header = last_info_->header = header;
  last_robot_ = robot;
  render_s_ += (ros::WallTime::now() - start).toSec();
  ++frames_;
  resendLast();
}

void CameraWorld::resendLast() {
  if (last_robot_ < 0) return;
  const Publishers& p = publishers_.at(static_cast<size_t>(last_robot_));
  // The detector matches the three by stamp, in whatever order they arrive.
  p.depth.publish(last_depth_);
  p.info.publish(last_info_);
  p.image.publish(last_image_);
}

}  // namespace unik::node
