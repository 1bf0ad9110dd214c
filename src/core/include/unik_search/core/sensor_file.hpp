#pragma once
// The sensor files of config/sensor/*.yaml and the detector calibrations of
// config/perception/detection_noise_*.yaml, read without a YAML library: they
// are flat, a `sensor:` group of `key: value` lines (comments with #). A file
// may hold only some keys; the others keep the model's values.
#include <istream>
#include <string>
#include <vector>

#include "unik_search/core/sensor.hpp"

namespace unik {

// A sensor named as every tool names it: NAME (no '/' or '.': the file
// NAME.yaml in sensor_dir, e.g. config/sensor: paper, precise, camera) or a
// path to a file (returned as it is; applySensorFile names what is wrong
// with it). False with *error naming the known names for an unknown NAME.
bool resolveSensorFile(const std::string& name_or_path, const std::string& sensor_dir, std::string* path,
                       std::string* error);

// Keys of the `sensor:` group (units as in config/sensor/paper.yaml):
//   fov_half_angle_deg, max_range_cells, location_sigma_cells,
//   detection_coefficient, detection_exponent     (targets and empty cells),
//   empty_detection_coefficient, empty_detection_exponent (empty cells only;
//   applied after the two above whatever the order of the lines).
// Returns an empty string on success, else a message naming `source`, the
// line and the key. Unknown keys and groups, repeated keys, values that are
// not finite numbers and an invalid resulting model are errors; `model` is
// left unchanged on error.
// `keys`, when given, receives the keys the file set.
std::string applySensorYaml(std::istream& in, const std::string& source, SensorModel* model,
                            std::vector<std::string>* keys = nullptr);
// Opens `path` and applies it (the message names the path when it cannot be read).
std::string applySensorFile(const std::string& path, SensorModel* model,
                            std::vector<std::string>* keys = nullptr);

}  // namespace unik
