#pragma once
// Admission of measurements into a belief: validation (unik_core's
// validateMeasurement) and de-duplication, with counters. ROS-free.
#include <array>
#include <cstddef>
#include <cstdint>
#include <unordered_map>
#include <vector>

#include "unik_search/core/grid.hpp"
#include "unik_search/core/measurement.hpp"

namespace unik {

// Identity of a measurement across the team. boot_epoch separates the runs
// of a robot whose sequence restarts after a reboot (the LCM layer sets it).
struct MeasurementKey {
  int robot_id = 0;
  uint64_t boot_epoch = 0;
  uint64_t sequence = 0;
  bool operator==(const MeasurementKey& o) const {
    return robot_id == o.robot_id && boot_epoch == o.boot_epoch && sequence == o.sequence;
  }
};

struct MeasurementKeyHash {
  size_t operator()(const MeasurementKey& key) const;
};

// Order-sensitive hash of a measurement's content (action, cells, y, ranges).
uint64_t contentHash(const Measurement& m);

enum class Verdict {
  kAccepted,   // new and valid: integrate it
  kDuplicate,  // same key and content as an accepted one (an echo or a resend)
  kConflict,   // same key as an accepted one but different content: kept the first
  kRejected,   // failed validation (see the error)
};
const char* toString(Verdict verdict);

struct Admission {
  Verdict verdict = Verdict::kRejected;
  ValidationResult validation;  // set when kRejected
};

class MeasurementLedger {
 public:
  // team_size <= 0 skips the robot id check; max_rows <= 0 the row count check.
  MeasurementLedger(const GridGeometry& grid, int team_size, int max_rows);

  // Decides about one measurement and records it when accepted.
  Admission admit(const Measurement& m, uint64_t boot_epoch);

  uint64_t accepted() const { return accepted_; }
  uint64_t duplicates() const { return duplicates_; }
  uint64_t conflicts() const { return conflicts_; }
  uint64_t rejected() const;
  uint64_t rejected(MeasurementError reason) const {
    return rejected_[static_cast<size_t>(reason)];
  }

 private:
  GridGeometry grid_;
  int team_size_;
  int max_rows_;
  std::unordered_map<MeasurementKey, uint64_t, MeasurementKeyHash> seen_;  // key -> content hash
  uint64_t accepted_ = 0;
  uint64_t duplicates_ = 0;
  uint64_t conflicts_ = 0;
  std::array<uint64_t, kMeasurementErrorCount> rejected_{};
};

// At most one message per key per period, with the number suppressed since
// the last one. Time is passed in [s] so that tests need no clock.
class RateLimiter {
 public:
  explicit RateLimiter(double period_s) : period_s_(period_s) {}
  // True when a message for `key` may be logged at `now_s`; *suppressed is
  // then the count of calls since the last allowed one.
  bool allow(int key, double now_s, uint64_t* suppressed);

 private:
  struct Entry {
    double last_s = 0.0;
    uint64_t suppressed = 0;
    bool logged = false;
  };
  double period_s_;
  std::unordered_map<int, Entry> entries_;
};

}  // namespace unik
