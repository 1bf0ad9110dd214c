#pragma once
// Command-line options the perception tools (unik_detect, unik_render,
// unik_calibrate) share, parsed once.
#include <string>
#include <vector>

#include <opencv2/core.hpp>

#include "unik_search/perception/person_check.hpp"
#include "unik_search/perception/renderer.hpp"
#include "unik_search/perception/tiling.hpp"

namespace unik::perception {

// --tiles on|off. Empty when parsed, else the message naming the option.
std::string parseTilesOption(const std::string& value, TilingParams* tiling);

// --ground-relief M: the band holds people on ground up to M metres above or
// below the camera's (TilingParams::ground_relief_m). Empty when parsed.
std::string parseGroundReliefOption(const std::string& value, TilingParams* tiling);

// The ground relief of a rendered world, the band's default in unik_render
// and unik_calibrate when --ground-relief is not given: the terrain's
// amplitude [m]. Heights lie within +-amplitude, so two points may differ by
// twice it, but the ground 2-5 cells from a camera is within one amplitude
// of the camera's nearly everywhere (docs/perception/far_sight.md).
double renderedGroundRelief(const RendererParams& params);

// The tools' band relief for a rendered world: renderedGroundRelief unless
// --ground-relief gave one (`given`), then checked against the rendered
// camera's height (TilingParams::validate(mount)). Empty when valid, else
// the message naming --ground-relief.
std::string settleRenderedGroundRelief(bool given, const RendererParams& params, TilingParams* tiling);

// "band rows 353..420, 5 tiles of 320x68 px" (the tools' report of the
// tiled detection's band), "no band in view" when it is empty.
std::string describeBand(const cv::Rect& band, const std::vector<cv::Rect>& tiles);
// --person-check on|off (person_check.hpp). Empty when parsed, else the message.
std::string parsePersonCheckOption(const std::string& value, PersonCheckParams* check);

// --trees D (trees per hectare), --lighting X (0-1) and --terrain A (the
// ground's undulation amplitude [m]). `option` is the
// flag as typed; empty when parsed and valid, else the message.
std::string parseSceneryOption(const std::string& option, const std::string& value, RendererParams* params);

}  // namespace unik::perception
