#include "unik_search/lcm/ros/delivery_tracker.hpp"

#include <algorithm>
#include <tuple>

namespace unik::node {

MeasurementKey keyOf(const unik_search::Measurement& msg) {
  return MeasurementKey{msg.robot_id, msg.boot_epoch, msg.sequence};
}

bool DeliveryTracker::add(const unik_search::Measurement& msg, double now_s) {
  const MeasurementKey key = keyOf(msg);
  auto it = entries_.find(key);
  if (it != entries_.end()) {
    it->second.handed_s = now_s;
    return true;
  }
  if (entries_.size() >= capacity_) {
    ++untracked_;
    return false;
  }
  entries_.emplace(key, Entry{msg, now_s});
  return true;
}

void DeliveryTracker::acknowledge(const MeasurementKey& key) {
  if (entries_.erase(key) > 0) ++acknowledged_;
}

std::vector<unik_search::Measurement> DeliveryTracker::due(double now_s, double period_s, size_t max) {
  std::vector<Entry*> old;
  for (auto& [key, entry] : entries_) {
    if (now_s - entry.handed_s >= period_s) old.push_back(&entry);
  }
  // Oldest first; ties in the order the robots numbered them.
  std::sort(old.begin(), old.end(), [](const Entry* a, const Entry* b) {
    return std::make_tuple(a->handed_s, a->msg.robot_id, a->msg.boot_epoch, a->msg.sequence) <
           std::make_tuple(b->handed_s, b->msg.robot_id, b->msg.boot_epoch, b->msg.sequence);
  });
  if (old.size() > max) old.resize(max);
  std::vector<unik_search::Measurement> out;
  out.reserve(old.size());
  for (Entry* entry : old) {
    entry->handed_s = now_s;
    out.push_back(entry->msg);
  }
  handed_again_ += out.size();
  return out;
}

}  // namespace unik::node
