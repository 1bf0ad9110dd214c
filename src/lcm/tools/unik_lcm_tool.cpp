// unik_lcm_tool: team-channel utilities without ROS.
//   keygen FILE        writes a fresh team key (mode 0600)
//   agent  ...         a ROS-free team member: simulated sensor, random
//                      actions, the team link over LCM, an estimator and a
//                      durable log; prints a JSON summary at the end
//   flood  ...         an adversary: garbage, truncated, foreign, absurd and
//                      forged packets plus replays of what it hears
#include <algorithm>
#include <cerrno>
#include <cstdint>
#include <chrono>
#include <csignal>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <iostream>
#include <map>
#include <memory>
#include <stdexcept>
#include <string>
#include <thread>
#include <vector>

#include <lcm/lcm-cpp.hpp>
#include <unik_lcm/heartbeat_t.hpp>
#include <unik_lcm/measurement_t.hpp>
#include <unik_lcm/request_t.hpp>

#include "unik_search/core/sensor.hpp"
#include "unik_search/core/search_method.hpp"
#include "unik_search/core/world.hpp"
#include "unik_search/lcm/durable_log.hpp"
#include "unik_search/lcm/lcm_transport.hpp"
#include "unik_search/lcm/packet.hpp"

namespace {

using unik::team::nowMicros;

const char kUsage[] =
    "usage: unik_lcm_tool keygen FILE\n"
    "       unik_lcm_tool agent --robot R --team N --key FILE --mission FILE --robot-key FILE --roster FILE\n"
    "                     [--url URL] [--seconds S]\n"
    "                     [--count N] [--rate HZ] [--start-after S] [--seed S] [--grid WxH]\n"
    "                     [--targets K] [--budget BYTES_PER_S] [--log FILE] [--out DIR]\n"
    "       unik_lcm_tool flood [--url URL] [--seconds S] [--rate HZ] [--seed S] [--mission FILE]\n"
    "  --url        LCM URL (default: $LCM_DEFAULT_URL, else udpm://239.255.76.67:7667?ttl=1)\n"
    "  agent: takes --count measurements (default 60) at --rate Hz (default 5) after\n"
    "  --start-after seconds, runs --seconds (default 20) in all, then writes\n"
    "  DIR/summary.json and DIR/belief_final.csv; the world is drawn from --seed (same\n"
    "  seed: same ground truth on every robot). keygen FILE is unik_keygen team FILE.\n";

volatile std::sig_atomic_t g_stop = 0;
void onSignal(int) { g_stop = 1; }

int usage(const std::string& message) {
  std::cerr << "unik_lcm_tool: " << message << "\n" << kUsage;
  return 2;
}

struct Args {
  std::map<std::string, std::string> values;
  bool has(const std::string& k) const { return values.count(k) > 0; }
  std::string get(const std::string& k, const std::string& fallback) const {
    auto it = values.find(k);
    return it == values.end() ? fallback : it->second;
  }
};

bool parseArgs(int argc, char** argv, int first, const std::vector<std::string>& known, Args* out,
               std::string* error) {
  for (int i = first; i < argc; ++i) {
    const std::string arg = argv[i];
    bool ok = false;
    for (const std::string& k : known) ok = ok || k == arg;
    if (!ok) {
      *error = "unknown option " + arg;
      return false;
    }
    if (i + 1 >= argc) {
      *error = "option " + arg + " needs a value";
      return false;
    }
    out->values[arg] = argv[++i];
  }
  return true;
}

bool toNumber(const std::string& text, double lo, double hi, double* out) {
  char* end = nullptr;
  errno = 0;
  const double v = std::strtod(text.c_str(), &end);
  if (errno != 0 || end == text.c_str() || *end != '\0' || !(v >= lo && v <= hi)) return false;
  *out = v;
  return true;
}

std::string defaultUrl() {
  const char* env = std::getenv("LCM_DEFAULT_URL");
  return env && *env ? env : "udpm://239.255.76.67:7667?ttl=1";
}

int keygen(int argc, char** argv) {
  if (argc != 3) return usage("keygen needs exactly one FILE");
  std::string error;
  if (!unik::team::TeamKey::generate(argv[2], &error)) {
    std::cerr << "unik_lcm_tool: " << error << "\n";
    return 1;
  }
  std::cout << "wrote team key " << argv[2] << " (mode 0600)\n";
  return 0;
}

int agent(int argc, char** argv) {
  Args args;
  std::string error;
  if (!parseArgs(argc, argv, 2,
                 {"--robot", "--team", "--key", "--mission", "--robot-key", "--roster", "--url", "--seconds", "--count", "--rate",
                  "--start-after", "--seed", "--grid", "--targets", "--budget", "--log", "--out"},
                 &args, &error)) {
    return usage(error);
  }
  double robot, team, seconds, count, rate, start_after, seed, targets, budget;
  if (!args.has("--robot") || !args.has("--team") || !args.has("--key") || !args.has("--mission") ||
      !args.has("--robot-key") || !args.has("--roster")) {
    return usage("agent needs --robot, --team, --key, --mission, --robot-key and --roster");
  }
  if (!toNumber(args.get("--team", ""), 1, 1024, &team)) return usage("--team must be in [1, 1024]");
  if (!toNumber(args.get("--robot", ""), 0, team - 1, &robot)) return usage("--robot must be in [0, team)");
  if (!toNumber(args.get("--seconds", "20"), 0.1, 86400, &seconds)) return usage("--seconds must be in [0.1, 86400]");
  if (!toNumber(args.get("--count", "60"), 0, 1e6, &count)) return usage("--count must be in [0, 1e6]");
  if (!toNumber(args.get("--rate", "5"), 0.01, 1000, &rate)) return usage("--rate must be in [0.01, 1000]");
  if (!toNumber(args.get("--start-after", "0"), 0, 86400, &start_after)) return usage("--start-after must be >= 0");
  if (!toNumber(args.get("--seed", "1"), 0, 1e15, &seed)) return usage("--seed must be >= 0");
  if (!toNumber(args.get("--targets", "3"), 0, 1e6, &targets)) return usage("--targets must be >= 0");
  if (!toNumber(args.get("--budget", "50000"), 0, 1e9, &budget)) return usage("--budget must be in [0, 1e9]");
  unik::GridGeometry grid;
  if (!unik::parseGridSize(args.get("--grid", "12x12"), &grid.width, &grid.height)) {
    return usage("--grid must look like 12x12");
  }
  if (targets > grid.cellCount()) return usage("--targets exceeds the grid's cells");

  unik::team::TeamKey key;
  if (!unik::team::TeamKey::load(args.get("--key", ""), &key, &error)) {
    std::cerr << "unik_lcm_tool: " << error << "\n";
    return 1;
  }
  unik::team::Mission mission;
  if (!unik::team::Mission::load(args.get("--mission", ""), &mission, &error)) {
    std::cerr << "unik_lcm_tool: " << error << "\n";
    return 1;
  }
  unik::team::RobotKey robot_key;
  unik::team::Roster roster;
  if (!unik::team::RobotKey::load(args.get("--robot-key", ""), &robot_key, &error) ||
      !unik::team::Roster::load(args.get("--roster", ""), key, mission, &roster, &error)) {
    std::cerr << "unik_lcm_tool: " << error << "\n";
    return 1;
  }
  std::unique_ptr<unik::team::Authenticator> auth_holder;
  try {
    auth_holder = std::make_unique<unik::team::Authenticator>(
        key, mission, roster, std::map<int, unik::team::RobotKey>{{static_cast<int>(robot), robot_key}});
  } catch (const std::invalid_argument& e) {
    std::cerr << "unik_lcm_tool: --robot-key/--roster: " << e.what() << "\n";
    return 1;
  }
  const unik::team::Authenticator& auth = *auth_holder;
  const unik::SensorModel sensor_model;
  const unik::ActionSet actions(grid, sensor_model.fov);
  unik::Rng world_rng(unik::deriveSeed(static_cast<uint64_t>(seed), 0));
  const unik::World world = unik::World::random(grid, static_cast<int>(targets), world_rng);
  const unik::SimulatedSensor sensor(world, sensor_model);
  unik::Rng rng(unik::deriveSeed(static_cast<uint64_t>(seed), 1, static_cast<uint64_t>(robot)));

  unik::team::EstimatorConfig config;
  config.robot_id = static_cast<int>(robot);
  config.team_size = static_cast<int>(team);
  config.grid = grid;
  config.max_rows = actions.maxFovSize();
  std::unique_ptr<unik::Estimator> estimator = unik::makeEstimator(config.inference, grid, config.params);

  unik::team::TeamLinkParams params;
  params.robot_id = config.robot_id;
  params.team_size = config.team_size;
  params.boot_epoch = nowMicros();
  params.grid = grid;
  params.max_rows = config.max_rows;
  params.budget_bytes_per_s = budget;
  unik::team::TeamLink link(params, auth);

  std::unique_ptr<unik::team::DurableLogWriter> log;
  if (args.has("--log")) {
    unik::team::LogContents existing;
    log = unik::team::DurableLogWriter::open(args.get("--log", ""), config, &auth, true, &existing, &error);
    if (!log) {
      std::cerr << "unik_lcm_tool: " << error << "\n";
      return 1;
    }
    for (const std::string& w : existing.warnings) std::cerr << "unik_lcm_tool: warning: " << w << "\n";
    for (size_t i = 0; i < existing.measurements.size(); ++i) {
      estimator->integrate(existing.measurements[i].measurement);
      if (!link.restore(existing.packets[i], &error)) std::cerr << "unik_lcm_tool: warning: " << error << "\n";
    }
  }
  const std::string url = unik::team::withReceiveBuffer(args.get("--url", defaultUrl()), 4 << 20);
  auto transport = unik::team::LcmTransport::create(url, &link, &error);
  if (!transport) {
    std::cerr << "unik_lcm_tool: " << error << "\n";
    return 1;
  }
  std::signal(SIGINT, onSignal);
  std::signal(SIGTERM, onSignal);
  std::cerr << "unik_lcm_tool agent: robot " << config.robot_id << " of " << config.team_size
            << ", LCM " << unik::team::lcmVersionInfo() << ", " << url << "\n";
  transport->start();

  const auto t0 = std::chrono::steady_clock::now();
  auto elapsed = [&] { return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count(); };
  int own = 0, from_peers = 0;
  uint64_t sequence = 0;
  double next_sense = start_after;
  auto integrate = [&](const unik::team::TeamMeasurement& m) {
    estimator->integrate(m.measurement);
    // Teammates' as the packets their robots signed; own ones signed here.
    if (log && !(m.packet.empty() ? log->append(m, nowMicros(), &error) : log->appendSigned(m.packet, nowMicros(), &error))) {
      std::cerr << "unik_lcm_tool: " << error << "\n";
    }
  };
  while (!g_stop && elapsed() < seconds) {
    if (own < count && elapsed() >= next_sense) {
      const int id = actions.feasibleIds()[rng.uniformInt(actions.feasibleIds().size())];
      const unik::Measurement m =
          sensor.sense(unik::SensingAction::fromId(id), config.robot_id, sequence++, rng);
      unik::team::TeamMeasurement sent;
      if (link.offerOwn(m, nowMicros(), &sent, &error)) {
        integrate(sent);
        ++own;
      } else {
        std::cerr << "unik_lcm_tool: own measurement refused: " << error << "\n";
      }
      next_sense += 1.0 / rate;
    }
    unik::team::TeamMeasurement peer;
    while (link.popPeerMeasurement(&peer)) {
      integrate(peer);
      ++from_peers;
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(5));
  }
  transport->stop();
  // A clean stop (time up, SIGINT or SIGTERM): the signed end record.
  if (log && !log->close(nowMicros(), &error)) std::cerr << "unik_lcm_tool: " << error << "\n";

  const unik::team::LinkStats stats = link.stats();
  const bool recovered = unik::fullRecovery(estimator->mean(), world.targets);
  const std::string json =
      "{\"robot\": " + std::to_string(config.robot_id) + ", \"recovered\": " +
      (recovered ? "true" : "false") + ", \"measurements_own\": " + std::to_string(own) +
      ", \"measurements_from_peers\": " + std::to_string(from_peers) +
      ", \"duplicates_dropped\": " + std::to_string(stats.duplicates()) +
      ", \"own_echoes\": " + std::to_string(stats.own_echoes) +
      ", \"reoffers_sent\": " + std::to_string(stats.reoffers_sent) +
      ", \"verified_by_receiver_mac\": " + std::to_string(stats.verified_by_receiver_mac) +
      ", \"verified_by_signature\": " + std::to_string(stats.verified_by_signature) +
      ", \"requests_sent\": " + std::to_string(stats.requests_sent) +
      ", \"publish_failed\": " + std::to_string(stats.publish_failed) +
      ", \"rejected\": " + unik::team::countsJson(stats.rejectedAll()) + "}\n";
  std::cout << json;
  if (args.has("--out")) {
    const std::string dir = args.get("--out", "");
    std::ofstream(dir + "/summary.json") << json;
    if (!unik::writeBeliefCsv(dir + "/belief_final.csv", *estimator)) {
      std::cerr << "unik_lcm_tool: cannot write " << dir << "/belief_final.csv\n";
      return 1;
    }
  }
  return 0;
}

// Packets no teammate may accept: every reject path of the receiver.
class Flooder {
 public:
  // `mission`: the team's (public) mission id, so that forgeries reach the
  // MAC check (bad_mac); else an id of its own (wrong_mission).
  Flooder(uint64_t seed, const unik::team::Mission* mission)
      : rng_(seed), forged_(forgedKey(seed)), mission_(mission ? *mission : ownMission()) {}

  void onRaw(const lcm::ReceiveBuffer* rbuf, const std::string& channel) {
    const auto* p = static_cast<const uint8_t*>(rbuf->data);
    if (heard_.size() < 256) {
      heard_.push_back({channel, std::vector<uint8_t>(p, p + rbuf->data_size)});
    }
  }

  // One adversarial packet; kind rotates through the attacks.
  std::pair<std::string, std::vector<uint8_t>> next() {
    const std::string meas = "UNIK_TEAM_MEAS", hb = "UNIK_TEAM_HEARTBEAT", req = "UNIK_TEAM_REQUEST";
    const int attack = static_cast<int>(counter_++ % 9);
    unik_lcm::measurement_t m = plausible();
    switch (attack) {
      case 0: return {meas, randomBytes(rng_.uniformInt(1500))};
      case 1: {  // truncated genuine-looking packet
        std::vector<uint8_t> b = encode(m, meas, &forged_);
        b.resize(rng_.uniformInt(b.size()));
        return {meas, b};
      }
      case 2: {  // foreign fingerprint
        std::vector<uint8_t> b = encode(m, meas, &forged_);
        b[3] ^= 0x5a;
        return {meas, b};
      }
      case 3: {  // absurd (negative) row count with the right fingerprint
        std::vector<uint8_t> b = encode(m, meas, &forged_);
        b[58] = 0xff;  // num_rows after the 58-byte header
        b[59] = 0xfe;
        return {meas, b};
      }
      case 4: m.y[0] = std::nan(""); return {meas, encode(m, meas, &forged_)};
      case 5: m.cells[0] = 1 << 20; return {meas, encode(m, meas, &forged_)};
      case 6: return {meas, encode(m, meas, &forged_)};  // forged tag, plausible content
      case 7: {  // replay, or a bit-flipped copy, of something heard
        if (heard_.empty()) return {hb, randomBytes(100)};
        auto copy = heard_[rng_.uniformInt(heard_.size())];
        if (rng_.uniform() < 0.5) copy.second[rng_.uniformInt(copy.second.size())] ^= 1;
        return copy;
      }
      default: return {counter_ % 2 ? hb : req, randomBytes(40 + rng_.uniformInt(200))};
    }
  }

 private:
  static unik::team::Mission ownMission() {
    unik::team::Mission mission;
    mission.id.fill(0x42);
    mission.not_after_utime = INT64_MAX;
    return mission;
  }
  static unik::team::TeamKey forgedKey(uint64_t seed) {
    std::array<uint8_t, 32> bytes{};
    unik::Rng rng(seed ^ 0x9e3779b97f4a7c15ULL);
    for (auto& b : bytes) b = static_cast<uint8_t>(rng.next());
    return unik::team::TeamKey::fromBytes(bytes);
  }
  std::vector<uint8_t> randomBytes(size_t n) {
    std::vector<uint8_t> b(n);
    for (auto& x : b) x = static_cast<uint8_t>(rng_.next());
    return b;
  }
  unik_lcm::measurement_t plausible() {
    unik_lcm::measurement_t m;
    m.version = unik_lcm::measurement_t::VERSION;
    m.robot_id = static_cast<int16_t>(rng_.uniformInt(4));
    m.boot_epoch = nowMicros();
    m.sequence = static_cast<int64_t>(rng_.uniformInt(100));
    m.sender_utime = nowMicros();
    m.action_cell = 0;
    m.action_heading = 0;
    m.num_rows = 3;
    m.cells = {1, 2, 3};
    m.y = {1.0, 1.0, 1.0};  // "targets everywhere": would change any belief
    m.ranges = {1.0, 2.0, 3.0};
    m.num_visibility = 0;  // every row fully seen
    m.num_receivers = 0;  // an outsider knows no pairwise key
    std::fill(std::begin(m.signature), std::end(m.signature), 0);
    std::fill(std::begin(m.tag), std::end(m.tag), 0);
    return m;
  }
  std::vector<uint8_t> encode(const unik_lcm::measurement_t& m, const std::string& channel,
                              const unik::team::TeamKey* key) {
    std::vector<uint8_t> b(static_cast<size_t>(m.getEncodedSize()));
    m.encode(b.data(), 0, static_cast<int>(b.size()));
    // An outsider's key, under the mission id it was given (else its own).
    std::copy(mission_.id.begin(), mission_.id.end(), b.begin() + unik::team::kMissionIdOffset);
    unik::team::Authenticator(*key, mission_).sign(channel, b.data(), b.size());
    return b;
  }

  unik::Rng rng_;
  unik::team::TeamKey forged_;
  unik::team::Mission mission_;
  uint64_t counter_ = 0;
  std::vector<std::pair<std::string, std::vector<uint8_t>>> heard_;
};

int flood(int argc, char** argv) {
  Args args;
  std::string error;
  if (!parseArgs(argc, argv, 2, {"--url", "--seconds", "--rate", "--seed", "--mission"}, &args, &error)) {
    return usage(error);
  }
  double seconds, rate, seed;
  if (!toNumber(args.get("--seconds", "10"), 0.1, 86400, &seconds)) return usage("--seconds must be in [0.1, 86400]");
  if (!toNumber(args.get("--rate", "500"), 1, 100000, &rate)) return usage("--rate must be in [1, 100000]");
  if (!toNumber(args.get("--seed", "1"), 0, 1e15, &seed)) return usage("--seed must be >= 0");
  const std::string url = args.get("--url", defaultUrl());
  lcm::LCM lcm(url);
  if (!lcm.good()) {
    std::cerr << "unik_lcm_tool: LCM could not start on " << url << "\n";
    return 1;
  }
  unik::team::Mission mission;
  if (args.has("--mission") && !unik::team::Mission::load(args.get("--mission", ""), &mission, &error)) {
    std::cerr << "unik_lcm_tool: " << error << "\n";
    return 1;
  }
  Flooder flooder(static_cast<uint64_t>(seed), args.has("--mission") ? &mission : nullptr);
  lcm.subscribe("UNIK_TEAM_.*", &Flooder::onRaw, &flooder);
  std::signal(SIGINT, onSignal);
  std::signal(SIGTERM, onSignal);
  const auto t0 = std::chrono::steady_clock::now();
  const auto period = std::chrono::duration<double>(1.0 / rate);
  uint64_t sent = 0, failed = 0;
  auto next = t0;
  while (!g_stop && std::chrono::steady_clock::now() - t0 < std::chrono::duration<double>(seconds)) {
    lcm.handleTimeout(0);
    const auto [channel, bytes] = flooder.next();
    if (lcm.publish(channel, bytes.data(), static_cast<unsigned>(bytes.size())) == 0) {
      ++sent;
    } else {
      ++failed;
    }
    next += std::chrono::duration_cast<std::chrono::steady_clock::duration>(period);
    std::this_thread::sleep_until(next);
  }
  std::cout << "{\"sent\": " << sent << ", \"publish_failed\": " << failed << "}\n";
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  if (argc < 2) return usage("a command is required");
  const std::string command = argv[1];
  if (command == "--help" || command == "-h") {
    std::cout << kUsage;
    return 0;
  }
  if (command == "keygen") return keygen(argc, argv);
  if (command == "agent") return agent(argc, argv);
  if (command == "flood") return flood(argc, argv);
  return usage("unknown command " + command);
}
