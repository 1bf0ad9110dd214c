#include "unik_search/lcm/ros/bridge_params.hpp"

#include <cstdlib>

#include <unik_lcm/measurement_t.hpp>

#include "unik_search/core/action.hpp"
#include "unik_search/lcm/boot_epoch.hpp"

namespace unik::node {

namespace {

void readCapacity(ParamReader& reader, const std::string& key, int* value) {
  reader.get(key, value);
  reader.checkRange(key, *value, 1, 100000000);
}

}  // namespace

BridgeParams loadBridgeParams(ParamReader& reader) {
  BridgeParams p;
  reader.require("team_size", &p.team_size);
  reader.checkRange("team_size", p.team_size, 1, 1024);
  reader.require("robot_id", &p.robot_id);
  // -1: an observer (the ground station) that receives everything and sends nothing.
  reader.checkRange("robot_id", p.robot_id, -1, p.team_size - 1);
  p.grid = readGrid(reader);
  p.sensor = readSensor(reader);
  const int max_rows = unik::ActionSet(p.grid, p.sensor.fov).maxFovSize();
  if (max_rows > unik_lcm::measurement_t::MAX_ROWS) {
    reader.fail("sensor", "gives fields of view of up to " + std::to_string(max_rows) +
                              " cells; one team packet carries at most " +
                              std::to_string(unik_lcm::measurement_t::MAX_ROWS));
  }

  reader.get("lcm_url", &p.lcm_url);
  if (p.lcm_url.find("://") == std::string::npos) {
    reader.fail("lcm_url", "= \"" + p.lcm_url + "\" is not an LCM URL (e.g. " + kDefaultLcmUrl + ")");
  }
  reader.get("team_key_file", &p.team_key_file);
  if (p.team_key_file.empty()) {
    reader.fail("team_key_file", "is required: the path of the team key (scripts/run unik_lcm_tool keygen FILE)");
  }
  std::string error;
  if (!unik::team::TeamKey::load(p.team_key_file, &p.team_key, &error)) {
    reader.fail("team_key_file", "is unusable: " + error);
  }
  reader.get("mission_file", &p.mission_file);
  if (p.mission_file.empty()) {
    reader.fail("mission_file", "is required: the mission's id and time window (scripts/run unik_keygen mission FILE)");
  }
  if (!unik::team::Mission::load(p.mission_file, &p.mission, &error)) {
    reader.fail("mission_file", "is unusable: " + error);
  }
  // Per-robot signatures are required: this robot signs with its own key,
  // teammates' packets verify only under the roster's key of their robot.
  // An observer (robot_id -1) sends nothing and so holds no robot key.
  const bool observer = p.robot_id < 0;
  reader.get("robot_key_file", &p.robot_key_file);
  if (observer) {
    if (!p.robot_key_file.empty()) {
      reader.fail("robot_key_file", "is set, but an observer (robot_id -1) signs nothing: leave it empty");
    }
  } else {
    if (p.robot_key_file.empty()) {
      reader.fail("robot_key_file", "is required: this robot's own secret key (scripts/run unik_keygen robot FILE)");
    }
    if (!unik::team::RobotKey::load(p.robot_key_file, &p.robot_key, &error)) {
      reader.fail("robot_key_file", "is unusable: " + error);
    }
  }
  reader.get("roster_file", &p.roster_file);
  if (p.roster_file.empty()) {
    reader.fail("roster_file", "is required: the mission's roster of robot public keys (scripts/run unik_keygen "
                               "roster FILE --key TEAM_KEY --mission MISSION ID=FILE.pub...)");
  }
  if (!unik::team::Roster::load(p.roster_file, p.team_key, p.mission, &p.roster, &error)) {
    reader.fail("roster_file", "is unusable: " + error);
  }
  // The ground station's own key (optional): listed in the roster as an
  // observer, it lets the bridge check its receiver MAC instead of every
  // signature; a robot's key (or one the roster lacks) is refused.
  reader.get("observer_key_file", &p.observer_key_file);
  if (!observer && !p.observer_key_file.empty()) {
    reader.fail("observer_key_file", "is set, but robot " + std::to_string(p.robot_id) +
                                         " is no observer: only the ground station's bridge (robot_id -1) holds one");
  }
  if (observer && !p.observer_key_file.empty()) {
    if (!unik::team::RobotKey::load(p.observer_key_file, &p.observer_key, &error, unik::team::KeyRole::kObserver)) {
      reader.fail("observer_key_file", "is unusable: " + error);
    }
    if (!p.roster.holderOf(p.observer_key.publicKey(), &p.observer_id)) {
      reader.fail("observer_key_file", p.observer_key_file + " is not an observer key the roster " + p.roster_file +
                                           " lists (add its .pub: scripts/run unik_keygen roster ... --observer "
                                           "FILE.pub; or leave observer_key_file empty to check signatures)");
    }
    if (p.observer_id >= 0) {
      reader.fail("observer_key_file", p.observer_key_file + " is robot " + std::to_string(p.observer_id) +
                                           "'s key in the roster " + p.roster_file +
                                           ", not an observer's (make one: scripts/run unik_keygen observer FILE)");
    }
  }
  if (!observer) {
    const unik::team::PublicKey* listed = p.roster.find(p.robot_id);
    if (!listed) {
      reader.fail("roster_file", p.roster_file + " lists no public key of robot " + std::to_string(p.robot_id) +
                                     " (not in this mission's team, or revoked)");
    }
    if (*listed != p.robot_key.publicKey()) {
      reader.fail("robot_key_file", p.robot_key_file + " is not the key the roster " + p.roster_file +
                                        " lists for robot " + std::to_string(p.robot_id) + " (another robot's key?)");
    }
  }
  reader.get("bridge/boot_counter_file", &p.boot_counter_file);
  if (p.boot_counter_file.empty()) {
    const std::string name =
        (observer ? std::string("observer") : "robot_" + std::to_string(p.robot_id)) + "_boot_counter";
    std::string error;
    if (!unik::team::defaultBootCounterFile(std::getenv("ROS_HOME"), std::getenv("HOME"), name,
                                            "parameter " + reader.resolve("bridge/boot_counter_file"), &p.boot_counter_file,
                                            &error)) {
      throw ParamError(error);
    }
  }

  reader.getInRange("bridge/receive_buffer_bytes", &p.receive_buffer_bytes, 65536, 1 << 30);
  reader.get("bridge/channel_prefix", &p.channel_prefix);
  if (p.channel_prefix.empty() || p.channel_prefix.size() > 40) {
    reader.fail("bridge/channel_prefix", "must have 1 to 40 characters");
  }
  reader.getInRange("bridge/budget_bytes_per_s", &p.budget_bytes_per_s, 0.0, 1e9);
  for (const auto& [key, value] :
       {std::pair<const char*, double*>{"bridge/heartbeat_period", &p.heartbeat_period_s},
        {"bridge/request_period", &p.request_period_s},
        {"bridge/tick_period", &p.tick_period_s},
        {"bridge/handoff_period", &p.handoff_period_s},
        {"bridge/redeliver_period", &p.redeliver_period_s},
        {"bridge/peer_stale_after", &p.peer_stale_s}}) {
    reader.get(key, value);
    reader.checkRange(key, *value, 0.001, 3600.0);
  }
  reader.getInRange("bridge/reoffer_suppress", &p.reoffer_suppress_s, 0.0, 3600.0);
  readCapacity(reader, "bridge/queues/inbound", &p.inbound_capacity);
  readCapacity(reader, "bridge/queues/outbound", &p.outbound_capacity);
  readCapacity(reader, "bridge/queues/reoffer", &p.reoffer_capacity);
  readCapacity(reader, "bridge/queues/store", &p.store_capacity);
  readCapacity(reader, "bridge/queues/pending", &p.pending_capacity);
  reader.getInRange("bridge/max_epochs_per_robot", &p.max_epochs_per_robot, 1, 100000);
  reader.getInRange("bridge/source_expiry", &p.source_expiry_s, 1.0, 86400.0);
  reader.get("bridge/durable_log", &p.durable_log);
  if (p.robot_id < 0 && !p.durable_log.empty()) {
    reader.fail("bridge/durable_log", "is set, but an observer (robot_id -1) keeps no durable log");
  }
  reader.get("bridge/stats_file", &p.stats_file);
  reader.getAtLeast("bridge/warn_period", &p.warn_period_s, 0.0);
  reader.getAtLeast("bridge/no_publisher_warning", &p.no_publisher_warning_s, 0.0);
  p.measurements = readTopic(reader, "bridge/subscribers/measurements", p.measurements);
  p.integrated = readTopic(reader, "bridge/subscribers/integrated_measurements", p.integrated);
  p.team_measurements = readTopic(reader, "bridge/publishers/team_measurements", p.team_measurements);
  p.team_status = readTopic(reader, "bridge/publishers/team_status", p.team_status);
  p.robot_state = readTopic(reader, "bridge/subscribers/robot_state", p.robot_state);
  p.mission_state = readTopic(reader, "bridge/subscribers/mission_state", p.mission_state);
  p.belief = readTopic(reader, "bridge/subscribers/belief", p.belief);
  p.operator_commands = readTopic(reader, "bridge/publishers/operator_commands", p.operator_commands);
  p.operator_observations = readTopic(reader, "bridge/publishers/operator_observations", p.operator_observations);
  reader.getInRange("bridge/operator_max_age", &p.operator_max_age_s, 1.0, 86400.0);
  reader.getInRange("bridge/operator_max_skew", &p.operator_max_skew_s, 0.0, 3600.0);
  reader.getNonEmpty("bridge/services/integrated_log", &p.integrated_log_service);

  const std::string invalid = teamLinkParams(p, 1).validate();
  if (!invalid.empty()) reader.fail("bridge", "is invalid: " + invalid);
  return p;
}

const std::vector<std::string>& bridgeGroups() {
  static const std::vector<std::string> groups{"grid", "sensor", "bridge"};
  return groups;
}

unik::team::TeamLinkParams teamLinkParams(const BridgeParams& p, int64_t boot_epoch) {
  unik::team::TeamLinkParams link;
  link.robot_id = p.robot_id;
  link.team_size = p.team_size;
  link.boot_epoch = boot_epoch;
  link.grid = p.grid;
  link.max_rows = unik::ActionSet(p.grid, p.sensor.fov).maxFovSize();
  link.channel_prefix = p.channel_prefix;
  link.inbound_capacity = static_cast<size_t>(p.inbound_capacity);
  link.outbound_capacity = static_cast<size_t>(p.outbound_capacity);
  link.reoffer_capacity = static_cast<size_t>(p.reoffer_capacity);
  link.store_capacity = static_cast<size_t>(p.store_capacity);
  link.heartbeat_period_s = p.heartbeat_period_s;
  link.request_period_s = p.request_period_s;
  link.budget_bytes_per_s = p.budget_bytes_per_s;
  link.reoffer_suppress_s = p.reoffer_suppress_s;
  link.max_epochs_per_robot = p.max_epochs_per_robot;
  link.source_expiry_s = p.source_expiry_s;
  link.operator_max_age_s = p.operator_max_age_s;
  link.operator_max_skew_s = p.operator_max_skew_s;
  return link;
}

}  // namespace unik::node
