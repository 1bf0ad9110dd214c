#include "unik_search/core/team_view.hpp"

#include <algorithm>
#include <cmath>

namespace unik {

TeamTracks::TeamTracks(const GridGeometry& grid, int team_size, size_t max_path)
    : grid_(grid),
      team_size_(std::max(team_size, 0)),
      max_path_(std::max<size_t>(max_path, 1)),
      robots_(static_cast<size_t>(team_size_)) {}

bool TeamTracks::add(int robot, uint64_t boot_epoch, uint64_t sequence, const SensingAction& action,
                     std::string* error) {
  if (robot < 0 || robot >= team_size_) {
    *error = "robot " + std::to_string(robot) + " is not in the team of " + std::to_string(team_size_);
    return false;
  }
  if (!grid_.containsIndex(action.cell)) {
    *error = "action cell " + std::to_string(action.cell) + " is off the " + std::to_string(grid_.width) + "x" +
             std::to_string(grid_.height) + " grid";
    return false;
  }
  if (!headingFromInt(static_cast<int>(action.heading))) {
    *error = "action heading " + std::to_string(static_cast<int>(action.heading)) + " is not one of 0..3";
    return false;
  }
  Robot& r = robots_[static_cast<size_t>(robot)];
  if (!r.actions.emplace(std::make_pair(boot_epoch, sequence), action).second) return true;
  ++r.measurements;
  if (r.actions.size() > max_path_) r.actions.erase(r.actions.begin());
  return true;
}

RobotTrack TeamTracks::track(int robot) const {
  RobotTrack t;
  if (robot < 0 || robot >= team_size_) return t;
  const Robot& r = robots_[static_cast<size_t>(robot)];
  t.measurements = r.measurements;
  for (const auto& [key, action] : r.actions) {
    if (t.path.empty() || t.path.back() != action.cell) t.path.push_back(action.cell);
  }
  if (!r.actions.empty()) t.last = r.actions.rbegin()->second;
  return t;
}

std::optional<PlanarPose> TeamTracks::pose(int robot, const std::optional<PlanarPose>& reported) const {
  if (reported) return reported;
  const RobotTrack t = track(robot);
  if (!t.last) return std::nullopt;
  return actionPose(grid_, *t.last);
}

std::vector<LikelyTarget> likelyTargets(const Eigen::VectorXd& mean, const std::vector<int>& support, size_t max) {
  std::vector<LikelyTarget> out;
  for (int cell : support) {
    if (cell < 0 || cell >= mean.size()) continue;
    const double m = mean[cell];
    const double p = std::isfinite(m) ? std::clamp(m, 0.0, 1.0) : 0.0;
    // A prior belief's support is every cell (mean_i > max / 2 with max 0): none is likely.
    if (p > 0.0) out.push_back({cell, p});
  }
  std::stable_sort(out.begin(), out.end(), [](const LikelyTarget& a, const LikelyTarget& b) {
    return a.probability > b.probability || (a.probability == b.probability && a.cell < b.cell);
  });
  if (out.size() > max) out.resize(max);
  return out;
}

}  // namespace unik
