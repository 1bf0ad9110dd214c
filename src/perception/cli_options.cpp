#include "unik_search/perception/cli_options.hpp"

#include <cmath>
#include <cstdlib>

namespace unik::perception {

std::string parseTilesOption(const std::string& value, TilingParams* tiling) {
  if (value != "on" && value != "off") return "--tiles must be on or off, got '" + value + "'";
  tiling->enabled = value == "on";
  return {};
}

std::string parseGroundReliefOption(const std::string& value, TilingParams* tiling) {
  char* end = nullptr;
  const double x = std::strtod(value.c_str(), &end);
  if (value.empty() || end != value.c_str() + value.size() || !std::isfinite(x) || x < 0.0) {
    return "--ground-relief must be a number of metres >= 0, got '" + value + "'";
  }
  tiling->ground_relief_m = x;
  return {};
}

double renderedGroundRelief(const RendererParams& params) { return params.terrain_amplitude_m; }

std::string settleRenderedGroundRelief(bool given, const RendererParams& params, TilingParams* tiling) {
  if (!given) tiling->ground_relief_m = renderedGroundRelief(params);
  if (std::string e = tiling->validate(CameraMount{params.camera_height_m, 0.0}); !e.empty()) {
    return "--ground-relief: " + e;
  }
  return {};
}

std::string describeBand(const cv::Rect& band, const std::vector<cv::Rect>& tiles) {
  if (band.empty()) return "no band in view";
  return "band rows " + std::to_string(band.y) + ".." + std::to_string(band.y + band.height - 1) + ", " +
         std::to_string(tiles.size()) + " tiles of " + std::to_string(tiles.empty() ? 0 : tiles[0].width) + "x" +
         std::to_string(band.height) + " px";
}

std::string parsePersonCheckOption(const std::string& value, PersonCheckParams* check) {
  if (value != "on" && value != "off") return "--person-check must be on or off, got '" + value + "'";
  check->enabled = value == "on";
  return {};
}

std::string parseSceneryOption(const std::string& option, const std::string& value, RendererParams* params) {
  char* end = nullptr;
  const double x = std::strtod(value.c_str(), &end);
  if (value.empty() || end != value.c_str() + value.size() || !std::isfinite(x)) {
    return option + " must be a number, got '" + value + "'";
  }
  if (option == "--trees") {
    params->tree_density_per_ha = x;
  } else if (option == "--lighting") {
    params->lighting_variation = x;
  } else if (option == "--terrain") {
    params->terrain_amplitude_m = x;
  } else {
    return "unknown scenery option " + option;
  }
  if (const std::string e = params->validate(); !e.empty()) return option + ": " + e;
  return {};
}

}  // namespace unik::perception
