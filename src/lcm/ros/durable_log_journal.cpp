#include "unik_search/lcm/ros/durable_log_journal.hpp"

#include <cstdio>
#include <filesystem>
#include <map>
#include <stdexcept>
#include <system_error>

#include <unik_lcm/measurement_t.hpp>

#include "unik_search/core/action.hpp"
#include "unik_search/lcm/team_link.hpp"
#include "unik_search/ros/conversions.hpp"

namespace unik::node {

unik::team::EstimatorConfig estimatorConfig(const EstimatorParams& params) {
  if (params.robot_id < 0) {
    throw ParamError("estimator/durable_log/path is set, but an observer (robot_id -1) keeps no "
                     "durable log: give it a robot id or leave the path empty");
  }
  unik::team::EstimatorConfig config;
  config.robot_id = params.robot_id;
  config.team_size = params.team_size;
  config.inference = params.inference.method;
  config.max_rows = unik::ActionSet(params.grid, params.sensor.fov).maxFovSize();
  config.grid = params.grid;
  config.params = params.inference.params;
  return config;
}

DurableLogJournal::DurableLogJournal(const EstimatorParams& params, std::vector<unik::MeasurementRecord>* existing,
                                     std::vector<std::string>* warnings)
    : path_(params.durable_log) {
  const unik::team::EstimatorConfig config = estimatorConfig(params);
  std::string error;
  if (!params.durable_log_key_file.empty()) {
    unik::team::TeamKey key;
    if (!unik::team::TeamKey::load(params.durable_log_key_file, &key, &error)) {
      throw std::runtime_error("estimator/durable_log/key_file: " + error);
    }
    unik::team::Mission mission;
    if (!unik::team::Mission::load(params.durable_log_mission_file, &mission, &error)) {
      throw std::runtime_error("estimator/durable_log/mission_file: " + error);
    }
    unik::team::RobotKey robot_key;
    if (!unik::team::RobotKey::load(params.durable_log_robot_key_file, &robot_key, &error)) {
      throw std::runtime_error("estimator/durable_log/robot_key_file: " + error);
    }
    unik::team::Roster roster;
    if (!unik::team::Roster::load(params.durable_log_roster_file, key, mission, &roster, &error)) {
      throw std::runtime_error("estimator/durable_log/roster_file: " + error);
    }
    try {
      auth_ = std::make_unique<unik::team::Authenticator>(
          key, mission, roster, std::map<int, unik::team::RobotKey>{{params.robot_id, robot_key}});
    } catch (const std::invalid_argument& e) {
      throw std::runtime_error(std::string("estimator/durable_log/robot_key_file: ") + e.what());
    }
    robot_id_ = params.robot_id;
  }
  const std::filesystem::path folder = std::filesystem::path(path_).parent_path();
  std::error_code ec;
  if (!folder.empty()) std::filesystem::create_directories(folder, ec);
  if (ec) throw std::runtime_error("cannot create the folder of the durable log " + path_ + ": " + ec.message());
  unik::team::LogContents contents;
  writer_ = unik::team::DurableLogWriter::open(path_, config, auth_.get(), params.durable_log_sync, &contents,
                                               &error);
  if (!writer_) throw std::runtime_error(error);
  *existing = std::move(contents.measurements);
  *warnings = std::move(contents.warnings);
}

DurableLogJournal::~DurableLogJournal() {
  std::string error;
  if (writer_ && !writer_->close(unik::team::nowMicros(), &error)) {
    std::fprintf(stderr, "durable log %s: no end record written: %s\n", path_.c_str(), error.c_str());
  }
}

namespace {
// The packet names the record's (robot, boot epoch, sequence): the bytes
// logged are the measurement integrated (their signature is checked when written).
bool samePacketIdentity(const unik::MeasurementRecord& record) {
  const std::vector<uint8_t>& p = record.packet;
  unik::team::RejectReason reason;
  unik_lcm::measurement_t m;
  return unik::team::checkPacket(unik::team::PacketKind::kMeasurement, p.data(), p.size(), &reason, nullptr) &&
         m.decode(p.data(), 0, static_cast<int>(p.size())) == static_cast<int>(p.size()) &&
         m.robot_id == record.measurement.agent_id && m.boot_epoch == record.boot_epoch &&
         static_cast<uint64_t>(m.sequence) == record.measurement.sequence;
}
}  // namespace

bool DurableLogJournal::append(const unik::MeasurementRecord& record, std::string* error) {
  // A signed log holds teammates' measurements only as their robots signed
  // them (the bridge hands the packet over): this robot cannot sign for them.
  const int robot = record.measurement.agent_id;
  const bool teammate = auth_ && robot != robot_id_;
  if (teammate && record.packet.empty()) {
    *error = "robot " + std::to_string(robot) + "'s measurement " + std::to_string(record.measurement.sequence) +
             " came without its signed packet (not from the LCM bridge?): not logged";
    ++failures_;
    return false;
  }
  if (teammate && !samePacketIdentity(record)) {
    *error = "robot " + std::to_string(robot) + "'s measurement " + std::to_string(record.measurement.sequence) +
             " came with the signed packet of another measurement: not logged";
    ++failures_;
    return false;
  }
  // Own measurements: append encodes and signs the fields (it never reads
  // the record's packet).
  const bool ok = teammate ? writer_->appendSigned(record.packet, unik::team::nowMicros(), error)
                           : writer_->append(record, unik::team::nowMicros(), error);
  if (!ok) {
    ++failures_;
    return false;
  }
  ++appended_;
  return true;
}

std::unique_ptr<unik::MeasurementJournal> openDurableLogJournal(const EstimatorParams& params,
                                                                std::vector<unik::MeasurementRecord>* existing,
                                                                std::vector<std::string>* warnings) {
  return std::make_unique<DurableLogJournal>(params, existing, warnings);
}

}  // namespace unik::node
