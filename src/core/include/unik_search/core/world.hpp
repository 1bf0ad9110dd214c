#pragma once
// The ground truth: beta in {0,1}^M with k targets.
#include <vector>

#include "unik_search/core/grid.hpp"
#include "unik_search/core/rng.hpp"

namespace unik {

struct World {
  GridGeometry grid;
  std::vector<int> targets;         // sorted cell indices holding a target
  std::vector<unsigned char> beta;  // 0/1 per cell

  // k distinct cells drawn uniformly without replacement; requires
  // 0 <= k <= cellCount (throws std::invalid_argument otherwise).
  static World random(const GridGeometry& grid, int targets, Rng& rng);
  static World fromTargets(const GridGeometry& grid, std::vector<int> targets);
  bool isTarget(int cell) const { return beta.at(cell) != 0; }
};

}  // namespace unik
