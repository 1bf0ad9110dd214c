#pragma once
// Command-line options the perception tools (unik_detect, unik_render,
// unik_calibrate) share, parsed once.
#include <string>

#include "unik_search/perception/person_check.hpp"
#include "unik_search/perception/renderer.hpp"
#include "unik_search/perception/tiling.hpp"

namespace unik::perception {

// --tiles on|off. Empty when parsed, else the message naming the option.
std::string parseTilesOption(const std::string& value, TilingParams* tiling);

// --person-check on|off (person_check.hpp). Empty when parsed, else the message.
std::string parsePersonCheckOption(const std::string& value, PersonCheckParams* check);

// --trees D (trees per hectare), --lighting X (0-1) and --terrain A (the
// ground's undulation amplitude [m]). `option` is the
// flag as typed; empty when parsed and valid, else the message.
std::string parseSceneryOption(const std::string& option, const std::string& value, RendererParams* params);

}  // namespace unik::perception
