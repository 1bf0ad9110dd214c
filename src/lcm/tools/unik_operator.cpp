// unik_operator --lcm-url URL --key FILE [--mission FILE] [options] COMMAND
// Sends one operator command to the team (docs/operator.md), signed with the
// mission's key on the team's operator channel. Exit status 0 when sent, 1
// when LCM or the sequence file fails, 2 on bad arguments (nothing sent).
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
    "usage: unik_operator --lcm-url URL --key FILE [--mission FILE] [--sender ID]\n"
    "                     [--sequence-file FILE] [--confidence C] [--team N] [--grid WxH]\n"
    "                     [--channel-prefix P] [--repeat N] COMMAND\n"
    "  COMMAND: pause|resume|abort ROBOT|all    stop or restart robots (abort: for good)\n"
    "           no-go add CELLS                 cells no robot may stand in\n"
    "           no-go clear [CELLS]             those cells (none: every no-go cell) allowed again\n"
    "           confirm|reject CELL             the operator's observation of a likely target\n"
    "  CELLS: cell indices separated by commas or spaces (3,4,17).\n"
    "  --mission      the mission file (default: 'mission' next to the key file)\n"
    "  --sender       operator id in [0, 32767] (default 0); sequences are per sender\n"
    "  --sequence-file  persisted sequence counter (default $HOME/.ros/unik_search/operator_<ID>_sequence)\n"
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
  std::string url, key_file, mission_file, sequence_file, prefix = "UNIK_TEAM";
  int sender = 0, team = 0, repeat = 3;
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
    } else if (arg == "--mission") {
      mission_file = value;
    } else if (arg == "--sequence-file") {
      sequence_file = value;
    } else if (arg == "--channel-prefix") {
      prefix = value;
    } else if (arg == "--sender") {
      if (!parseInt(value, 0, 32767, &sender)) return usage("--sender must be in [0, 32767], got '" + value + "'");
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
  if (prefix.empty() || prefix.size() > 40) return usage("--channel-prefix must have 1 to 40 characters");
  unik::team::OperatorCommand command;
  std::string error;
  if (!unik::team::parseOperatorWords(words, &command, &error)) return usage(error);
  command.sender_id = sender;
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
  if (mission_file.empty()) {
    const size_t slash = key_file.find_last_of('/');
    mission_file = (slash == std::string::npos ? std::string() : key_file.substr(0, slash + 1)) + "mission";
  }
  unik::team::Mission mission;
  if (!unik::team::Mission::load(mission_file, &mission, &error)) return usage("--mission: " + error);
  if (!mission.contains(command.sender_utime)) {
    return usage("mission " + mission.idHex() + " (" + mission_file + ") is not valid now");
  }
  if (sequence_file.empty()) {
    const char* home = std::getenv("HOME");
    sequence_file = std::string(home ? home : "/tmp") + "/.ros/unik_search/operator_" + std::to_string(sender) +
                    "_sequence";
    std::error_code ec;
    std::filesystem::create_directories(std::filesystem::path(sequence_file).parent_path(), ec);
  }

  lcm::LCM lcm(url);
  if (!lcm.good()) {
    std::cerr << "unik_operator: LCM cannot start on " << url << "\n";
    return 1;
  }
  // The persisted start counter of boot_epoch.hpp, without its nonce:
  // 1, 2, 3, ... for this sender, never repeated.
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
  if (!unik::team::encodeOperatorCommand(command, channels.operatorChannel(), auth, &bytes, &error)) {
    return usage(error);
  }
  for (int k = 0; k < repeat; ++k) {
    if (k > 0) std::this_thread::sleep_for(std::chrono::milliseconds(50));
    if (lcm.publish(channels.operatorChannel(), bytes.data(), static_cast<unsigned int>(bytes.size())) != 0) {
      std::cerr << "unik_operator: publishing on " << channels.operatorChannel() << " failed\n";
      return 1;
    }
  }
  std::cout << "sent " << unik::team::describe(command) << " (sender " << sender << ", sequence "
            << command.sequence << ", mission " << mission.idHex() << ") on " << channels.operatorChannel()
            << "\n";
  return 0;
}
