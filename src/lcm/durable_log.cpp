#include "unik_search/lcm/durable_log.hpp"

#include <sys/stat.h>
#include <unistd.h>

#include <cerrno>
#include <cstdio>
#include <cstring>
#include <set>
#include <tuple>

#include <lcm/eventlog.h>
#include <unik_lcm/estimator_config_t.hpp>
#include <unik_lcm/measurement_t.hpp>

#include "unik_search/core/team_sim.hpp"
#include "unik_search/lcm/auth.hpp"
#include "unik_search/lcm/packet.hpp"
#include "unik_search/lcm/team_link.hpp"

namespace unik {
namespace team {

std::string defaultMeasurementChannel() { return TeamLinkParams().measurementChannel(); }

namespace {

struct EventDeleter {
  void operator()(lcm_eventlog_event_t* e) const { lcm_eventlog_free_event(e); }
};
using EventPtr = std::unique_ptr<lcm_eventlog_event_t, EventDeleter>;

std::string eventName(int64_t index) { return "event " + std::to_string(index); }

bool decodeConfig(const lcm_eventlog_event_t& event, EstimatorConfig* config, std::string* error) {
  const auto* data = static_cast<const uint8_t*>(event.data);
  const size_t size = static_cast<size_t>(event.datalen);
  RejectReason reason;
  std::string detail;
  if (std::string(event.channel) != kConfigChannel ||
      !checkPacket(PacketKind::kEstimatorConfig, data, size, &reason, &detail)) {
    *error = "the first event is not an estimator config on " + std::string(kConfigChannel) +
             (detail.empty() ? "" : " (" + detail + ")");
    return false;
  }
  unik_lcm::estimator_config_t msg;
  if (msg.decode(data, 0, static_cast<int>(size)) != static_cast<int>(size)) {
    *error = "the estimator config event does not decode";
    return false;
  }
  return fromLcm(msg, config, error);
}

}  // namespace

bool readDurableLog(const std::string& path, const Authenticator* auth, LogContents* out,
                    std::string* error) {
  *out = LogContents();
  lcm_eventlog_t* log = lcm_eventlog_create(path.c_str(), "r");
  if (!log) {
    *error = "cannot open log " + path + ": " + std::strerror(errno);
    return false;
  }
  std::unique_ptr<lcm_eventlog_t, void (*)(lcm_eventlog_t*)> closer(log, lcm_eventlog_destroy);
  std::set<std::tuple<int, int64_t, uint64_t>> seen;
  for (int64_t index = 0;; ++index) {
    const off_t before = ftello(log->f);
    EventPtr event(lcm_eventlog_read_next_event(log));
    if (!event) {
      fseeko(log->f, 0, SEEK_END);
      if (ftello(log->f) > before) {
        out->warnings.push_back(path + ": damaged or partly written data after byte " +
                                std::to_string(before) + " (" + eventName(index) +
                                ") ignored");
      }
      break;
    }
    out->events = index + 1;
    out->valid_bytes = ftello(log->f);
    if (index == 0) {
      if (!decodeConfig(*event, &out->config, error)) {
        *error = path + ": " + *error;
        return false;
      }
      continue;
    }
    const std::string channel = event->channel;
    const auto* data = static_cast<const uint8_t*>(event->data);
    const size_t size = static_cast<size_t>(event->datalen);
    const std::string where = path + " " + eventName(index) + " on " + channel + ": ";
    RejectReason reason;
    std::string detail;
    if (!checkPacket(PacketKind::kMeasurement, data, size, &reason, &detail)) {
      out->warnings.push_back(where + "skipped, " + toString(reason) + ": " + detail);
      continue;
    }
    if (auth && !auth->verify(channel, data, size)) {
      out->warnings.push_back(where + "skipped, bad_mac: the tag does not verify with the key");
      continue;
    }
    unik_lcm::measurement_t msg;
    TeamMeasurement tm;
    if (msg.decode(data, 0, static_cast<int>(size)) != static_cast<int>(size) ||
        !fromLcm(msg, &tm, &detail)) {
      out->warnings.push_back(where + "skipped, does not decode: " + detail);
      continue;
    }
    const ValidationResult valid = validateMeasurement(tm.measurement, out->config.grid,
                                                       out->config.team_size, out->config.max_rows);
    if (!valid.ok()) {
      out->warnings.push_back(where + "skipped, " + toString(valid.error) + ": " + valid.detail);
      continue;
    }
    if (!seen.emplace(tm.measurement.agent_id, tm.boot_epoch, tm.measurement.sequence).second) {
      out->warnings.push_back(where + "skipped, duplicate of robot " +
                              std::to_string(tm.measurement.agent_id) + " sequence " +
                              std::to_string(tm.measurement.sequence));
      continue;
    }
    out->measurements.push_back(std::move(tm));
  }
  if (out->events == 0) {
    *error = path + ": empty log (no estimator config event)";
    return false;
  }
  return true;
}

bool writeBeliefCsv(const std::string& path, const Estimator& estimator) {
  FILE* f = std::fopen(path.c_str(), "w");
  if (!f) return false;
  const Eigen::VectorXd mean = estimator.mean();
  const Eigen::VectorXd variance = estimator.varianceDiagonal();
  std::fprintf(f, "cell,mean,variance\n");
  for (Eigen::Index i = 0; i < mean.size(); ++i) {
    std::fprintf(f, "%ld,%.17g,%.17g\n", static_cast<long>(i), mean[i], variance[i]);
  }
  return std::fclose(f) == 0;
}

std::unique_ptr<Estimator> rebuildEstimator(const LogContents& log, int64_t until) {
  std::unique_ptr<Estimator> estimator =
      makeEstimator(log.config.inference, log.config.grid, log.config.params);
  const size_t count = until < 0 ? log.measurements.size()
                                 : std::min(log.measurements.size(), static_cast<size_t>(until));
  for (size_t i = 0; i < count; ++i) estimator->integrate(log.measurements[i].measurement);
  return estimator;
}

DurableLogWriter::DurableLogWriter(std::string path, lcm_eventlog_t* log, std::string channel,
                                   const Authenticator* auth, bool sync)
    : path_(std::move(path)), log_(log), channel_(std::move(channel)), auth_(auth), sync_(sync) {}

DurableLogWriter::~DurableLogWriter() { lcm_eventlog_destroy(log_); }

std::unique_ptr<DurableLogWriter> DurableLogWriter::open(const std::string& path,
                                                         const EstimatorConfig& config,
                                                         const Authenticator* auth, bool sync,
                                                         LogContents* existing,
                                                         std::string* error) {
  const std::string invalid = config.validate();
  if (!invalid.empty()) {
    *error = "estimator config: " + invalid;
    return nullptr;
  }
  LogContents contents;
  struct stat st {};
  const bool exists = stat(path.c_str(), &st) == 0 && st.st_size > 0;
  if (exists) {
    if (!readDurableLog(path, auth, &contents, error)) return nullptr;
    const std::string difference = configDifference(contents.config, config);
    if (!difference.empty()) {
      *error = "log " + path + " was written by another estimator configuration (" + difference +
               "); move it away or point the log path elsewhere";
      return nullptr;
    }
    if (contents.valid_bytes < st.st_size && truncate(path.c_str(), contents.valid_bytes) != 0) {
      *error = "cannot cut the damaged tail of " + path + ": " + std::strerror(errno);
      return nullptr;
    }
  }
  lcm_eventlog_t* log = lcm_eventlog_create(path.c_str(), exists ? "a" : "w");
  if (!log) {
    *error = "cannot open log " + path + " for writing: " + std::strerror(errno);
    return nullptr;
  }
  log->eventcount = contents.events;  // continue the event numbering
  std::unique_ptr<DurableLogWriter> writer(
      new DurableLogWriter(path, log, defaultMeasurementChannel(), auth, sync));
  if (!exists) {
    unik_lcm::estimator_config_t msg;
    EstimatorConfig stamped = config;
    stamped.created_utime = config.created_utime > 0 ? config.created_utime : nowMicros();
    toLcm(stamped, &msg);
    std::vector<uint8_t> bytes(static_cast<size_t>(msg.getEncodedSize()));
    msg.encode(bytes.data(), 0, static_cast<int>(bytes.size()));
    if (!writer->writeEvent(kConfigChannel, bytes, stamped.created_utime, error)) return nullptr;
    contents.config = stamped;
  }
  if (existing) *existing = std::move(contents);
  return writer;
}

bool DurableLogWriter::writeEvent(const std::string& channel, const std::vector<uint8_t>& bytes,
                                  int64_t now_us, std::string* error) {
  lcm_eventlog_event_t event{};
  event.timestamp = now_us;
  event.channellen = static_cast<int32_t>(channel.size());
  event.datalen = static_cast<int32_t>(bytes.size());
  event.channel = const_cast<char*>(channel.c_str());
  event.data = const_cast<uint8_t*>(bytes.data());
  if (lcm_eventlog_write_event(log_, &event) != 0 || std::fflush(log_->f) != 0 ||
      (sync_ && fdatasync(fileno(log_->f)) != 0)) {
    *error = "cannot write log " + path_ + ": " + std::strerror(errno);
    return false;
  }
  return true;
}

bool DurableLogWriter::append(const TeamMeasurement& m, int64_t now_us, std::string* error) {
  std::vector<uint8_t> bytes;
  if (!encodeMeasurement(m, channel_, auth_, &bytes, error)) return false;
  return writeEvent(channel_, bytes, now_us, error);
}

}  // namespace team
}  // namespace unik
