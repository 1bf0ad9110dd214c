#pragma once
// Checks raw LCM packets before any generated decoder sees them: LCM's
// decoders trust length fields (a negative or huge array length throws
// std::length_error or reads past the buffer), so the size, fingerprint and
// every length field are checked against the packet's byte count first.
#include <cstddef>
#include <cstdint>
#include <string>

namespace unik::team {

enum class PacketKind { kMeasurement, kHeartbeat, kRequest, kEstimatorConfig, kOperatorCommand };
const char* toString(PacketKind kind);

// Why a packet was dropped. Stable names (toString) are used in counters,
// diagnostics and summaries; content errors of measurements use the names
// of core MeasurementError instead (toString(MeasurementError)).
enum class RejectReason {
  kUnknownChannel,  // not one of the team's channels
  kTooShort,        // fewer bytes than the smallest packet of its type
  kTooLong,         // more bytes than the largest packet of its type
  kBadFingerprint,  // the LCM type fingerprint does not match
  kBadLength,       // an array or string length field disagrees with the size
  kBadMac,          // the authentication tag does not verify with the team key
  kDecodeFailed,    // the generated decoder refused a checked packet (a bug)
  kBadVersion,      // the sender speaks another VERSION
  kUnknownRobot,    // robot id outside the team (core's kUnknownAgent name)
  kBadEpoch,        // boot epoch not positive
  kBadSequence,     // sequence or count negative or inconsistent
  kOutOfWindow,     // sequence too far ahead of what is held
  kTooManyEpochs,   // a robot restarted more often than tracked
  kReplayed,        // a heartbeat or request counter that is not newer
  kQueueFull,       // the estimator's inbound queue is full (re-requested later)
  kOldFormat,       // a packet of an older wire format (version 1: no mission id; heartbeat version 2: no pose)
  kWrongMission,    // the mission id is not this mission's
  kOutsideMission,  // a timestamp outside the mission's time window
  kBadStatus,       // a heartbeat's pose, mission state or counts out of range
  // Operator commands (operator_command.hpp); kUnknownRobot, kBadSequence,
  // kReplayed and kOutsideMission apply to them too.
  kUnknownCommand,  // a command value outside PAUSE..REJECT
  kBadCells,        // a cell count the command does not allow, or a cell twice
  kCellOffGrid,     // a command's cell is off the grid (core's kCellOffGrid name)
  kBadConfidence,   // confirm/reject with a confidence outside (0.5, 0.9999]
  kStaleCommand,    // sent longer ago than operator_max_age (by the receiver's clock, corrected)
  kOperatorRelayed, // an operator observation in a teammate's measurement (never shared)
  kNotInRoster,     // the robot id it names has no public key in the mission's roster
  kBadSignature,    // its signature does not verify under that robot's key (another signer, tampered)
  kBadReceiverMac,  // this receiver's entry does not verify under its pairwise key with the robot named
  kBadReceivers,    // receiver MAC entries out of increasing id order, repeated, or naming the sender
  // Per-source limits (issue 19): what one insider may cost the others.
  kRequestedHeld,         // a request range the requester's own heartbeat says it holds
  kSignatureRateLimited,  // no entry for this receiver from a sender that has one, beyond the signature budget
};
const char* toString(RejectReason reason);

// Encoded size bounds [bytes] of a packet kind.
size_t minPacketSize(PacketKind kind);
size_t maxPacketSize(PacketKind kind);

// Big-endian (LCM's byte order) unsigned value of the `bytes` bytes at p, bytes in [1, 8].
inline uint64_t readBigEndian(const uint8_t* p, int bytes) {
  uint64_t value = 0;
  for (int i = 0; i < bytes; ++i) value = (value << 8) | p[i];
  return value;
}

// Bytes of the authentication tag, the last field of every signed type.
constexpr size_t kTagBytes = 32;
// Bytes of the robot's Ed25519 signature, right before the tag in the team
// types (measurement, heartbeat, request; not the log config).
constexpr size_t kSignatureBytes = 64;
// Offset [bytes] of mission_id in every team type and the config: after the
// 8-byte fingerprint and the 1-byte version.
constexpr size_t kMissionIdOffset = 9;
// Offset [bytes] of robot_id (int16) in the team types and the config:
// after the fingerprint (8), the version (1) and the mission id (16).
constexpr size_t kRobotIdOffset = 25;
// Offsets [bytes] of boot_epoch and sequence (int64) in a measurement.
constexpr size_t kMeasurementEpochOffset = 27;
constexpr size_t kMeasurementSequenceOffset = 35;
// Offset [bytes] of num_receivers (int16) in every team type: after robot_id,
// boot_epoch, sequence/counter and sender_utime.
constexpr size_t kReceiverCountOffset = 51;
// One receiver_mac_t entry: robot id (2) and a MAC of kReceiverMacBytes.
constexpr size_t kReceiverMacBytes = 16;
constexpr size_t kReceiverEntryBytes = 2 + kReceiverMacBytes;
// The most entries a team packet carries (receiver_mac_t.MAX_PER_PACKET).
constexpr int kMaxReceivers = 63;
// The fewest bytes a team packet has: header through num_receivers, signature, tag.
constexpr size_t kMinTeamPacketBytes = kReceiverCountOffset + 2 + kSignatureBytes + kTagBytes;

// The robot id a team packet (or the config) names, at kRobotIdOffset.
inline int packetRobotId(const uint8_t* data) {
  return static_cast<int16_t>(static_cast<uint16_t>(readBigEndian(data + kRobotIdOffset, 2)));
}

// Where the robot's signature and the receiver MACs of a team packet lie.
struct TeamTrailer {
  size_t signature = 0;  // offset [bytes] of signature[64]
  size_t receivers = 0;  // offset [bytes] of the first receiver_mac_t entry (right after the signature)
  int count = 0;         // entries (num_receivers)
};
// Reads num_receivers; false when it is outside [0, kMaxReceivers] or the
// size cannot hold the header, the signature, that many entries and the tag.
bool teamTrailer(const uint8_t* data, size_t size, TeamTrailer* out);

// Encoded size of a measurement with `rows` rows and `receivers` receiver
// MACs (the roster's robots but its sender) [bytes]; `visibility`: it
// carries a visibility per row (8 bytes each; none when every row is fully seen).
constexpr size_t measurementPacketSize(int rows, int receivers, bool visibility = false) {
  return 158 + (visibility ? 28 : 20) * static_cast<size_t>(rows) +
         kReceiverEntryBytes * static_cast<size_t>(receivers);
}

// True when `data` is a well-formed encoding of `kind`: the size lies in the
// type's bounds, the fingerprint matches and every length field is in its
// range and agrees exactly with the byte count; a team packet's receiver
// MAC entries name receivers in strictly increasing id order (observers'
// negative ids first), none the sender (kBadReceivers). Then the generated
// decode() cannot fail. Otherwise sets *reason and *detail (naming the field).
bool checkPacket(PacketKind kind, const uint8_t* data, size_t size, RejectReason* reason,
                 std::string* detail);

}  // namespace unik::team
