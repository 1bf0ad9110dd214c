#include "unik_search/perception/ros/detector_node.hpp"

#include <cmath>
#include <limits>

#include <geometry_msgs/TransformStamped.h>
#include <tf2/exceptions.h>
#include <unik_search/MeasureReply.h>

#include "unik_search/core/mission_executive.hpp"
#include "unik_search/perception/error.hpp"
#include "unik_search/ros/conversions.hpp"

namespace unik::node {

using unik::perception::CameraPose2D;
using unik::perception::DetectionPipeline;
using unik::perception::DetectorParams;
using unik::perception::Placement;

namespace {

constexpr uint64_t kDetectorStream = 0x64657465;  // "dete": the range-noise stream
constexpr int kNoDepthKey = 100;                  // rate-limiter keys beside the FrameError values
constexpr int kPlacementKey = 101;

void checkInputSize(ParamReader& reader, const std::string& key, int value) {
  if (value < 32 || value > 4096 || value % 32 != 0) {
    reader.fail(key, "= " + std::to_string(value) + " must be a multiple of 32 in [32, 4096] (YOLO's stride)");
  }
}

// Fails naming `key` unless its value is more than `other_key`'s.
void checkMoreThan(ParamReader& reader, const std::string& key, double value, const std::string& other_key,
                   double other) {
  if (!(value > other)) {
    reader.fail(key, "= " + std::to_string(value) + " must be more than " + other_key + " = " + std::to_string(other));
  }
}

std::string resolveModelPath(const std::string& model_dir, const std::string& path) {
  if (path.empty() || path.front() == '/') return path;
  return model_dir + "/" + path;
}

DetectionPipeline loadPipeline(const DetectorNodeParams& params) {
  const DetectorParams& d = params.pipeline.detector;
  try {
    return DetectionPipeline(params.pipeline);
  } catch (const unik::perception::PerceptionError& e) {
    // Name the parameter whose file is at fault.
    const std::string what = e.what();
    std::string key = "detector";
    for (const auto& [k, path] : {std::pair<const char*, const std::string*>{"detector/weights", &d.weights_path},
                                  {"detector/cfg", &d.cfg_path},
                                  {"detector/names", &d.names_path}}) {
      if (!path->empty() && what.find("'" + *path + "'") != std::string::npos) {
        key = k;
        break;
      }
    }
    throw ParamError("parameter " + ros::this_node::getName() + "/" + key + ": " + what);
  }
}

}  // namespace

DetectorNodeParams loadDetectorNodeParams(ParamReader& reader) {
  DetectorNodeParams p;
  reader.require("robot_id", &p.robot_id);
  reader.checkRange("robot_id", p.robot_id, 0, 1023);
  reader.getInRange("seed", &p.seed, 0, std::numeric_limits<int>::max());
  p.grid = readGrid(reader);
  p.sensor = readSensor(reader);

  std::string model_dir = unik::perception::defaultModelDir();
  reader.get("detector/model_dir", &model_dir);
  if (model_dir.empty()) model_dir = unik::perception::defaultModelDir();
  DetectorParams& d = p.pipeline.detector;
  d = DetectorParams::yoloV3Tiny(model_dir);
  reader.get("detector/cfg", &d.cfg_path);
  reader.get("detector/weights", &d.weights_path);
  reader.get("detector/names", &d.names_path);
  for (const auto& [key, path] : {std::pair<const char*, std::string*>{"detector/cfg", &d.cfg_path},
                                  {"detector/weights", &d.weights_path},
                                  {"detector/names", &d.names_path}}) {
    if (path->empty()) reader.fail(key, "must not be empty");
    *path = resolveModelPath(model_dir, *path);
  }
  reader.get("detector/classes", &d.classes_of_interest);
  if (d.classes_of_interest.empty()) reader.fail("detector/classes", "must name at least one class (e.g. [person])");
  reader.get("detector/input_width", &d.input_width);
  reader.get("detector/input_height", &d.input_height);
  checkInputSize(reader, "detector/input_width", d.input_width);
  checkInputSize(reader, "detector/input_height", d.input_height);
  reader.getInRange("detector/confidence_threshold", &d.confidence_threshold, 1e-6, 1.0 - 1e-6);
  reader.getInRange("detector/nms_threshold", &d.nms_threshold, 1e-6, 1.0);

  std::string depth_kind = unik::perception::toString(p.pipeline.depth_kind);
  reader.get("detector/depth_kind", &depth_kind);
  reader.checkOneOf("detector/depth_kind", depth_kind, {"planar", "euclidean"});
  unik::perception::parseDepthKind(depth_kind, &p.pipeline.depth_kind);
  reader.get("detector/add_range_noise", &p.pipeline.measurement.add_range_noise);
  unik::perception::TilingParams& tiles = p.pipeline.tiling;
  tiles.enabled = unik::perception::kDetectorNodeTiles;
  reader.get("detector/tiles/enabled", &tiles.enabled);
  reader.getInRange("detector/tiles/near_cells", &tiles.near_cells, 0.0, 1000.0);
  reader.getInRange("detector/tiles/far_cells", &tiles.far_cells, 0.0, 1000.0);
  reader.getInRange("detector/tiles/person_height", &tiles.person_height_m, 0.1, 10.0);
  // Below the camera's height too: checked per frame, the height is tf's.
  reader.getAtLeast("detector/tiles/ground_relief", &tiles.ground_relief_m, 0.0);
  reader.getInRange("detector/tiles/margin", &tiles.margin_px, 0, 1000);
  reader.getInRange("detector/tiles/tile_width", &tiles.tile_width_px, 32, 4096);
  reader.getInRange("detector/tiles/overlap", &tiles.overlap_px, 0, 4095);
  reader.getInRange("detector/tiles/scale", &tiles.scale, 1.0, 8.0);
  reader.getInRange("detector/tiles/containment_threshold", &tiles.containment_threshold, 1e-6, 1.0);
  checkMoreThan(reader, "detector/tiles/far_cells", tiles.far_cells, "detector/tiles/near_cells", tiles.near_cells);
  if (tiles.overlap_px >= tiles.tile_width_px) {
    reader.fail("detector/tiles/overlap", "= " + std::to_string(tiles.overlap_px) +
                                              " must be less than detector/tiles/tile_width = " +
                                              std::to_string(tiles.tile_width_px));
  }
  if (tiles.edge_margin_px > tiles.overlap_px) tiles.edge_margin_px = tiles.overlap_px;
  unik::perception::PersonCheckParams& check = p.pipeline.person_check;
  check.enabled = unik::perception::kDetectorNodePersonCheck;
  reader.get("detector/person_check/enabled", &check.enabled);
  reader.getInRange("detector/person_check/min_height", &check.min_height_m, 0.0, 100.0);
  reader.getInRange("detector/person_check/max_height", &check.max_height_m, 0.0, 100.0);
  reader.getInRange("detector/person_check/min_top_height", &check.min_top_height_m, 0.0, 99.0);
  reader.getInRange("detector/person_check/max_ground_gap", &check.max_ground_gap_m, 1e-6, 1000.0);
  checkMoreThan(reader, "detector/person_check/max_height", check.max_height_m, "detector/person_check/min_height",
                check.min_height_m);
  p.pipeline.measurement.fov = p.sensor.fov;
  p.pipeline.measurement.range_noise = p.sensor.location;

  int boot_epoch = -1;
  reader.getInRange("detector/boot_epoch", &boot_epoch, -1, std::numeric_limits<int>::max());
  p.boot_epoch = boot_epoch;
  reader.getNonEmpty("detector/map_frame", &p.map_frame);
  reader.getAtLeast("detector/max_frame_age", &p.max_frame_age_s, 0.0);
  reader.getInRange("detector/tf_timeout", &p.tf_timeout_s, 0.0, 60.0);
  reader.getAtLeast("detector/warn_period", &p.warn_period_s, 0.0);
  reader.getAtLeast("detector/no_publisher_warning", &p.no_publisher_warning_s, 0.0);
  p.image = readTopic(reader, "detector/subscribers/image", p.image);
  p.depth = readTopic(reader, "detector/subscribers/depth", p.depth);
  p.camera_info = readTopic(reader, "detector/subscribers/camera_info", p.camera_info);
  p.measurements = readTopic(reader, "detector/publishers/measurements", p.measurements);
  reader.get("detector/mode", &p.mode);
  reader.checkOneOf("detector/mode", p.mode, {"continuous", "triggered"});
  p.measure_request = readTopic(reader, "detector/subscribers/measure_request", p.measure_request);
  p.measure_reply = readTopic(reader, "detector/publishers/measure_reply", p.measure_reply);
  if (const std::string e = p.pipeline.validate(); !e.empty()) reader.fail("detector", "is invalid: " + e);
  return p;
}

const std::vector<std::string>& detectorGroups() {
  static const std::vector<std::string> groups{"grid", "sensor", "detector"};
  return groups;
}

FrameProcessor::FrameProcessor(const DetectorNodeParams& params)
    : params_(params),
      pipeline_(loadPipeline(params)),
      rng_(unik::deriveSeed(static_cast<uint64_t>(params.seed), kDetectorStream,
                            static_cast<uint64_t>(params.robot_id))),
      boot_epoch_(params.boot_epoch >= 0 ? static_cast<uint64_t>(params.boot_epoch)
                                         : static_cast<uint64_t>(ros::WallTime::now().toNSec() / 1000)) {}

FrameProcessor::Result FrameProcessor::process(const sensor_msgs::Image& color, const sensor_msgs::Image& depth,
                                               const sensor_msgs::CameraInfo& info, const CameraPose2D& camera,
                                               const unik::perception::CameraMount& mount) {
  Result r;
  cv::Mat bgr, depth_m;
  unik::perception::CameraIntrinsics k;
  r.error = colorFromMessage(color, &bgr, &r.detail);
  if (r.error != FrameError::kNone) return r;
  r.error = depthFromMessage(depth, &depth_m, &r.detail);
  if (r.error != FrameError::kNone) return r;
  if (depth_m.size() != bgr.size()) {
    r.error = FrameError::kSizeMismatch;
    r.detail = "colour image is " + std::to_string(bgr.cols) + "x" + std::to_string(bgr.rows) +
               " but depth image is " + std::to_string(depth_m.cols) + "x" + std::to_string(depth_m.rows) +
               " (subscribe to the depth registered to the colour camera)";
    return r;
  }
  r.error = intrinsicsFromMessage(info, &k, &r.detail);
  if (r.error != FrameError::kNone) return r;
  if (k.width != bgr.cols || k.height != bgr.rows) {
    r.error = FrameError::kSizeMismatch;
    r.detail = "camera info is for " + std::to_string(k.width) + "x" + std::to_string(k.height) +
               " but the images are " + std::to_string(bgr.cols) + "x" + std::to_string(bgr.rows);
    return r;
  }
  const std::optional<unik::SensingAction> action = unik::perception::actionForPose(params_.grid, camera);
  if (!action || unik::fieldOfView(params_.grid, *action, params_.sensor.fov).empty()) {
    r.error = FrameError::kOffGrid;
    r.detail = "the camera at (" + std::to_string(camera.position_m.x()) + ", " +
               std::to_string(camera.position_m.y()) + ") m, yaw " +
               std::to_string(camera.yaw_rad * 180.0 / M_PI) + " deg, " +
               (action ? "sees no cell of" : "is outside") + " the " + std::to_string(params_.grid.width) + "x" +
               std::to_string(params_.grid.height) + " grid of " + std::to_string(params_.grid.cell_size_m) +
               " m cells";
    return r;
  }
  unik::perception::PipelineOutput out;
  try {
    out = pipeline_.process(bgr, depth_m, k, params_.grid, *action, camera, mount, params_.robot_id, next_sequence_,
                            &rng_);
  } catch (const unik::perception::PerceptionError& e) {
    r.error = FrameError::kPipeline;
    r.detail = e.what();
    return r;
  }
  toMessage(out.result.measurement, params_.grid, &r.measurement);
  r.measurement.header = color.header;
  r.measurement.boot_epoch = boot_epoch_;
  r.placed = std::move(out.result.placed);
  ++next_sequence_;
  return r;
}

DetectorNode::DetectorNode(ros::NodeHandle& private_nh)
    : private_nh_(private_nh),
      params_(loadNodeParams(private_nh, loadDetectorNodeParams, detectorGroups())),
      processor_(params_),
      tf_listener_(tf_buffer_),
      limiter_(params_.warn_period_s),
      diagnostics_(nh_, private_nh_),
      watch_(nh_, params_.no_publisher_warning_s) {
  measurement_pub_ = advertise<unik_search::Measurement>(nh_, params_.measurements);
  if (params_.mode == "triggered") {
    reply_pub_ = advertise<unik_search::MeasureReply>(nh_, params_.measure_reply);
    request_sub_ = nh_.subscribe(params_.measure_request.topic,
                                 static_cast<uint32_t>(params_.measure_request.queue_size), &DetectorNode::onRequest,
                                 this, ros::TransportHints().tcpNoDelay());
    request_timer_ = nh_.createWallTimer(ros::WallDuration(0.05),
                                         [this](const ros::WallTimerEvent&) { checkRequestTimeout(); });
  }
  const ros::TransportHints hints = ros::TransportHints().tcpNoDelay();
  image_sub_ = nh_.subscribe<sensor_msgs::Image>(
      params_.image.topic, static_cast<uint32_t>(params_.image.queue_size),
      [this](const sensor_msgs::Image::ConstPtr& msg) {
        if (auto frame = matcher_.addColor(msg->header.stamp.toNSec(), msg)) onFrame(*frame);
      },
      ros::VoidConstPtr(), hints);
  depth_sub_ = nh_.subscribe<sensor_msgs::Image>(
      params_.depth.topic, static_cast<uint32_t>(params_.depth.queue_size),
      [this](const sensor_msgs::Image::ConstPtr& msg) {
        if (auto frame = matcher_.addDepth(msg->header.stamp.toNSec(), msg)) onFrame(*frame);
      },
      ros::VoidConstPtr(), hints);
  info_sub_ = nh_.subscribe<sensor_msgs::CameraInfo>(
      params_.camera_info.topic, static_cast<uint32_t>(params_.camera_info.queue_size),
      [this](const sensor_msgs::CameraInfo::ConstPtr& msg) {
        if (auto frame = matcher_.addInfo(msg->header.stamp.toNSec(), msg)) onFrame(*frame);
      },
      ros::VoidConstPtr(), hints);
  const std::string source = "the RGB-D camera driver, or world_node with world/sensor: camera";
  watch_.watch(image_sub_, source);
  watch_.watch(depth_sub_, source);
  watch_.watch(info_sub_, source);
  diagnostics_.setHardwareID("robot_" + std::to_string(params_.robot_id));
  diagnostics_.add("detector", this, &DetectorNode::diagnose);
  diagnostics_timer_ = nh_.createWallTimer(ros::WallDuration(1.0),
                                           [this](const ros::WallTimerEvent&) { diagnostics_.update(); });
  const DetectorParams& d = params_.pipeline.detector;
  std::string classes;
  for (const std::string& c : d.classes_of_interest) classes += (classes.empty() ? "" : ", ") + c;
  const unik::perception::TilingParams& t = params_.pipeline.tiling;
  const std::string tiling =
      t.enabled ? " + " + std::to_string(t.tile_width_px) + " px tiles x" + std::to_string(t.scale).substr(0, 4) +
                      " of the band of " + std::to_string(t.near_cells).substr(0, 4) + "-" +
                      std::to_string(t.far_cells).substr(0, 4) + " cells"
                : "";
  const unik::perception::PersonCheckParams& c = params_.pipeline.person_check;
  const std::string check = c.enabled ? ", person check (box top >= " + std::to_string(c.min_top_height_m).substr(0, 4) +
                                            " m above the ground, height <= " +
                                            std::to_string(c.max_height_m).substr(0, 4) + " m)"
                                      : "";
  ROS_INFO("detector for robot %d: %s at %dx%d input%s%s (%s, confidence >= %.2f) on %dx%d cells of %.3g m; "
           "frames from %s, %s, %s; measurements on %s",
           params_.robot_id, d.cfg_path.c_str(), d.input_width, d.input_height, tiling.c_str(), check.c_str(),
           classes.c_str(),
           d.confidence_threshold, params_.grid.width, params_.grid.height, params_.grid.cell_size_m,
           image_sub_.getTopic().c_str(), depth_sub_.getTopic().c_str(), info_sub_.getTopic().c_str(),
           measurement_pub_.getTopic().c_str());
}

void DetectorNode::onRequest(const unik_search::MeasureRequest::ConstPtr& msg) {
  if (msg->robot_id != params_.robot_id) {
    ROS_WARN("detector of robot %d: ignored a measure request for robot %d", params_.robot_id, msg->robot_id);
    return;
  }
  if (request_) replyToRequest(false, "superseded by request " + std::to_string(msg->request_id), 0);
  request_ = *msg;
  request_deadline_ = ros::WallTime::now() + ros::WallDuration(std::max(0.0, msg->timeout));
  request_miss_ = "no frame stamped after the request arrived";
}

void DetectorNode::replyToRequest(bool success, const std::string& reason, uint64_t sequence) {
  if (!request_) return;
  unik_search::MeasureReply reply;
  reply.header.stamp = ros::Time::now();
  reply.header.frame_id = params_.map_frame;
  reply.robot_id = params_.robot_id;
  reply.request_id = request_->request_id;
  reply.success = success;
  reply.reason = reason;
  reply.sequence = sequence;
  reply_pub_.publish(reply);
  if (success) {
    ++requests_answered_;
  } else {
    ++requests_failed_;
    ROS_WARN("detector of robot %d: measure request %u failed: %s", params_.robot_id, request_->request_id,
             reason.c_str());
  }
  request_.reset();
}

void DetectorNode::checkRequestTimeout() {
  if (request_ && ros::WallTime::now() > request_deadline_) {
    replyToRequest(false, "no frame matched the action in " + std::to_string(request_->timeout) + " s (last: " +
                              request_miss_ + ")",
                   0);
  }
}

void DetectorNode::onFrame(const Matcher::Frame& frame) {
  const std_msgs::Header& header = frame.color->header;
  const bool triggered = params_.mode == "triggered";
  if (triggered) {
    if (!request_) {
      ++unrequested_frames_;  // a moving camera's frames are not measurements
      return;
    }
    if (header.stamp <= request_->header.stamp) return;  // taken before the robot had arrived
  } else if (has_last_ && header.stamp == last_stamp_ && header.frame_id == last_frame_id_) {
    measurement_pub_.publish(last_measurement_);
    ++repeated_;
    return;
  }
  if (params_.max_frame_age_s > 0.0) {
    const double age_s = (ros::Time::now() - header.stamp).toSec();
    if (age_s > params_.max_frame_age_s) {
      reject(FrameError::kStale,
             "the frame is " + std::to_string(age_s) + " s old, more than detector/max_frame_age = " +
                 std::to_string(params_.max_frame_age_s) + " s" +
                 (header.stamp.isZero() ? " (the camera driver does not stamp its images)" : ""),
             header);
      return;
    }
  }
  if (header.frame_id.empty()) {
    reject(FrameError::kNoTransform, "the colour image has no frame_id", header);
    return;
  }
  geometry_msgs::TransformStamped map_to_camera;
  try {
    map_to_camera = tf_buffer_.lookupTransform(params_.map_frame, header.frame_id, header.stamp,
                                               ros::Duration(params_.tf_timeout_s));
  } catch (const tf2::TransformException& e) {
    reject(FrameError::kNoTransform, std::string("tf2: ") + e.what(), header);
    return;
  }
  CameraPose2D camera;
  std::string detail;
  if (cameraPoseFromTransform(map_to_camera.transform, &camera, &detail) != FrameError::kNone) {
    reject(FrameError::kBadCameraPose, detail, header);
    if (triggered) request_miss_ = detail;
    return;
  }
  unik::SensingAction requested;
  if (triggered && fromMessage(request_->action, &requested)) {
    std::string off;
    if (!unik::poseMatchesAction(params_.grid, {camera.position_m.x(), camera.position_m.y(), camera.yaw_rad},
                                 requested, request_->position_tolerance, request_->yaw_tolerance, &off)) {
      request_miss_ = "the camera is " + off;
      return;
    }
  }
  const ros::WallTime start = ros::WallTime::now();
  FrameProcessor::Result result = processor_.process(*frame.color, *frame.depth, *frame.info, camera,
                                                     cameraMountFromTransform(map_to_camera.transform));
  processing_s_ += (ros::WallTime::now() - start).toSec();
  ++processed_;
  if (result.error != FrameError::kNone) {
    reject(result.error, result.detail, header);
    if (triggered) request_miss_ = result.detail;
    return;
  }
  reportPlacements(result);
  measurement_pub_.publish(result.measurement);
  ++published_;
  if (triggered) replyToRequest(true, "", result.measurement.sequence);
  has_last_ = true;
  last_stamp_ = header.stamp;
  last_frame_id_ = header.frame_id;
  last_measurement_ = std::move(result.measurement);
}

void DetectorNode::reject(FrameError error, const std::string& detail, const std_msgs::Header& header) {
  const uint64_t total = ++errors_[static_cast<size_t>(error)];
  uint64_t suppressed = 0;
  if (limiter_.allow(static_cast<int>(error), ros::WallTime::now().toSec(), &suppressed)) {
    ROS_WARN("dropped the frame of %.3f s in %s: %s: %s [%lu suppressed, %lu %s in total]", header.stamp.toSec(),
             header.frame_id.empty() ? "(no frame)" : header.frame_id.c_str(), toString(error), detail.c_str(),
             static_cast<unsigned long>(suppressed), static_cast<unsigned long>(total), toString(error));
  }
}

void DetectorNode::reportPlacements(const FrameProcessor::Result& result) {
  const double now = ros::WallTime::now().toSec();
  for (const unik::perception::PlacedDetection& p : result.placed) {
    const uint64_t total = ++placements_[static_cast<size_t>(p.placement)];
    uint64_t suppressed = 0;
    const unik::perception::Detection& d = p.located.detection;
    if (p.placement == Placement::kNoRange) {
      // NaN, 0 or inf depth in the box: the person is seen but cannot be placed.
      if (limiter_.allow(kNoDepthKey, now, &suppressed)) {
        ROS_WARN("a %s (confidence %.2f, box [%d, %d, %d, %d]) has no valid depth in its box (NaN, 0 or inf): "
                 "not placed [%lu suppressed, %lu in total]",
                 d.class_name.c_str(), d.confidence, d.box.x, d.box.y, d.box.width, d.box.height,
                 static_cast<unsigned long>(suppressed), static_cast<unsigned long>(total));
      }
    } else if (p.placement != Placement::kInView && limiter_.allow(kPlacementKey, now, &suppressed)) {
      // Beyond the modelled range or beside the field of view: expected now and then.
      ROS_DEBUG("a %s (confidence %.2f) at %.1f m landed %s", d.class_name.c_str(), d.confidence,
                p.perceived_range_m.value_or(NAN), unik::perception::toString(p.placement));
    }
  }
}

void DetectorNode::diagnose(diagnostic_updater::DiagnosticStatusWrapper& status) {
  uint64_t dropped = 0;
  for (uint64_t e : errors_) dropped += e;
  if (dropped > 0) {
    status.summary(diagnostic_msgs::DiagnosticStatus::WARN, "some frames were dropped");
  } else {
    status.summary(diagnostic_msgs::DiagnosticStatus::OK, "every matched frame measured");
  }
  status.add("measurements published", published_);
  if (params_.mode == "triggered") {
    status.add("measure requests answered", requests_answered_);
    status.add("measure requests failed", requests_failed_);
    status.add("frames without a request", unrequested_frames_);
  }
  status.add("frames repeated (same measurement sent again)", repeated_);
  for (int e = 1; e < kFrameErrorCount; ++e) {
    status.add(std::string("dropped ") + toString(static_cast<FrameError>(e)), errors_[static_cast<size_t>(e)]);
  }
  for (int s = 0; s < unik::perception::kFrameStreamCount; ++s) {
    const auto stream = static_cast<unik::perception::FrameStream>(s);
    status.add(std::string("unmatched ") + unik::perception::toString(stream), matcher_.dropped(stream));
  }
  for (int p = 0; p < 5; ++p) {
    status.add(std::string("detections ") + unik::perception::toString(static_cast<Placement>(p)),
               placements_[static_cast<size_t>(p)]);
  }
  status.add("mean processing time [s]", processed_ > 0 ? processing_s_ / static_cast<double>(processed_) : 0.0);
}

}  // namespace unik::node
