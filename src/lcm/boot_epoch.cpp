#include "unik_search/lcm/boot_epoch.hpp"

#include <fcntl.h>
#include <unistd.h>

#include <cerrno>
#include <cstdio>
#include <cstring>
#include <sstream>

#include <sodium.h>

#include "unik_search/lcm/auth.hpp"

namespace unik::team {

namespace {
constexpr char kMagic[] = "unik-boot-counter-v1";
constexpr int64_t kMaxCounter = (int64_t{1} << (62 - kBootNonceBits)) - 1;
// fsync of the folder holding `file`, so that a rename into it is durable.
bool syncFolderOf(const std::string& file, std::string* error) {
  const size_t slash = file.find_last_of('/');
  const std::string folder = slash == std::string::npos ? "." : slash == 0 ? "/" : file.substr(0, slash);
  const int fd = ::open(folder.c_str(), O_RDONLY | O_DIRECTORY | O_CLOEXEC);
  const bool ok = fd >= 0 && ::fsync(fd) == 0;
  if (!ok) *error = "cannot fsync the folder " + folder + " of the boot counter file: " + std::strerror(errno);
  if (fd >= 0) ::close(fd);
  return ok;
}
}  // namespace

bool defaultBootCounterFile(const char* ros_home, const char* home, const std::string& file_name,
                            const std::string& parameter, std::string* path, std::string* error) {
  if (ros_home && *ros_home) {
    *path = std::string(ros_home) + "/unik_search/" + file_name;
    return true;
  }
  if (home && *home) {
    *path = std::string(home) + "/.ros/unik_search/" + file_name;
    return true;
  }
  *error = parameter + " is not set, and neither $ROS_HOME nor $HOME is: the boot counter needs a file that "
           "survives reboots (not /tmp); set the parameter to such a path, or $ROS_HOME or $HOME";
  return false;
}

bool readBootCounter(const std::string& counter_file, int64_t* counter_out, std::string* error) {
  int64_t counter = 0;
  if (::access(counter_file.c_str(), F_OK) == 0 || errno != ENOENT) {
    std::string text;
    if (!readCheckedFile(counter_file, "boot counter file", 64, false, &text, error)) return false;
    std::istringstream in(text);
    std::string magic, extra;
    long long value = -1;
    if (!(in >> magic >> value) || (in >> extra) || magic != kMagic || value < 0 || value >= kMaxCounter) {
      *error = "boot counter file " + counter_file + " is damaged (expected \"" + kMagic +
               " <n>\"); the bridge refuses to guess its epoch: restore the file, or delete it (teammates "
               "adopt the restarted, smaller epoch: it is sent after everything they accepted)";
      return false;
    }
    counter = value;
  }
  *counter_out = counter;
  return true;
}

bool writeBootCounter(const std::string& counter_file, int64_t counter, std::string* error) {
  if (counter < 0 || counter >= kMaxCounter) {
    *error = "boot counter " + std::to_string(counter) + " is outside [0, 2^38)";
    return false;
  }
  const std::string tmp = counter_file + ".tmp";
  const std::string text = std::string(kMagic) + " " + std::to_string(counter) + "\n";
  ::unlink(tmp.c_str());
  if (!writeNewPrivateFile(tmp, text, error)) {
    *error = "boot counter: " + *error;
    return false;
  }
  if (std::rename(tmp.c_str(), counter_file.c_str()) != 0) {
    *error = "cannot replace boot counter file " + counter_file + ": " + std::strerror(errno);
    return false;
  }
  if (!syncFolderOf(counter_file, error)) return false;
  return true;
}

bool nextBootEpoch(const std::string& counter_file, int64_t* epoch, std::string* error) {
  int64_t counter = 0;
  if (!readBootCounter(counter_file, &counter, error) || !writeBootCounter(counter_file, ++counter, error)) {
    return false;
  }
  if (sodium_init() < 0) {
    *error = "libsodium failed to initialize";
    return false;
  }
  const int64_t nonce = static_cast<int64_t>(randombytes_uniform(1u << kBootNonceBits));
  *epoch = (counter << kBootNonceBits) | nonce;
  return true;
}

}  // namespace unik::team
