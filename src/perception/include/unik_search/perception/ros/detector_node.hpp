#pragma once
// detector_node: one robot's camera sensor. Matches a colour image, the
// depth image registered to it and its CameraInfo by stamp, looks up the
// camera's pose in the map on tf2 at that stamp, runs the perception
// pipeline (YOLO -> box depth -> bearing and range -> cell) and publishes
// the sensing action's Measurement on `measurements` with the image's stamp
// and frame_id. Frames are never queued: subscriber queues of 1, the newest
// frame wins, and a frame older than max_frame_age when its turn comes is
// dropped. Every frame it cannot use is counted under a named reason with a
// rate-limited warning; nothing crashes it.
#include <array>
#include <cstdint>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include <diagnostic_updater/diagnostic_updater.h>
#include <ros/ros.h>
#include <sensor_msgs/CameraInfo.h>
#include <sensor_msgs/Image.h>
#include <tf2_ros/buffer.h>
#include <tf2_ros/transform_listener.h>
#include <unik_search/MeasureRequest.h>
#include <unik_search/Measurement.h>

#include "unik_search/core/rng.hpp"
#include "unik_search/perception/frame_matcher.hpp"
#include "unik_search/perception/pipeline.hpp"
#include "unik_search/perception/ros/image_conversions.hpp"
#include "unik_search/core/measurement_ledger.hpp"
#include "unik_search/ros/node_util.hpp"
#include "unik_search/ros/params.hpp"

namespace unik::node {

struct DetectorNodeParams {
  int robot_id = 0;  // required: the robot this camera is on
  int seed = 0;      // range noise draws from stream (seed, robot_id)
  unik::GridGeometry grid;
  unik::SensorModel sensor;  // fov: the measurement's rows; location: r_u of the range noise
  unik::perception::PipelineParams pipeline;
  // The boot epoch of the published measurements; -1: the wall clock at
  // start [us since 1970], so a restarted detector's sequence numbers are new keys.
  int64_t boot_epoch = -1;
  std::string map_frame = "map";
  double max_frame_age_s = 1.0;  // [s] drop frames older than this when processed; 0: never
  double tf_timeout_s = 0.2;     // [s] wait for the camera's transform at the image's stamp
  double warn_period_s = 5.0;    // [s] at most one warning per reason per period
  double no_publisher_warning_s = 5.0;  // [s] after start, warn for inputs without publisher
  TopicParams image{topics::kCameraImage, 1, false};
  TopicParams depth{topics::kCameraDepth, 1, false};
  TopicParams camera_info{topics::kCameraInfo, 1, false};
  TopicParams measurements{topics::kMeasurements, 10, false};
  // "continuous": every frame becomes a measurement (tests, lockstep
  // simulation). "triggered" (robots, robot.launch's default): only a
  // MeasureRequest from executive_node is answered, from the first frame
  // stamped after it whose camera pose on tf matches the requested action
  // within the request's tolerances; a request no frame answers within its
  // timeout gets a failed MeasureReply with the reason.
  std::string mode = "continuous";
  TopicParams measure_request{"measure_request", 10, false};
  TopicParams measure_reply{"measure_reply", 10, false};
};
// robot_id, seed, grid/*, sensor/*, detector/*. The model files are checked
// when the detector loads them (FrameProcessor).
DetectorNodeParams loadDetectorNodeParams(ParamReader& reader);
const std::vector<std::string>& detectorGroups();

// What detector_node does with one matched frame, without subscriptions or
// tf (the unit tests drive it directly).
class FrameProcessor {
 public:
  // Loads the network. A missing, empty or corrupt model file throws
  // ParamError naming its parameter, the file and how to get it.
  explicit FrameProcessor(const DetectorNodeParams& params);

  struct Result {
    FrameError error = FrameError::kNone;
    std::string detail;                      // what was wrong, when error is set
    unik_search::Measurement measurement;    // when error is kNone: header = the colour image's
    std::vector<unik::perception::PlacedDetection> placed;
  };
  // Converts the messages, checks that they fit together, finds the sensing
  // action of the camera pose and runs the pipeline. The sequence number
  // advances only when a measurement is made.
  // `mount`: the camera's height and pitch (from tf), which the tiled
  // detection's horizon band follows.
  Result process(const sensor_msgs::Image& color, const sensor_msgs::Image& depth,
                 const sensor_msgs::CameraInfo& info, const unik::perception::CameraPose2D& camera,
                 const unik::perception::CameraMount& mount = {});

  uint64_t nextSequence() const { return next_sequence_; }
  uint64_t bootEpoch() const { return boot_epoch_; }
  const DetectorNodeParams& params() const { return params_; }

 private:
  DetectorNodeParams params_;
  unik::perception::DetectionPipeline pipeline_;
  unik::Rng rng_;
  uint64_t boot_epoch_;
  uint64_t next_sequence_ = 0;
};

class DetectorNode {
 public:
  explicit DetectorNode(ros::NodeHandle& private_nh);

 private:
  using Matcher = unik::perception::FrameMatcher<sensor_msgs::Image::ConstPtr, sensor_msgs::Image::ConstPtr,
                                                 sensor_msgs::CameraInfo::ConstPtr>;
  void onFrame(const Matcher::Frame& frame);
  void reject(FrameError error, const std::string& detail, const std_msgs::Header& header);
  void reportPlacements(const FrameProcessor::Result& result);
  void onRequest(const unik_search::MeasureRequest::ConstPtr& msg);
  void replyToRequest(bool success, const std::string& reason, uint64_t sequence);
  void checkRequestTimeout();
  void diagnose(diagnostic_updater::DiagnosticStatusWrapper& status);

  ros::NodeHandle nh_;
  ros::NodeHandle private_nh_;
  DetectorNodeParams params_;
  FrameProcessor processor_;
  tf2_ros::Buffer tf_buffer_;
  tf2_ros::TransformListener tf_listener_;
  Matcher matcher_;
  RateLimiter limiter_;
  ros::Publisher measurement_pub_;
  ros::Subscriber image_sub_;
  ros::Subscriber depth_sub_;
  ros::Subscriber info_sub_;
  // The latest measurement and the frame it came from: a frame sent again
  // (same stamp and frame, as world_node's lockstep does when a belief
  // misses it) gets the same measurement again instead of a second one.
  bool has_last_ = false;
  ros::Time last_stamp_;
  std::string last_frame_id_;
  unik_search::Measurement last_measurement_;
  // Triggered mode: the request being answered and why the frames so far did not.
  std::optional<unik_search::MeasureRequest> request_;
  ros::WallTime request_deadline_;
  std::string request_miss_;
  uint64_t requests_answered_ = 0;
  uint64_t requests_failed_ = 0;
  uint64_t unrequested_frames_ = 0;
  ros::Publisher reply_pub_;
  ros::Subscriber request_sub_;
  ros::WallTimer request_timer_;
  uint64_t published_ = 0;
  uint64_t repeated_ = 0;
  std::array<uint64_t, kFrameErrorCount> errors_{};
  std::array<uint64_t, 5> placements_{};  // per unik::perception::Placement
  uint64_t processed_ = 0;                // frames given to the FrameProcessor
  double processing_s_ = 0.0;             // [s] their total wall time
  diagnostic_updater::Updater diagnostics_;
  ros::WallTimer diagnostics_timer_;
  PublisherWatch watch_;
};

}  // namespace unik::node
