#include "unik_search/core/grid.hpp"

#include <cmath>
#include <cstdlib>

namespace unik {

Eigen::Vector2d GridGeometry::cellCenterMeters(int index) const {
  const CellCoord c = coord(index);
  return {(c.x + 0.5) * cell_size_m, (c.y + 0.5) * cell_size_m};
}

int GridGeometry::cellAtMeters(const Eigen::Vector2d& point_m) const {
  if (!std::isfinite(point_m.x()) || !std::isfinite(point_m.y())) return -1;
  const int x = static_cast<int>(std::floor(point_m.x() / cell_size_m));
  const int y = static_cast<int>(std::floor(point_m.y() / cell_size_m));
  return contains(x, y) ? index(x, y) : -1;
}

std::string GridGeometry::validate() const {
  if (width < 1) return "grid width must be >= 1 cell, got " + std::to_string(width);
  if (height < 1) return "grid height must be >= 1 cell, got " + std::to_string(height);
  if (static_cast<long long>(width) * height > 1LL << 20) {
    return "grid of " + std::to_string(width) + "x" + std::to_string(height) +
           " cells is too large (at most 2^20 cells)";
  }
  if (!(cell_size_m > 0.0) || !std::isfinite(cell_size_m)) {
    return "cell size must be a positive number of metres, got " + std::to_string(cell_size_m);
  }
  return {};
}

bool parseGridSize(const std::string& text, int* width, int* height) {
  const auto x = text.find('x');
  if (x == std::string::npos || x == 0 || x + 1 >= text.size()) return false;
  const std::string w = text.substr(0, x);
  const std::string h = text.substr(x + 1);
  for (const std::string& part : {w, h}) {
    if (part.size() > 6) return false;
    for (char ch : part) {
      if (ch < '0' || ch > '9') return false;
    }
  }
  *width = std::atoi(w.c_str());
  *height = std::atoi(h.c_str());
  return *width >= 1 && *height >= 1;
}

}  // namespace unik
