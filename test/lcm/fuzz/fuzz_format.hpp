#pragma once
// Input format of the unik_lcm fuzzer, shared with the seed-corpus
// generator: records of [mode:1][channel:1][length:2, big-endian][bytes].
// mode bit 0 set: the harness signs the bytes first (the signature of the
// robot id at kRobotIdOffset when it is one of the fuzz team's, and a valid
// tag, so mutations reach decoding and validation); channel: 0 measurement,
// 1 heartbeat, 2 request, 3 operator command, else an unknown channel.
#include <array>
#include <cstdint>
#include <map>
#include <string>
#include <vector>

#include "unik_search/lcm/auth.hpp"
#include "unik_search/lcm/team_link.hpp"

namespace unik::team {
namespace fuzz {

inline TeamKey fuzzKey() {
  std::array<uint8_t, TeamKey::kBytes> bytes{};
  for (size_t i = 0; i < bytes.size(); ++i) bytes[i] = static_cast<uint8_t>(0xa5 ^ (i * 13));
  return TeamKey::fromBytes(bytes);
}

inline Mission fuzzMission() {
  Mission m;
  for (size_t i = 0; i < m.id.size(); ++i) m.id[i] = static_cast<uint8_t>(0x3c ^ (i * 7));
  m.not_before_utime = 0;
  m.not_after_utime = INT64_MAX;
  return m;
}

// The team's robots [0, 4): their Ed25519 keys and the mission's roster.
inline std::map<int, RobotKey> fuzzRobotKeys() {
  std::map<int, RobotKey> keys;
  for (int r = 0; r < 4; ++r) {
    std::array<uint8_t, RobotKey::kSeedBytes> seed{};
    for (size_t i = 0; i < seed.size(); ++i) seed[i] = static_cast<uint8_t>(0x5a ^ (i * 3 + 29 * r));
    keys[r] = RobotKey::fromSeed(seed);
  }
  return keys;
}

// Operator 1's key: the corpus's operator commands carry its signature.
inline RobotKey fuzzOperatorKey() {
  std::array<uint8_t, RobotKey::kSeedBytes> seed{};
  for (size_t i = 0; i < seed.size(); ++i) seed[i] = static_cast<uint8_t>(0xc3 ^ (i * 5));
  return RobotKey::fromSeed(seed);
}

inline Roster fuzzRoster() {
  Roster roster;
  roster.mission_id = fuzzMission().id;
  for (const auto& [robot, key] : fuzzRobotKeys()) roster.keys[robot] = key.publicKey();
  roster.operators[1] = fuzzOperatorKey().publicKey();
  return roster;
}

inline TeamLinkParams fuzzParams(int robot) {
  TeamLinkParams p;
  p.robot_id = robot;
  p.team_size = 4;
  p.boot_epoch = 1000 + robot;
  p.grid.width = 8;
  p.grid.height = 8;
  p.max_rows = 64;
  p.inbound_capacity = 64;
  p.reoffer_capacity = 64;
  p.store_capacity = 256;
  p.max_epochs_per_robot = 4;
  p.sequence_window = 4096;
  return p;
}

inline std::string channelName(uint8_t index) {
  const TeamLinkParams p;
  switch (index) {
    case 0: return p.measurementChannel();
    case 1: return p.heartbeatChannel();
    case 2: return p.requestChannel();
    case 3: return p.operatorChannel();
    default: return "OTHER";
  }
}

inline void appendRecord(std::vector<uint8_t>* input, bool sign, uint8_t channel,
                         const std::vector<uint8_t>& bytes) {
  input->push_back(sign ? 1 : 0);
  input->push_back(channel);
  input->push_back(static_cast<uint8_t>(bytes.size() >> 8));
  input->push_back(static_cast<uint8_t>(bytes.size() & 0xff));
  input->insert(input->end(), bytes.begin(), bytes.end());
}

}  // namespace fuzz
}  // namespace unik::team
