// unik_keygen team FILE | mission FILE [--hours H] [--id HEX]
// Creates the files a team needs (docs/security.md): the long-lived team
// key (64 hex digits, mode 0600) and one mission file per mission (its
// random 128-bit id and time window, mode 0600; not secret, but only its
// owner may change it). Never overwrites a file.
#include <cstdlib>
#include <iostream>
#include <string>

#include "unik_search/lcm/auth.hpp"
#include "unik_search/lcm/team_link.hpp"

namespace {

const char kUsage[] =
    "usage: unik_keygen team FILE\n"
    "       unik_keygen mission FILE [--hours H] [--id HEX]\n"
    "  team     a fresh random team key: 64 hex digits and a newline, mode 0600\n"
    "  mission  a fresh random mission id valid from 1 h before now for H hours\n"
    "           (default 24, at most 8760); --id: 32 hex digits instead of a random id\n";

int usage(const std::string& message) {
  std::cerr << "unik_keygen: " << message << "\n" << kUsage;
  return 2;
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
  if (command != "mission") return usage("unknown command " + command);
  double hours = 24.0;
  std::string id_hex;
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
    } else {
      return usage("unknown option " + arg);
    }
  }
  unik::team::Mission mission = unik::team::Mission::fresh(unik::team::nowMicros(), hours * 3600.0);
  if (!id_hex.empty() && !unik::team::Mission::parseId(id_hex, &mission.id, &error)) return usage("--id: " + error);
  if (!unik::team::Mission::generate(path, mission, &error)) {
    std::cerr << "unik_keygen: " << error << "\n";
    return 1;
  }
  std::cout << "wrote mission " << mission.idHex() << " to " << path << ", valid until utime "
            << mission.not_after_utime << ": give the same file to every robot of this mission\n";
  return 0;
}
