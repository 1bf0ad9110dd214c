// unik_operator --lcm-url URL --key FILE --operator-key FILE [--mission FILE] [--roster FILE] [options] COMMAND
// Sends one operator command to the team (docs/operator.md) on the team's
// operator channel, signed by the operator's own key (the roster's operator
// n) and tagged with the mission key (--key: the team key). Exit status 0
// when sent, 1 when LCM or the sequence file fails, 2 on bad arguments
// (nothing sent).
#include <chrono>
#include <cstdlib>
#include <filesystem>
#include <iostream>
#include <string>
#include <thread>
#include <vector>

#include <lcm/lcm-cpp.hpp>

#include "unik_search/core/grid.hpp"
#include "unik_search/core/operator_observation.hpp"
#include "unik_search/lcm/auth.hpp"
#include "unik_search/lcm/boot_epoch.hpp"
#include "unik_search/lcm/operator_command.hpp"
#include "unik_search/lcm/team_link.hpp"

namespace {

const char kUsage[] =
    "usage: unik_operator --lcm-url URL --key FILE --operator-key FILE [--mission FILE] [--roster FILE]\n"
    "                     [--sequence-file FILE] [--next-sequence N] [--confidence C] [--team N]\n"
    "                     [--grid WxH] [--channel-prefix P] [--repeat N] COMMAND\n"
    "  COMMAND: pause|resume|abort ROBOT|all    stop or restart robots (abort: for good)\n"
    "           no-go add CELLS                 cells no robot may stand in\n"
    "           no-go clear [CELLS]             those cells (none: every no-go cell) allowed again\n"
    "           confirm|reject CELL             the operator's observation of a likely target\n"
    "  CELLS: cell indices separated by commas or spaces (3,4,17).\n"
    "  --key          the team key (the mission-key tag every team packet carries)\n"
    "  --operator-key this operator's own secret key (unik_keygen operator FILE): it signs the command;\n"
    "                 the roster lists its FILE.pub as operator N, the number the command is sent under\n"
    "  --mission      the mission file (default: 'mission' next to the key file)\n"
    "  --roster       the mission's roster (default: 'roster' next to the key file)\n"
    "  --sequence-file  persisted sequence counter (default $HOME/.ros/unik_search/operator_<N>_sequence)\n"
    "  --next-sequence  a lost or new sequence file: send this sequence (one past the last the robots\n"
    "                 accepted: their diagnostics 'operator sequences'), and continue from it\n"
    "  --confidence   confirm/reject: the stated confidence, in (0.5, 0.9999] (default 0.99)\n"
    "  --team, --grid when given, robot ids and cells are checked here too (else only by the robots)\n"
    "  --repeat       copies sent, 50 ms apart (default 3; robots apply one)\n"
    "Exit status: 0 sent, 1 LCM or sequence file failed, 2 bad arguments (nothing sent).\n";

int usage(const std::string& message) {
  std::cerr << "unik_operator: " << message << "\n" << kUsage;
  return 2;
}

bool parseInt(const std::string& text, long lo, long hi, int* out) {
  char* end = nullptr;
  const long v = std::strtol(text.c_str(), &end, 10);
  if (text.empty() || *end != '\0' || v < lo || v > hi) return false;
  *out = static_cast<int>(v);
  return true;
}

}  // namespace

int main(int argc, char** argv) {
  std::string url, key_file, operator_key_file, mission_file, roster_file, sequence_file, prefix = "UNIK_TEAM";
  int team = 0, repeat = 3;
  long long next_sequence = 0;
  double confidence = 0.99;
  unik::GridGeometry grid;
  bool have_grid = false;
  std::vector<std::string> words;
  for (int i = 1; i < argc; ++i) {
    const std::string arg = argv[i];
    if (arg == "--help" || arg == "-h") {
      std::cout << kUsage;
      return 0;
    }
    if (arg.rfind("--", 0) != 0) {
      words.assign(argv + i, argv + argc);
      break;
    }
    if (i + 1 >= argc) return usage("option " + arg + " needs a value");
    const std::string value = argv[++i];
    if (arg == "--lcm-url") {
      url = value;
    } else if (arg == "--key") {
      key_file = value;
    } else if (arg == "--operator-key") {
      operator_key_file = value;
    } else if (arg == "--mission") {
      mission_file = value;
    } else if (arg == "--roster") {
      roster_file = value;
    } else if (arg == "--next-sequence") {
      char* end = nullptr;
      next_sequence = std::strtoll(value.c_str(), &end, 10);
      if (value.empty() || *end != '\0' || next_sequence < 1 || next_sequence > unik::team::kMaxOperatorSequence) {
        return usage("--next-sequence must be in [1, 2^40), got '" + value + "'");
      }
    } else if (arg == "--sequence-file") {
      sequence_file = value;
    } else if (arg == "--channel-prefix") {
      prefix = value;
    } else if (arg == "--sender") {
      return usage("--sender is gone: a command goes out under the roster's operator number of --operator-key "
                   "(make one: scripts/run unik_keygen operator FILE, and list FILE.pub in the roster with "
                   "unik_keygen roster ... --operator FILE.pub)");
    } else if (arg == "--team") {
      if (!parseInt(value, 1, 1024, &team)) return usage("--team must be in [1, 1024], got '" + value + "'");
    } else if (arg == "--repeat") {
      if (!parseInt(value, 1, 100, &repeat)) return usage("--repeat must be in [1, 100], got '" + value + "'");
    } else if (arg == "--confidence") {
      char* end = nullptr;
      confidence = std::strtod(value.c_str(), &end);
      if (value.empty() || *end != '\0' || !unik::validOperatorConfidence(confidence)) {
        return usage("--confidence must be in (0.5, 0.9999], got '" + value + "'");
      }
    } else if (arg == "--grid") {
      const size_t x = value.find('x');
      if (x == std::string::npos || !parseInt(value.substr(0, x), 1, 100000, &grid.width) ||
          !parseInt(value.substr(x + 1), 1, 100000, &grid.height)) {
        return usage("--grid must be WxH (e.g. 16x16), got '" + value + "'");
      }
      have_grid = true;
    } else {
      return usage("unknown option " + arg);
    }
  }
  if (url.empty()) return usage("--lcm-url is required");
  if (url.find("://") == std::string::npos) return usage("--lcm-url '" + url + "' is not an LCM URL");
  if (key_file.empty()) return usage("--key is required");
  if (operator_key_file.empty()) {
    return usage("--operator-key is required: commands are signed by the operator's own key (make one: "
                 "scripts/run unik_keygen operator FILE, and list FILE.pub in the roster with unik_keygen roster "
                 "... --operator FILE.pub)");
  }
  if (prefix.empty() || prefix.size() > 40) return usage("--channel-prefix must have 1 to 40 characters");
  unik::team::OperatorCommand command;
  std::string error;
  if (!unik::team::parseOperatorWords(words, &command, &error)) return usage(error);
  command.confidence = confidence;
  command.sequence = 1;  // checked below with the real one
  command.sender_utime = unik::team::nowMicros();
  if (team > 0 || have_grid) {
    // Without --team every robot id passes here; without --grid every cell.
    unik::GridGeometry check_grid = have_grid ? grid : unik::GridGeometry{1 << 15, 1 << 15};
    unik::team::RejectReason reason;
    if (!unik::team::checkOperatorCommand(command, check_grid, team > 0 ? team : 32767, &reason, &error)) {
      return usage(std::string(unik::team::toString(reason)) + ": " + error);
    }
  }
  unik::team::TeamKey key;
  if (!unik::team::TeamKey::load(key_file, &key, &error)) return usage("--key: " + error);
  // Defaults: the mission and roster files next to the team key file.
  const size_t slash = key_file.find_last_of('/');
  const std::string key_dir = slash == std::string::npos ? std::string() : key_file.substr(0, slash + 1);
  if (mission_file.empty()) mission_file = key_dir + "mission";
  unik::team::Mission mission;
  if (!unik::team::Mission::load(mission_file, &mission, &error)) return usage("--mission: " + error);
  if (!mission.contains(command.sender_utime)) {
    return usage("mission " + mission.idHex() + " (" + mission_file + ") is not valid now");
  }
  if (roster_file.empty()) roster_file = key_dir + "roster";
  unik::team::Roster roster;
  if (!unik::team::Roster::load(roster_file, key, mission, &roster, &error)) return usage("--roster: " + error);
  unik::team::RobotKey operator_key;
  if (!unik::team::RobotKey::load(operator_key_file, &operator_key, &error, unik::team::KeyRole::kOperator)) {
    return usage("--operator-key: " + error);
  }
  if (!roster.operatorOf(operator_key.publicKey(), &command.sender_id)) {
    int holder = 0;
    const bool other_role = roster.holderOf(operator_key.publicKey(), &holder);
    return usage("--operator-key " + operator_key_file + " is not an operator key of roster " + roster_file +
                 " version " + std::to_string(roster.version) +
                 (other_role ? std::string(" (it is ") + (holder >= 0 ? "robot " + std::to_string(holder)
                                                                      : "observer " + std::to_string(-holder)) +
                                   "'s key: robot and observer keys never sign commands)"
                             : " (never listed, or revoked: list its .pub with unik_keygen roster ... --operator)"));
  }
  const int sender = command.sender_id;
  if (sequence_file.empty()) {
    const char* home = std::getenv("HOME");
    if (!home || !*home) return usage("$HOME is not set: give --sequence-file (no default outside $HOME)");
    sequence_file = std::string(home) + "/.ros/unik_search/operator_" + std::to_string(sender) + "_sequence";
    std::error_code ec;
    std::filesystem::create_directories(std::filesystem::path(sequence_file).parent_path(), ec);
  }

  if (next_sequence > 0) {
    // A lost (or new) file: continue from the sequence given, never back.
    int64_t counter = 0;
    if (!unik::team::readBootCounter(sequence_file, &counter, &error)) {
      std::cerr << "unik_operator: --sequence-file: " << error << "\n";
      return 1;
    }
    if (counter >= next_sequence) {
      return usage("--next-sequence " + std::to_string(next_sequence) + ": " + sequence_file +
                   " already went up to " + std::to_string(counter) + " (the robots would refuse it as replayed)");
    }
  }
  lcm::LCM lcm(url);
  if (!lcm.good()) {
    std::cerr << "unik_operator: LCM cannot start on " << url << "\n";
    return 1;
  }
  if (next_sequence > 0 && !unik::team::writeBootCounter(sequence_file, next_sequence - 1, &error)) {
    std::cerr << "unik_operator: --sequence-file: " << error << "\n";
    return 1;
  }
  // The persisted start counter of boot_epoch.hpp, without its nonce:
  // 1, 2, 3, ... for this operator, never repeated.
  int64_t epoch = 0;
  if (!unik::team::nextBootEpoch(sequence_file, &epoch, &error)) {
    std::cerr << "unik_operator: --sequence-file: " << error << "\n";
    return 1;
  }
  command.sequence = epoch >> unik::team::kBootNonceBits;
  const unik::team::Authenticator auth(key, mission);
  unik::team::TeamLinkParams channels;
  channels.channel_prefix = prefix;
  std::vector<uint8_t> bytes;
  if (!unik::team::encodeOperatorCommand(command, channels.operatorChannel(), auth, operator_key, &bytes, &error)) {
    return usage(error);
  }
  for (int k = 0; k < repeat; ++k) {
    if (k > 0) std::this_thread::sleep_for(std::chrono::milliseconds(50));
    if (lcm.publish(channels.operatorChannel(), bytes.data(), static_cast<unsigned int>(bytes.size())) != 0) {
      std::cerr << "unik_operator: publishing on " << channels.operatorChannel() << " failed\n";
      return 1;
    }
  }
  std::cout << "sent " << unik::team::describe(command) << " (operator " << sender << ", sequence "
            << command.sequence << ", mission " << mission.idHex() << ") on " << channels.operatorChannel()
            << "\n";
  return 0;
}
