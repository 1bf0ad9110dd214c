#include "unik_search/core/measurement_ledger.hpp"

#include <cstring>
#include <numeric>

namespace unik {

namespace {
// FNV-1a over raw bytes.
struct Fnv {
  uint64_t h = 1469598103934665603ULL;
  void bytes(const void* data, size_t n) {
    const auto* p = static_cast<const unsigned char*>(data);
    for (size_t i = 0; i < n; ++i) {
      h ^= p[i];
      h *= 1099511628211ULL;
    }
  }
  template <class T>
  void value(const T& v) { bytes(&v, sizeof(v)); }
};
}  // namespace

size_t MeasurementKeyHash::operator()(const MeasurementKey& key) const {
  Fnv f;
  f.value(key.robot_id);
  f.value(key.boot_epoch);
  f.value(key.sequence);
  return static_cast<size_t>(f.h);
}

uint64_t contentHash(const Measurement& m) {
  Fnv f;
  f.value(m.action.cell);
  f.value(static_cast<int>(m.action.heading));
  f.value(m.cells.size());
  f.bytes(m.cells.data(), m.cells.size() * sizeof(int));
  f.value(m.y.size());
  f.bytes(m.y.data(), m.y.size() * sizeof(double));
  f.value(m.ranges.size());
  f.bytes(m.ranges.data(), m.ranges.size() * sizeof(double));
  // Fully seen (no visibility, or every row 1) hashes as before the field existed.
  if (hasOcclusion(m)) {
    f.value(m.visibility.size());
    f.bytes(m.visibility.data(), m.visibility.size() * sizeof(double));
  }
  return f.h;
}

const char* toString(Verdict verdict) {
  switch (verdict) {
    case Verdict::kAccepted: return "accepted";
    case Verdict::kDuplicate: return "duplicate";
    case Verdict::kConflict: return "conflict";
    case Verdict::kRejected: return "rejected";
  }
  return "invalid";
}

MeasurementLedger::MeasurementLedger(const GridGeometry& grid, int team_size, int max_rows)
    : grid_(grid), team_size_(team_size), max_rows_(max_rows) {}

Admission MeasurementLedger::admit(const Measurement& m, uint64_t boot_epoch) {
  Admission out;
  out.validation = validateMeasurement(m, grid_, team_size_, max_rows_);
  if (!out.validation.ok()) {
    ++rejected_[static_cast<size_t>(out.validation.error)];
    out.verdict = Verdict::kRejected;
    return out;
  }
  const MeasurementKey key{m.agent_id, boot_epoch, m.sequence};
  const uint64_t hash = contentHash(m);
  const auto [it, inserted] = seen_.emplace(key, hash);
  if (inserted) {
    ++accepted_;
    out.verdict = Verdict::kAccepted;
  } else if (it->second == hash) {
    ++duplicates_;
    out.verdict = Verdict::kDuplicate;
  } else {
    ++conflicts_;
    out.verdict = Verdict::kConflict;
  }
  return out;
}

uint64_t MeasurementLedger::rejected() const {
  return std::accumulate(rejected_.begin(), rejected_.end(), uint64_t{0});
}

bool RateLimiter::allow(int key, double now_s, uint64_t* suppressed) {
  Entry& e = entries_[key];
  if (e.logged && now_s - e.last_s < period_s_) {
    ++e.suppressed;
    return false;
  }
  *suppressed = e.suppressed;
  e.suppressed = 0;
  e.last_s = now_s;
  e.logged = true;
  return true;
}

}  // namespace unik
