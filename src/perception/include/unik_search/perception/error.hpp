#pragma once
// The one exception type of the perception library: its message names the
// offending file, parameter or input and, where it helps, how to fix it.
#include <stdexcept>
#include <string>

namespace unik::perception {

class PerceptionError : public std::runtime_error {
 public:
  explicit PerceptionError(const std::string& what) : std::runtime_error(what) {}
};

}  // namespace unik::perception
