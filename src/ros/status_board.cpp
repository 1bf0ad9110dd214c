#include "unik_search/ros/status_board.hpp"

#include <algorithm>
#include <cmath>
#include <cstdarg>
#include <cstdio>
#include <vector>

#include "unik_search/core/team_view.hpp"

namespace unik::node {

namespace {

std::string format(const char* fmt, ...) __attribute__((format(printf, 1, 2)));
std::string format(const char* fmt, ...) {
  char buffer[512];
  va_list args;
  va_start(args, fmt);
  std::vsnprintf(buffer, sizeof(buffer), fmt, args);
  va_end(args);
  return buffer;
}

std::string lastHeard(const unik_search::PeerStatus& p) {
  if (!p.heard) return "never";
  return format("%.1f s ago", p.heard_ago);
}

std::string loss(double value) { return value < 0.0 ? "?" : format("%.0f %%", 100.0 * value); }

// P(done) [0, 1] with three decimals; "-" unknown (-1, NaN).
std::string probabilityDone(double value) { return value >= 0.0 ? format("%.3f", value) : "-"; }

}  // namespace

std::string renderStatusBoard(const StatusBoardInput& in) {
  std::string out = "unik_status  " + in.source + "  (Ctrl-C quits)\n";
  if (!in.status) {
    out += "no team_status yet: is ground_station.launch (its lcm_bridge_node) running?\n";
  } else {
    const unik_search::TeamStatus& s = *in.status;
    out += format("team of %d, heard by %s, stale after %.0f s, status %.1f s old\n", s.team_size,
                  s.robot_id < 0 ? "the observer" : ("robot " + std::to_string(s.robot_id)).c_str(),
                  s.peer_stale_after, in.status_age_s);
    out += format("%-6s %-9s %8s %8s %7s %12s %6s %6s %s\n", "robot", "state", "meas", "reported", "P(done)",
                  "last heard", "loss", "gaps", "link");
    for (const unik_search::PeerStatus& p : s.peers) {
      uint32_t held = 0;
      if (in.belief && p.robot_id >= 0 &&
          static_cast<size_t>(p.robot_id) < in.belief->measurements_per_robot.size()) {
        held = in.belief->measurements_per_robot[static_cast<size_t>(p.robot_id)];
      }
      const std::string reported = p.measurements_own < 0 ? "-" : std::to_string(p.measurements_own);
      const std::string state = p.mission_state_name.empty() ? "unknown" : p.mission_state_name;
      out += format("%-6d %-9s %8u %8s %7s %12s %6s %6lu %s\n", p.robot_id, state.c_str(), held, reported.c_str(),
                    probabilityDone(p.probability_done).c_str(), lastHeard(p).c_str(), loss(p.link_loss).c_str(),
                    static_cast<unsigned long>(p.gaps),
                    !p.heard ? "NEVER HEARD" : (p.stale ? "STALE" : "ok"));
    }
  }
  if (!in.belief) {
    out += "team belief: none yet (the team estimator publishes after its first measurement)\n";
    return out;
  }
  const BeliefState& b = *in.belief;
  out += format("team belief (%s, %.1f s old): %u measurements from %u robots", b.method.c_str(), in.belief_age_s,
                b.measurementsIntegrated(), b.robotsHeard());
  if (b.method == "occupancy") {
    // Only the occupancy filter's mean is a probability per cell: its sum is
    // the expected number of targets (UnIK's, LU's and NATS's are not).
    double expected = 0.0;
    for (int i = 0; i < b.mean.size(); ++i) {
      if (std::isfinite(b.mean[i])) expected += std::clamp(b.mean[i], 0.0, 1.0);
    }
    out += format("; expected targets %.1f", expected);
  }
  out += "; P(done) " + probabilityDone(b.probability_done);
  if (b.declared) out += format(", declared at %u", b.measurements_at_declaration);
  out += "\n";
  const auto likely = unik::likelyTargets(b.mean, b.support, b.support.size());
  const std::vector<unik::LikelyTarget> targets(
      likely.begin(), likely.begin() + std::min(likely.size(), static_cast<size_t>(std::max(in.max_targets, 0))));
  out += format("likely targets: %zu", likely.size());
  const char* sep = "  ";
  for (const unik::LikelyTarget& t : targets) {
    const unik::CellCoord c = b.grid.coord(t.cell);
    out += format("%scell %d (%d,%d) %.2f", sep, t.cell, c.x, c.y, t.probability);
    sep = ", ";
  }
  if (likely.size() > targets.size()) out += ", ...";
  out += "\n";
  return out;
}

}  // namespace unik::node
