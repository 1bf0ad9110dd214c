#include "unik_search/core/sensor_file.hpp"

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <fstream>
#include <filesystem>
#include <map>

namespace unik {
namespace {

std::string trim(const std::string& text) {
  const auto first = text.find_first_not_of(" \t\r");
  if (first == std::string::npos) return {};
  return text.substr(first, text.find_last_not_of(" \t\r") - first + 1);
}

// Why `value` is out of range for `key`, or empty (the rules of
// FovParams/DetectionNoiseModel/LocationNoiseModel::validate()).
std::string rangeError(const std::string& key, double value) {
  const bool exponent = key.size() >= 8 && key.compare(key.size() - 8, 8, "exponent") == 0;
  if (key == "fov_half_angle_deg" && !(value > 0.0 && value <= 180.0)) return "must be in (0, 180] deg";
  if (key == "max_range_cells" && !(value > 0.0 && value <= 1000.0)) return "must be in (0, 1000] cells";
  if (key == "location_sigma_cells" && !(value >= 0.0)) return "must be >= 0 cells";
  if (key == "report_threshold" && !(value >= 0.0 && value < 1.0)) return "must be in [0, 1)";
  if (exponent && !(value >= 0.0)) return "must be >= 0";
  if (!exponent && key.find("coefficient") != std::string::npos && !(value > 0.0)) return "must be > 0";
  return {};
}

}  // namespace

std::string applySensorYaml(std::istream& in, const std::string& source, SensorModel* model,
                            std::vector<std::string>* keys) {
  SensorModel out = *model;
  // Both detection models for the shared keys; empty-only ones after them.
  std::map<std::string, double*> shared = {
      {"fov_half_angle_deg", &out.fov.half_angle_deg},
      {"max_range_cells", &out.fov.max_range_cells},
      {"location_sigma_cells", &out.location.radial_sigma_cells},
      {"detection_coefficient", &out.target_detection.coefficient},
      {"detection_exponent", &out.target_detection.exponent},
      {"report_threshold", &out.report_threshold}};
  const std::map<std::string, double DetectionNoiseModel::*> empty_only = {
      {"empty_detection_coefficient", &DetectionNoiseModel::coefficient},
      {"empty_detection_exponent", &DetectionNoiseModel::exponent}};
  std::map<std::string, double> values;
  bool in_sensor = false, saw_sensor = false;
  int line_number = 0;
  for (std::string line; std::getline(in, line);) {
    ++line_number;
    const std::string where = source + ":" + std::to_string(line_number) + ": ";
    const std::string content = trim(line.substr(0, line.find('#')));
    if (content.empty()) continue;
    const bool indented = line[0] == ' ' || line[0] == '\t';
    const auto colon = content.find(':');
    if (colon == std::string::npos) return where + "'" + content + "' is not 'key: value'";
    const std::string key = trim(content.substr(0, colon));
    const std::string value = trim(content.substr(colon + 1));
    if (!indented) {
      if (key != "sensor" || !value.empty()) {
        return where + "unknown group '" + key + "' (a sensor file holds only the 'sensor:' group)";
      }
      if (saw_sensor) return where + "the 'sensor:' group appears twice";
      in_sensor = saw_sensor = true;
      continue;
    }
    if (!in_sensor) return where + "'" + key + "' is outside the 'sensor:' group";
    if (!shared.count(key) && !empty_only.count(key)) {
      return where + "unknown key sensor/" + key +
             " (known: fov_half_angle_deg, max_range_cells, location_sigma_cells, detection_coefficient, "
             "detection_exponent, empty_detection_coefficient, empty_detection_exponent, report_threshold)";
    }
    if (values.count(key)) return where + "sensor/" + key + " is given twice";
    char* end = nullptr;
    const double number = std::strtod(value.c_str(), &end);
    if (value.empty() || end != value.c_str() + value.size() || !std::isfinite(number)) {
      return where + "sensor/" + key + ": '" + value + "' is not a finite number";
    }
    if (const std::string e = rangeError(key, number); !e.empty()) {
      return where + "sensor/" + key + " = " + value + " " + e;
    }
    values[key] = number;
  }
  if (in.bad()) return source + ": read error";
  if (!saw_sensor) return source + ": no 'sensor:' group";
  for (const auto& [key, target] : shared) {
    if (values.count(key)) *target = values.at(key);
  }
  out.empty_detection.coefficient = values.count("detection_coefficient") ? out.target_detection.coefficient
                                                                          : out.empty_detection.coefficient;
  out.empty_detection.exponent = values.count("detection_exponent") ? out.target_detection.exponent
                                                                    : out.empty_detection.exponent;
  for (const auto& [key, member] : empty_only) {
    if (values.count(key)) out.empty_detection.*member = values.at(key);
  }
  if (const std::string e = out.validate(); !e.empty()) return source + ": sensor is invalid: " + e;
  *model = out;
  if (keys != nullptr) {
    keys->clear();
    for (const auto& entry : values) keys->push_back(entry.first);
  }
  return {};
}

std::string applySensorFile(const std::string& path, SensorModel* model, std::vector<std::string>* keys) {
  std::ifstream in(path);
  if (!in) return "cannot open sensor file '" + path + "'";
  return applySensorYaml(in, path, model, keys);
}

bool resolveSensorFile(const std::string& name_or_path, const std::string& sensor_dir, std::string* path,
                       std::string* error) {
  namespace fs = std::filesystem;
  if (name_or_path.empty()) {
    *error = "an empty sensor name (a name of " + sensor_dir + " or a file)";
    return false;
  }
  std::error_code ec;
  const bool plain_name = !name_or_path.empty() && name_or_path.find('/') == std::string::npos &&
                          name_or_path.find('.') == std::string::npos;
  if (plain_name && fs::is_regular_file(fs::path(sensor_dir) / (name_or_path + ".yaml"), ec)) {
    *path = (fs::path(sensor_dir) / (name_or_path + ".yaml")).string();
    return true;
  }
  if (!plain_name) {  // a path: applySensorFile names what is wrong with it
    *path = name_or_path;
    return true;
  }
  std::vector<std::string> names;
  for (const fs::directory_entry& entry : fs::directory_iterator(sensor_dir, ec)) {
    if (entry.path().extension() == ".yaml") names.push_back(entry.path().stem().string());
  }
  std::sort(names.begin(), names.end());
  std::string known;
  for (const std::string& n : names) known += (known.empty() ? "" : ", ") + n;
  *error = "'" + name_or_path + "' is neither a sensor name (" + (known.empty() ? "none in " + sensor_dir : known) +
           ": " + sensor_dir + "/NAME.yaml) nor a sensor file";
  return false;
}

}  // namespace unik
