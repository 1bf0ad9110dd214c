// Writes the fuzzer's seed corpus into DIR: well-formed, signed
// measurements, heartbeats, requests and operator commands (fuzz_format.hpp records), plus
// sequences that make the link answer requests.
#include <sys/stat.h>

#include <cstdio>
#include <fstream>
#include <iostream>

#include <unik_lcm/heartbeat_t.hpp>
#include <unik_lcm/request_t.hpp>

#include "fuzz_format.hpp"
#include "unik_search/core/sensor.hpp"
#include "unik_search/core/world.hpp"

namespace {

using namespace unik;
using namespace unik::team;

template <typename T>
std::vector<uint8_t> encode(const T& msg) {
  std::vector<uint8_t> bytes(static_cast<size_t>(msg.getEncodedSize()));
  msg.encode(bytes.data(), 0, static_cast<int>(bytes.size()));
  return bytes;  // tag zero; the harness signs records with mode 1
}

}  // namespace

int main(int argc, char** argv) {
  if (argc != 2) {
    std::cerr << "usage: unik_lcm_fuzz_corpus DIR\n";
    return 2;
  }
  const std::string dir = argv[1];
  mkdir(dir.c_str(), 0755);
  const TeamLinkParams params = fuzz::fuzzParams(0);
  SensorModel model;
  const World world = World::fromTargets(params.grid, {9, 30});
  const SimulatedSensor sensor(world, model);
  const ActionSet actions(params.grid, model.fov);
  Rng rng(1);
  // Packets list their receivers (receiver MACs), as robots send them.
  const Authenticator auth(fuzz::fuzzKey(), fuzz::fuzzMission(), fuzz::fuzzRoster(), fuzz::fuzzRobotKeys());
  std::vector<std::vector<uint8_t>> measurements;
  for (int i = 0; i < 6; ++i) {
    const int id = actions.feasibleIds()[rng.uniformInt(actions.feasibleIds().size())];
    TeamMeasurement tm{sensor.sense(SensingAction::fromId(id), 1 + i % 3, static_cast<uint64_t>(i / 3), rng),
                       1001 + i % 3, 5};
    std::vector<uint8_t> bytes;
    std::string error;
    if (!encodeMeasurement(tm, params.measurementChannel(), &auth, &bytes, &error)) {
      std::cerr << error << "\n";
      return 1;
    }
    measurements.push_back(bytes);
  }
  unik_lcm::heartbeat_t hb{};
  hb.version = unik_lcm::heartbeat_t::VERSION;
  hb.robot_id = 2;
  hb.boot_epoch = 1002;
  hb.counter = 3;
  hb.num_sources = 2;
  hb.sources.resize(2);
  hb.sources[0] = {1, 1001, 2, 5};
  hb.sources[1] = {3, 1003, 0, 9};
  setReceivers(auth, &hb);
  unik_lcm::request_t rq{};
  rq.version = unik_lcm::request_t::VERSION;
  rq.robot_id = 3;
  rq.boot_epoch = 1003;
  rq.counter = 1;
  rq.num_ranges = 1;
  rq.ranges.resize(1);
  rq.ranges[0] = {1, 1001, 0, 4};
  setReceivers(auth, &rq);

  // Operator commands stamped at the harness's clock (1 us, then 0.4 s per
  // record), so that they pass the staleness check: no-go, pause, reject,
  // signed by operator 1 (the harness re-tags records; the signature stays).
  std::vector<std::vector<uint8_t>> commands;
  for (int k = 0; k < 3; ++k) {
    OperatorCommand c;
    c.sender_id = 1;
    c.sequence = k + 1;
    c.sender_utime = 1 + 400000 * k;
    c.kind = k == 0 ? OperatorCommand::Kind::kNoGoAdd : k == 1 ? OperatorCommand::Kind::kPause
                                                               : OperatorCommand::Kind::kReject;
    c.robot_id = k == 1 ? 2 : OperatorCommand::kAllRobots;
    c.confidence = k == 2 ? 0.99 : 0.0;
    c.cells = k == 0 ? std::vector<int>{3, 4} : k == 2 ? std::vector<int>{9} : std::vector<int>{};
    std::vector<uint8_t> bytes;
    std::string error;
    if (!encodeOperatorCommand(c, params.operatorChannel(), auth, fuzz::fuzzOperatorKey(), &bytes, &error)) {
      std::cerr << error << "\n";
      return 1;
    }
    commands.push_back(bytes);
  }

  std::vector<std::vector<uint8_t>> inputs;
  for (const auto& m : measurements) {
    inputs.emplace_back();
    fuzz::appendRecord(&inputs.back(), true, 0, m);
  }
  inputs.emplace_back();
  fuzz::appendRecord(&inputs.back(), true, 1, encode(hb));
  inputs.emplace_back();
  fuzz::appendRecord(&inputs.back(), true, 2, encode(rq));
  inputs.emplace_back();  // a session: measurements, a heartbeat, a request, duplicates
  for (const auto& m : measurements) fuzz::appendRecord(&inputs.back(), true, 0, m);
  fuzz::appendRecord(&inputs.back(), true, 1, encode(hb));
  fuzz::appendRecord(&inputs.back(), true, 2, encode(rq));
  fuzz::appendRecord(&inputs.back(), true, 0, measurements[0]);
  fuzz::appendRecord(&inputs.back(), false, 0, measurements[1]);  // unsigned: bad_mac
  inputs.emplace_back();  // the operator's commands, one twice
  for (const auto& c : commands) fuzz::appendRecord(&inputs.back(), true, 3, c);
  fuzz::appendRecord(&inputs.back(), true, 3, commands[0]);
  for (size_t i = 0; i < inputs.size(); ++i) {
    std::ofstream out(dir + "/seed_" + std::to_string(i), std::ios::binary);
    out.write(reinterpret_cast<const char*>(inputs[i].data()), static_cast<std::streamsize>(inputs[i].size()));
  }
  std::cout << "wrote " << inputs.size() << " seeds to " << dir << "\n";
  return 0;
}
