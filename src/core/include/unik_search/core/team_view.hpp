#pragma once
// What a ground station draws of a team: each robot's path, last action and
// pose from the measurements the team shared (and the pose its heartbeats
// report, when they do), and the likely targets of the team's belief.
#include <cstddef>
#include <cstdint>
#include <map>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include <Eigen/Core>

#include "unik_search/core/action.hpp"
#include "unik_search/core/grid.hpp"
#include "unik_search/core/mission_executive.hpp"  // PlanarPose, actionPose

namespace unik {

struct RobotTrack {
  std::vector<int> path;              // cells of its actions by (boot epoch, sequence); repeats collapsed
  std::optional<SensingAction> last;  // its latest action (highest epoch, then sequence)
  uint64_t measurements = 0;          // distinct measurements seen (also those beyond max_path)
};

class TeamTracks {
 public:
  // Keeps the latest max_path (>= 1) actions per robot.
  TeamTracks(const GridGeometry& grid, int team_size, size_t max_path);

  // One measurement (robot, boot_epoch, sequence) taken from `action`; a
  // second copy changes nothing. False with the reason, and nothing kept,
  // when the robot is not in the team or the action not on the grid.
  bool add(int robot, uint64_t boot_epoch, uint64_t sequence, const SensingAction& action, std::string* error);
  // Empty for a robot not heard of (or not in the team).
  RobotTrack track(int robot) const;
  // Where to draw the robot: `reported` (its heartbeat's pose) when given,
  // else its last action's cell centre facing the heading; nullopt when
  // neither is known.
  std::optional<PlanarPose> pose(int robot, const std::optional<PlanarPose>& reported) const;

  int teamSize() const { return team_size_; }

 private:
  struct Robot {
    std::map<std::pair<uint64_t, uint64_t>, SensingAction> actions;  // by (epoch, sequence)
    uint64_t measurements = 0;
  };
  GridGeometry grid_;
  int team_size_;
  size_t max_path_;
  std::vector<Robot> robots_;
};

struct LikelyTarget {
  int cell = 0;
  double probability = 0.0;  // the cell's posterior mean clamped to [0, 1] (occupancy: p)
};
// The belief's support cells with a probability above 0, most probable
// first (ties: lower index), at most `max`; support indices off `mean` are
// skipped.
std::vector<LikelyTarget> likelyTargets(const Eigen::VectorXd& mean, const std::vector<int>& support, size_t max);

}  // namespace unik
