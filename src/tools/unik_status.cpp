// unik_status: the ground station's status board in a terminal (works over
// ssh, like rostopic or htop). See src/ros/include/unik_search/ros/status_board.hpp.
#include <unistd.h>

#include <cstdio>
#include <cstdlib>
#include <iostream>
#include <string>
#include <vector>

#include <ros/ros.h>
#include <unik_search/Belief.h>
#include <unik_search/TeamStatus.h>

#include "unik_search/ros/status_board.hpp"

namespace {

const char* kUsage = R"(usage: unik_status [--ns NAMESPACE] [--period S] [--once] [--targets N]
  The ground station's team at a glance: per robot id its mission state,
  measurements, last heard, link loss; the team's recovery estimate. Reads
  NAMESPACE/team_status (the observer lcm_bridge_node) and NAMESPACE/belief
  (the team estimator) of ground_station.launch on ROS_MASTER_URI.
  --ns NAMESPACE  where ground_station.launch runs (default /team)
  --period S      [s] redraw period, 0.1..60 (default 1)
  --once          print the board once, as soon as team_status arrived (at most
                  5 s), and exit
  --targets N     likely targets listed, 0..100 (default 5)
Without a ROS master it waits for one (--once: 5 s, then exit status 1).
Exit status: 0; 1 (--once) when no ROS master answers; 2 on bad arguments.
)";

bool parseDouble(const std::string& text, double* value) {
  char* end = nullptr;
  *value = std::strtod(text.c_str(), &end);
  return !text.empty() && end && *end == '\0';
}

}  // namespace

int main(int argc, char** argv) {
  std::vector<std::string> args(argv + 1, argv + argc);
  std::string ns = "/team";
  double period_s = 1.0, targets = 5.0;
  bool once = false;
  for (size_t i = 0; i < args.size(); ++i) {
    const std::string& a = args[i];
    const bool has_value = i + 1 < args.size();
    if (a == "--help" || a == "-h") {
      std::cout << kUsage;
      return 0;
    } else if (a == "--once") {
      once = true;
    } else if (a == "--ns" && has_value) {
      ns = args[++i];
    } else if (a == "--period" && has_value) {
      if (!parseDouble(args[++i], &period_s) || !(period_s >= 0.1 && period_s <= 60.0)) {
        std::cerr << "unik_status: --period wants seconds in [0.1, 60], got '" << args[i] << "'\n" << kUsage;
        return 2;
      }
    } else if (a == "--targets" && has_value) {
      if (!parseDouble(args[++i], &targets) || targets != static_cast<int>(targets) || targets < 0 ||
          targets > 100) {
        std::cerr << "unik_status: --targets wants an integer in [0, 100], got '" << args[i] << "'\n" << kUsage;
        return 2;
      }
    } else {
      const bool wants_value = a == "--ns" || a == "--period" || a == "--targets";
      std::cerr << "unik_status: " << (wants_value ? "missing value for " : "unknown argument ") << "'" << a
                << "'\n" << kUsage;
      return 2;
    }
  }
  while (ns.size() > 1 && ns.back() == '/') ns.pop_back();
  if (ns.empty() || ns == "/") {
    std::cerr << "unik_status: --ns wants a namespace such as /team, got '" << ns << "'\n" << kUsage;
    return 2;
  }

  ros::init(argc, argv, "unik_status", ros::init_options::AnonymousName | ros::init_options::NoSigintHandler);
  // NoSigintHandler + the default SIGINT: Ctrl-C ends it at once, like rostopic.
  // roscpp would block in its first subscribe until a master answers: wait
  // here instead, saying so (--once: at most 5 s, then exit 1).
  const ros::WallTime asked = ros::WallTime::now();
  bool said = false;
  while (!ros::master::check()) {
    if (once && (ros::WallTime::now() - asked).toSec() > 5.0) {
      std::cerr << "unik_status: no ROS master at " << ros::master::getURI()
                << " (set ROS_MASTER_URI to the ground station's)\n";
      return 1;
    }
    if (!said) {
      std::printf("unik_status: waiting for the ROS master at %s ...\n", ros::master::getURI().c_str());
      std::fflush(stdout);
      said = true;
    }
    ros::WallDuration(0.5).sleep();
  }
  ros::NodeHandle nh;
  unik::node::StatusBoardInput input;
  input.source = ns;
  input.max_targets = static_cast<int>(targets);
  ros::WallTime status_at, belief_at;
  auto status_sub = nh.subscribe<unik_search::TeamStatus>(
      ns + "/team_status", 2, [&](const unik_search::TeamStatus::ConstPtr& msg) {
        input.status = *msg;
        status_at = ros::WallTime::now();
      });
  auto belief_sub = nh.subscribe<unik_search::Belief>(ns + "/belief", 2, [&](const unik_search::Belief::ConstPtr& msg) {
    unik::BeliefState belief;
    std::string error;
    if (unik::node::fromMessage(*msg, &belief, &error)) {
      input.belief = std::move(belief);
      belief_at = ros::WallTime::now();
    } else {
      ROS_WARN_THROTTLE(5.0, "unik_status: ignoring a belief on %s: %s", (ns + "/belief").c_str(), error.c_str());
    }
  });
  const bool terminal = isatty(STDOUT_FILENO) == 1;
  const ros::WallTime start = ros::WallTime::now();
  ros::WallTime next_draw = start;
  while (ros::ok()) {
    ros::spinOnce();
    const ros::WallTime now = ros::WallTime::now();
    if (once && !input.status && (now - start).toSec() < 5.0) {
      ros::WallDuration(0.05).sleep();
      continue;
    }
    if (once || now >= next_draw) {
      input.status_age_s = input.status ? (now - status_at).toSec() : 0.0;
      input.belief_age_s = input.belief ? (now - belief_at).toSec() : 0.0;
      const std::string board = unik::node::renderStatusBoard(input);
      // Home and clear, then the board: redrawn in place on a terminal, a
      // plain sequence of boards in a pipe or a log.
      std::fputs(terminal ? ("\x1b[H\x1b[2J" + board).c_str() : (board + "\n").c_str(), stdout);
      std::fflush(stdout);
      if (once) break;
      next_draw = now + ros::WallDuration(period_s);
    }
    ros::WallDuration(0.05).sleep();
  }
  return 0;
}
