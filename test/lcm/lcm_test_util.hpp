#pragma once
// Shared pieces of the LCM tests: a fixed team key, measurements from the
// core simulated sensor, and a deterministic simulated network of TeamLinks
// with loss, duplication, reordering and blackouts (no sockets).
#include <sys/wait.h>

#include <algorithm>
#include <cstdio>
#include <deque>
#include <functional>
#include <limits>
#include <map>
#include <memory>
#include <stdexcept>
#include <string>
#include <vector>

#include "unik_search/core/sensor.hpp"
#include "unik_search/core/team_sim.hpp"
#include "unik_search/core/world.hpp"
#include "unik_search/lcm/team_link.hpp"

#include <unik_lcm/heartbeat_t.hpp>
#include <unik_lcm/request_t.hpp>

namespace unik::team {
namespace testing {

inline TeamKey testKey(uint8_t salt = 0) {
  std::array<uint8_t, TeamKey::kBytes> bytes{};
  for (size_t i = 0; i < bytes.size(); ++i) bytes[i] = static_cast<uint8_t>(i * 7 + 1 + salt);
  return TeamKey::fromBytes(bytes);
}

// The seed of robot `robot`'s fixed Ed25519 key (salt: another key of it).
inline std::array<uint8_t, RobotKey::kSeedBytes> testRobotSeed(int robot, uint8_t salt = 0);

// The mission authority's fixed key (it signs the test missions' rosters).
inline RobotKey testAuthorityKey(uint8_t salt = 0) { return RobotKey::fromSeed(testRobotSeed(300, salt)); }

// A mission with a fixed id, a window that admits every test time and
// testAuthorityKey() as its authority.
inline Mission testMission(uint8_t salt = 0) {
  Mission m;
  m.authority = testAuthorityKey().publicKey();
  for (size_t i = 0; i < m.id.size(); ++i) m.id[i] = static_cast<uint8_t>(i * 11 + 3 + salt);
  m.not_before_utime = 0;
  m.not_after_utime = std::numeric_limits<int64_t>::max();
  return m;
}

// The seed of robot `robot`'s fixed Ed25519 key (salt: another key of it).
inline std::array<uint8_t, RobotKey::kSeedBytes> testRobotSeed(int robot, uint8_t salt) {
  std::array<uint8_t, RobotKey::kSeedBytes> seed{};
  for (size_t i = 0; i < seed.size(); ++i) seed[i] = static_cast<uint8_t>(i * 5 + 17 * robot + 1 + salt);
  return seed;
}

inline RobotKey testRobotKey(int robot, uint8_t salt = 0) { return RobotKey::fromSeed(testRobotSeed(robot, salt)); }

constexpr int kTestRosterRobots = 8;

// Operator n's fixed key (another seed range than robots' and the observer's).
inline RobotKey testOperatorKey(int n = 1, uint8_t salt = 0) { return testRobotKey(200 + n, salt); }

// The roster of robots [0, kTestRosterRobots) and their test keys for
// `mission`, with testOperatorKey(1) as operator 1.
inline Roster testRoster(const Mission& mission = testMission()) {
  Roster roster;
  roster.mission_id = mission.id;
  for (int r = 0; r < kTestRosterRobots; ++r) roster.keys[r] = testRobotKey(r).publicKey();
  roster.operators[1] = testOperatorKey(1).publicKey();
  return roster;
}

// Every test robot's secret key: one Authenticator in a test can sign as any
// of them (a robot in the field holds only its own).
inline std::map<int, RobotKey> testRobotKeys() {
  std::map<int, RobotKey> keys;
  for (int r = 0; r < kTestRosterRobots; ++r) keys[r] = testRobotKey(r);
  return keys;
}

// The ground station's fixed observer key (not a robot's: another seed range).
inline RobotKey testObserverKey(uint8_t salt = 0) { return testRobotKey(100, salt); }

// testRoster() with testObserverKey() listed as observer 1 (receiver id -1):
// every robot's packets carry a receiver MAC for it.
inline Roster testRosterWithObserver(const Mission& mission = testMission()) {
  Roster roster = testRoster(mission);
  roster.observers[1] = testObserverKey().publicKey();
  return roster;
}

inline GridGeometry testGrid() {
  GridGeometry grid;
  grid.width = 10;
  grid.height = 10;
  return grid;
}

// A world with fixed targets and a sensor that measures it.
struct Scene {
  GridGeometry grid = testGrid();
  SensorModel model;
  World world = World::fromTargets(testGrid(), {12, 47, 83});
  SimulatedSensor sensor{world, model};
  ActionSet actions{grid, model.fov};

  Measurement sense(int robot, uint64_t sequence, Rng& rng) const {
    const auto& ids = actions.feasibleIds();
    const int id = ids[rng.uniformInt(ids.size())];
    return sensor.sense(SensingAction::fromId(id), robot, sequence, rng);
  }
};

inline TeamLinkParams linkParams(int robot, int team, int64_t epoch = 1000) {
  TeamLinkParams p;
  p.robot_id = robot;
  p.team_size = team;
  p.boot_epoch = epoch + robot;
  p.grid = testGrid();
  p.max_rows = Scene().actions.maxFovSize();
  return p;
}

// Runs a shell command; its stdout and stderr, and its exit status in *status.
inline std::string run(const std::string& command, int* status) {
  std::string output;
  FILE* pipe = popen((command + " 2>&1").c_str(), "r");
  char buf[512];
  while (pipe && fgets(buf, sizeof buf, pipe)) output += buf;
  const int rc = pipe ? pclose(pipe) : -1;
  *status = WIFEXITED(rc) ? WEXITSTATUS(rc) : -1;
  return output;
}

// Keeps every packet published (fail: publish reports failure).
class CollectingSink : public PacketSink {
 public:
  bool publish(const std::string& channel, const std::vector<uint8_t>& bytes) override {
    packets.push_back({channel, bytes});
    return !fail;
  }
  std::vector<std::pair<std::string, std::vector<uint8_t>>> packets;
  bool fail = false;
};

inline std::vector<uint8_t> signedMeasurement(const TeamMeasurement& m, const Authenticator& auth) {
  std::vector<uint8_t> bytes;
  std::string error;
  if (!encodeMeasurement(m, TeamLinkParams().measurementChannel(), &auth, &bytes, &error)) {
    throw std::runtime_error(error);
  }
  return bytes;
}

// A hand-made team packet of this mission, signed by `auth` (robot
// signature, a receiver MAC for every roster member but the sender, tag).
template <typename T>
std::vector<uint8_t> signedPacket(T msg, const std::string& channel, const Authenticator& auth) {
  std::copy(auth.mission().id.begin(), auth.mission().id.end(), std::begin(msg.mission_id));
  setReceivers(auth, &msg);
  std::vector<uint8_t> bytes(static_cast<size_t>(msg.getEncodedSize()));
  msg.encode(bytes.data(), 0, static_cast<int>(bytes.size()));
  auth.signTeamPacket(channel, bytes.data(), bytes.size());
  return bytes;
}

// A heartbeat of robot `robot` in `epoch` (status unknown, no sources), as the wire carries it.
inline unik_lcm::heartbeat_t heartbeatOf(int robot, int64_t epoch, int64_t counter, int64_t sender_utime,
                                         std::vector<unik_lcm::source_count_t> sources = {}) {
  unik_lcm::heartbeat_t hb{};
  hb.version = unik_lcm::heartbeat_t::VERSION;
  hb.robot_id = static_cast<int16_t>(robot);
  hb.boot_epoch = epoch;
  hb.counter = counter;
  hb.sender_utime = sender_utime;
  hb.sources = std::move(sources);
  hb.num_sources = static_cast<int16_t>(hb.sources.size());
  return hb;
}

// A request of robot `robot` in `epoch` for `ranges`, as the wire carries it.
inline unik_lcm::request_t requestOf(int robot, int64_t sender_utime, std::vector<unik_lcm::seq_range_t> ranges,
                                     int64_t epoch = 5, int64_t counter = 0) {
  unik_lcm::request_t req{};
  req.version = unik_lcm::request_t::VERSION;
  req.robot_id = static_cast<int16_t>(robot);
  req.boot_epoch = epoch;
  req.counter = counter;
  req.sender_utime = sender_utime;
  req.ranges = std::move(ranges);
  req.num_ranges = static_cast<int16_t>(req.ranges.size());
  return req;
}

// Offsets of a signed team packet's signature and receiver MACs.
inline TeamTrailer trailerOf(const std::vector<uint8_t>& packet) {
  TeamTrailer trailer;
  if (!teamTrailer(packet.data(), packet.size(), &trailer)) throw std::runtime_error("not a team packet");
  return trailer;
}

// The same with only the mission key's tag (no robot signature): how an
// operator command is authenticated.
template <typename T>
std::vector<uint8_t> taggedPacket(T msg, const std::string& channel, const Authenticator& auth) {
  std::copy(auth.mission().id.begin(), auth.mission().id.end(), std::begin(msg.mission_id));
  std::vector<uint8_t> bytes(static_cast<size_t>(msg.getEncodedSize()));
  msg.encode(bytes.data(), 0, static_cast<int>(bytes.size()));
  auth.sign(channel, bytes.data(), bytes.size());
  return bytes;
}

// Robots on a shared simulated medium. Every publish reaches every robot
// (the sender too, as multicast loops back) unless lost.
class SimTeam {
 public:
  struct Options {
    int robots = 3;
    int measurements_per_robot = 40;
    double loss = 0.0;       // per packet and receiver
    double duplicate = 0.0;  // per packet and receiver
    double reorder = 0.0;    // per packet and receiver: extra delay of up to 300 ms
    int64_t blackout_start_us = -1;
    int64_t blackout_end_us = -1;
    int64_t measure_period_us = 100000;
    std::vector<int64_t> start_us;  // per robot: when it joins (default 0)
    std::vector<int64_t> stop_us;   // per robot: when it dies (default never)
    uint64_t seed = 1;
  };

  SimTeam(const Options& options, const Scene& scene)
      : options_(options), scene_(scene), auth_(testKey(), testMission(), testRoster(), testRobotKeys()), rng_(options.seed) {
    for (int r = 0; r < options.robots; ++r) {
      robots_.push_back(std::make_unique<Robot>(r, options, auth_, scene));
    }
  }

  // Advances simulated time to end_us in 10 ms steps.
  void runUntil(int64_t end_us) {
    for (; now_ < end_us; now_ += 10000) {
      deliverDue();
      for (auto& robot : robots_) {
        if (!alive(*robot)) continue;
        if (robot->taken < options_.measurements_per_robot && now_ >= robot->next_measure_us) {
          Measurement m = scene_.sense(robot->id, static_cast<uint64_t>(robot->taken), robot->rng);
          TeamMeasurement sent;
          std::string error;
          if (!robot->link.offerOwn(m, now_, &sent, &error)) throw std::runtime_error(error);
          robot->integrated.push_back(sent);
          robot->estimator->integrate(sent.measurement);
          ++robot->taken;
          robot->next_measure_us = now_ + options_.measure_period_us;
        }
        TeamMeasurement peer;
        while (robot->link.popPeerMeasurement(&peer)) {
          robot->integrated.push_back(peer);
          robot->estimator->integrate(peer.measurement);
        }
        Sink sink(this, robot->id);
        robot->link.tick(now_, sink);
      }
    }
  }

  // Extra packets from outside the team (an adversary on the medium).
  void inject(const std::string& channel, const std::vector<uint8_t>& bytes) {
    for (auto& robot : robots_) {
      if (alive(*robot)) robot->link.onPacket(channel, bytes.data(), bytes.size(), now_);
    }
  }

  struct Robot {
    Robot(int id_, const Options& o, const Authenticator& auth, const Scene& scene)
        : id(id_),
          link(linkParams(id_, o.robots), auth),
          estimator(makeEstimator(InferenceMethod::kUnik, scene.grid, MethodParams())),
          rng(deriveSeed(o.seed, 100, static_cast<uint64_t>(id_))),
          next_measure_us(id_ < static_cast<int>(o.start_us.size()) ? o.start_us[id_] : 0) {}
    int id;
    TeamLink link;
    std::unique_ptr<Estimator> estimator;
    Rng rng;
    int taken = 0;
    int64_t next_measure_us = 0;
    std::vector<TeamMeasurement> integrated;
  };

  Robot& robot(int r) { return *robots_.at(r); }
  int64_t now() const { return now_; }
  int totalTaken() const {
    int n = 0;
    for (const auto& r : robots_) n += r->taken;
    return n;
  }
  uint64_t sentPackets() const { return sent_packets_; }

 private:
  struct Delivery {
    int64_t at_us;
    int to;
    std::string channel;
    std::vector<uint8_t> bytes;
  };
  class Sink : public PacketSink {
   public:
    Sink(SimTeam* team, int from) : team_(team), from_(from) {}
    bool publish(const std::string& channel, const std::vector<uint8_t>& bytes) override {
      team_->send(from_, channel, bytes);
      return true;
    }

   private:
    SimTeam* team_;
    int from_;
  };

  bool alive(const Robot& r) const {
    const int64_t start = r.id < static_cast<int>(options_.start_us.size()) ? options_.start_us[r.id] : 0;
    const int64_t stop = r.id < static_cast<int>(options_.stop_us.size()) ? options_.stop_us[r.id] : -1;
    return now_ >= start && (stop < 0 || now_ < stop);
  }

  void send(int from, const std::string& channel, const std::vector<uint8_t>& bytes) {
    (void)from;
    ++sent_packets_;
    if (now_ >= options_.blackout_start_us && now_ < options_.blackout_end_us) return;
    for (int to = 0; to < options_.robots; ++to) {
      if (rng_.uniform() < options_.loss) continue;
      const int copies = rng_.uniform() < options_.duplicate ? 2 : 1;
      for (int c = 0; c < copies; ++c) {
        int64_t delay = 2000;
        if (rng_.uniform() < options_.reorder) delay += static_cast<int64_t>(rng_.uniform() * 300000);
        in_flight_.push_back({now_ + delay, to, channel, bytes});
      }
    }
  }

  void deliverDue() {
    std::stable_sort(in_flight_.begin(), in_flight_.end(),
                     [](const Delivery& a, const Delivery& b) { return a.at_us < b.at_us; });
    size_t done = 0;
    for (; done < in_flight_.size() && in_flight_[done].at_us <= now_; ++done) {
      const Delivery& d = in_flight_[done];
      Robot& robot = *robots_[d.to];
      if (alive(robot)) robot.link.onPacket(d.channel, d.bytes.data(), d.bytes.size(), now_);
    }
    in_flight_.erase(in_flight_.begin(), in_flight_.begin() + static_cast<long>(done));
  }

  Options options_;
  const Scene& scene_;
  Authenticator auth_;
  Rng rng_;
  int64_t now_ = 1;
  uint64_t sent_packets_ = 0;
  std::vector<std::unique_ptr<Robot>> robots_;
  std::vector<Delivery> in_flight_;
};

}  // namespace testing
}  // namespace unik::team
