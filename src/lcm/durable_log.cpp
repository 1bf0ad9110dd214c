#include "unik_search/lcm/durable_log.hpp"

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <algorithm>

#include <cerrno>
#include <cstdio>
#include <cstring>
#include <set>
#include <tuple>

#include <lcm/eventlog.h>
#include <sodium.h>
#include <unik_lcm/estimator_config_t.hpp>
#include <unik_lcm/measurement_t.hpp>

#include "unik_search/core/search_method.hpp"
#include "unik_search/lcm/auth.hpp"
#include "unik_search/lcm/packet.hpp"
#include "unik_search/lcm/team_link.hpp"

namespace unik::team {

std::string defaultMeasurementChannel() { return TeamLinkParams().measurementChannel(); }

namespace {

// LCM log event layout (lcm eventlog.c): big-endian magic, event number,
// timestamp [us], channel length, data length, channel, data.
constexpr uint32_t kEventMagic = 0xEDA1DA01;
constexpr size_t kEventHeaderBytes = 4 + 8 + 8 + 4 + 4;
constexpr uint32_t kMaxChannelBytes = 256;
constexpr uint32_t kMaxEventDataBytes = 1 << 16;  // every unik packet is far smaller

struct Event {
  size_t offset = 0;
  size_t size = 0;  // [bytes] header included
  std::string channel;
  const uint8_t* data = nullptr;
  size_t datalen = 0;
};

// The event starting at `pos`, when its header is sane and it fits.
bool parseEvent(const std::vector<uint8_t>& file, size_t pos, Event* event) {
  if (file.size() - pos < kEventHeaderBytes) return false;
  const uint8_t* p = file.data() + pos;
  if (readBigEndian(p, 4) != kEventMagic) return false;
  const uint64_t channellen = readBigEndian(p + 20, 4);
  const uint64_t datalen = readBigEndian(p + 24, 4);
  if (channellen < 1 || channellen > kMaxChannelBytes || datalen > kMaxEventDataBytes) return false;
  if (file.size() - pos - kEventHeaderBytes < channellen + datalen) return false;
  const uint8_t* channel = p + kEventHeaderBytes;
  for (uint64_t i = 0; i < channellen; ++i) {
    if (channel[i] < 0x21 || channel[i] > 0x7e) return false;
  }
  event->offset = pos;
  event->size = kEventHeaderBytes + channellen + datalen;
  event->channel.assign(reinterpret_cast<const char*>(channel), channellen);
  event->data = channel + channellen;
  event->datalen = datalen;
  return true;
}

// The next offset after `pos` where an intact event starts (file size: none).
size_t nextEvent(const std::vector<uint8_t>& file, size_t pos, Event* event) {
  for (size_t at = pos + 1; at + kEventHeaderBytes <= file.size(); ++at) {
    if (file[at] == 0xED && parseEvent(file, at, event)) return at;
  }
  return file.size();
}

bool readFile(const std::string& path, std::vector<uint8_t>* file, std::string* error) {
  const int fd = ::open(path.c_str(), O_RDONLY | O_NOFOLLOW | O_CLOEXEC | O_NONBLOCK);
  if (fd < 0) {
    *error = "cannot open log " + path + ": " + (errno == ELOOP ? "it is a symbolic link" : std::strerror(errno));
    return false;
  }
  struct stat st {};
  bool ok = fstat(fd, &st) == 0 && S_ISREG(st.st_mode);
  if (!ok) *error = "log " + path + " is not a regular file";
  file->clear();
  uint8_t buffer[1 << 16];
  while (ok) {
    const ssize_t n = ::read(fd, buffer, sizeof buffer);
    if (n < 0 && errno == EINTR) continue;
    if (n < 0) {
      *error = "cannot read log " + path + ": " + std::strerror(errno);
      ok = false;
    }
    if (n <= 0) break;
    file->insert(file->end(), buffer, buffer + n);
  }
  ::close(fd);
  return ok;
}

std::string eventName(int64_t index) { return "event " + std::to_string(index); }

constexpr char kChainMagic[8] = {'U', 'N', 'I', 'K', 'C', 'H', 'N', '1'};
constexpr size_t kChainRecordBytes = 8 + 8 + kChainHashBytes + kTagBytes;
using ChainHash = std::array<uint8_t, kChainHashBytes>;

void hashLength(crypto_generichash_state* state, size_t length) {
  const uint8_t be[4] = {static_cast<uint8_t>(length >> 24), static_cast<uint8_t>(length >> 16),
                         static_cast<uint8_t>(length >> 8), static_cast<uint8_t>(length)};
  crypto_generichash_update(state, be, sizeof be);
}

// BLAKE2b-256 of the previous record's hash and of one event (channel, data).
ChainHash chainHash(const ChainHash& previous, const std::string& channel, const uint8_t* data, size_t size) {
  crypto_generichash_state state;
  crypto_generichash_init(&state, nullptr, 0, kChainHashBytes);
  crypto_generichash_update(&state, previous.data(), previous.size());
  hashLength(&state, channel.size());
  crypto_generichash_update(&state, reinterpret_cast<const uint8_t*>(channel.data()), channel.size());
  hashLength(&state, size);
  crypto_generichash_update(&state, data, size);
  ChainHash out;
  crypto_generichash_final(&state, out.data(), out.size());
  return out;
}

// Big-endian `bytes` bytes of value at p.
void putBigEndian(uint64_t value, int bytes, uint8_t* p) {
  for (int i = 0; i < bytes; ++i) p[i] = static_cast<uint8_t>(value >> (8 * (bytes - 1 - i)));
}

std::vector<uint8_t> chainRecord(int64_t index, const ChainHash& hash, const Authenticator* auth) {
  std::vector<uint8_t> record(kChainRecordBytes, 0);
  std::copy(std::begin(kChainMagic), std::end(kChainMagic), record.begin());
  putBigEndian(static_cast<uint64_t>(index), 8, record.data() + 8);
  std::copy(hash.begin(), hash.end(), record.begin() + 16);
  if (auth) auth->sign(kChainChannel, record.data(), record.size());
  return record;
}

// Checkpoint and end records (durable_log.hpp kCheckpointChannel).
constexpr char kCheckpointMagic[8] = {'U', 'N', 'I', 'K', 'C', 'K', 'P', '1'};
constexpr uint8_t kCheckpointKind = 1, kEndKind = 2;
constexpr size_t kCheckpointWriterOffset = 9, kCheckpointIndexOffset = 11, kCheckpointHashOffset = 19;
constexpr size_t kCheckpointSignedBytes = kCheckpointHashOffset + kChainHashBytes;
constexpr size_t kCheckpointRecordBytes = kCheckpointSignedBytes + kSignatureBytes + kTagBytes;
static_assert(kCheckpointRecordBytes == 147, "durable_log.hpp states the checkpoint size");

// Signed by `writer` with auth (unsigned: signature and tag zero).
std::vector<uint8_t> checkpointRecord(bool end, int writer, int64_t chain_index, const ChainHash& hash,
                                      const Authenticator* auth) {
  std::vector<uint8_t> record(kCheckpointRecordBytes, 0);
  std::copy(std::begin(kCheckpointMagic), std::end(kCheckpointMagic), record.begin());
  record[8] = end ? kEndKind : kCheckpointKind;
  putBigEndian(static_cast<uint16_t>(writer), 2, record.data() + kCheckpointWriterOffset);
  putBigEndian(static_cast<uint64_t>(chain_index), 8, record.data() + kCheckpointIndexOffset);
  std::copy(hash.begin(), hash.end(), record.begin() + kCheckpointHashOffset);
  if (auth) {
    auth->signAs(writer, kCheckpointChannel, record.data(), kCheckpointSignedBytes,
                 record.data() + kCheckpointSignedBytes);
    auth->sign(kCheckpointChannel, record.data(), record.size());
  }
  return record;
}

// The writer's signature at data[signed_bytes] of a record that passed the
// mission tag: one that another roster robot's key made is named (only
// tried when the writer's key fails).
bool verifyWriter(const Authenticator& auth, int writer, const std::string& channel, const uint8_t* data,
                  size_t signed_bytes, const std::string& what, std::string* error) {
  RejectReason reason;
  if (auth.verifySignatureOf(writer, channel, data, signed_bytes, data + signed_bytes, &reason)) return true;
  const std::string claimed = "robot " + std::to_string(writer);
  if (reason == RejectReason::kNotInRoster) {
    *error = what + " names " + claimed + " as the log's writer, which the roster does not list: refused";
    return false;
  }
  for (const auto& entry : auth.roster().keys) {
    RejectReason ignored;
    if (entry.first != writer &&
        auth.verifySignatureOf(entry.first, channel, data, signed_bytes, data + signed_bytes, &ignored)) {
      *error = what + " is signed by robot " + std::to_string(entry.first) + "'s key, not by " + claimed +
               "'s, whose log it claims to be (rewritten by another robot holding the mission key): refused";
      return false;
    }
  }
  *error = what + " carries the mission tag but not " + claimed +
           "'s signature (written by another holder of the mission key, or altered before its tag): refused";
  return false;
}

bool decodeConfig(const Event& event, const Authenticator* auth, EstimatorConfig* config, std::string* error) {
  RejectReason reason = RejectReason::kDecodeFailed;
  std::string detail;
  if (event.channel != kConfigChannel ||
      !checkPacket(PacketKind::kEstimatorConfig, event.data, event.datalen, &reason, &detail)) {
    if (event.channel == kConfigChannel && reason == RejectReason::kOldFormat) {
      *error = "a log of an earlier build (" + detail +
               "), which this build does not read: its writer's signatures, checkpoints and end record "
               "cannot be checked. Move it aside (the robot then starts a new log, with an empty belief), "
               "or replay it with the build that wrote it";
      return false;
    }
    *error = "the first event is not an estimator config on " + std::string(kConfigChannel) +
             (detail.empty() ? "" : " (" + detail + ")");
    return false;
  }
  if (auth) {
    if (!std::equal(auth->mission().id.begin(), auth->mission().id.end(), event.data + kMissionIdOffset)) {
      *error = "the log belongs to another mission than " + auth->mission().idHex() + " (or is unsigned)";
      return false;
    }
    if (!auth->verify(kConfigChannel, event.data, event.datalen)) {
      *error = "the estimator config event does not verify with the key (forged, damaged or unsigned)";
      return false;
    }
    if (!verifyWriter(*auth, packetRobotId(event.data), kConfigChannel, event.data,
                      event.datalen - kTagBytes - kSignatureBytes, "the estimator config event", error)) {
      return false;
    }
  }
  unik_lcm::estimator_config_t msg;
  if (msg.decode(event.data, 0, static_cast<int>(event.datalen)) != static_cast<int>(event.datalen)) {
    *error = "the estimator config event does not decode";
    return false;
  }
  if (!fromLcm(msg, config, error)) return false;
  if (config->grid.cellCount() > kMaxLogGridCells) {
    *error = "the config's " + std::to_string(config->grid.width) + "x" + std::to_string(config->grid.height) +
             " grid exceeds the " + std::to_string(kMaxLogGridCells) + " cells a log may configure";
    return false;
  }
  return true;
}

}  // namespace

bool checkOwnFile(const std::string& path, bool narrow_mode, std::string* warning, std::string* error) {
  const int fd = ::open(path.c_str(), O_RDONLY | O_NOFOLLOW | O_CLOEXEC | O_NONBLOCK);
  if (fd < 0) {
    *error = "log " + path + ": " + (errno == ELOOP ? "is a symbolic link (refused)" : std::strerror(errno));
    return false;
  }
  struct stat st {};
  bool ok = false;
  if (fstat(fd, &st) != 0 || !S_ISREG(st.st_mode)) {
    *error = "log " + path + " is not a regular file";
  } else if (st.st_uid != geteuid()) {
    *error = "log " + path + " belongs to user " + std::to_string(st.st_uid) + ", not to this user (" +
             std::to_string(geteuid()) + "); refusing it";
  } else if ((st.st_mode & (S_IRWXG | S_IRWXO)) && !narrow_mode) {
    *error = "log " + path + " is accessible by group or others; refusing it: run chmod 600 " + path;
  } else {
    ok = true;
    if (st.st_mode & (S_IRWXG | S_IRWXO)) {
      char mode[8];
      std::snprintf(mode, sizeof mode, "%04o", static_cast<unsigned>(st.st_mode & 07777));
      if (fchmod(fd, 0600) != 0) {
        *error = "log " + path + " has mode " + mode + " and cannot be narrowed to 0600: " + std::strerror(errno);
        ok = false;
      } else if (warning) {
        *warning = path + ": mode " + mode + " narrowed to 0600 (it was readable or writable by others)";
      }
    }
  }
  ::close(fd);
  return ok;
}

bool readDurableLog(const std::string& path, const Authenticator* auth, LogContents* out,
                    std::string* error) {
  *out = LogContents();
  out->verified = auth != nullptr;
  std::vector<uint8_t> file;
  if (!readFile(path, &file, error)) return false;
  std::set<std::tuple<int, int64_t, uint64_t>> seen;
  // The last config or measurement event, waiting for its chain record.
  struct Pending {
    bool active = false;
    bool usable = false;  // passed every check: kept once chained
    int64_t index = 0;
    std::string channel;
    std::vector<uint8_t> data;
    TeamMeasurement tm;
  } pending;
  auto chainBreak = [&](const std::string& what) {
    ++out->chain_breaks;
    out->damaged_inside = true;
    out->warnings.push_back(path + ": " + what);
  };
  auto commit = [&] {
    if (pending.usable && pending.index > 0) {
      const auto& m = pending.tm.measurement;
      if (seen.emplace(m.agent_id, pending.tm.boot_epoch, m.sequence).second) {
        out->measurements.push_back(pending.tm);
        out->packets.push_back(pending.data);
      } else {
        out->warnings.push_back(path + " " + eventName(pending.index) + ": skipped, duplicate of robot " +
                                std::to_string(m.agent_id) + " sequence " + std::to_string(m.sequence));
        ++out->skipped;
      }
    }
    pending.active = false;
  };
  Event event;
  size_t pos = 0;
  bool tail_damaged = false;
  for (int64_t index = 0; pos < file.size(); ++index) {
    if (!parseEvent(file, pos, &event)) {
      if (index == 0) {
        *error = path + ": " + (file.size() < kEventHeaderBytes ? "too short for an LCM log"
                                                                : "the first event (estimator config) is damaged");
        return false;
      }
      const size_t next = nextEvent(file, pos, &event);
      out->damaged_bytes += static_cast<int64_t>(next - pos);
      if (next == file.size()) {
        out->warnings.push_back(path + ": damaged or partly written data after byte " + std::to_string(pos) +
                                " (" + eventName(index) + ", " + std::to_string(file.size() - pos) +
                                " bytes to the end) ignored");
        tail_damaged = true;
        break;
      }
      out->damaged_inside = true;
      out->warnings.push_back(path + ": bytes " + std::to_string(pos) + " to " + std::to_string(next) +
                              " are damaged (" + eventName(index) + "); reading on from the next intact event");
      pos = next;
    }
    pos += event.size;
    out->events = index + 1;
    const uint8_t* data = event.data;
    const size_t size = event.datalen;
    if (out->ended) {
      // The writer cuts its end record before appending again: not a clean end.
      out->ended = false;
      out->warnings.push_back(path + ": " + eventName(index) + " follows the end record (" +
                              eventName(out->end_event) + "): appended after the log was closed");
    }
    if (event.channel == kCheckpointChannel) {
      const bool well_formed = size == kCheckpointRecordBytes &&
                               std::equal(std::begin(kCheckpointMagic), std::end(kCheckpointMagic), data) &&
                               (data[8] == kCheckpointKind || data[8] == kEndKind);
      if (!well_formed || (auth && !auth->verify(kCheckpointChannel, data, size))) {
        chainBreak(eventName(index) + ": a checkpoint that is " +
                   (well_formed ? "not signed with the key (forged or damaged)" : "malformed") + "; ignored");
        continue;
      }
      const bool end = data[8] == kEndKind;
      const int writer = static_cast<int16_t>(static_cast<uint16_t>(readBigEndian(data + kCheckpointWriterOffset, 2)));
      const auto covered = static_cast<int64_t>(readBigEndian(data + kCheckpointIndexOffset, 8));
      const std::string what = path + " " + eventName(index) + " (" + (end ? "end record" : "checkpoint") + ")";
      if (writer != out->config.robot_id) {
        *error = what + " is robot " + std::to_string(writer) + "'s, in a log whose config names robot " +
                 std::to_string(out->config.robot_id) + " as its writer (events of another robot's log): refused";
        return false;
      }
      if (auth && !verifyWriter(*auth, writer, kCheckpointChannel, data, kCheckpointSignedBytes, what, error)) {
        return false;
      }
      if (pending.active || covered != out->chain_index - 1 ||
          !std::equal(out->chain_hash.begin(), out->chain_hash.end(), data + kCheckpointHashOffset)) {
        chainBreak(eventName(index) + ": a " + (end ? "end record" : "checkpoint") + " for chain record " +
                   std::to_string(covered) + " where the chain is at record " + std::to_string(out->chain_index - 1) +
                   ": events were deleted, reordered or inserted before it");
        continue;
      }
      ++out->checkpoints;
      out->checkpoint_chain_index = out->chain_index;
      if (auth && out->chain_breaks == 0) {
        out->verified_measurements = static_cast<int64_t>(out->measurements.size());
        out->last_checkpoint_event = index;
      }
      if (end) {
        out->ended = true;
        out->end_event = index;
      } else {
        out->valid_bytes = static_cast<int64_t>(pos);
      }
      continue;
    }
    if (event.channel == kChainChannel) {
      const bool well_formed = size == kChainRecordBytes && std::equal(std::begin(kChainMagic), std::end(kChainMagic), data);
      if (!well_formed || (auth && !auth->verify(kChainChannel, data, size))) {
        chainBreak(eventName(index) + ": a chain record that is " +
                   (well_formed ? "not signed with the key (forged)" : "malformed") + "; ignored");
        continue;
      }
      const auto record_index = static_cast<int64_t>(readBigEndian(data + 8, 8));
      ChainHash record_hash;
      std::copy(data + 16, data + 16 + kChainHashBytes, record_hash.begin());
      if (!pending.active) {
        chainBreak(eventName(index) + ": chain record " + std::to_string(record_index) +
                   " follows no event (the event before it was deleted or damaged)");
      } else if (record_index != out->chain_index ||
                 chainHash(out->chain_hash, pending.channel, pending.data.data(), pending.data.size()) != record_hash) {
        chainBreak(eventName(pending.index) + " breaks the chain (record " + std::to_string(record_index) +
                   ", expected " + std::to_string(out->chain_index) +
                   "): events were deleted, reordered or inserted before it");
        commit();
      } else {
        commit();
      }
      out->chain_hash = record_hash;
      out->chain_index = record_index + 1;
      out->valid_bytes = static_cast<int64_t>(pos);
      continue;
    }
    if (pending.active) {
      chainBreak(eventName(pending.index) + " has no chain record (inserted, or its record deleted): skipped");
      if (pending.usable) ++out->skipped;
      pending.active = false;
    }
    pending.active = true;
    pending.usable = false;
    pending.index = index;
    pending.channel = event.channel;
    pending.data.assign(data, data + size);
    if (index == 0) {
      if (!decodeConfig(event, auth, &out->config, error)) {
        *error = path + ": " + *error;
        return false;
      }
      continue;
    }
    const std::string where = path + " " + eventName(index) + " on " + event.channel + ": ";
    auto skip = [&](const std::string& why) {
      out->warnings.push_back(where + "skipped, " + why);
      ++out->skipped;
    };
    RejectReason reason;
    std::string detail;
    if (!checkPacket(PacketKind::kMeasurement, data, size, &reason, &detail)) {
      skip(std::string(toString(reason)) + ": " + detail);
      continue;
    }
    if (auth && !std::equal(auth->mission().id.begin(), auth->mission().id.end(), data + kMissionIdOffset)) {
      skip("wrong_mission: the measurement belongs to another mission");
      continue;
    }
    // As the log's robot: its own receiver MAC when it holds its key (the
    // bridge restoring its log), else the signature (unik_replay).
    if (auth && !auth->verifyTeamPacket(event.channel, data, size, &reason, out->config.robot_id)) {
      skip(std::string(toString(reason)) + ": " + senderCheckFailure(reason));
      continue;
    }
    unik_lcm::measurement_t msg;
    if (msg.decode(data, 0, static_cast<int>(size)) != static_cast<int>(size) ||
        !fromLcm(msg, &pending.tm, &detail)) {
      skip("does not decode: " + detail);
      continue;
    }
    const ValidationResult valid = validateMeasurement(pending.tm.measurement, out->config.grid,
                                                       out->config.team_size, out->config.max_rows);
    if (!valid.ok()) {
      skip(std::string(toString(valid.error)) + ": " + valid.detail);
      continue;
    }
    pending.usable = true;
  }
  if (tail_damaged) out->ended = false;  // bytes after the end record
  if (pending.active && pending.index > 0 && !tail_damaged) {
    // Written, its chain record not (a crash in between): a partial final event.
    out->warnings.push_back(path + ": the final " + eventName(pending.index) +
                            " has no chain record (partly written before a crash); ignored");
  }
  if (out->events == 0) {
    *error = path + ": empty log (no estimator config event)";
    return false;
  }
  return true;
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
                                   const Authenticator* auth, bool sync, int robot_id, int checkpoint_every)
    : path_(std::move(path)),
      log_(log),
      channel_(std::move(channel)),
      auth_(auth),
      sync_(sync),
      robot_id_(robot_id),
      checkpoint_every_(checkpoint_every) {}

DurableLogWriter::~DurableLogWriter() { lcm_eventlog_destroy(log_); }

std::unique_ptr<DurableLogWriter> DurableLogWriter::create(const std::string& path, const EstimatorConfig& config,
                                                           const Authenticator* auth, bool sync,
                                                           const std::vector<std::vector<uint8_t>>& packets,
                                                           int checkpoint_every, std::string* error) {
  if (auth && !auth->canSignAs(config.robot_id)) {
    *error = "cannot sign the log " + path + " as robot " + std::to_string(config.robot_id) +
             ", the robot it is for: no secret key of it here (the robot key file)";
    return nullptr;
  }
  // 0600 from the start: lcm_eventlog_create would create it 0666 & ~umask.
  const int fd = ::open(path.c_str(), O_WRONLY | O_CREAT | O_EXCL | O_NOFOLLOW | O_CLOEXEC, 0600);
  if (fd < 0) {
    *error = "cannot create log " + path + ": " + std::strerror(errno);
    return nullptr;
  }
  ::close(fd);
  lcm_eventlog_t* log = lcm_eventlog_create(path.c_str(), "a");
  if (!log) {
    *error = "cannot open log " + path + " for writing: " + std::strerror(errno);
    return nullptr;
  }
  std::unique_ptr<DurableLogWriter> writer(
      new DurableLogWriter(path, log, defaultMeasurementChannel(), auth, sync, config.robot_id, checkpoint_every));
  unik_lcm::estimator_config_t msg;
  toLcm(config, &msg);
  if (auth) std::copy(auth->mission().id.begin(), auth->mission().id.end(), std::begin(msg.mission_id));
  std::vector<uint8_t> bytes(static_cast<size_t>(msg.getEncodedSize()));
  msg.encode(bytes.data(), 0, static_cast<int>(bytes.size()));
  if (auth) {
    const size_t signature = bytes.size() - kTagBytes - kSignatureBytes;
    auth->signAs(config.robot_id, kConfigChannel, bytes.data(), signature, bytes.data() + signature);
    auth->sign(kConfigChannel, bytes.data(), bytes.size());
  }
  if (!writer->writeChained(kConfigChannel, bytes, config.created_utime, error)) return nullptr;
  writer->checkpointed_index_ = writer->chain_index_;  // the config carries its own signature
  for (const std::vector<uint8_t>& packet : packets) {
    if (!writer->writeChained(writer->channel_, packet, nowMicros(), error)) return nullptr;
  }
  return writer;
}

std::unique_ptr<DurableLogWriter> DurableLogWriter::open(const std::string& path,
                                                         const EstimatorConfig& config,
                                                         const Authenticator* auth, bool sync,
                                                         LogContents* existing,
                                                         std::string* error, int checkpoint_every) {
  if (checkpoint_every < 1) {
    *error = "checkpoint_every must be at least 1 chain record, got " + std::to_string(checkpoint_every);
    return nullptr;
  }
  const std::string invalid = config.validate();
  if (!invalid.empty()) {
    *error = "estimator config: " + invalid;
    return nullptr;
  }
  LogContents contents;
  struct stat st {};
  const bool exists = lstat(path.c_str(), &st) == 0;
  if (!exists || (S_ISREG(st.st_mode) && st.st_size == 0)) {
    if (exists) ::unlink(path.c_str());  // an empty file holds nothing to keep
    EstimatorConfig stamped = config;
    stamped.created_utime = config.created_utime > 0 ? config.created_utime : nowMicros();
    std::unique_ptr<DurableLogWriter> writer = create(path, stamped, auth, sync, {}, checkpoint_every, error);
    if (writer && existing) {
      *existing = LogContents();
      existing->config = stamped;
      existing->events = 1;
      existing->verified = auth != nullptr;
    }
    return writer;
  }
  std::string mode_warning;
  if (!checkOwnFile(path, true, &mode_warning, error)) return nullptr;
  if (!readDurableLog(path, auth, &contents, error)) return nullptr;
  if (!mode_warning.empty()) contents.warnings.insert(contents.warnings.begin(), mode_warning);
  const std::string difference = configDifference(contents.config, config);
  if (!difference.empty()) {
    *error = "log " + path + " was written by another estimator configuration (" + difference +
             "); move it away or point the log path elsewhere";
    return nullptr;
  }
  if (contents.chain_index == 0) {
    // Not even the config's chain record made it (a crash right after
    // creating the log): nothing to keep, start it again.
    ::unlink(path.c_str());
    EstimatorConfig stamped = config;
    stamped.created_utime = config.created_utime > 0 ? config.created_utime : nowMicros();
    std::unique_ptr<DurableLogWriter> writer = create(path, stamped, auth, sync, {}, checkpoint_every, error);
    if (writer && existing) {
      *existing = LogContents();
      existing->config = stamped;
      existing->warnings.push_back(path + " held only an unchained config (a crash at creation): started again");
    }
    return writer;
  }
  if (contents.damaged_inside) {
    // Keep the damaged file for inspection; go on with what is intact.
    const std::string aside = path + ".damaged-" + std::to_string(nowMicros());
    if (std::rename(path.c_str(), aside.c_str()) != 0) {
      *error = "log " + path + " is damaged inside and cannot be moved aside: " + std::strerror(errno);
      return nullptr;
    }
    std::unique_ptr<DurableLogWriter> writer = create(path, contents.config, auth, sync, contents.packets, checkpoint_every, error);
    if (!writer) return nullptr;
    contents.warnings.push_back(path + " was damaged inside (" + std::to_string(contents.damaged_bytes) +
                                " bytes unreadable, " + std::to_string(contents.skipped) +
                                " events skipped): moved aside to " + aside + "; " +
                                std::to_string(contents.packets.size()) + " intact" +
                                (auth ? ", verified" : "") + " measurements salvaged into a new " + path);
    contents.events = 1 + static_cast<int64_t>(contents.packets.size());
    if (existing) *existing = std::move(contents);
    return writer;
  }
  // Cuts a partly written final event, and the end record of a log that
  // ended cleanly (it is open again: a crash from now on leaves no end).
  if (contents.valid_bytes < st.st_size && truncate(path.c_str(), contents.valid_bytes) != 0) {
    *error = "cannot cut the " + std::string(contents.ended ? "end record" : "partly written final event") + " of " +
             path + ": " + std::strerror(errno);
    return nullptr;
  }
  lcm_eventlog_t* log = lcm_eventlog_create(path.c_str(), "a");
  if (!log) {
    *error = "cannot open log " + path + " for writing: " + std::strerror(errno);
    return nullptr;
  }
  log->eventcount = contents.events - (contents.ended ? 1 : 0);  // continue the event numbering (the end record cut)
  std::unique_ptr<DurableLogWriter> writer(
      new DurableLogWriter(path, log, defaultMeasurementChannel(), auth, sync, config.robot_id, checkpoint_every));
  writer->chain_index_ = contents.chain_index;
  writer->chain_hash_ = contents.chain_hash;
  writer->checkpointed_index_ = std::max<int64_t>(1, contents.checkpoint_chain_index);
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

bool DurableLogWriter::writeChained(const std::string& channel, const std::vector<uint8_t>& bytes,
                                    int64_t now_us, std::string* error) {
  if (closed_) {
    *error = "log " + path_ + " is closed";
    return false;
  }
  const ChainHash hash = chainHash(chain_hash_, channel, bytes.data(), bytes.size());
  if (!writeEvent(channel, bytes, now_us, error) ||
      !writeEvent(kChainChannel, chainRecord(chain_index_, hash, auth_), now_us, error)) {
    return false;
  }
  chain_hash_ = hash;
  ++chain_index_;
  if (auth_ && chain_index_ - checkpointed_index_ >= checkpoint_every_ && !writeCheckpoint(false, now_us, error)) {
    *error = "logged, but its checkpoint was not: " + *error;
    return false;
  }
  return true;
}

bool DurableLogWriter::writeCheckpoint(bool end, int64_t now_us, std::string* error) {
  if (!writeEvent(kCheckpointChannel, checkpointRecord(end, robot_id_, chain_index_ - 1, chain_hash_, auth_), now_us,
                  error)) {
    return false;
  }
  checkpointed_index_ = chain_index_;
  return true;
}

bool DurableLogWriter::close(int64_t now_us, std::string* error) {
  if (closed_) return true;
  if (!writeCheckpoint(true, now_us, error)) return false;
  closed_ = true;
  return true;
}

bool DurableLogWriter::append(const TeamMeasurement& m, int64_t now_us, std::string* error) {
  std::vector<uint8_t> bytes;
  if (!encodeMeasurement(m, channel_, auth_, &bytes, error)) return false;
  return writeChained(channel_, bytes, now_us, error);
}

bool DurableLogWriter::appendSigned(const std::vector<uint8_t>& packet, int64_t now_us, std::string* error) {
  RejectReason reason;
  std::string detail;
  if (!checkPacket(PacketKind::kMeasurement, packet.data(), packet.size(), &reason, &detail)) {
    *error = "not a measurement packet: " + std::string(toString(reason)) + ": " + detail;
    return false;
  }
  if (auth_ && !auth_->verifyTeamPacket(channel_, packet.data(), packet.size(), &reason, robot_id_)) {
    *error = "the packet does not verify (" + std::string(toString(reason)) + "): not logged";
    return false;
  }
  return writeChained(channel_, packet, now_us, error);
}

}  // namespace unik::team
