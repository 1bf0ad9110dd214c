#include "unik_search/lcm/sequence_set.hpp"

#include <algorithm>

namespace unik::team {

bool SequenceSet::insert(int64_t seq) {
  if (seq < contiguous_) return false;
  if (seq == contiguous_) {
    ++contiguous_;
    // Absorb the run that now continues the prefix.
    while (!above_.empty() && *above_.begin() == contiguous_) {
      above_.erase(above_.begin());
      ++contiguous_;
    }
    return true;
  }
  return above_.insert(seq).second;
}

bool SequenceSet::contains(int64_t seq) const {
  return (seq >= 0 && seq < contiguous_) || above_.count(seq) > 0;
}

int64_t SequenceSet::countBelow(int64_t limit) const {
  if (limit <= contiguous_) return std::max<int64_t>(limit, 0);
  return contiguous_ + static_cast<int64_t>(std::distance(above_.begin(), above_.lower_bound(limit)));
}

std::vector<std::pair<int64_t, int64_t>> SequenceSet::missing(int64_t limit, size_t max_ranges,
                                                              int64_t max_count) const {
  std::vector<std::pair<int64_t, int64_t>> ranges;
  int64_t gap_start = contiguous_;
  auto add = [&](int64_t first, int64_t end) {
    while (first < end && ranges.size() < max_ranges) {
      const int64_t count = std::min(end - first, max_count);
      ranges.emplace_back(first, count);
      first += count;
    }
  };
  for (auto it = above_.begin(); it != above_.end() && *it < limit && ranges.size() < max_ranges;
       ++it) {
    add(gap_start, *it);
    gap_start = *it + 1;
  }
  add(gap_start, limit);
  return ranges;
}

}  // namespace unik::team
