// unik_keygen team FILE | authority FILE | mission FILE --authority FILE.pub [--hours H] [--id HEX]
//           | robot FILE | observer FILE | operator FILE
//           | roster FILE --key TEAM_KEY --mission MISSION --authority-key FILE ID=PUBLIC_KEY_FILE...
//             --operator FILE.pub... [--observer FILE.pub]... [--version K]
// Creates the files a team needs (docs/security.md): the long-lived team
// key (64 hex digits, mode 0600), the mission authority's key pair (kept
// offline: it signs rosters), one mission file per mission (its random
// 128-bit id, time window and authority public key, mode 0600; not
// secret, but only its owner may change it), each robot's own Ed25519 key pair, the ground
// station's observer key pair, each operator's key pair (it signs operator
// commands), and the mission's roster of robot, observer and operator
// public keys, tagged with the team key for the mission and signed by the
// mission authority. Never overwrites a file.
#include <cstdlib>
#include <iostream>
#include <map>
#include <string>

#include "unik_search/lcm/auth.hpp"
#include "unik_search/lcm/team_link.hpp"

namespace {

const char kUsage[] =
    "usage: unik_keygen team FILE\n"
    "       unik_keygen authority FILE\n"
    "       unik_keygen mission FILE --authority AUTHORITY.pub [--hours H] [--id HEX]\n"
    "       unik_keygen robot FILE\n"
    "       unik_keygen observer FILE\n"
    "       unik_keygen operator FILE\n"
    "       unik_keygen roster FILE --key TEAM_KEY --mission MISSION --authority-key AUTHORITY\n"
    "                          ID=PUBLIC_KEY_FILE...\n"
    "                          --operator OPERATOR_PUBLIC_KEY_FILE... [--observer OBSERVER_PUBLIC_KEY_FILE]...\n"
    "                          [--version K]\n"
    "  team     a fresh random team key: 64 hex digits and a newline, mode 0600\n"
    "  authority the mission authority's key pair (FILE secret, mode 0600: keep it offline,\n"
    "           on the machine that makes rosters; FILE.pub for missions): it signs rosters\n"
    "  mission  a fresh random mission id valid from 1 h before now for H hours\n"
    "           (default 24, at most 8760), naming the authority whose signature its\n"
    "           rosters need; --id: 32 hex digits instead of a random id\n"
    "  robot    a robot's own Ed25519 key pair: FILE (secret, mode 0600, stays on the\n"
    "           robot) and FILE.pub (its public key, for the roster)\n"
    "  observer the ground station's key pair (the same files as robot, FILE.pub marked\n"
    "           as an observer's): with it listed, its bridge checks receiver MACs\n"
    "  operator an operator's key pair (FILE secret, mode 0600, stays with the operator;\n"
    "           FILE.pub for the roster): it signs every operator command (unik_operator\n"
    "           --operator-key FILE); robot and observer keys never do\n"
    "  roster   the mission's roster: robot ID -> the public key in PUBLIC_KEY_FILE, one\n"
    "           ID=FILE per robot, observers 1, 2, ... in the order of --observer and\n"
    "           operators 1, 2, ... in the order of --operator (none: every command is\n"
    "           refused), tagged with the team key for the mission and signed with the\n"
    "           mission's authority key (--authority-key); give the same file to\n"
    "           every robot, ground station and operator. --version K (default 1): a later\n"
    "           roster of the mission (an operator revoked: one without it) has a higher K,\n"
    "           and running bridges adopt its operators\n";

int usage(const std::string& message) {
  std::cerr << "unik_keygen: " << message << "\n" << kUsage;
  return 2;
}

int roster(const std::string& path, int argc, char** argv) {
  std::string key_path, mission_path, authority_path, error;
  unik::team::Roster roster;
  for (int i = 3; i < argc; ++i) {
    const std::string arg = argv[i];
    if (arg == "--key" || arg == "--mission" || arg == "--authority-key") {
      if (i + 1 >= argc) return usage("option " + arg + " needs a value");
      (arg == "--key" ? key_path : arg == "--mission" ? mission_path : authority_path) = argv[++i];
      continue;
    }
    if (arg == "--version") {
      char* end = nullptr;
      const std::string value = i + 1 < argc ? argv[++i] : "";
      roster.version = std::strtoll(value.c_str(), &end, 10);
      if (value.empty() || *end != '\0' || roster.version < 1) {
        return usage("--version must be an integer >= 1, got '" + value + "'");
      }
      continue;
    }
    if (arg == "--observer" || arg == "--operator") {
      const bool observer = arg == "--observer";
      if (i + 1 >= argc) return usage("option " + arg + " needs " + (observer ? "an observer's" : "an operator's") + " FILE.pub");
      unik::team::PublicKey key{};
      if (!unik::team::RobotKey::loadPublic(argv[++i], &key, &error,
                                            observer ? unik::team::KeyRole::kObserver : unik::team::KeyRole::kOperator)) {
        std::cerr << "unik_keygen: " << error << "\n";
        return 1;
      }
      std::map<int, unik::team::PublicKey>& role = observer ? roster.observers : roster.operators;
      role[static_cast<int>(role.size()) + 1] = key;
      continue;
    }
    const size_t eq = arg.find('=');
    char* end = nullptr;
    const long id = eq == std::string::npos ? -1 : std::strtol(arg.c_str(), &end, 10);
    if (eq == std::string::npos || end != arg.c_str() + eq || eq == 0 || id < 0 || id > 32767) {
      return usage("roster entries are ID=PUBLIC_KEY_FILE with ID in [0, 32767], got '" + arg + "'");
    }
    unik::team::PublicKey key{};
    if (!unik::team::RobotKey::loadPublic(arg.substr(eq + 1), &key, &error)) {
      std::cerr << "unik_keygen: " << error << "\n";
      return 1;
    }
    if (!roster.keys.emplace(static_cast<int>(id), key).second) return usage("robot " + std::to_string(id) + " given twice");
  }
  if (key_path.empty() || mission_path.empty() || authority_path.empty()) {
    return usage("roster needs --key TEAM_KEY, --mission MISSION and --authority-key AUTHORITY (the mission "
                 "authority's secret key: unik_keygen authority FILE)");
  }
  if (roster.keys.empty()) return usage("roster needs at least one ID=PUBLIC_KEY_FILE");
  unik::team::TeamKey key;
  unik::team::Mission mission;
  unik::team::RobotKey authority;
  if (!unik::team::TeamKey::load(key_path, &key, &error) || !unik::team::Mission::load(mission_path, &mission, &error) ||
      !unik::team::RobotKey::load(authority_path, &authority, &error, unik::team::KeyRole::kAuthority)) {
    std::cerr << "unik_keygen: " << error << "\n";
    return 1;
  }
  if (authority.publicKey() != mission.authority) {
    std::cerr << "unik_keygen: --authority-key " << authority_path << " is not the authority mission "
              << mission_path << " names (robots would refuse the roster)\n";
    return 1;
  }
  // parse() refuses a public key listed twice: check before writing.
  unik::team::Roster check;
  if (!unik::team::Roster::parse(roster.text(key, mission, authority), path, key, mission, &check, &error) ||
      !unik::team::Roster::generate(path, roster, key, mission, authority, &error)) {
    std::cerr << "unik_keygen: " << error << "\n";
    return 1;
  }
  std::cout << "wrote the roster of mission " << mission.idHex() << " (" << roster.keys.size() << " robots";
  const size_t observers = roster.observers.size(), operators = roster.operators.size();
  if (observers > 0) std::cout << ", " << observers << (observers == 1 ? " observer" : " observers");
  std::cout << ", " << operators << (operators == 1 ? " operator" : " operators") << ", version " << roster.version
            << ") to " << path << ": give the same file to every robot"
            << (observers > 0 ? ", ground station" : "") << " and operator of this mission\n";
  if (operators == 0) std::cerr << "unik_keygen: warning: no --operator: the robots refuse every operator command\n";
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  if (argc >= 2 && (std::string(argv[1]) == "--help" || std::string(argv[1]) == "-h")) {
    std::cout << kUsage;
    return 0;
  }
  if (argc < 3) return usage("a command and a FILE are required");
  const std::string command = argv[1];
  const std::string path = argv[2];
  std::string error;
  if (command == "team") {
    if (argc != 3) return usage("team takes exactly one FILE");
    if (!unik::team::TeamKey::generate(path, &error)) {
      std::cerr << "unik_keygen: " << error << "\n";
      return 1;
    }
    std::cout << "wrote team key " << path << " (mode 0600): copy it to every robot over a secure channel\n";
    return 0;
  }
  if (command == "authority") {
    if (argc != 3) return usage("authority takes exactly one FILE");
    if (!unik::team::RobotKey::generate(path, path + ".pub", &error, unik::team::KeyRole::kAuthority)) {
      std::cerr << "unik_keygen: " << error << "\n";
      return 1;
    }
    std::cout << "wrote the mission authority key " << path << " (mode 0600: keep it offline, it signs rosters) "
              << "and its public key " << path << ".pub (for: unik_keygen mission FILE --authority)\n";
    return 0;
  }
  if (command == "robot" || command == "observer" || command == "operator") {
    const bool robot = command == "robot", observer = command == "observer";
    if (argc != 3) return usage(command + " takes exactly one FILE");
    if (!unik::team::RobotKey::generate(path, path + ".pub", &error,
                                        robot      ? unik::team::KeyRole::kRobot
                                        : observer ? unik::team::KeyRole::kObserver
                                                   : unik::team::KeyRole::kOperator)) {
      std::cerr << "unik_keygen: " << error << "\n";
      return 1;
    }
    std::cout << "wrote " << command << " key " << path << " (mode 0600, keep it "
              << (robot ? "on its robot" : observer ? "on its ground station" : "with its operator only")
              << ") and its public key " << path
              << (robot ? ".pub (for: unik_keygen roster)\n"
                        : observer ? ".pub (for: unik_keygen roster ... --observer)\n"
                                   : ".pub (for: unik_keygen roster ... --operator)\n");
    return 0;
  }
  if (command == "roster") return roster(path, argc, argv);
  if (command != "mission") return usage("unknown command " + command);
  double hours = 24.0;
  std::string id_hex, authority_pub;
  for (int i = 3; i < argc; ++i) {
    const std::string arg = argv[i];
    if (i + 1 >= argc) return usage("option " + arg + " needs a value");
    const std::string value = argv[++i];
    if (arg == "--hours") {
      char* end = nullptr;
      hours = std::strtod(value.c_str(), &end);
      if (end == value.c_str() || *end != '\0' || !(hours > 0.0) || hours > 8760.0) {
        return usage("--hours must be in (0, 8760], got '" + value + "'");
      }
    } else if (arg == "--id") {
      id_hex = value;
    } else if (arg == "--authority") {
      authority_pub = value;
    } else {
      return usage("unknown option " + arg);
    }
  }
  if (authority_pub.empty()) {
    return usage("mission needs --authority AUTHORITY.pub (the mission authority's public key: "
                 "unik_keygen authority FILE)");
  }
  unik::team::PublicKey authority{};
  if (!unik::team::RobotKey::loadPublic(authority_pub, &authority, &error, unik::team::KeyRole::kAuthority)) {
    std::cerr << "unik_keygen: " << error << "\n";
    return 1;
  }
  unik::team::Mission mission = unik::team::Mission::fresh(unik::team::nowMicros(), hours * 3600.0, authority);
  if (!id_hex.empty() && !unik::team::Mission::parseId(id_hex, &mission.id, &error)) return usage("--id: " + error);
  if (!unik::team::Mission::generate(path, mission, &error)) {
    std::cerr << "unik_keygen: " << error << "\n";
    return 1;
  }
  std::cout << "wrote mission " << mission.idHex() << " to " << path << ", valid until utime "
            << mission.not_after_utime << ": give the same file to every robot of this mission\n";
  return 0;
}
