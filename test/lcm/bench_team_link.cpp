// Receive -> size/length checks -> MAC -> this robot's receiver MAC (or, for
// an observer, the Ed25519 signature of the robot) -> decode -> validate ->
// dedupe -> hand-off to the estimator's queue, per measurement, on one core;
// and the sending side (encode + sign + receiver MACs + tag). Counters:
// measurements/s and bytes on the wire per measurement. Packets come from
// robot 1 of the 8-robot test roster: 7 receiver MACs each.
#include <benchmark/benchmark.h>
#include <sodium.h>
#include <unik_lcm/request_t.hpp>

#include "lcm_test_util.hpp"

namespace unik::team {
namespace {

// Distinct packets from robot 1 (so none is a duplicate) with `rows` rows.
std::vector<std::vector<uint8_t>> packets(int rows, int count, const Authenticator& auth) {
  GridGeometry grid;  // 16 x 16
  std::vector<std::vector<uint8_t>> out;
  Rng rng(3);
  for (int i = 0; i < count; ++i) {
    TeamMeasurement tm;
    tm.boot_epoch = 1001;
    tm.sender_utime = 1;
    tm.measurement.agent_id = 1;
    tm.measurement.sequence = static_cast<uint64_t>(i);
    tm.measurement.action = {100, Heading::kNorth};
    for (int q = 0; q < rows; ++q) {
      tm.measurement.cells.push_back(q);
      tm.measurement.y.push_back(rng.uniform());
      tm.measurement.ranges.push_back(1.0 + q % 5);
    }
    out.push_back(testing::signedMeasurement(tm, auth));
  }
  return out;
}

// As robot `receiver` (0: its receiver MAC; -1: an observer, the signature;
// with observer_key: an observer listed in the roster, its receiver MAC).
void receiveToHandOff(benchmark::State& state, int receiver, bool observer_key = false) {
  const int rows = static_cast<int>(state.range(0));
  const RobotKey observer = testing::testObserverKey();
  const Authenticator auth(testing::testKey(), testing::testMission(),
                           observer_key ? testing::testRosterWithObserver() : testing::testRoster(),
                           testing::testRobotKeys(), observer_key ? &observer : nullptr);
  TeamLinkParams params = testing::linkParams(receiver, 3);
  params.grid = GridGeometry();
  params.max_rows = 64;
  const int count = 4096;
  const auto wire = packets(rows, count, auth);
  auto link = std::make_unique<TeamLink>(params, auth);
  TeamMeasurement out;
  int i = 0;
  for (auto _ : state) {
    if (i == count) {  // fresh link: the next round is new, not duplicates
      state.PauseTiming();
      link = std::make_unique<TeamLink>(params, auth);
      i = 0;
      state.ResumeTiming();
    }
    const auto& p = wire[static_cast<size_t>(i++)];
    link->onPacket("UNIK_TEAM_MEAS", p.data(), p.size(), 1);
    if (!link->popPeerMeasurement(&out)) state.SkipWithError("measurement not handed on");
    benchmark::DoNotOptimize(out);
  }
  state.SetItemsProcessed(state.iterations());
  state.counters["wire_bytes_per_measurement"] = static_cast<double>(wire[0].size());
  const LinkStats s = link->stats();
  if ((receiver >= 0 || observer_key ? s.verified_by_signature : s.verified_by_receiver_mac) > 0) {
    state.SkipWithError("other path");
  }
}
void BM_ReceiveToHandOff(benchmark::State& state) { receiveToHandOff(state, 0); }
// 20 rows: the paper's 90 deg, 5-cell field of view; 64: the most a packet holds.
BENCHMARK(BM_ReceiveToHandOff)->Arg(20)->Arg(64);
// The same for a receiver without an entry (an observer): the signature.
void BM_ReceiveToHandOffBySignature(benchmark::State& state) { receiveToHandOff(state, -1); }
BENCHMARK(BM_ReceiveToHandOffBySignature)->Arg(20);
// An observer with its key in the roster (the ground station with
// observer_key_file): its receiver MAC (packets carry 8 entries).
void BM_ReceiveToHandOffAsObserverWithKey(benchmark::State& state) { receiveToHandOff(state, -1, true); }
BENCHMARK(BM_ReceiveToHandOffAsObserverWithKey)->Arg(20);

// Offers `wire` round and round to `link`, one packet per iteration.
void receiveRepeatedly(benchmark::State& state, TeamLink& link, const std::vector<std::vector<uint8_t>>& wire) {
  size_t i = 0;
  for (auto _ : state) {
    const auto& p = wire[i++ % wire.size()];
    link.onPacket("UNIK_TEAM_MEAS", p.data(), p.size(), 1);
  }
  state.SetItemsProcessed(state.iterations());
}

// Further copies (re-offers, duplicates) of a held measurement: dropped
// after the tag, before the signature check.
void BM_ReceiveDuplicate(benchmark::State& state) {
  const Authenticator auth(testing::testKey(), testing::testMission(), testing::testRoster(), testing::testRobotKeys());
  TeamLinkParams params = testing::linkParams(0, 3);
  params.grid = GridGeometry();  // packets() senses on a 16 x 16 grid
  params.max_rows = 64;
  TeamLink link(params, auth);
  const auto wire = packets(20, 64, auth);
  TeamMeasurement out;
  for (const auto& p : wire) link.onPacket("UNIK_TEAM_MEAS", p.data(), p.size(), 1);
  size_t held = 0;
  while (link.popPeerMeasurement(&out)) ++held;
  if (held != wire.size()) state.SkipWithError("the originals were not accepted");
  receiveRepeatedly(state, link, wire);
  if (link.popPeerMeasurement(&out)) state.SkipWithError("a copy was handed on");
}
BENCHMARK(BM_ReceiveDuplicate);

void BM_RejectForged(benchmark::State& state) {
  const Authenticator auth(testing::testKey(), testing::testMission(), testing::testRoster(), testing::testRobotKeys());
  const Authenticator forger(testing::testKey(5), testing::testMission(), testing::testRoster(), testing::testRobotKeys());
  TeamLink link(testing::linkParams(0, 3), auth);
  receiveRepeatedly(state, link, packets(20, 64, forger));
}
BENCHMARK(BM_RejectForged);

// An insider's forgery: the tag verifies (it holds the team key), the
// receiver MAC (robot 0) or the signature (an observer) is not the named
// robot's. The observer pays the full signature check.
void rejectInsiderForgery(benchmark::State& state, int receiver, const char* reason) {
  const Authenticator auth(testing::testKey(), testing::testMission(), testing::testRoster(), testing::testRobotKeys());
  Roster forged = testing::testRoster();
  forged.keys[1] = testing::testRobotKey(2).publicKey();
  forged.keys[2] = testing::testRobotKey(2, 99).publicKey();
  const Authenticator thief(testing::testKey(), testing::testMission(), forged, {{1, testing::testRobotKey(2)}});
  TeamLink link(testing::linkParams(receiver, 3), auth);
  receiveRepeatedly(state, link, packets(20, 64, thief));
  if (link.stats().rejected_unauthenticated.count(reason) == 0) state.SkipWithError("not rejected");
}
void BM_RejectBadReceiverMac(benchmark::State& state) { rejectInsiderForgery(state, 0, "bad_receiver_mac"); }
BENCHMARK(BM_RejectBadReceiverMac);
void BM_RejectBadSignature(benchmark::State& state) { rejectInsiderForgery(state, -1, "bad_signature"); }
BENCHMARK(BM_RejectBadSignature);

// Issue 19, finding 5: packets of robot 1 without robot 0's entry (its
// sender's roster lacks robot 0, or an insider left it out) at robot 0,
// which shares a pairwise key with robot 1. All arrive at one instant, so
// after the first signature_burst (20) every one is dropped before Ed25519
// (signature_rate_limited); forged: the signature does not verify either.
void rejectWithoutEntry(benchmark::State& state, bool forged) {
  const Authenticator auth(testing::testKey(), testing::testMission(), testing::testRoster(), testing::testRobotKeys());
  Roster without_0 = testing::testRoster();
  without_0.keys.erase(0);
  const Authenticator sender(testing::testKey(), testing::testMission(), without_0, {{1, testing::testRobotKey(1)}});
  TeamLinkParams params = testing::linkParams(0, 3);
  params.grid = GridGeometry();
  params.max_rows = 64;
  TeamLink link(params, auth);
  auto wire = packets(20, 64 + static_cast<int>(params.signature_burst), sender);
  if (forged) {
    for (auto& p : wire) {
      p[testing::trailerOf(p).signature] ^= 1;
      sender.sign("UNIK_TEAM_MEAS", p.data(), p.size());
    }
  }
  // The burst spent first (checked, accepted or bad_signature), so the
  // packets timed are all beyond it (and none a copy of one held).
  const auto timed = wire.begin() + static_cast<long>(params.signature_burst);
  for (auto p = wire.begin(); p != timed; ++p) link.onPacket("UNIK_TEAM_MEAS", p->data(), p->size(), 1);
  receiveRepeatedly(state, link, {timed, wire.end()});
  if (link.stats().rejected_unauthenticated.count("signature_rate_limited") == 0) {
    state.SkipWithError(("not limited: " + countsJson(link.stats().rejectedAll())).c_str());
  }
}
void BM_RejectNoEntryForgedSignature(benchmark::State& state) { rejectWithoutEntry(state, true); }
BENCHMARK(BM_RejectNoEntryForgedSignature);
void BM_RejectNoEntryGenuineSignature(benchmark::State& state) { rejectWithoutEntry(state, false); }
BENCHMARK(BM_RejectNoEntryGenuineSignature);

// Same team key, another mission: refused on the mission id in clear, before any MAC.
void BM_RejectOtherMission(benchmark::State& state) {
  const Authenticator auth(testing::testKey(), testing::testMission(), testing::testRoster(), testing::testRobotKeys());
  const Authenticator other(testing::testKey(), testing::testMission(5), testing::testRoster(testing::testMission(5)),
                            testing::testRobotKeys());
  TeamLink link(testing::linkParams(0, 3), auth);
  receiveRepeatedly(state, link, packets(20, 64, other));
  if (link.stats().rejected_unauthenticated.count("wrong_mission") == 0) state.SkipWithError("not rejected");
}
BENCHMARK(BM_RejectOtherMission);

// Malformed: a measurement cut short (size checks only).
void BM_RejectTruncated(benchmark::State& state) {
  const Authenticator auth(testing::testKey(), testing::testMission(), testing::testRoster(), testing::testRobotKeys());
  TeamLink link(testing::linkParams(0, 3), auth);
  auto wire = packets(20, 64, auth);
  for (auto& p : wire) p.resize(p.size() - 1);
  receiveRepeatedly(state, link, wire);
}
BENCHMARK(BM_RejectTruncated);

// An insider's request for 4,096 measurements its own heartbeat said it
// holds: receiver MAC, decode, refused per range (requested_held), nothing queued.
void BM_RejectRequestedHeld(benchmark::State& state) {
  const Authenticator auth(testing::testKey(), testing::testMission(), testing::testRoster(), testing::testRobotKeys());
  TeamLinkParams params = testing::linkParams(0, 3);
  params.grid = GridGeometry();
  params.max_rows = 64;
  TeamLink link(params, auth);
  const auto wire = packets(20, 64, auth);
  for (const auto& p : wire) link.onPacket("UNIK_TEAM_MEAS", p.data(), p.size(), 1);
  unik_lcm::heartbeat_t hb = testing::heartbeatOf(2, 5, 0, 1, {{1, 1001, 4096, 4096}});
  const auto heartbeat = testing::signedPacket(hb, "UNIK_TEAM_HEARTBEAT", auth);
  link.onPacket("UNIK_TEAM_HEARTBEAT", heartbeat.data(), heartbeat.size(), 1);
  std::vector<std::vector<uint8_t>> requests;
  for (int64_t counter = 0; counter < 4096; ++counter) {
    requests.push_back(testing::signedPacket(testing::requestOf(2, 1, {{1, 1001, 0, 4096}}, 5, counter),
                                             "UNIK_TEAM_REQUEST", auth));
  }
  size_t i = 0;
  for (auto _ : state) {
    if (i == requests.size()) state.SkipWithError("out of fresh requests");
    const auto& p = requests[i++];
    link.onPacket("UNIK_TEAM_REQUEST", p.data(), p.size(), 1);
  }
  state.SetItemsProcessed(state.iterations());
  if (link.stats().peers.at(2).rejected.count("requested_held") == 0) {
    state.SkipWithError(("not refused: " + countsJson(link.stats().rejectedAll())).c_str());
  }
}
BENCHMARK(BM_RejectRequestedHeld)->Iterations(4000);

void BM_EncodeAndSign(benchmark::State& state) {
  const Authenticator auth(testing::testKey(), testing::testMission(), testing::testRoster(), testing::testRobotKeys());
  const testing::Scene scene;
  Rng rng(2);
  const TeamMeasurement tm{scene.sense(1, 0, rng), 1001, 1};
  std::vector<uint8_t> bytes;
  std::string error;
  for (auto _ : state) {
    encodeMeasurement(tm, "UNIK_TEAM_MEAS", &auth, &bytes, &error);
    benchmark::DoNotOptimize(bytes.data());
  }
  state.SetItemsProcessed(state.iterations());
  state.counters["wire_bytes_per_measurement"] = static_cast<double>(bytes.size());
}
BENCHMARK(BM_EncodeAndSign);

// A request naming 64 ranges of 4096 sequences each of a source that holds
// 64 measurements: the holder's work (under the link's lock) follows what
// it stores, not the 262,144 sequences named (issue 14, finding 7).
void BM_AnswerWideRequest(benchmark::State& state) {
  const Authenticator auth(testing::testKey(), testing::testMission(), testing::testRoster(), testing::testRobotKeys());
  TeamLinkParams params = testing::linkParams(0, 3);
  params.grid = GridGeometry();
  params.max_rows = 64;
  params.reoffer_capacity = 1 << 20;
  const auto wire = packets(20, 64, auth);
  unik_lcm::request_t req{};
  req.version = unik_lcm::request_t::VERSION;
  req.robot_id = 2;
  req.boot_epoch = 5;
  for (int i = 0; i < unik_lcm::request_t::MAX_RANGES; ++i) {
    req.ranges.push_back({1, 1001, i * unik_lcm::request_t::MAX_COUNT, unik_lcm::request_t::MAX_COUNT});
  }
  req.num_ranges = static_cast<int16_t>(req.ranges.size());
  int64_t counter = 0;
  for (auto _ : state) {
    state.PauseTiming();
    TeamLink link(params, auth);
    for (const auto& p : wire) link.onPacket("UNIK_TEAM_MEAS", p.data(), p.size(), 1);
    req.counter = counter++;
    const auto request = testing::signedPacket(req, "UNIK_TEAM_REQUEST", auth);
    state.ResumeTiming();
    link.onPacket("UNIK_TEAM_REQUEST", request.data(), request.size(), 2);
  }
  state.SetItemsProcessed(state.iterations());
}
BENCHMARK(BM_AnswerWideRequest);

// One Ed25519 verify (crypto_sign_verify_detached) of a 20-row packet's
// bytes alone: the share of the signature in the receive path.
void BM_Ed25519VerifyOnly(benchmark::State& state) {
  if (sodium_init() < 0) state.SkipWithError("libsodium");
  unsigned char pk[crypto_sign_PUBLICKEYBYTES], sk[crypto_sign_SECRETKEYBYTES], sig[crypto_sign_BYTES];
  crypto_sign_keypair(pk, sk);
  std::vector<unsigned char> message(measurementPacketSize(20, testing::kTestRosterRobots - 1), 0x5a);
  crypto_sign_detached(sig, nullptr, message.data(), message.size(), sk);
  for (auto _ : state) {
    if (crypto_sign_verify_detached(sig, message.data(), message.size(), pk) != 0) state.SkipWithError("verify");
  }
  state.SetItemsProcessed(state.iterations());
}
BENCHMARK(BM_Ed25519VerifyOnly);

}  // namespace
}  // namespace unik::team

BENCHMARK_MAIN();
