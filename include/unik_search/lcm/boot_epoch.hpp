#pragma once
// A bridge's boot epoch (numbers its heartbeats and requests; teammates
// refuse anything not newer than what they heard): a counter persisted in a
// file, incremented at every start, in the high bits and a random nonce in
// the low 24 bits. Not the wall clock, so a robot whose clock stepped back
// is not taken for a replay, and two starts never share an epoch.
#include <cstdint>
#include <string>

namespace unik::team {

constexpr int kBootNonceBits = 24;

// Reads the counter file (format: "unik-boot-counter-v1 <n>" and a newline;
// a missing file counts as 0), writes n + 1 back (fsync'ed, then renamed
// over the old file, mode 0600) and returns the epoch
// ((n + 1) << kBootNonceBits) | nonce. False with a message naming the
// file when it cannot be read, parsed or written.
bool nextBootEpoch(const std::string& counter_file, int64_t* epoch, std::string* error);
// The two halves of nextBootEpoch: the counter n the file holds (0 when
// missing), and writing n (fsync'ed, renamed over the old file). unik_operator
// uses them to restart a lost operator sequence file at a given sequence.
bool readBootCounter(const std::string& counter_file, int64_t* counter, std::string* error);
bool writeBootCounter(const std::string& counter_file, int64_t counter, std::string* error);

}  // namespace unik::team
