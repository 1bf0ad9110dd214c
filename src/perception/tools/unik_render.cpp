// unik_render: draws the camera world's RGB-D view for one sensing action and
// optionally runs the detector on it, printing the Measurement.
#include <cstdlib>
#include <iostream>
#include <sstream>
#include <string>
#include <vector>

#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "unik_search/perception/cli_options.hpp"
#include "unik_search/perception/error.hpp"
#include "unik_search/perception/pfm.hpp"
#include "unik_search/perception/pipeline.hpp"
#include "unik_search/perception/renderer.hpp"

namespace {

using namespace unik;
using namespace unik::perception;

const char* const kUsage =
    "usage: unik_render --targets C1,C2,... --cell C --heading north|east|south|west --out VIEW.png\n"
    "                   [--depth-out VIEW.pfm] [--grid WxH] [--cell-size M] [--detect [--tiles on|off]\n"
    "                   [--ground-relief M] [--person-check on|off]] [--trees D] [--terrain A]\n"
    "                   [--world-seed S] [--lighting X] [--video PATH]\n"
    "Renders what a robot standing in cell C sees along the heading, people standing in the target\n"
    "cells (row-major indices). --detect runs the detector and prints the action's Measurement.\n"
    "  --grid WxH        grid size in cells (default 16x16)\n"
    "  --cell-size M     cell side in metres (default 15)\n"
    "  --depth-out PATH  also write the depth map (PFM, AirSim row order, metres, sky = +inf)\n"
    "  --video PATH      pedestrian video for the people (default Debian's opencv-doc vtest.avi)\n"
    "  --trees D         trees per hectare, as many bushes, half as many rocks, a tenth as many\n"
    "                    posts, placed by the world seed (default 0: a bare lawn)\n"
    "  --terrain A       gently undulating ground, heights within +-A metres (wavelengths 20-80 m)\n"
    "                    by the world seed; people, scenery and the camera stand on it (default 0:\n"
    "                    flat; 0.5 is a rough field a ground robot crosses; A < half the camera height)\n"
    "  --world-seed S    seed of the scenery, the terrain and the lighting (default 1)\n"
    "  --lighting X      lighting varied by the world seed, 0 (fixed) to 1 (default 0)\n"
    "  --tiles on|off    with --detect: far sight, enlarged tiles of the horizon band besides the\n"
    "                    full frame (default: detector_node's, on)\n"
    "  --ground-relief M with --detect: the band holds people on ground up to M metres above or\n"
    "                    below the camera's (default: the --terrain amplitude, 0 on flat ground)\n"
    "  --person-check on|off  with --detect: leave out detections whose box at its depth is no\n"
    "                    standing person's height or place (default: detector_node's); each\n"
    "                    detection's metric height and ground gap is printed\n";

int usageError(const std::string& message) {
  std::cerr << "unik_render: " << message << "\n" << kUsage;
  return 2;
}

bool parseIntList(const std::string& text, std::vector<int>* values) {
  std::stringstream in(text);
  for (std::string item; std::getline(in, item, ',');) {
    if (item.empty() || item.size() > 9 || item.find_first_not_of("0123456789") != std::string::npos) return false;
    values->push_back(std::atoi(item.c_str()));
  }
  return !values->empty();
}

}  // namespace

int main(int argc, char** argv) {
  GridGeometry grid;
  std::vector<int> targets;
  int cell = -1;
  std::string heading_text, out_path, depth_out, video = SpriteLibrary::findDefaultVideo();
  bool detect = false, relief_given = false;
  PipelineParams params;
  params.tiling.enabled = kDetectorNodeTiles;
  params.person_check.enabled = kDetectorNodePersonCheck;
  RendererParams render_params;
  for (int i = 1; i < argc; ++i) {
    const std::string arg = argv[i];
    if (arg == "--help" || arg == "-h") {
      std::cout << kUsage;
      return 0;
    }
    if (arg == "--detect") {
      detect = true;
      continue;
    }
    if (i + 1 >= argc) return usageError("missing value after " + arg);
    const std::string value = argv[++i];
    if (arg == "--targets") {
      if (!parseIntList(value, &targets)) return usageError("--targets must be cell indices like 3,40, got '" + value + "'");
    } else if (arg == "--cell") {
      std::vector<int> one;
      if (!parseIntList(value, &one) || one.size() != 1) return usageError("--cell must be one cell index, got '" + value + "'");
      cell = one[0];
    } else if (arg == "--heading") {
      heading_text = value;
    } else if (arg == "--out") {
      out_path = value;
    } else if (arg == "--depth-out") {
      depth_out = value;
    } else if (arg == "--grid") {
      if (!parseGridSize(value, &grid.width, &grid.height)) return usageError("--grid must be WxH, got '" + value + "'");
    } else if (arg == "--cell-size") {
      char* end = nullptr;
      grid.cell_size_m = std::strtod(value.c_str(), &end);
      if (end != value.c_str() + value.size()) return usageError("--cell-size must be a number, got '" + value + "'");
    } else if (arg == "--video") {
      video = value;
    } else if (arg == "--trees" || arg == "--lighting" || arg == "--terrain") {
      if (const std::string e = parseSceneryOption(arg, value, &render_params); !e.empty()) return usageError(e);
    } else if (arg == "--world-seed") {
      if (value.empty() || value.size() > 18 || value.find_first_not_of("0123456789") != std::string::npos) {
        return usageError("--world-seed must be a non-negative integer, got '" + value + "'");
      }
      render_params.world_seed = std::strtoull(value.c_str(), nullptr, 10);
    } else if (arg == "--tiles") {
      if (const std::string e = parseTilesOption(value, &params.tiling); !e.empty()) return usageError(e);
    } else if (arg == "--ground-relief") {
      if (const std::string e = parseGroundReliefOption(value, &params.tiling); !e.empty()) return usageError(e);
      relief_given = true;
    } else if (arg == "--person-check") {
      if (const std::string e = parsePersonCheckOption(value, &params.person_check); !e.empty()) return usageError(e);
    } else {
      return usageError("unknown option '" + arg + "'");
    }
  }
  if (const std::string e = grid.validate(); !e.empty()) return usageError(e);
  if (const std::string e = settleRenderedGroundRelief(relief_given, render_params, &params.tiling); !e.empty()) {
    return usageError(e);
  }
  if (out_path.empty()) return usageError("--out is required");
  if (!grid.containsIndex(cell)) return usageError("--cell must be a cell of the grid (0.." + std::to_string(grid.cellCount() - 1) + ")");
  Heading heading = Heading::kNorth;
  bool heading_ok = false;
  for (int h = 0; h < kHeadingCount; ++h) {
    if (heading_text == toString(static_cast<Heading>(h))) {
      heading = static_cast<Heading>(h);
      heading_ok = true;
    }
  }
  if (!heading_ok) return usageError("--heading must be north, east, south or west");
  for (int t : targets) {
    if (!grid.containsIndex(t)) return usageError("target cell " + std::to_string(t) + " is not in the grid");
  }

  try {
    const CameraRenderer renderer(render_params, SpriteLibrary::fromVideo(video));
    const SensingAction action{cell, heading};
    const CameraPose2D pose = cameraPoseForAction(grid, action);
    const RgbdFrame frame = renderer.render(grid, targets, pose);
    if (!cv::imwrite(out_path, frame.bgr)) throw PerceptionError("cannot write image '" + out_path + "'");
    if (!depth_out.empty()) writePfm(depth_out, frame.depth_m, PfmRowOrder::kTopToBottom);
    std::cout << "wrote " << out_path << (depth_out.empty() ? "" : " and " + depth_out) << "\n";
    if (!frame.occluded_cells.empty()) {
      std::cout << "occluded targets (less than half visible):";
      for (int c : frame.occluded_cells) std::cout << " " << c;
      std::cout << "\n";
    }
    if (detect) {
      DetectionPipeline pipeline(params);
      const CameraMount mount{render_params.camera_height_m, 0.0};
      const PipelineOutput out = pipeline.process(frame.bgr, frame.depth_m, frame.intrinsics, grid, action,
                                                  pose, mount, 0, 0, nullptr);
      if (params.tiling.enabled) {
        std::cout << "tiles: " << describeBand(out.band, out.tiles) << " (ground relief "
                  << params.tiling.ground_relief_m << " m)\n";
      }
      auto shape_text = [](const PersonShape& shape) {
        return shape.height_m ? " height_m " + std::to_string(*shape.height_m) + " above_ground_m " +
                                    std::to_string(*shape.bottom_height_m)
                              : std::string(" height_m -");
      };
      for (size_t i = 0; i < out.result.placed.size(); ++i) {
        const PlacedDetection& p = out.result.placed[i];
        std::cout << "  " << p.located.detection.class_name << " confidence " << p.located.detection.confidence
                  << " range_m " << (p.located.range_m ? std::to_string(*p.located.range_m) : "-")
                  << " bearing_deg " << p.located.bearing_rad * 180.0 / M_PI << shape_text(out.shapes[i])
                  << " -> cell " << p.cell << " (" << toString(p.placement) << ")\n";
      }
      for (const RefusedDetection& r : out.refused) {
        std::cout << "  " << r.located.detection.class_name << " confidence " << r.located.detection.confidence
                  << " range_m " << (r.located.range_m ? std::to_string(*r.located.range_m) : "-")
                  << shape_text(r.shape) << " -> refused (" << toString(r.verdict) << ")\n";
      }
      const Measurement& m = out.result.measurement;
      std::cout << "measurement: " << m.cells.size() << " rows\n";
      for (size_t q = 0; q < m.cells.size(); ++q) {
        if (m.y[q] > 0.0) std::cout << "  cell " << m.cells[q] << " range " << m.ranges[q] << " y " << m.y[q] << "\n";
      }
    }
  } catch (const PerceptionError& e) {
    std::cerr << "unik_render: " << e.what() << "\n";
    return 1;
  }
  return 0;
}
