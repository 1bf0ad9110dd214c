#include "unik_search/lcm/packet.hpp"

#include <array>
#include <vector>

#include <unik_lcm/estimator_config_t.hpp>
#include <unik_lcm/heartbeat_t.hpp>
#include <unik_lcm/measurement_t.hpp>
#include <unik_lcm/operator_command_t.hpp>
#include <unik_lcm/receiver_mac_t.hpp>
#include <unik_lcm/request_t.hpp>

#include "unik_search/core/measurement.hpp"

namespace unik::team {

static_assert(kMaxReceivers == unik_lcm::receiver_mac_t::MAX_PER_PACKET, "receiver_mac_t.MAX_PER_PACKET");
static_assert(kReceiverMacBytes == sizeof(unik_lcm::receiver_mac_t::mac), "receiver_mac_t.mac");

const char* toString(PacketKind kind) {
  switch (kind) {
    case PacketKind::kMeasurement: return "measurement";
    case PacketKind::kHeartbeat: return "heartbeat";
    case PacketKind::kRequest: return "request";
    case PacketKind::kEstimatorConfig: return "estimator_config";
    case PacketKind::kOperatorCommand: return "operator_command";
  }
  return "unknown";
}

const char* toString(RejectReason reason) {
  switch (reason) {
    case RejectReason::kUnknownChannel: return "unknown_channel";
    case RejectReason::kTooShort: return "too_short";
    case RejectReason::kTooLong: return "too_long";
    case RejectReason::kBadFingerprint: return "bad_fingerprint";
    case RejectReason::kBadLength: return "bad_length";
    case RejectReason::kBadMac: return "bad_mac";
    case RejectReason::kDecodeFailed: return "decode_failed";
    case RejectReason::kBadVersion: return "bad_version";
    case RejectReason::kUnknownRobot: return toString(MeasurementError::kUnknownAgent);
    case RejectReason::kBadEpoch: return "bad_epoch";
    case RejectReason::kBadSequence: return "bad_sequence";
    case RejectReason::kOutOfWindow: return "out_of_window";
    case RejectReason::kTooManyEpochs: return "too_many_epochs";
    case RejectReason::kReplayed: return "replayed";
    case RejectReason::kQueueFull: return "queue_full";
    case RejectReason::kOldFormat: return "old_format";
    case RejectReason::kWrongMission: return "wrong_mission";
    case RejectReason::kOutsideMission: return "outside_mission_window";
    case RejectReason::kBadStatus: return "bad_status";
    case RejectReason::kUnknownCommand: return "unknown_command";
    case RejectReason::kBadCells: return "bad_cells";
    case RejectReason::kCellOffGrid: return toString(MeasurementError::kCellOffGrid);
    case RejectReason::kBadConfidence: return "bad_confidence";
    case RejectReason::kStaleCommand: return "stale_command";
    case RejectReason::kOperatorRelayed: return "operator_observation_relayed";
    case RejectReason::kNotInRoster: return "not_in_roster";
    case RejectReason::kBadSignature: return "bad_signature";
    case RejectReason::kBadReceiverMac: return "bad_receiver_mac";
    case RejectReason::kBadReceivers: return "bad_receivers";
    case RejectReason::kRequestedHeld: return "requested_held";
    case RejectReason::kSignatureRateLimited: return "signature_rate_limited";
  }
  return "unknown_reason";
}

namespace {

// One step of an encoded layout, walked the way the generated decoder reads.
struct Step {
  enum Op { kFixed, kCount16, kArray, kString } op;
  int a = 0;  // kFixed: bytes; kCount16: minimum; kArray: bytes per element; kString: max chars
  int b = 0;  // kCount16: maximum
  const char* field = "";
  // kCount16 stores its count in this slot, kArray reads it: a count need not
  // precede its array directly (num_receivers sits in the header). Slots: 0
  // a type's rows, 1 num_receivers, 2 a measurement's num_visibility.
  int slot = 0;
};

// The same type in an older wire format: recognized by its fingerprint.
struct OldFormat {
  int64_t fingerprint;
  const char* what;  // "version 1 (no mission id)"
};

struct Layout {
  int64_t fingerprint;
  std::vector<OldFormat> old_formats;
  std::vector<Step> steps;
  const char* version = "version 2";  // what this build speaks
};

constexpr OldFormat kNoMissionId(int64_t fingerprint) { return {fingerprint, "version 1 (no mission id)"}; }
constexpr OldFormat kNoReceiverMacs(int64_t fingerprint, const char* what) { return {fingerprint, what}; }

// The end of the team types: the receivers' count is in the header (slot
// 1); after the body the robot's signature, the receiver MACs, the tag.
const Step kReceiverCount{Step::kCount16, 0, kMaxReceivers, "num_receivers", 1};
const Step kReceiverEntries{Step::kArray, static_cast<int>(kReceiverEntryBytes), 0, "receivers", 1};
const Step kSignature{Step::kFixed, static_cast<int>(kSignatureBytes), 0, "signature"};
const Step kTag{Step::kFixed, static_cast<int>(kTagBytes), 0, "tag"};

// Byte counts follow the .lcm files in lcmtypes/ (big-endian, 8-byte
// fingerprint first); test_lcm_packet checks them against getEncodedSize().
const Layout& layoutOf(PacketKind kind) {
  static const Layout measurement{
      unik_lcm::measurement_t::getHash(),
      {kNoMissionId(5912117660151755164),
       kNoReceiverMacs(2416811579100223506, "version 2 (no receiver MACs)"),
       {-888930261606929058, "version 3 (no visibility)"}},
      // 51 bytes up to sender_utime, num_receivers, action cell and heading.
      // num_visibility (slot 2) is 0 or num_rows: validateMeasurement says which.
      {{Step::kFixed, 51, 0, "header"},
       kReceiverCount,
       {Step::kFixed, 5, 0, "action"},
       {Step::kCount16, 1, unik_lcm::measurement_t::MAX_ROWS, "num_rows"},
       {Step::kArray, 4 + 8 + 8, 0, "cells/y/ranges"},
       {Step::kCount16, 0, unik_lcm::measurement_t::MAX_ROWS, "num_visibility", 2},
       {Step::kArray, 8, 0, "visibility", 2},
       kSignature, kReceiverEntries, kTag},
      "version 4"};
  static const Layout heartbeat{
      unik_lcm::heartbeat_t::getHash(),
      {kNoMissionId(2913392742639398467), {-796550959194421765, "version 2 (no pose or mission state)"},
       kNoReceiverMacs(5025301725106237357, "version 3 (no receiver MACs)"),
       {2697311407652133094, "version 4 (no declaration)"}},
      // 51 bytes up to sender_utime, num_receivers, then pose_valid, x, y,
      // yaw, mission_state, probability_done, measurements_own, operator_sequence.
      {{Step::kFixed, 51, 0, "header"},
       kReceiverCount,
       {Step::kFixed, 1 + 3 * 8 + 1 + 4 + 4 + 8, 0, "status"},
       {Step::kCount16, 0, unik_lcm::heartbeat_t::MAX_SOURCES, "num_sources"},
       {Step::kArray, 2 + 8 + 4 + 4, 0, "sources"},
       kSignature, kReceiverEntries, kTag},
      "version 5"};
  static const Layout request{
      unik_lcm::request_t::getHash(),
      {kNoMissionId(4374324068070705063), kNoReceiverMacs(-5091606276058845483, "version 2 (no receiver MACs)")},
      {{Step::kFixed, 51, 0, "header"},
       kReceiverCount,
       {Step::kCount16, 1, unik_lcm::request_t::MAX_RANGES, "num_ranges"},
       {Step::kArray, 2 + 8 + 4 + 4, 0, "ranges"},
       kSignature, kReceiverEntries, kTag},
      "version 3"};
  static const Layout config{unik_lcm::estimator_config_t::getHash(),
                             {{7406080558236851289, "version 2 (no row robustness)"},
                              {5473084404113090861, "version 3 (no robot signature)"}},
                             {{Step::kFixed, 37, 0, "header"},
                              {Step::kString, 32, 0, "inference"},
                              {Step::kFixed, 60, 0, "grid and filter parameters"},
                              {Step::kString, 32, 0, "swap_weighting"},
                              {Step::kFixed, 80, 0, "filter and NATS parameters"},
                              {Step::kFixed, 56, 0, "occupancy parameters"},
                              {Step::kString, 32, 0, "occupancy_support_rule"},
                              {Step::kFixed, 32, 0, "row robustness"},
                              kSignature,
                              kTag},
                             "version 4"};
  // 54 bytes: fingerprint, version, mission_id, sender_id, sequence,
  // sender_utime, command, robot_id, confidence.
  static const Layout command{unik_lcm::operator_command_t::getHash(),
                              {{5774685891934839058,
                                "version 1 (the mission-key MAC only, no operator signature: send with this "
                                "build's unik_operator --operator-key, an operator key listed in the roster)"}},
                              {{Step::kFixed, 54, 0, "header"},
                               {Step::kCount16, 0, unik_lcm::operator_command_t::MAX_CELLS, "num_cells"},
                               {Step::kArray, 4, 0, "cells"},
                               kSignature, kTag},
                              "version 2"};
  switch (kind) {
    case PacketKind::kMeasurement: return measurement;
    case PacketKind::kHeartbeat: return heartbeat;
    case PacketKind::kRequest: return request;
    case PacketKind::kOperatorCommand: return command;
    case PacketKind::kEstimatorConfig: break;
  }
  return config;
}


size_t boundSize(PacketKind kind, bool largest) {
  size_t size = 0;
  std::array<int, 3> counts{};
  for (const Step& step : layoutOf(kind).steps) {
    switch (step.op) {
      case Step::kFixed: size += static_cast<size_t>(step.a); break;
      case Step::kCount16:
        size += 2;
        counts.at(static_cast<size_t>(step.slot)) = largest ? step.b : step.a;
        break;
      case Step::kArray:
        size += static_cast<size_t>(step.a) * static_cast<size_t>(counts.at(static_cast<size_t>(step.slot)));
        break;
      case Step::kString: size += 4 + (largest ? static_cast<size_t>(step.a) + 1 : 2); break;
    }
  }
  return size;
}

int64_t readFingerprint(const uint8_t* data) { return static_cast<int64_t>(readBigEndian(data, 8)); }

bool reject(RejectReason why, std::string text, RejectReason* reason, std::string* detail) {
  if (reason) *reason = why;
  if (detail) *detail = std::move(text);
  return false;
}

}  // namespace

bool teamTrailer(const uint8_t* data, size_t size, TeamTrailer* out) {
  if (size < kMinTeamPacketBytes) return false;
  const int count = static_cast<int16_t>(static_cast<uint16_t>(readBigEndian(data + kReceiverCountOffset, 2)));
  if (count < 0 || count > kMaxReceivers) return false;
  const size_t entries = kReceiverEntryBytes * static_cast<size_t>(count);
  if (size - kMinTeamPacketBytes < entries) return false;
  out->count = count;
  out->receivers = size - kTagBytes - entries;
  out->signature = out->receivers - kSignatureBytes;
  return true;
}

size_t minPacketSize(PacketKind kind) { return boundSize(kind, false); }
size_t maxPacketSize(PacketKind kind) { return boundSize(kind, true); }

bool checkPacket(PacketKind kind, const uint8_t* data, size_t size, RejectReason* reason,
                 std::string* detail) {
  const std::string type = toString(kind);
  const Layout& layout = layoutOf(kind);
  // Before the size bounds: older formats have other sizes.
  for (const OldFormat& old : layout.old_formats) {
    if (size >= 8 && readFingerprint(data) == old.fingerprint) {
      return reject(RejectReason::kOldFormat,
                    type + " packet of wire format " + old.what + "; this build speaks " + layout.version,
                    reason, detail);
    }
  }
  if (size < minPacketSize(kind)) {
    return reject(RejectReason::kTooShort,
                  type + " packet of " + std::to_string(size) + " bytes, at least " +
                      std::to_string(minPacketSize(kind)) + " expected",
                  reason, detail);
  }
  if (size > maxPacketSize(kind)) {
    return reject(RejectReason::kTooLong,
                  type + " packet of " + std::to_string(size) + " bytes, at most " +
                      std::to_string(maxPacketSize(kind)) + " expected",
                  reason, detail);
  }
  if (readFingerprint(data) != layout.fingerprint) {
    return reject(RejectReason::kBadFingerprint, type + " packet with a foreign LCM fingerprint",
                  reason, detail);
  }
  // The first step's bytes include the fingerprint.
  size_t pos = 0;
  std::array<int, 3> counts{};
  for (const Step& step : layout.steps) {
    const std::string ends_inside =
        type + " packet of " + std::to_string(size) + " bytes ends inside " + step.field;
    size_t need = 0;
    switch (step.op) {
      case Step::kFixed: need = static_cast<size_t>(step.a); break;
      case Step::kCount16: {
        if (size - pos < 2) return reject(RejectReason::kBadLength, ends_inside, reason, detail);
        const int count = static_cast<int16_t>(static_cast<uint16_t>(readBigEndian(data + pos, 2)));
        counts.at(static_cast<size_t>(step.slot)) = count;
        if (count < step.a || count > step.b) {
          return reject(RejectReason::kBadLength,
                        type + " " + step.field + " = " + std::to_string(count) +
                            " is outside [" + std::to_string(step.a) + ", " +
                            std::to_string(step.b) + "]",
                        reason, detail);
        }
        need = 2;
        break;
      }
      case Step::kArray:
        need = static_cast<size_t>(step.a) * static_cast<size_t>(counts.at(static_cast<size_t>(step.slot)));
        break;
      case Step::kString: {
        if (size - pos < 4) return reject(RejectReason::kBadLength, ends_inside, reason, detail);
        const auto length = static_cast<int32_t>(readBigEndian(data + pos, 4));  // includes the NUL
        if (length < 1 || length > step.a + 1 || size - pos - 4 < static_cast<size_t>(length) ||
            data[pos + 4 + static_cast<size_t>(length) - 1] != 0) {
          return reject(RejectReason::kBadLength,
                        type + " string " + step.field + " has a bad length field (" +
                            std::to_string(length) + ")",
                        reason, detail);
        }
        need = 4 + static_cast<size_t>(length);
        break;
      }
    }
    if (size - pos < need) return reject(RejectReason::kBadLength, ends_inside, reason, detail);
    pos += need;
  }
  if (pos != size) {
    return reject(RejectReason::kBadLength,
                  type + " packet has " + std::to_string(size - pos) +
                      " bytes after its last field (length fields say " + std::to_string(pos) +
                      " bytes)",
                  reason, detail);
  }
  TeamTrailer trailer;
  if (kind == PacketKind::kMeasurement || kind == PacketKind::kHeartbeat || kind == PacketKind::kRequest) {
    // The walk above checked num_receivers against the size.
    if (!teamTrailer(data, size, &trailer)) {
      return reject(RejectReason::kBadLength, type + " packet's receiver MACs do not fit its size", reason, detail);
    }
    const int sender = packetRobotId(data);
    int previous = 0;
    for (int i = 0; i < trailer.count; ++i) {
      const int id = static_cast<int16_t>(static_cast<uint16_t>(
          readBigEndian(data + trailer.receivers + kReceiverEntryBytes * static_cast<size_t>(i), 2)));
      if (id == sender || (i > 0 && id <= previous)) {
        return reject(RejectReason::kBadReceivers,
                      type + " receivers[" + std::to_string(i) + "] names " + std::to_string(id) +
                          (id == sender ? ", its own sender"
                                        : " after " + std::to_string(previous) +
                                              " (entries are in increasing receiver id order, each once)"),
                      reason, detail);
      }
      previous = id;
    }
  }
  return true;
}

}  // namespace unik::team
