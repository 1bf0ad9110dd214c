#pragma once
// unik_status: the ground station's terminal status board. Reads the ground
// station's ROS topics (the observer bridge's team_status and the team
// estimator's belief): one LCM decoder and one estimator on the laptop, and
// the board shows exactly what RViz shows. Plain text; the tool redraws it in
// place (ANSI home + clear, as watch does) when stdout is a terminal.
#include <optional>
#include <string>

#include <unik_search/TeamStatus.h>

#include "unik_search/ros/conversions.hpp"

namespace unik::node {

struct StatusBoardInput {
  std::optional<unik_search::TeamStatus> status;  // latest team_status
  double status_age_s = 0.0;                      // [s] since it arrived
  std::optional<BeliefState> belief;              // latest team belief
  double belief_age_s = 0.0;                      // [s]
  std::string source;                             // the namespace read, e.g. /team
  int max_targets = 5;                            // likely targets listed
};

// The board: a header line, one row per robot id (state, measurements the
// team holds of it and the count it reports, last heard, link loss, gaps),
// and the team's recovery estimate (measurements, likely targets with their
// probability; for the occupancy filter the expected number of targets).
// Lines end with '\n'.
std::string renderStatusBoard(const StatusBoardInput& input);

}  // namespace unik::node
