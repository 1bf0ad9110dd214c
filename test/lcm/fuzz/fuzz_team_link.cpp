// libFuzzer target: receive -> size and length checks -> MAC -> decode ->
// validation -> dedupe -> hand-off, and the catch-up answers, on records of
// fuzz_format.hpp. Aborts when an invariant breaks: a packet that passed
// checkPacket must decode to exactly its size; whatever reaches the
// estimator must pass validateMeasurement and arrive once.
#include <cstdio>
#include <cstdlib>
#include <set>
#include <stdexcept>
#include <tuple>

#include <unik_lcm/heartbeat_t.hpp>
#include <unik_lcm/operator_command_t.hpp>
#include <unik_lcm/measurement_t.hpp>
#include <unik_lcm/request_t.hpp>

#include "fuzz_format.hpp"

namespace {

using namespace unik::team;

[[noreturn]] void fail(const char* what) {
  std::fprintf(stderr, "fuzz invariant broken: %s\n", what);
  std::abort();
}

template <typename T>
void checkDecodes(const uint8_t* data, size_t size) {
  T msg;
  if (msg.decode(data, 0, static_cast<int>(size)) != static_cast<int>(size)) {
    fail("checkPacket accepted a packet the generated decoder rejects");
  }
}

class Forward : public PacketSink {
 public:
  explicit Forward(TeamLink* to) : to_(to) {}
  bool publish(const std::string& channel, const std::vector<uint8_t>& bytes) override {
    to_->onPacket(channel, bytes.data(), bytes.size(), now);
    return true;
  }
  int64_t now = 0;

 private:
  TeamLink* to_;
};

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  static const Authenticator auth(fuzz::fuzzKey(), fuzz::fuzzMission(), fuzz::fuzzRoster(), fuzz::fuzzRobotKeys());
  TeamLink a(fuzz::fuzzParams(0), auth);
  TeamLink b(fuzz::fuzzParams(1), auth);
  Forward to_b(&b), to_a(&a);
  std::set<std::tuple<int, int64_t, uint64_t>> delivered;
  int64_t now = 1;
  size_t pos = 0;
  while (pos + 4 <= size) {
    const bool sign = data[pos] & 1;
    const uint8_t channel_index = data[pos + 1];
    const size_t length = std::min<size_t>((size_t{data[pos + 2]} << 8) | data[pos + 3], size - pos - 4);
    std::vector<uint8_t> bytes(data + pos + 4, data + pos + 4 + length);
    pos += 4 + length;
    const std::string channel = fuzz::channelName(channel_index);
    if (sign && bytes.size() >= kTagBytes + kMissionIdOffset + Mission::kIdBytes) {
      std::copy(auth.mission().id.begin(), auth.mission().id.end(), bytes.begin() + kMissionIdOffset);
    }
    TeamTrailer trailer;
    const bool team_packet = teamTrailer(bytes.data(), bytes.size(), &trailer);
    bool signed_as_robot = false;
    if (sign && team_packet && auth.canSignAs(packetRobotId(bytes.data()))) {
      try {
        auth.signTeamPacket(channel, bytes.data(), bytes.size());
        signed_as_robot = true;
      } catch (const std::invalid_argument&) {
        // It lists a receiver the robot has no pairwise key with: tag only.
      }
    }
    if (sign && !signed_as_robot && bytes.size() >= kTagBytes) auth.sign(channel, bytes.data(), bytes.size());

    RejectReason reason;
    for (PacketKind kind : {PacketKind::kMeasurement, PacketKind::kHeartbeat, PacketKind::kRequest,
                            PacketKind::kEstimatorConfig, PacketKind::kOperatorCommand}) {
      if (!checkPacket(kind, bytes.data(), bytes.size(), &reason, nullptr)) continue;
      switch (kind) {
        case PacketKind::kMeasurement: checkDecodes<unik_lcm::measurement_t>(bytes.data(), bytes.size()); break;
        case PacketKind::kHeartbeat: checkDecodes<unik_lcm::heartbeat_t>(bytes.data(), bytes.size()); break;
        case PacketKind::kRequest: checkDecodes<unik_lcm::request_t>(bytes.data(), bytes.size()); break;
        case PacketKind::kOperatorCommand:
          checkDecodes<unik_lcm::operator_command_t>(bytes.data(), bytes.size());
          break;
        case PacketKind::kEstimatorConfig: break;
      }
    }

    a.onPacket(channel, bytes.data(), bytes.size(), now);
    now += 400000;  // 0.4 s per record: heartbeats, requests and re-offers fall due
    to_b.now = now;
    a.tick(now, to_b);
    to_a.now = now;
    b.tick(now, to_a);
    TeamMeasurement m;
    while (a.popPeerMeasurement(&m)) {
      if (!unik::validateMeasurement(m.measurement, a.params().grid, a.params().team_size,
                                     a.params().max_rows)
               .ok()) {
        fail("an invalid measurement reached the estimator");
      }
      if (!delivered.emplace(m.measurement.agent_id, m.boot_epoch, m.measurement.sequence).second) {
        fail("a measurement reached the estimator twice");
      }
    }
  }
  const LinkStats stats = a.stats();
  (void)stats;
  return 0;
}
