#pragma once
// The sequence numbers held of one source (robot, epoch): a contiguous
// prefix [0, contiguous) plus a sparse set above it.
#include <cstddef>
#include <cstdint>
#include <set>
#include <utility>
#include <vector>

namespace unik::team {

class SequenceSet {
 public:
  // True when seq (>= 0) was not held before.
  bool insert(int64_t seq);
  bool contains(int64_t seq) const;
  // Every sequence < contiguous() is held.
  int64_t contiguous() const { return contiguous_; }
  // Highest held + 1; 0 when empty.
  int64_t next() const { return above_.empty() ? contiguous_ : *above_.rbegin() + 1; }
  int64_t size() const { return contiguous_ + static_cast<int64_t>(above_.size()); }
  // Held sequences below `limit`.
  int64_t countBelow(int64_t limit) const;
  // Sequences in [0, limit) not held, as [first, first + count) ranges in
  // increasing order: at most max_ranges ranges of at most max_count each.
  std::vector<std::pair<int64_t, int64_t>> missing(int64_t limit, size_t max_ranges,
                                                   int64_t max_count) const;

 private:
  int64_t contiguous_ = 0;
  std::set<int64_t> above_;  // all > contiguous_
};

}  // namespace unik::team
