#pragma once
// A Darknet YOLO object detector run through OpenCV's DNN module (CPU).
#include <string>
#include <vector>

#include <opencv2/core.hpp>
#include <opencv2/dnn.hpp>

namespace unik::perception {

// The default input, 960x544, keeps a 1280x720 frame's aspect ratio at 3/4
// scale: on the UE4 images YOLOv3-tiny finds all 18 clearly visible people
// there (11 to 30 m away, 17 to 46 px tall) at 960x544 but only 8 at the
// Darknet default 416x416, which shrinks a far person to a few pixels.
struct DetectorParams {
  std::string cfg_path;      // Darknet .cfg, e.g. .deps/models/yolov3-tiny.cfg
  std::string weights_path;  // Darknet .weights
  std::string names_path;    // class names, one a line (coco.names)
  std::vector<std::string> classes_of_interest = {"person"};
  int input_width = 960;   // [px] network input, a multiple of 32 (see below)
  int input_height = 544;  // [px]
  double confidence_threshold = 0.2;  // detections below are dropped
  double nms_threshold = 0.4;         // IoU above which the weaker box is dropped

  // The YOLOv3-tiny files that scripts/setup installs in `model_dir`.
  static DetectorParams yoloV3Tiny(const std::string& model_dir);
  // Empty when valid, else a message naming the bad parameter (files are
  // checked when the detector loads them).
  std::string validate() const;
};

// The directory holding the default model files: $UNIK_MODELS when set, else
// the build's .deps/models.
std::string defaultModelDir();

struct Detection {
  int class_id = 0;
  std::string class_name;
  double confidence = 0.0;  // in [0, 1]
  cv::Rect box;             // [px] x, y, width, height, clipped to the image
};

class YoloDetector {
 public:
  // Loads the network and the class names. Throws PerceptionError naming the
  // missing, unreadable or corrupt file and how to get it.
  explicit YoloDetector(const DetectorParams& params);

  // Detections of the classes of interest, strongest first. Accepts 8-bit
  // BGR, BGRA or grey images; throws PerceptionError for an empty image or
  // another type.
  std::vector<Detection> detect(const cv::Mat& image);
  // The same at another network input [px] (multiples of 32), e.g. an
  // enlarged tile of the image; throws PerceptionError for another size.
  std::vector<Detection> detect(const cv::Mat& image, const cv::Size& input_size);
  // Several images through the network in one batch at `input_size` (one
  // network plan for all of them): the detections of each, in order.
  std::vector<std::vector<Detection>> detectBatch(const std::vector<cv::Mat>& images, const cv::Size& input_size);

  const DetectorParams& params() const { return params_; }
  const std::vector<std::string>& classNames() const { return class_names_; }

 private:
  // One image's detections from its rows of the YOLO layers' outputs.
  std::vector<Detection> decode(const std::vector<cv::Mat>& outputs, const cv::Size& image) const;

  DetectorParams params_;
  cv::dnn::Net net_;
  std::vector<std::string> class_names_;
  std::vector<bool> of_interest_;  // per class id
  std::vector<std::string> output_names_;
};

}  // namespace unik::perception
