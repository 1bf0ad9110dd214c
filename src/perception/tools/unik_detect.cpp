// unik_detect: runs the detector library on one image (optionally with its
// depth map) and prints each detection's class, confidence, pixel box, depth
// and bearing, as text or JSON.
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <iostream>
#include <sstream>
#include <string>
#include <vector>

#include <opencv2/imgcodecs.hpp>

#include "unik_search/perception/camera.hpp"
#include "unik_search/perception/depth.hpp"
#include "unik_search/perception/detector.hpp"
#include "unik_search/perception/cli_options.hpp"
#include "unik_search/perception/error.hpp"
#include "unik_search/perception/measurement_builder.hpp"
#include "unik_search/perception/pfm.hpp"
#include "unik_search/perception/tiling.hpp"

namespace {

using namespace unik::perception;

const char* const kUsage =
    "usage: unik_detect --image X.png [--depth X.pfm] [--json] [options]\n"
    "Detects the classes of interest in one image; with a depth map also their depth.\n"
    "  --image PATH        RGB(A) image (any format OpenCV reads)\n"
    "  --depth PATH        depth map in metres, same size: .pfm (float32), or a 16-bit PNG in mm\n"
    "  --pfm-rows ORDER    airsim (top row first, as AirSim writes; default) or standard\n"
    "                      (bottom row first, as the PFM format defines)\n"
    "  --depth-kind KIND   planar (along the optical axis; default, AirSim DepthPlanar) or euclidean\n"
    "  --hfov DEG          horizontal field of view when no intrinsics are known (default 90)\n"
    "  --model-dir DIR     directory with yolov3-tiny.cfg/.weights and coco.names\n"
    "                      (default $UNIK_MODELS, else .deps/models)\n"
    "  --cfg PATH --weights PATH --names PATH   other Darknet files (e.g. full YOLOv3)\n"
    "  --classes A,B       classes of interest (default person)\n"
    "  --input-size N|WxH  network input in px, multiples of 32 (default 960x544)\n"
    "  --confidence X      confidence threshold in (0, 1) (default 0.2)\n"
    "  --nms X             NMS IoU threshold in (0, 1] (default 0.4)\n"
    "  --tiles on|off      far sight: also run the network on enlarged tiles of the horizon band\n"
    "                      where people 2-5 cells away stand (default: detector_node's, on)\n"
    "  --camera-height M   the camera's height above the ground for the band (default 1.8)\n"
    "  --pitch DEG         the optical axis' angle below the horizontal (default 0)\n"
    "  --cell-size M       cell side for the band's distances (default 15)\n"
    "  --json              print JSON instead of text\n";

int usageError(const std::string& message) {
  std::cerr << "unik_detect: " << message << "\n" << kUsage;
  return 2;
}

bool parseDouble(const std::string& text, double* value) {
  char* end = nullptr;
  *value = std::strtod(text.c_str(), &end);
  return !text.empty() && end == text.c_str() + text.size() && std::isfinite(*value);
}

bool parseInputSize(const std::string& text, int* w, int* h) {
  const auto x = text.find('x');
  auto parse = [](const std::string& s, int* v) {
    if (s.empty() || s.size() > 5 || s.find_first_not_of("0123456789") != std::string::npos) return false;
    *v = std::atoi(s.c_str());
    return true;
  };
  if (x == std::string::npos) return parse(text, w) && parse(text, h);
  return parse(text.substr(0, x), w) && parse(text.substr(x + 1), h);
}

std::string jsonEscape(const std::string& s) {
  std::string out;
  for (char c : s) {
    switch (c) {
      case '"': out += "\\\""; break;
      case '\\': out += "\\\\"; break;
      case '\n': out += "\\n"; break;
      case '\t': out += "\\t"; break;
      default:
        if (static_cast<unsigned char>(c) < 0x20) {
          char buf[8];
          std::snprintf(buf, sizeof(buf), "\\u%04x", c);
          out += buf;
        } else {
          out += c;
        }
    }
  }
  return out;
}

std::string fixed(double v, int digits) {
  std::ostringstream out;
  out.setf(std::ios::fixed);
  out.precision(digits);
  out << v;
  return out.str();
}

cv::Mat loadDepth(const std::string& path, PfmRowOrder order) {
  const bool pfm = path.size() >= 4 && (path.compare(path.size() - 4, 4, ".pfm") == 0 ||
                                        path.compare(path.size() - 4, 4, ".PFM") == 0);
  if (pfm) {
    cv::Mat depth = readPfm(path, order);
    if (depth.channels() != 1) {
      throw PerceptionError("depth file '" + path + "' is a 3-channel PFM ('PF'); expected 'Pf'");
    }
    return depth;
  }
  const cv::Mat raw = cv::imread(path, cv::IMREAD_ANYDEPTH | cv::IMREAD_GRAYSCALE);
  if (raw.empty()) throw PerceptionError("cannot read depth image '" + path + "'");
  if (raw.type() != CV_16UC1) {
    throw PerceptionError("depth image '" + path + "' must be a .pfm in metres or a 16-bit image in mm");
  }
  return depthFromMillimetres(raw);
}

}  // namespace

int main(int argc, char** argv) {
  std::string image_path, depth_path, model_dir = defaultModelDir(), cfg, weights, names;
  std::string classes = "person";
  bool json = false;
  PfmRowOrder row_order = PfmRowOrder::kTopToBottom;
  DepthKind depth_kind = DepthKind::kPlanar;
  double hfov_deg = 90.0;
  DetectorParams defaults;
  int input_w = defaults.input_width, input_h = defaults.input_height;
  double confidence = defaults.confidence_threshold, nms = defaults.nms_threshold;
  TilingParams tiling;
  tiling.enabled = kDetectorNodeTiles;
  CameraMount mount;
  double pitch_deg = 0.0, cell_size_m = 15.0;

  for (int i = 1; i < argc; ++i) {
    const std::string arg = argv[i];
    if (arg == "--help" || arg == "-h") {
      std::cout << kUsage;
      return 0;
    }
    if (arg == "--json") {
      json = true;
      continue;
    }
    if (i + 1 >= argc) return usageError("missing value after " + arg);
    const std::string value = argv[++i];
    if (arg == "--image") {
      image_path = value;
    } else if (arg == "--depth") {
      depth_path = value;
    } else if (arg == "--pfm-rows") {
      if (!parsePfmRowOrder(value, &row_order)) return usageError("--pfm-rows must be airsim or standard, got '" + value + "'");
    } else if (arg == "--depth-kind") {
      if (!parseDepthKind(value, &depth_kind)) return usageError("--depth-kind must be planar or euclidean, got '" + value + "'");
    } else if (arg == "--hfov") {
      if (!parseDouble(value, &hfov_deg) || hfov_deg <= 0.0 || hfov_deg >= 180.0) {
        return usageError("--hfov must be a number of degrees in (0, 180), got '" + value + "'");
      }
    } else if (arg == "--model-dir") {
      model_dir = value;
    } else if (arg == "--cfg") {
      cfg = value;
    } else if (arg == "--weights") {
      weights = value;
    } else if (arg == "--names") {
      names = value;
    } else if (arg == "--classes") {
      classes = value;
    } else if (arg == "--input-size") {
      if (!parseInputSize(value, &input_w, &input_h)) return usageError("--input-size must be N or WxH, got '" + value + "'");
    } else if (arg == "--confidence") {
      if (!parseDouble(value, &confidence)) return usageError("--confidence must be a number, got '" + value + "'");
    } else if (arg == "--nms") {
      if (!parseDouble(value, &nms)) return usageError("--nms must be a number, got '" + value + "'");
    } else if (arg == "--tiles") {
      if (const std::string e = parseTilesOption(value, &tiling); !e.empty()) return usageError(e);
    } else if (arg == "--camera-height") {
      if (!parseDouble(value, &mount.height_m) || mount.height_m <= 0.0 || mount.height_m > 100.0) {
        return usageError("--camera-height must be a number of metres in (0, 100], got '" + value + "'");
      }
    } else if (arg == "--pitch") {
      if (!parseDouble(value, &pitch_deg) || std::abs(pitch_deg) >= 80.0) {
        return usageError("--pitch must be a number of degrees in (-80, 80), got '" + value + "'");
      }
      mount.pitch_rad = pitch_deg * M_PI / 180.0;
    } else if (arg == "--cell-size") {
      if (!parseDouble(value, &cell_size_m) || cell_size_m <= 0.0) {
        return usageError("--cell-size must be a positive number of metres, got '" + value + "'");
      }
    } else {
      return usageError("unknown option '" + arg + "'");
    }
  }
  if (image_path.empty()) return usageError("--image is required");

  DetectorParams params = DetectorParams::yoloV3Tiny(model_dir);
  if (!cfg.empty()) params.cfg_path = cfg;
  if (!weights.empty()) params.weights_path = weights;
  if (!names.empty()) params.names_path = names;
  params.classes_of_interest.clear();
  std::stringstream class_list(classes);
  for (std::string c; std::getline(class_list, c, ',');) {
    if (!c.empty()) params.classes_of_interest.push_back(c);
  }
  params.input_width = input_w;
  params.input_height = input_h;
  params.confidence_threshold = confidence;
  params.nms_threshold = nms;
  if (const std::string e = params.validate(); !e.empty()) return usageError(e);

  try {
    const cv::Mat image = cv::imread(image_path, cv::IMREAD_COLOR);
    if (image.empty()) throw PerceptionError("cannot read image '" + image_path + "' (missing or not an image)");
    cv::Mat depth;
    if (!depth_path.empty()) {
      depth = loadDepth(depth_path, row_order);
      if (depth.size() != image.size()) {
        throw PerceptionError("depth '" + depth_path + "' is " + std::to_string(depth.cols) + "x" +
                              std::to_string(depth.rows) + " but image '" + image_path + "' is " +
                              std::to_string(image.cols) + "x" + std::to_string(image.rows));
      }
    }
    YoloDetector detector(params);
    const CameraIntrinsics intrinsics = CameraIntrinsics::fromHorizontalFov(image.cols, image.rows, hfov_deg);
    const std::vector<Detection> detections =
        tiling.enabled ? detectTiled(detector, image, intrinsics, mount, cell_size_m, tiling).detections
                       : detector.detect(image);
    const std::vector<LocatedDetection> located =
        locateDetections(detections, depth, intrinsics, depth_kind, BoxDepthParams{});

    if (json) {
      std::cout << "{\"image\": \"" << jsonEscape(image_path) << "\", \"detections\": [";
      for (size_t i = 0; i < located.size(); ++i) {
        const LocatedDetection& l = located[i];
        const cv::Rect& b = l.detection.box;
        std::cout << (i ? ", " : "") << "{\"class\": \"" << jsonEscape(l.detection.class_name)
                  << "\", \"confidence\": " << fixed(l.detection.confidence, 3) << ", \"box\": [" << b.x
                  << ", " << b.y << ", " << b.width << ", " << b.height << "], \"depth_m\": "
                  << (l.depth_m ? fixed(*l.depth_m, 2) : std::string("null"))
                  << ", \"bearing_deg\": " << fixed(l.bearing_rad * 180.0 / M_PI, 2) << "}";
      }
      std::cout << "]}\n";
    } else {
      std::cout << image_path << ": " << located.size() << " detection(s)\n";
      for (const LocatedDetection& l : located) {
        const cv::Rect& b = l.detection.box;
        std::cout << "  " << l.detection.class_name << "  confidence " << fixed(l.detection.confidence, 3)
                  << "  box [" << b.x << ", " << b.y << ", " << b.width << ", " << b.height << "]"
                  << "  depth_m " << (l.depth_m ? fixed(*l.depth_m, 2) : std::string("-"))
                  << "  bearing_deg " << fixed(l.bearing_rad * 180.0 / M_PI, 2) << "\n";
      }
    }
  } catch (const PerceptionError& e) {
    std::cerr << "unik_detect: " << e.what() << "\n";
    return 1;
  } catch (const cv::Exception& e) {
    std::cerr << "unik_detect: OpenCV error: " << e.what() << "\n";
    return 1;
  }
  return 0;
}
