#pragma once
// A bridge's boot epoch (numbers its heartbeats and requests; teammates
// adopt a new one when it is larger and never heard, or sent after
// everything they accepted from the robot, so a lost file costs no
// lock-out: TeamLink): a counter persisted in a file, incremented at every
// start, in the high bits and a random nonce in the low 24 bits. Not the
// wall clock, so a robot whose clock stepped back is not taken for a
// replay, and two starts never share an epoch.
#include <cstdint>
#include <string>

namespace unik::team {

constexpr int kBootNonceBits = 24;

// The default counter file <base>/unik_search/<file_name>, base $ROS_HOME
// or else $HOME/.ros (ros_home, home: those variables, null when unset).
// Never a folder under /tmp (lost at a reboot, so teammates would refuse the
// robot's restarted counter): false with a message naming `parameter` (the
// setting that gives the path) when neither variable is set or non-empty.
bool defaultBootCounterFile(const char* ros_home, const char* home, const std::string& file_name,
                            const std::string& parameter, std::string* path, std::string* error);

// Reads the counter file (format: "unik-boot-counter-v1 <n>" and a newline;
// a missing file counts as 0), writes n + 1 back (fsync'ed, then renamed
// over the old file, mode 0600, and the folder fsync'ed so that the rename
// survives a power loss) and returns the epoch
// ((n + 1) << kBootNonceBits) | nonce. False with a message naming the
// file when it cannot be read, parsed or written.
bool nextBootEpoch(const std::string& counter_file, int64_t* epoch, std::string* error);
// The two halves of nextBootEpoch: the counter n the file holds (0 when
// missing), and writing n (fsync'ed, renamed over the old file, the folder
// fsync'ed). unik_operator uses them to restart a lost operator sequence
// file at a given sequence.
bool readBootCounter(const std::string& counter_file, int64_t* counter, std::string* error);
bool writeBootCounter(const std::string& counter_file, int64_t counter, std::string* error);

}  // namespace unik::team
