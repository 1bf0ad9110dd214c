#include "unik_search/core/world.hpp"

#include <algorithm>
#include <numeric>
#include <stdexcept>

namespace unik {

World World::random(const GridGeometry& grid, int targets, Rng& rng) {
  const int cells = grid.cellCount();
  if (targets < 0 || targets > cells) {
    throw std::invalid_argument("cannot place " + std::to_string(targets) + " targets on " +
                                std::to_string(cells) + " cells");
  }
  // Partial Fisher-Yates: the first k entries are a uniform k-subset.
  std::vector<int> order(cells);
  std::iota(order.begin(), order.end(), 0);
  for (int i = 0; i < targets; ++i) {
    const int j = i + static_cast<int>(rng.uniformInt(static_cast<uint64_t>(cells - i)));
    std::swap(order[i], order[j]);
  }
  order.resize(targets);
  return fromTargets(grid, order);
}

World World::fromTargets(const GridGeometry& grid, std::vector<int> targets) {
  World world;
  world.grid = grid;
  world.beta.assign(grid.cellCount(), 0);
  std::sort(targets.begin(), targets.end());
  targets.erase(std::unique(targets.begin(), targets.end()), targets.end());
  for (int t : targets) {
    if (!grid.containsIndex(t)) {
      throw std::invalid_argument("target cell " + std::to_string(t) + " is off the grid");
    }
    world.beta[t] = 1;
  }
  world.targets = std::move(targets);
  return world;
}

}  // namespace unik
