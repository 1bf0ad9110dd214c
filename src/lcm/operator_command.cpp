#include "unik_search/lcm/operator_command.hpp"

#include <algorithm>
#include <cerrno>
#include <cstdlib>
#include <limits>
#include <set>
#include <sstream>

#include <sodium.h>
#include <unik_lcm/operator_command_t.hpp>

#include "unik_search/core/measurement.hpp"
#include "unik_search/core/operator_observation.hpp"
#include "unik_search/lcm/auth.hpp"

namespace unik::team {

using Kind = OperatorCommand::Kind;

const char* toString(Kind kind) {
  switch (kind) {
    case Kind::kPause: return "pause";
    case Kind::kResume: return "resume";
    case Kind::kAbort: return "abort";
    case Kind::kNoGoAdd: return "no-go add";
    case Kind::kNoGoClear: return "no-go clear";
    case Kind::kConfirm: return "confirm";
    case Kind::kReject: return "reject";
  }
  return "unknown";
}

namespace {

bool isRobotCommand(Kind kind) { return kind == Kind::kPause || kind == Kind::kResume || kind == Kind::kAbort; }

bool fail(RejectReason why, std::string text, RejectReason* reason, std::string* detail) {
  if (reason) *reason = why;
  if (detail) *detail = std::move(text);
  return false;
}

// A non-negative decimal integer that fits int; false otherwise.
bool parseIndex(const std::string& text, int* out) {
  if (text.empty() || text.size() > 9 || !std::all_of(text.begin(), text.end(), ::isdigit)) return false;
  *out = std::stoi(text);
  return true;
}

}  // namespace

std::string describe(const OperatorCommand& c) {
  std::ostringstream s;
  s << toString(c.kind);
  if (isRobotCommand(c.kind)) {
    if (c.robot_id == OperatorCommand::kAllRobots) {
      s << " all";
    } else {
      s << " robot " << c.robot_id;
    }
  }
  for (int cell : c.cells) s << ' ' << cell;
  if (c.kind == Kind::kConfirm || c.kind == Kind::kReject) s << " (confidence " << c.confidence << ")";
  return s.str();
}

bool parseOperatorWords(const std::vector<std::string>& words, OperatorCommand* out, std::string* error) {
  const std::string usage =
      "expected pause|resume|abort ROBOT|all, no-go add CELLS, no-go clear [CELLS] or confirm|reject CELL";
  if (words.empty()) {
    *error = "no command: " + usage;
    return false;
  }
  OperatorCommand c;
  size_t next = 1;
  const std::string& verb = words[0];
  if (verb == "pause" || verb == "resume" || verb == "abort") {
    c.kind = verb == "pause" ? Kind::kPause : verb == "resume" ? Kind::kResume : Kind::kAbort;
    if (words.size() != 2) {
      *error = verb + " takes one ROBOT id or 'all'";
      return false;
    }
    if (words[1] == "all") {
      c.robot_id = OperatorCommand::kAllRobots;
    } else if (!parseIndex(words[1], &c.robot_id)) {
      *error = verb + ": robot '" + words[1] + "' is neither a robot id (0, 1, ...) nor 'all'";
      return false;
    }
    *out = c;
    return true;
  }
  if (verb == "no-go") {
    if (words.size() < 2 || (words[1] != "add" && words[1] != "clear")) {
      *error = "no-go takes 'add CELLS' or 'clear [CELLS]'";
      return false;
    }
    c.kind = words[1] == "add" ? Kind::kNoGoAdd : Kind::kNoGoClear;
    next = 2;
  } else if (verb == "confirm" || verb == "reject") {
    c.kind = verb == "confirm" ? Kind::kConfirm : Kind::kReject;
  } else {
    *error = "unknown command '" + verb + "': " + usage;
    return false;
  }
  for (size_t i = next; i < words.size(); ++i) {
    std::string item;
    std::istringstream list(words[i]);
    while (std::getline(list, item, ',')) {
      if (item.empty()) continue;
      int cell = 0;
      if (!parseIndex(item, &cell)) {
        *error = std::string(toString(c.kind)) + ": cell '" + item + "' is not a cell index (0, 1, ...)";
        return false;
      }
      c.cells.push_back(cell);
    }
  }
  if (c.kind == Kind::kNoGoAdd && c.cells.empty()) {
    *error = "no-go add needs at least one cell";
    return false;
  }
  if ((c.kind == Kind::kConfirm || c.kind == Kind::kReject) && c.cells.size() != 1) {
    *error = verb + " takes exactly one CELL";
    return false;
  }
  *out = c;
  return true;
}

bool checkOperatorCommand(const OperatorCommand& c, const GridGeometry& grid, int team_size,
                          RejectReason* reason, std::string* detail) {
  if (static_cast<int>(c.kind) < static_cast<int>(Kind::kPause) ||
      static_cast<int>(c.kind) > static_cast<int>(Kind::kReject)) {
    return fail(RejectReason::kUnknownCommand, "command " + std::to_string(static_cast<int>(c.kind)), reason,
                detail);
  }
  if (c.sequence < 1 || c.sequence > kMaxOperatorSequence || c.sender_id < 1 || c.sender_id > kMaxOperators) {
    return fail(RejectReason::kBadSequence,
                "operator " + std::to_string(c.sender_id) + " sequence " + std::to_string(c.sequence) +
                    " (sequences are in [1, 2^40), operators in [1, " + std::to_string(kMaxOperators) + "])",
                reason, detail);
  }
  if (c.robot_id != OperatorCommand::kAllRobots && (c.robot_id < 0 || c.robot_id >= team_size)) {
    return fail(RejectReason::kUnknownRobot,
                "robot " + std::to_string(c.robot_id) + " is not in the team of " + std::to_string(team_size),
                reason, detail);
  }
  if (!isRobotCommand(c.kind) && c.robot_id != OperatorCommand::kAllRobots) {
    return fail(RejectReason::kUnknownRobot,
                std::string(toString(c.kind)) + " is for the whole team, not robot " + std::to_string(c.robot_id),
                reason, detail);
  }
  const size_t n = c.cells.size();
  const bool count_ok = isRobotCommand(c.kind)  ? n == 0
                        : c.kind == Kind::kNoGoAdd ? n >= 1
                        : c.kind == Kind::kNoGoClear ? true
                                                     : n == 1;
  if (!count_ok || n > static_cast<size_t>(unik_lcm::operator_command_t::MAX_CELLS)) {
    return fail(RejectReason::kBadCells,
                std::string(toString(c.kind)) + " with " + std::to_string(n) + " cells", reason, detail);
  }
  std::set<int> seen;
  for (int cell : c.cells) {
    if (!grid.containsIndex(cell)) {
      return fail(RejectReason::kCellOffGrid,
                  "cell " + std::to_string(cell) + " is off the " + std::to_string(grid.width) + "x" +
                      std::to_string(grid.height) + " grid",
                  reason, detail);
    }
    if (!seen.insert(cell).second) {
      return fail(RejectReason::kBadCells, "cell " + std::to_string(cell) + " appears twice", reason, detail);
    }
  }
  if ((c.kind == Kind::kConfirm || c.kind == Kind::kReject) && !validOperatorConfidence(c.confidence)) {
    return fail(RejectReason::kBadConfidence,
                "confidence " + std::to_string(c.confidence) + " is outside (0.5, " +
                    std::to_string(kMaxOperatorConfidence) + "]",
                reason, detail);
  }
  return true;
}

TeamMeasurement operatorObservationFor(const OperatorCommand& c, int robot_id) {
  const uint64_t sequence = (static_cast<uint64_t>(c.sender_id) << 40) | static_cast<uint64_t>(c.sequence);
  return TeamMeasurement{operatorObservation(robot_id, sequence, c.cells.at(0), c.kind == Kind::kConfirm, c.confidence),
                         kOperatorBootEpoch, c.sender_utime};
}

void toLcm(const OperatorCommand& in, unik_lcm::operator_command_t* out) {
  out->version = unik_lcm::operator_command_t::VERSION;
  out->sender_id = static_cast<int16_t>(in.sender_id);
  out->sequence = in.sequence;
  out->sender_utime = in.sender_utime;
  out->command = static_cast<int8_t>(in.kind);
  out->robot_id = static_cast<int16_t>(in.robot_id);
  out->confidence = in.confidence;
  out->cells.assign(in.cells.begin(), in.cells.end());
  out->num_cells = static_cast<int16_t>(out->cells.size());
}

bool fromLcm(const unik_lcm::operator_command_t& in, OperatorCommand* out, std::string* error) {
  if (in.command < static_cast<int>(Kind::kPause) || in.command > static_cast<int>(Kind::kReject)) {
    *error = "command " + std::to_string(in.command) + " is not one of 1..7";
    return false;
  }
  out->kind = static_cast<Kind>(in.command);
  out->sender_id = in.sender_id;
  out->sequence = in.sequence;
  out->sender_utime = in.sender_utime;
  out->robot_id = in.robot_id;
  out->confidence = in.confidence;
  out->cells.assign(in.cells.begin(), in.cells.end());
  return true;
}

namespace {
constexpr char kOperatorSignatureDomain[] = "unik_search.operator_signature.v1";

// What an operator signs: domain (with its NUL), mission id, channel (with
// its NUL), the bytes before the signature.
std::vector<uint8_t> operatorSignedMessage(const uint8_t* mission_id, const std::string& channel,
                                           const uint8_t* data, size_t signature_offset) {
  std::vector<uint8_t> message(kOperatorSignatureDomain, kOperatorSignatureDomain + sizeof kOperatorSignatureDomain);
  message.insert(message.end(), mission_id, mission_id + Mission::kIdBytes);
  message.insert(message.end(), channel.c_str(), channel.c_str() + channel.size() + 1);
  message.insert(message.end(), data, data + signature_offset);
  return message;
}
}  // namespace

int operatorCommandSender(const uint8_t* data) { return packetRobotId(data); }

bool verifyOperatorSignature(const PublicKey& operator_public, const uint8_t* mission_id, const std::string& channel,
                             const uint8_t* data, size_t size) {
  if (size < kSignatureBytes + kTagBytes) return false;
  const size_t signature = size - kTagBytes - kSignatureBytes;
  const std::vector<uint8_t> message = operatorSignedMessage(mission_id, channel, data, signature);
  return crypto_sign_verify_detached(data + signature, message.data(), message.size(), operator_public.data()) == 0;
}

bool encodeOperatorCommand(const OperatorCommand& in, const std::string& channel, const Authenticator& auth,
                           const RobotKey& operator_key, std::vector<uint8_t>* bytes, std::string* error) {
  if (in.cells.size() > static_cast<size_t>(unik_lcm::operator_command_t::MAX_CELLS)) {
    *error = std::to_string(in.cells.size()) + " cells do not fit one command (at most " +
             std::to_string(unik_lcm::operator_command_t::MAX_CELLS) + ")";
    return false;
  }
  if (in.sender_id < 0 || in.sender_id > std::numeric_limits<int16_t>::max() ||
      in.robot_id < std::numeric_limits<int16_t>::min() || in.robot_id > std::numeric_limits<int16_t>::max()) {
    *error = "operator or robot id does not fit int16";
    return false;
  }
  unik_lcm::operator_command_t msg{};
  toLcm(in, &msg);
  std::copy(auth.mission().id.begin(), auth.mission().id.end(), std::begin(msg.mission_id));
  bytes->assign(static_cast<size_t>(msg.getEncodedSize()), 0);
  msg.encode(bytes->data(), 0, static_cast<int>(bytes->size()));
  const size_t signature = bytes->size() - kTagBytes - kSignatureBytes;
  const std::vector<uint8_t> message = operatorSignedMessage(auth.mission().id.data(), channel, bytes->data(), signature);
  operator_key.sign(message.data(), message.size(), bytes->data() + signature);
  auth.sign(channel, bytes->data(), bytes->size());
  return true;
}

}  // namespace unik::team
