// unik_replay --log FILE [--until N] --out DIR [--key FILE --mission FILE --roster FILE] [--robot R]
//             [--allow-truncated] [--targets C1,C2,...]
// Rebuilds a robot's belief from its durable measurement log and writes
// DIR/belief_final.csv (cell,mean,variance) and DIR/belief.png; with the
// true targets also DIR/recovery.json.
#include <sys/stat.h>

#include <algorithm>
#include <cerrno>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <iostream>
#include <map>
#include <sstream>
#include <string>
#include <vector>

#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "unik_search/core/estimator.hpp"
#include "unik_search/lcm/auth.hpp"
#include "unik_search/lcm/durable_log.hpp"

namespace {

const char kUsage[] =
    "usage: unik_replay --log FILE [--until N] --out DIR [--key FILE --mission FILE --roster FILE] [--robot R]\n"
    "                   [--allow-truncated] [--targets C1,C2,...]\n"
    "  --log FILE   a robot's durable measurement log (LCM log format)\n"
    "  --until N    integrate only the first N measurements (default: all)\n"
    "  --out DIR    writes DIR/belief_final.csv (cell,mean,variance) and DIR/belief.png\n"
    "  --key FILE   team key, with --mission FILE the mission the log was signed for:\n"
    "               refuse a log whose config does not verify, skip measurements that do not\n"
    "  --mission F  see --key\n"
    "  --roster F   with --key: the mission's roster (unik_keygen roster); every measurement\n"
    "               must carry the signature of the robot it names (refused when the roster\n"
    "               is unsigned, of another team key or of another mission); the config, the\n"
    "               checkpoints and the end record must be signed by the robot the config names\n"
    "               (else the log is refused: rewritten by another robot); measurements after\n"
    "               the last checkpoint are reported unverified\n"
    "  --robot R    refuse a log that is not robot R's (its config names another writer)\n"
    "  --allow-truncated  use a log without its end record (a robot that crashed or was\n"
    "               killed, or a log cut short) with a warning instead of exit 4\n"
    "  --targets L  the true target cells (comma-separated, may be empty): also writes\n"
    "               DIR/recovery.json {\"recovered\", \"estimated_support\", \"targets\"}\n"
    "A config of more than 10000 grid cells is refused. Exit status: 0 every event was used,\n"
    "1 error or a refused log (unreadable, not verifying, written by another robot than it\n"
    "claims or than --robot, an earlier build's format), 2 usage, 3 the belief was written but\n"
    "events were skipped, data damaged or the event chain broken (each listed), 4 no end\n"
    "record: the log may be truncated (nothing written; --allow-truncated uses it).\n";

// Exit status of a log without its end record (kUsage).
constexpr int kExitTruncated = 4;

int usage(const std::string& message) {
  std::cerr << "unik_replay: " << message << "\n" << kUsage;
  return 2;
}

// Two panels, north up: the posterior mean on [0, 1] and the variance on
// [0, prior variance], 16 px per cell, viridis.
bool writePng(const std::string& path, const unik::GridGeometry& grid, const Eigen::VectorXd& mean,
              const Eigen::VectorXd& variance, double prior_variance) {
  const int px = 16;
  cv::Mat panels(grid.height, 2 * grid.width + 1, CV_8UC1, cv::Scalar(255));
  for (int i = 0; i < grid.cellCount(); ++i) {
    const unik::CellCoord c = grid.coord(i);
    const int row = grid.height - 1 - c.y;
    const double m = std::min(1.0, std::max(0.0, mean[i]));
    const double v = std::min(1.0, std::max(0.0, variance[i] / prior_variance));
    panels.at<uint8_t>(row, c.x) = static_cast<uint8_t>(m * 255.0 + 0.5);
    panels.at<uint8_t>(row, grid.width + 1 + c.x) = static_cast<uint8_t>(v * 255.0 + 0.5);
  }
  cv::Mat big, color;
  cv::resize(panels, big, cv::Size(), px, px, cv::INTER_NEAREST);
  cv::applyColorMap(big, color, cv::COLORMAP_VIRIDIS);
  color.colRange(grid.width * px, (grid.width + 1) * px).setTo(cv::Scalar(255, 255, 255));
  return cv::imwrite(path, color);
}

}  // namespace

int main(int argc, char** argv) {
  std::string log_path, out_dir, key_path, mission_path, roster_path;
  long long until = -1;
  long long robot = -1;
  bool allow_truncated = false;
  bool have_targets = false;
  std::vector<int> targets;
  for (int i = 1; i < argc; ++i) {
    const std::string arg = argv[i];
    if (arg == "--help" || arg == "-h") {
      std::cout << kUsage;
      return 0;
    }
    if (arg == "--allow-truncated") {
      allow_truncated = true;
      continue;
    }
    if (i + 1 >= argc) return usage("option " + arg + " needs a value");
    const std::string value = argv[++i];
    if (arg == "--log") {
      log_path = value;
    } else if (arg == "--out") {
      out_dir = value;
    } else if (arg == "--key") {
      key_path = value;
    } else if (arg == "--mission") {
      mission_path = value;
    } else if (arg == "--roster") {
      roster_path = value;
    } else if (arg == "--targets") {
      have_targets = true;
      std::stringstream list(value);
      std::string item;
      while (std::getline(list, item, ',')) {
        char* end = nullptr;
        errno = 0;
        const long cell = std::strtol(item.c_str(), &end, 10);
        if (errno != 0 || end == item.c_str() || *end != '\0' || cell < 0 || cell > (1L << 30)) {
          return usage("--targets needs cell indices >= 0 separated by commas, got '" + value + "'");
        }
        targets.push_back(static_cast<int>(cell));
      }
    } else if (arg == "--robot") {
      char* end = nullptr;
      errno = 0;
      robot = std::strtoll(value.c_str(), &end, 10);
      if (errno != 0 || end == value.c_str() || *end != '\0' || robot < 0 || robot > 32767) {
        return usage("--robot needs a robot id in [0, 32767], got '" + value + "'");
      }
    } else if (arg == "--until") {
      char* end = nullptr;
      errno = 0;
      until = std::strtoll(value.c_str(), &end, 10);
      if (errno != 0 || end == value.c_str() || *end != '\0' || until < 0) {
        return usage("--until needs a count >= 0, got '" + value + "'");
      }
    } else {
      return usage("unknown option " + arg);
    }
  }
  if (log_path.empty()) return usage("--log is required");
  if (out_dir.empty()) return usage("--out is required");
  if (key_path.empty() != mission_path.empty() || key_path.empty() != roster_path.empty()) {
    return usage("--key, --mission and --roster go together");
  }

  std::unique_ptr<unik::team::Authenticator> auth;
  std::string error;
  if (!key_path.empty()) {
    unik::team::TeamKey key;
    if (!unik::team::TeamKey::load(key_path, &key, &error)) {
      std::cerr << "unik_replay: " << error << "\n";
      return 1;
    }
    unik::team::Mission mission;
    if (!unik::team::Mission::load(mission_path, &mission, &error)) {
      std::cerr << "unik_replay: " << error << "\n";
      return 1;
    }
    unik::team::Roster roster;
    if (!unik::team::Roster::load(roster_path, key, mission, &roster, &error)) {
      std::cerr << "unik_replay: " << error << "\n";
      return 1;
    }
    auth = std::make_unique<unik::team::Authenticator>(key, mission, roster, std::map<int, unik::team::RobotKey>{});
  }
  unik::team::LogContents log;
  if (!unik::team::readDurableLog(log_path, auth.get(), &log, &error)) {
    std::cerr << "unik_replay: " << error << "\n";
    return 1;
  }
  for (const std::string& warning : log.warnings) std::cerr << "unik_replay: warning: " << warning << "\n";
  if (robot >= 0 && log.config.robot_id != robot) {
    std::cerr << "unik_replay: " << log_path << " is robot " << log.config.robot_id << "'s log (its config names "
              << "robot " << log.config.robot_id << " as its writer), not robot " << robot << "'s: refused\n";
    return 1;
  }
  const int64_t unverified = static_cast<int64_t>(log.measurements.size()) - log.verified_measurements;
  if (auth) {
    std::cerr << "unik_replay: " << log.verified_measurements << " of " << log.measurements.size()
              << " measurements covered by "
              << (log.ended ? "robot " + std::to_string(log.config.robot_id) + "'s signed end record"
                  : log.last_checkpoint_event >= 0
                      ? "robot " + std::to_string(log.config.robot_id) + "'s signed checkpoint at event " +
                            std::to_string(log.last_checkpoint_event)
                      : "a signed checkpoint of robot " + std::to_string(log.config.robot_id) +
                            " (none: only its config is signed)")
              << (unverified > 0 ? "; " + std::to_string(unverified) +
                                       " after the last checkpoint are unverified (anyone with the mission key "
                                       "could have appended, dropped or reordered them)"
                                 : std::string())
              << "\n";
  }
  if (!log.ended) {
    std::cerr << "unik_replay: " << (allow_truncated ? "warning: " : "") << "no end record: the log may be truncated "
              << "after event " << log.events - 1 << " (" << log.measurements.size()
              << " measurements; a robot that stopped cleanly writes one)"
              << (allow_truncated ? "; using it as --allow-truncated asks\n"
                                  : ": nothing written; --allow-truncated uses it\n");
    if (!allow_truncated) return kExitTruncated;
  }
  if (until > static_cast<long long>(log.measurements.size())) {
    std::cerr << "unik_replay: warning: --until " << until << " but the log holds "
              << log.measurements.size() << " measurements; integrating all\n";
  }
  if (mkdir(out_dir.c_str(), 0755) != 0 && errno != EEXIST) {
    std::cerr << "unik_replay: cannot create " << out_dir << ": " << std::strerror(errno) << "\n";
    return 1;
  }
  const std::unique_ptr<unik::Estimator> estimator = unik::team::rebuildEstimator(log, until);
  const Eigen::VectorXd mean = estimator->mean();
  const Eigen::VectorXd variance = estimator->varianceDiagonal();
  const std::string csv = out_dir + "/belief_final.csv";
  const std::string png = out_dir + "/belief.png";
  if (!unik::writeBeliefCsv(csv, *estimator)) {
    std::cerr << "unik_replay: cannot write " << csv << "\n";
    return 1;
  }
  if (!writePng(png, log.config.grid, mean, variance, log.config.params.unik.prior_variance)) {
    std::cerr << "unik_replay: cannot write " << png << "\n";
    return 1;
  }
  if (have_targets) {
    for (int t : targets) {
      if (!log.config.grid.containsIndex(t)) {
        std::cerr << "unik_replay: target cell " << t << " is off the log's " << log.config.grid.width << "x"
                  << log.config.grid.height << " grid\n";
        return 1;
      }
    }
    const std::vector<int> support = estimator->support();  // the method's own rule
    const bool recovered = unik::fullRecovery(*estimator, targets);
    auto list = [](const std::vector<int>& cells) {
      std::string s = "[";
      for (size_t i = 0; i < cells.size(); ++i) s += (i ? ", " : "") + std::to_string(cells[i]);
      return s + "]";
    };
    std::sort(targets.begin(), targets.end());
    const std::string path = out_dir + "/recovery.json";
    std::ofstream json(path);
    json << "{\"recovered\": " << (recovered ? "true" : "false") << ", \"estimated_support\": " << list(support)
         << ", \"targets\": " << list(targets) << "}\n";
    if (!json) {
      std::cerr << "unik_replay: cannot write " << path << "\n";
      return 1;
    }
    std::cout << "unik_replay: " << (recovered ? "recovered" : "did not recover") << " the targets "
              << list(targets) << " (estimated support " << list(support) << ")\n";
  }
  std::map<int, int> per_robot;
  const size_t used = static_cast<size_t>(estimator->measurementsIntegrated());
  for (size_t i = 0; i < used && i < log.measurements.size(); ++i) {
    ++per_robot[log.measurements[i].measurement.agent_id];
  }
  std::cout << "unik_replay: robot " << log.config.robot_id << " (" << toString(log.config.inference)
            << ", " << log.config.grid.width << "x" << log.config.grid.height << "): integrated "
            << used << " of " << log.measurements.size() << " measurements (";
  const char* sep = "";
  for (const auto& [robot, n] : per_robot) {
    std::cout << sep << "robot " << robot << ": " << n;
    sep = ", ";
  }
  std::cout << "); wrote " << csv << " and " << png << "\n";
  if (log.skipped > 0 || log.damaged_bytes > 0 || log.chain_breaks > 0) {
    std::cerr << "unik_replay: " << log.skipped << " measurement events skipped, " << log.damaged_bytes
              << " bytes damaged, " << log.chain_breaks
              << " chain breaks (warnings above say why); the belief holds only what was used\n";
    return 3;
  }
  if (!auth) std::cerr << "unik_replay: note: no --key/--mission given, the events were not verified\n";
  return 0;
}
