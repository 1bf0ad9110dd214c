#pragma once
// Team authentication. A long-lived pre-shared 32-byte team key never signs
// a packet itself: every mission gets a random 128-bit id, and the key that
// signs is derived from the team key and that id (keyed BLAKE2b), so a
// recording of another mission never verifies in this one. Tags are
// HMAC-SHA-512-256 (libsodium crypto_auth) over a domain string, the mission
// id, the channel name and every byte of a packet before its tag (the
// packet's last kTagBytes bytes). Authenticator::sign/verify take any
// channel and byte string, so a new message type (operator commands) reuses
// them as they are; docs/security.md has the threat model.
//
// Per-robot signatures: every robot holds its own Ed25519 key pair
// (RobotKey); the team key MACs a roster (robot id -> public key) for the
// mission; a team packet (measurement, heartbeat, request) carries its
// robot's signature before the tag, and verifies only under the key the
// roster lists for the robot id it names (signTeamPacket/verifyTeamPacket).
//
// Pairwise keys: a robot holding its own secret key derives, once, a key
// k_ij with every roster member j (X25519 of its secret and j's roster key,
// hashed with a domain string, the mission id and both robots' ids and
// roster keys; k_ij == k_ji). Each team packet carries, after the
// signature, one 16-byte MAC per roster member other than its sender, each
// under k_sender,member; a receiver that finds its own entry checks it
// (about a microsecond) instead of the Ed25519 signature (about 60 us).
// Nobody but i and j can compute k_ij: robot j cannot make robot i's entry
// for robot k. docs/security.md has the threat model.
//
// Observers (ground stations): the roster may list observer public keys in
// a role of their own (observer n, receiver id -n on the wire, never a
// robot id). Robots add a receiver MAC for each; an observer holding its
// key checks its entry like a robot does, but it is no sender: it signs
// nothing, and a packet naming anything but a roster robot as its sender is
// refused on every path.
#include <array>
#include <cstddef>
#include <cstdint>
#include <map>
#include <string>
#include <utility>
#include <vector>

#include "unik_search/lcm/packet.hpp"

namespace unik::team {

// Reads a small file once: opened with O_NOFOLLOW (a symlink is refused),
// then checked on the open descriptor (fstat: a regular file owned by this
// user or root; with `secret`, no permission for group or others), at most
// max_bytes read. `what` names the file in messages ("team key file").
bool readCheckedFile(const std::string& path, const std::string& what, size_t max_bytes, bool secret,
                     std::string* contents, std::string* error);
// Creates `path` with mode 0600 and writes `contents`; refuses to overwrite.
bool writeNewPrivateFile(const std::string& path, const std::string& contents, std::string* error);
// Lower-case hex digits of bytes (what key, mission and roster files hold).
std::string toHex(const uint8_t* data, size_t size);
// Parses the one key file format: exactly 64 hex digits (32 bytes) and an
// optional newline, not all zero. `what` names the file ("team key file"),
// `hint` says how to make one.
bool parseHexKey(const std::string& text, const std::string& what, const std::string& where,
                 const std::string& hint, std::array<uint8_t, 32>* bytes, std::string* error);
// readCheckedFile + parseHexKey, wiping the file's bytes after use.
bool loadHexKey(const std::string& path, const std::string& what, bool secret, const std::string& hint,
                std::array<uint8_t, 32>* bytes, std::string* error);

class TeamKey {
 public:
  static constexpr size_t kBytes = 32;

  TeamKey() = default;
  TeamKey(const TeamKey& other) = default;
  TeamKey& operator=(const TeamKey& other) = default;
  ~TeamKey();  // wipes the key bytes (sodium_memzero)

  // Reads a key file in its one format: exactly 64 hex digits, optionally
  // followed by one newline (what generate writes). Refuses a symlink, a
  // non-regular file, a file of another user, a file group or others may
  // access (chmod 600), any other content (raw bytes, passphrases, extra
  // lines) and the all-zero key, with a message naming the file and the fix.
  static bool load(const std::string& path, TeamKey* key, std::string* error);
  // Parses the file format above (`where` names the source in messages).
  static bool parse(const std::string& text, const std::string& where, TeamKey* key, std::string* error);
  // Writes a fresh random key as hex with mode 0600; refuses to overwrite.
  static bool generate(const std::string& path, std::string* error);
  static TeamKey fromBytes(const std::array<uint8_t, kBytes>& bytes);

  const std::array<uint8_t, kBytes>& bytes() const { return bytes_; }

 private:
  std::array<uint8_t, kBytes> bytes_{};
};

using PublicKey = std::array<uint8_t, 32>;  // Ed25519 public key

// A mission: its random id, the time window [not_before, not_after] [us
// since 1970] outside which teammates' timestamps are refused, and the
// public key of its mission authority (the offline key that signs its
// rosters). File format, one line: "unik-mission-v2 <32 hex digits>
// <not_before_utime> <not_after_utime> <authority public key, 64 hex digits>"
// and an optional newline (v1, without the authority, is refused naming
// how to make a v2 one). Not secret (its id travels in every packet), but
// only its owner may write it.
struct Mission {
  static constexpr size_t kIdBytes = 16;
  std::array<uint8_t, kIdBytes> id{};
  int64_t not_before_utime = 0;
  int64_t not_after_utime = 0;
  PublicKey authority{};  // the mission authority's Ed25519 public key (all zero: none, refused by text/parse)

  std::string idHex() const;
  std::string text() const;  // the file format
  bool contains(int64_t utime) const { return utime >= not_before_utime && utime <= not_after_utime; }

  static bool parse(const std::string& text, const std::string& where, Mission* mission, std::string* error);
  // Parses 32 hex digits (a mission id given on a command line).
  static bool parseId(const std::string& hex, std::array<uint8_t, kIdBytes>* id, std::string* error);
  static bool load(const std::string& path, Mission* mission, std::string* error);
  // A fresh random id valid from now_us - 1 h to now_us + duration_s,
  // its rosters signed by `authority`'s secret key.
  static Mission fresh(int64_t now_us, double duration_s, const PublicKey& authority);
  static bool generate(const std::string& path, const Mission& mission, std::string* error);
};

// Whose key pair a key file holds: a robot's (it signs its packets), an
// observer's (a ground station: it only checks its receiver MACs) or an
// operator's (it signs operator commands, operator_command.hpp; nothing
// else) or the mission authority's (offline: it signs rosters, nothing else).
enum class KeyRole { kRobot, kObserver, kOperator, kAuthority };

// A robot's (or an observer's) own Ed25519 key pair (libsodium crypto_sign).
// The secret key file holds the 32-byte seed in the team key's format (64
// hex digits and an optional newline, mode 0600, same checks); the public
// key file one line "unik-robot-public-key-v1 <64 hex digits>" (an
// observer's: "unik-observer-public-key-v1 ...", an operator's:
// "unik-operator-public-key-v1 ...") and an optional newline
// (not secret; the header keeps a secret key file out of rosters, and a
// robot's key out of the observer role and back).
class RobotKey {
 public:
  static constexpr size_t kSeedBytes = 32;
  RobotKey() = default;
  RobotKey(const RobotKey& other) = default;
  RobotKey& operator=(const RobotKey& other) = default;
  ~RobotKey();  // wipes the secret key

  static bool load(const std::string& path, RobotKey* key, std::string* error, KeyRole role = KeyRole::kRobot);
  // Refuses a public key file of the other role (naming it).
  static bool loadPublic(const std::string& path, PublicKey* key, std::string* error,
                         KeyRole role = KeyRole::kRobot);
  // Writes a fresh key pair: the seed to secret_path (0600) and the public
  // key to public_path; refuses to overwrite either.
  static bool generate(const std::string& secret_path, const std::string& public_path, std::string* error,
                       KeyRole role = KeyRole::kRobot);
  static RobotKey fromSeed(const std::array<uint8_t, kSeedBytes>& seed);

  const PublicKey& publicKey() const { return public_; }
  // Ed25519 signature of `message` into out[0, kSignatureBytes).
  void sign(const uint8_t* message, size_t size, uint8_t* out) const;
  // The pairwise key of this robot (id `me`) and robot `other` with roster
  // key other_public, for a mission: BLAKE2b-256 keyed with the X25519
  // shared secret of the two (Ed25519 keys converted to Curve25519) over a
  // domain string, the mission id and both (id, roster key) in id order, so
  // k(me, other) == k(other, me). False when other_public is not a usable
  // key (not a curve point, or a low-order one).
  bool pairKey(int me, int other, const PublicKey& other_public, const uint8_t* mission_id, size_t mission_bytes,
               std::array<uint8_t, 32>* out) const;

 private:
  std::array<uint8_t, 64> secret_{};  // libsodium's secret key: seed || public key
  PublicKey public_{};
};

// The receiver id (receiver_mac_t.robot_id) of the roster's observer n
// (n >= 1): -n, never a robot id.
constexpr int observerReceiverId(int observer) { return -observer; }
// No receiver: verifySender checks the signature.
constexpr int kNoReceiver = -32769;

// The mission's roster: robot id -> public key, MAC'd with a key derived
// from the team key and the mission id. File format (text, not secret, only
// its owner may write it):
//   unik-roster-v3 <mission id, 32 hex digits> <version, >= 1>
//   robot <id> <public key, 64 hex digits>      (one line per robot)
//   observer <n> <public key, 64 hex digits>    (one line per observer, n in [1, 63])
//   operator <n> <public key, 64 hex digits>    (one line per operator, n in [1, kMaxOperators])
//   tag <HMAC-SHA-512-256 of every byte before this line, 64 hex digits>
//   signature <Ed25519 by the mission authority, 128 hex digits>
// The signature covers a domain string, the mission id and every byte
// before the signature line, under the mission file's authority key: the
// team key alone (every robot holds it) cannot make a roster that passes.
// v3 added operators, the version (a roster update replaces a roster of a
// lower version) and the signature; v1 and v2 rosters of earlier builds
// are refused, naming how to make a new one.
constexpr int kMaxOperators = 63;
struct Roster {
  std::array<uint8_t, 16> mission_id{};
  int64_t version = 1;                 // a later roster of the mission has a higher one
  std::map<int, PublicKey> keys;       // robots by id
  std::map<int, PublicKey> observers;  // observers by number n (receiver id -n); never senders
  std::map<int, PublicKey> operators;  // operators by number n: they sign operator commands, nothing else

  const PublicKey* find(int robot) const;
  // Operator n's key; null when it lists none (never listed, or revoked).
  const PublicKey* findOperator(int n) const;
  // The robot (>= 0) or observer receiver id (-n) whose roster key is
  // `key`; false when it lists no such key (an operator's key included).
  bool holderOf(const PublicKey& key, int* id) const;
  // The operator number whose key is `key`; false when none.
  bool operatorOf(const PublicKey& key, int* n) const;
  // The file's text, tagged with team_key for `mission` and signed by the
  // mission authority's secret key (its public key must be mission.authority;
  // throws std::invalid_argument otherwise).
  std::string text(const TeamKey& team_key, const Mission& mission, const RobotKey& authority) const;
  // Refuses (naming the file) anything but the format above (v1 and v2
  // rosters saying how to make a v3 one), a roster of another mission, a
  // tag that does not verify with team_key for mission (another team key,
  // an edited file), a signature that does not verify under
  // mission.authority (made without the authority's key), a repeated id or public key (also across the three
  // roles: a robot or observer key never signs commands), more observers
  // than a packet has room for.
  static bool parse(const std::string& text, const std::string& where, const TeamKey& team_key,
                    const Mission& mission, Roster* roster, std::string* error);
  static bool load(const std::string& path, const TeamKey& team_key, const Mission& mission,
                   Roster* roster, std::string* error);
  static bool generate(const std::string& path, const Roster& roster, const TeamKey& team_key,
                       const Mission& mission, const RobotKey& authority, std::string* error);
};

// What a verifyTeamPacket failure with `reason` means, for messages ("the
// tag does not verify with this mission's key", ...).
std::string senderCheckFailure(RejectReason reason);

class Authenticator {
 public:
  // Derives the mission key: BLAKE2b-256 keyed with the team key over a
  // domain string and the mission id (crypto_generichash). Without a roster
  // it only MACs (durable log configs and chain records): every team packet
  // is refused by verifyTeamPacket (not_in_roster) and cannot be signed.
  Authenticator(const TeamKey& team_key, const Mission& mission);
  // With the mission's roster and the secret keys this process signs with
  // (a robot: its own one; by robot id). Throws std::invalid_argument when
  // the roster is of another mission or a key is not the roster's key of
  // its robot (naming it).
  // Derives the pairwise keys of every own key with every other roster
  // member (observers too); also throws when a packet would need more than
  // kMaxReceivers receiver MACs (robots - 1 + observers).
  // observer_key: an observer's (a ground station's) secret key, the one
  // the roster lists for its observer n: pairwise keys with every roster
  // robot, to check its own entry; it signs nothing. Throws when the roster
  // lists it as no observer (a robot's key: naming the robot).
  Authenticator(const TeamKey& team_key, const Mission& mission, const Roster& roster,
                const std::map<int, RobotKey>& own_keys, const RobotKey* observer_key = nullptr);
  ~Authenticator();  // wipes the mission key and the pairwise keys
  Authenticator(const Authenticator&) = delete;
  Authenticator& operator=(const Authenticator&) = delete;

  const Mission& mission() const { return mission_; }
  bool hasRoster() const { return has_roster_; }
  const Roster& roster() const { return roster_; }
  bool canSignAs(int robot) const { return own_keys_.count(robot) > 0; }
  // The receiver id of the observer key given (observerReceiverId(n)), or
  // kNoReceiver without one.
  int observerId() const { return observer_id_; }
  // Writes the tag into the last kTagBytes of data (size >= kTagBytes).
  void sign(const std::string& channel, uint8_t* data, size_t size) const;
  // Constant-time check of the tag in the last kTagBytes of data.
  bool verify(const std::string& channel, const uint8_t* data, size_t size) const;

  // How a team packet's sender was checked.
  enum class SenderCheck { kReceiverMac, kSignature };

  // The receivers a team packet of `sender` carries MACs for, in id order:
  // the roster's observers (-n) and every roster robot but the sender with
  // a valid public key (empty without a roster or sender key). The encoder
  // lists them in receivers[].
  std::vector<int> receiversOf(int sender) const;
  // The receiver MAC of `receiver` in a team packet of `sender` (ids as the
  // packet names them; size checked): BLAKE2b-128 keyed with k_sender,receiver
  // over both ids and a digest of the packet before its receiver MACs.
  // False (out untouched) when this process holds no secret key of either robot.
  bool receiverMac(const std::string& channel, const uint8_t* data, size_t size, int sender, int receiver,
                   uint8_t out[kReceiverMacBytes]) const;

  // A team packet (robot id at kRobotIdOffset, num_receivers at
  // kReceiverCountOffset, ... signature, receiver MACs, tag; the receivers'
  // ids filled in): signs it with the key of the robot it names, writes
  // every receiver's MAC, then tags it. Throws std::invalid_argument when
  // this process holds no key of that robot, or a listed receiver has no
  // pairwise key with it.
  void signTeamPacket(const std::string& channel, uint8_t* data, size_t size) const;
  // The cheap tag first (kBadMac: outsiders), then verifySender.
  // Reads nothing of the packet but the robot id and the trailer; size must be checked.
  bool verifyTeamPacket(const std::string& channel, const uint8_t* data, size_t size, RejectReason* reason,
                        int receiver = kNoReceiver) const;
  // The second half of verifyTeamPacket alone (the tag already verified),
  // as receiver `receiver` (a robot id, observerId(), or kNoReceiver): a
  // sender that is no roster robot is refused (kNotInRoster; an observer
  // is never a sender); when this process holds receiver's secret key and
  // the packet has an entry for receiver, that entry alone decides
  // (kBadReceiverMac when it does not verify: the signature is not tried);
  // otherwise the Ed25519 signature under the roster's key of the robot
  // the packet names (kBadSignature).
  bool verifySender(const std::string& channel, const uint8_t* data, size_t size, int receiver,
                    RejectReason* reason, SenderCheck* how = nullptr) const;
  // True when verifySender would check the Ed25519 signature although this
  // process shares a pairwise key with the sender (a roster robot) as
  // `receiver`: the packet carries no entry for receiver. Honest packets
  // always carry it, so these are the ones an insider can send to force
  // ~100 us of work each (TeamLink rate-limits them per sender). Reads only
  // the robot id and the receiver list; size must be checked.
  bool lacksExpectedEntry(const uint8_t* data, size_t size, int receiver) const;
  // The signature check of verifySender alone.
  bool verifySignature(const std::string& channel, const uint8_t* data, size_t size,
                       RejectReason* reason) const;

  // The one robot signature, for team packets and for any record a robot
  // vouches for (its durable log's config, checkpoints and end record):
  // Ed25519 with robot's own key over the domain, the mission id, the
  // channel and data[0, signed_bytes), into signature[0, kSignatureBytes).
  // Throws std::invalid_argument when this process holds no key of robot.
  void signAs(int robot, const std::string& channel, const uint8_t* data, size_t signed_bytes,
              uint8_t* signature) const;
  // Checks such a signature under the roster's key of robot (kNotInRoster
  // without a roster or an entry, kBadSignature).
  bool verifySignatureOf(int robot, const std::string& channel, const uint8_t* data, size_t signed_bytes,
                         const uint8_t* signature, RejectReason* reason) const;

 private:
  void mac(const std::string& channel, const uint8_t* data, size_t size, uint8_t* out) const;
  // What a robot signs: domain, mission id, channel, the bytes before the signature.
  void signedMessage(const std::string& channel, const uint8_t* data, size_t signature_offset,
                     std::vector<uint8_t>* out) const;
  // The pairwise key of receivers a and b when this process holds the secret key of either; null otherwise.
  const std::array<uint8_t, 32>* pairKey(int a, int b) const;
  // This process holds the secret key of receiver id `receiver` (an own robot's or the observer's).
  bool holdsKeyOf(int receiver) const { 
    return own_keys_.count(receiver) > 0 || (observer_id_ != kNoReceiver && receiver == observer_id_);
  }
  Mission mission_;
  std::array<uint8_t, TeamKey::kBytes> mission_key_{};
  bool has_roster_ = false;
  Roster roster_;
  std::map<int, RobotKey> own_keys_;
  int observer_id_ = kNoReceiver;
  // k_ij by (own robot or the observer, other roster member).
  std::map<std::pair<int, int>, std::array<uint8_t, 32>> pair_keys_;
};

}  // namespace unik::team
