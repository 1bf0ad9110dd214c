#pragma once
// The one name for a measurement as a robot's records keep it
// (MeasurementRecord: the measurement with its team identity and the packet
// its robot signed), and the interface of an estimator's durable journal of
// what it integrated. The LCM layer implements the journal as a signed,
// hash-chained LCM log (lcm/ros/durable_log_journal.hpp); estimator_node
// only appends, so the ROS layer needs neither LCM nor libsodium.
#include <cstdint>
#include <string>
#include <vector>

#include "unik_search/core/measurement.hpp"

namespace unik {

// A measurement with the identity it has on the team channel:
// (measurement.agent_id, boot_epoch, measurement.sequence).
struct MeasurementRecord {
  Measurement measurement;
  // [us since 1970] start of the robot's sequence counter; 0: the sensing
  // node does not number its runs (its sequences must then never repeat).
  int64_t boot_epoch = 0;
  int64_t sender_utime = 0;  // [us since 1970] when it was taken
  // The packet it arrived in, as its robot signed it (teammates' measurements
  // from the team link, durable logs); empty otherwise. Kept so that logs and
  // re-offers carry the original signature.
  std::vector<uint8_t> packet{};
};

// Every measurement an estimator integrates, in integration order, durable
// before anyone hears of it; an estimator that starts again reloads it
// (whoever opens the journal hands back what it already held).
class MeasurementJournal {
 public:
  virtual ~MeasurementJournal() = default;
  // Appends one integrated measurement; false with *error when it could not
  // be written (the belief keeps it; failures() counts it).
  virtual bool append(const MeasurementRecord& record, std::string* error) = 0;
  virtual const std::string& path() const = 0;
  // Whether appended records are signed (by the robot's own key).
  virtual bool signedLog() const = 0;
  virtual uint64_t appended() const = 0;
  virtual uint64_t failures() const = 0;
};

}  // namespace unik
