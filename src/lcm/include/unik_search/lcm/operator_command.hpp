#pragma once
// Operator commands (lcmtypes/unik_operator_command_t.lcm): what they mean,
// how the command line spells them, their content checks and their signed
// encoding: every command is signed by an operator's own Ed25519 key, the
// one the mission's roster lists as operator n (sender_id), and tagged with
// the mission key; robots check both, so neither a robot, the ground
// station's observer nor anyone holding only the team key can make or
// rename one. TeamLink receives, orders and re-sends them; docs/operator.md.
#include <cstdint>
#include <string>
#include <vector>

#include "unik_search/core/grid.hpp"
#include "unik_search/lcm/auth.hpp"
#include "unik_search/lcm/conversions.hpp"
#include "unik_search/lcm/packet.hpp"

namespace unik_lcm {
class operator_command_t;
}  // namespace unik_lcm

namespace unik::team {


struct OperatorCommand {
  // The values of operator_command_t's command field.
  enum class Kind { kPause = 1, kResume = 2, kAbort = 3, kNoGoAdd = 4, kNoGoClear = 5, kConfirm = 6, kReject = 7 };
  static constexpr int kAllRobots = -1;

  Kind kind = Kind::kPause;
  int sender_id = 1;         // the roster's operator number, in [1, kMaxOperators]
  int64_t sequence = 0;      // per operator, increasing, in [1, kMaxOperatorSequence]
  int64_t sender_utime = 0;  // [us since 1970]
  int robot_id = kAllRobots;  // pause/resume/abort: a robot or kAllRobots; others: kAllRobots
  double confidence = 0.0;   // confirm/reject: in (0.5, kMaxOperatorConfidence]
  std::vector<int> cells;    // see operator_command_t
};

constexpr int64_t kMaxOperatorSequence = (int64_t{1} << 40) - 1;

// "pause", "resume", "abort", "no-go add", "no-go clear", "confirm", "reject".
const char* toString(OperatorCommand::Kind kind);
// "pause robot 1", "no-go add 3 4", "reject 17 (confidence 0.99)".
std::string describe(const OperatorCommand& command);

// The command line's words (unik_operator, field_test --operator-script):
//   pause|resume|abort ROBOT|all
//   no-go add CELLS | no-go clear [CELLS]
//   confirm|reject CELL
// CELLS: cell indices separated by commas or spaces ("3,4 5"). Fills kind,
// robot_id and cells (sender, sequence, time and confidence are the
// caller's). False with a message naming the bad word.
bool parseOperatorWords(const std::vector<std::string>& words, OperatorCommand* out, std::string* error);

// Content checks against the team and the grid, the first that fails:
// unknown_command, bad_sequence (< 1, or sender_id outside [1, kMaxOperators]), unknown_robot
// (not in [0, team_size) nor all; a cell command for one robot), bad_cells
// (a count the kind does not allow, a cell twice), cell_off_grid,
// bad_confidence. True when none does.
bool checkOperatorCommand(const OperatorCommand& command, const GridGeometry& grid, int team_size,
                          RejectReason* reason, std::string* detail);

// The operator observation a confirm or reject becomes in robot_id's
// estimator (core operatorObservation), with the identity it is integrated,
// logged and replayed under: the robot's own id, boot epoch
// kOperatorBootEpoch (sensing nodes stamp their start time [us] or 0, never
// 1) and sequence sender_id * 2^40 + sequence; sender_utime as sent.
constexpr int64_t kOperatorBootEpoch = 1;
TeamMeasurement operatorObservationFor(const OperatorCommand& confirm_or_reject, int robot_id);

// Field copies (the content is checked by checkOperatorCommand). fromLcm
// fails on a command value outside PAUSE..REJECT (unknown_command).
void toLcm(const OperatorCommand& in, unik_lcm::operator_command_t* out);
bool fromLcm(const unik_lcm::operator_command_t& in, OperatorCommand* out, std::string* error);
// Encodes on `channel` under auth's mission, signs with operator_key (the
// key the roster lists for operator in.sender_id) and tags with the mission
// key; fails when the command has more cells than a packet carries.
bool encodeOperatorCommand(const OperatorCommand& in, const std::string& channel, const Authenticator& auth,
                           const RobotKey& operator_key, std::vector<uint8_t>* bytes, std::string* error);
// The operator signature of a checked operator command packet (size at
// least minPacketSize): Ed25519 under operator_public over a domain string,
// mission_id (16 bytes), the channel and every byte before the signature.
// A robot's or the observer's key never verifies: the roster lists
// operators' keys apart and refuses a key in two roles.
bool verifyOperatorSignature(const PublicKey& operator_public, const uint8_t* mission_id,
                             const std::string& channel, const uint8_t* data, size_t size);
// The operator number a checked operator command packet names (sender_id).
int operatorCommandSender(const uint8_t* data);

}  // namespace unik::team
