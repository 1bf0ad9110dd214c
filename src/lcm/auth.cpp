#include "unik_search/lcm/auth.hpp"

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <cinttypes>
#include <cstdio>
#include <cstring>
#include <sstream>
#include <stdexcept>

#include <sodium.h>

#include "unik_search/lcm/packet.hpp"

namespace unik {
namespace team {

static_assert(TeamKey::kBytes == crypto_auth_hmacsha512256_KEYBYTES, "team key size");
static_assert(kTagBytes == crypto_auth_hmacsha512256_BYTES, "tag size");
static_assert(TeamKey::kBytes >= crypto_generichash_KEYBYTES_MIN, "team key as BLAKE2b key");

namespace {
// Domain separation: a tag made for this protocol means nothing elsewhere.
constexpr char kDomain[] = "unik_search.lcm.v2";
constexpr char kMissionKeyDomain[] = "unik_search.mission_key.v2";
constexpr char kMissionMagic[] = "unik-mission-v1";

int hexValue(char c) {
  if (c >= '0' && c <= '9') return c - '0';
  if (c >= 'a' && c <= 'f') return c - 'a' + 10;
  if (c >= 'A' && c <= 'F') return c - 'A' + 10;
  return -1;
}

// Decodes exactly 2 * size hex digits; false on any other character.
bool decodeHex(const char* text, size_t size, uint8_t* out, size_t* bad_offset) {
  for (size_t i = 0; i < size; ++i) {
    const int hi = hexValue(text[2 * i]);
    const int lo = hexValue(text[2 * i + 1]);
    if (hi < 0 || lo < 0) {
      *bad_offset = hi < 0 ? 2 * i : 2 * i + 1;
      return false;
    }
    out[i] = static_cast<uint8_t>(hi * 16 + lo);
  }
  return true;
}

std::string encodeHex(const uint8_t* data, size_t size) {
  static const char digits[] = "0123456789abcdef";
  std::string hex;
  for (size_t i = 0; i < size; ++i) {
    hex += digits[data[i] >> 4];
    hex += digits[data[i] & 15];
  }
  return hex;
}

void initSodium() {
  if (sodium_init() < 0) throw std::runtime_error("libsodium failed to initialize");
}

std::string modeText(mode_t mode) {
  char text[8];
  std::snprintf(text, sizeof text, "%04o", static_cast<unsigned>(mode & 07777));
  return text;
}
}  // namespace

bool readCheckedFile(const std::string& path, const std::string& what, size_t max_bytes, bool secret,
                     std::string* contents, std::string* error) {
  contents->clear();
  if (path.empty()) {
    *error = "no " + what + " given";
    return false;
  }
  // O_NONBLOCK: a FIFO planted at the path must not hang the open.
  const int fd = ::open(path.c_str(), O_RDONLY | O_NOFOLLOW | O_CLOEXEC | O_NONBLOCK | O_NOCTTY);
  if (fd < 0) {
    const int err = errno;
    *error = what + " " + path + ": " + (err == ELOOP ? "is a symbolic link (refused: give the file itself)"
                                                      : std::string(std::strerror(err)));
    return false;
  }
  struct stat st {};
  bool ok = false;
  if (fstat(fd, &st) != 0) {
    *error = what + " " + path + ": " + std::strerror(errno);
  } else if (!S_ISREG(st.st_mode)) {
    *error = what + " " + path + " is not a regular file";
  } else if (st.st_uid != geteuid() && st.st_uid != 0) {
    *error = what + " " + path + " belongs to user " + std::to_string(st.st_uid) + ", not to this user (" +
             std::to_string(geteuid()) + ") or root; refusing it";
  } else if (secret && (st.st_mode & (S_IRWXG | S_IRWXO))) {
    *error = what + " " + path + " is accessible by group or others (mode " + modeText(st.st_mode) +
             "); refusing it: run chmod 600 " + path;
  } else if (!secret && (st.st_mode & (S_IWGRP | S_IWOTH))) {
    *error = what + " " + path + " is writable by group or others (mode " + modeText(st.st_mode) +
             "); refusing it: run chmod 644 " + path;
  } else if (static_cast<uint64_t>(st.st_size) > max_bytes) {
    *error = what + " " + path + " holds " + std::to_string(st.st_size) + " bytes, at most " +
             std::to_string(max_bytes) + " expected";
  } else {
    contents->resize(max_bytes + 1);
    size_t got = 0;
    ok = true;
    while (got < contents->size()) {
      const ssize_t n = ::read(fd, &(*contents)[got], contents->size() - got);
      if (n < 0 && errno == EINTR) continue;
      if (n < 0) {
        *error = what + " " + path + " could not be read: " + std::strerror(errno);
        ok = false;
        break;
      }
      if (n == 0) break;
      got += static_cast<size_t>(n);
    }
    if (ok && got > max_bytes) {
      *error = what + " " + path + " grew while being read (more than " + std::to_string(max_bytes) + " bytes)";
      ok = false;
    }
    if (secret) sodium_memzero(&(*contents)[got], contents->size() - got);
    contents->resize(ok ? got : 0);
  }
  ::close(fd);
  return ok;
}

bool writeNewPrivateFile(const std::string& path, const std::string& contents, std::string* error) {
  const int fd = ::open(path.c_str(), O_WRONLY | O_CREAT | O_EXCL | O_NOFOLLOW | O_CLOEXEC, 0600);
  if (fd < 0) {
    *error = "cannot create " + path + ": " + std::strerror(errno);
    return false;
  }
  const bool ok = ::write(fd, contents.data(), contents.size()) == static_cast<ssize_t>(contents.size()) &&
                  ::fsync(fd) == 0;
  if (!ok) *error = "cannot write " + path + ": " + std::strerror(errno);
  ::close(fd);
  return ok;
}

TeamKey::~TeamKey() { sodium_memzero(bytes_.data(), bytes_.size()); }

bool TeamKey::parse(const std::string& text, const std::string& where, TeamKey* key, std::string* error) {
  const size_t digits = 2 * kBytes;
  const bool newline = text.size() == digits + 1 && text.back() == '\n';
  if (text.size() != digits && !newline) {
    *error = "team key file " + where + " holds " + std::to_string(text.size()) + " bytes (" +
             (text.size() < digits ? "too short" : "too long") +
             "); a team key is exactly 64 hex digits and an optional newline "
             "(create one with: scripts/run unik_keygen team FILE)";
    return false;
  }
  TeamKey parsed;
  size_t bad = 0;
  if (!decodeHex(text.data(), kBytes, parsed.bytes_.data(), &bad)) {
    *error = "team key file " + where + " has a non-hex character at offset " + std::to_string(bad);
    return false;
  }
  if (sodium_is_zero(parsed.bytes_.data(), kBytes)) {
    *error = "team key file " + where + " holds an all-zero key";
    return false;
  }
  *key = parsed;
  return true;
}

bool TeamKey::load(const std::string& path, TeamKey* key, std::string* error) {
  std::string text;
  // Any small file is read, so that parse() names what is wrong with it.
  if (!readCheckedFile(path, "team key file", 4096, true, &text, error)) {
    if (path.empty() || error->find(std::strerror(ENOENT)) != std::string::npos) *error += " (create one with: scripts/run unik_keygen team FILE)";
    return false;
  }
  const bool ok = parse(text, path, key, error);
  sodium_memzero(&text[0], text.size());
  return ok;
}

bool TeamKey::generate(const std::string& path, std::string* error) {
  initSodium();
  TeamKey key;
  randombytes_buf(key.bytes_.data(), key.bytes_.size());
  std::string hex = encodeHex(key.bytes_.data(), kBytes) + "\n";
  const bool ok = writeNewPrivateFile(path, hex, error);
  sodium_memzero(&hex[0], hex.size());
  if (!ok) *error = "team key: " + *error;
  return ok;
}

TeamKey TeamKey::fromBytes(const std::array<uint8_t, kBytes>& bytes) {
  TeamKey key;
  key.bytes_ = bytes;
  return key;
}

std::string Mission::idHex() const { return encodeHex(id.data(), id.size()); }

std::string Mission::text() const {
  return std::string(kMissionMagic) + " " + idHex() + " " + std::to_string(not_before_utime) + " " +
         std::to_string(not_after_utime) + "\n";
}

bool Mission::parseId(const std::string& hex, std::array<uint8_t, kIdBytes>* id, std::string* error) {
  size_t bad = 0;
  if (hex.size() != 2 * kIdBytes) {
    *error = "a mission id is 32 hex digits, got " + std::to_string(hex.size()) + " characters";
    return false;
  }
  if (!decodeHex(hex.data(), kIdBytes, id->data(), &bad)) {
    *error = "mission id has a non-hex character at offset " + std::to_string(bad);
    return false;
  }
  return true;
}

bool Mission::parse(const std::string& text, const std::string& where, Mission* mission, std::string* error) {
  std::string body = text;
  if (!body.empty() && body.back() == '\n') body.pop_back();
  std::istringstream in(body);
  std::string magic, hex, extra;
  long long not_before = 0, not_after = 0;
  const std::string format = std::string("; the format is one line: ") + kMissionMagic +
                             " <32 hex digits> <not_before_utime> <not_after_utime> "
                             "(create one with: scripts/run unik_keygen mission FILE)";
  if (body.find('\n') != std::string::npos || !(in >> magic >> hex >> not_before >> not_after) || (in >> extra) ||
      magic != kMissionMagic) {
    *error = "mission file " + where + " is not a mission" + format;
    return false;
  }
  Mission parsed;
  if (!parseId(hex, &parsed.id, error)) {
    *error = "mission file " + where + ": " + *error;
    return false;
  }
  if (sodium_is_zero(parsed.id.data(), parsed.id.size())) {
    *error = "mission file " + where + " holds the all-zero mission id";
    return false;
  }
  if (not_before <= 0 || not_after <= not_before) {
    *error = "mission file " + where + ": the window [" + std::to_string(not_before) + ", " +
             std::to_string(not_after) + "] us is empty or not positive";
    return false;
  }
  parsed.not_before_utime = not_before;
  parsed.not_after_utime = not_after;
  *mission = parsed;
  return true;
}

bool Mission::load(const std::string& path, Mission* mission, std::string* error) {
  std::string text;
  if (!readCheckedFile(path, "mission file", 256, false, &text, error)) return false;
  return parse(text, path, mission, error);
}

Mission Mission::fresh(int64_t now_us, double duration_s) {
  initSodium();
  Mission m;
  randombytes_buf(m.id.data(), m.id.size());
  constexpr int64_t kClockSkewUs = int64_t{3600} * 1000000;  // robots' clocks may lag the operator's
  m.not_before_utime = std::max<int64_t>(1, now_us - kClockSkewUs);
  m.not_after_utime = now_us + static_cast<int64_t>(duration_s * 1e6);
  return m;
}

bool Mission::generate(const std::string& path, const Mission& mission, std::string* error) {
  if (!writeNewPrivateFile(path, mission.text(), error)) {
    *error = "mission: " + *error;
    return false;
  }
  return true;
}

Authenticator::Authenticator(const TeamKey& team_key, const Mission& mission) : mission_(mission) {
  initSodium();
  crypto_generichash_state state;
  crypto_generichash_init(&state, team_key.bytes().data(), TeamKey::kBytes, mission_key_.size());
  crypto_generichash_update(&state, reinterpret_cast<const unsigned char*>(kMissionKeyDomain),
                            sizeof kMissionKeyDomain);
  crypto_generichash_update(&state, mission.id.data(), mission.id.size());
  crypto_generichash_final(&state, mission_key_.data(), mission_key_.size());
  sodium_memzero(&state, sizeof state);
}

Authenticator::~Authenticator() { sodium_memzero(mission_key_.data(), mission_key_.size()); }

void Authenticator::mac(const std::string& channel, const uint8_t* data, size_t size,
                        uint8_t* out) const {
  crypto_auth_hmacsha512256_state state;
  crypto_auth_hmacsha512256_init(&state, mission_key_.data(), mission_key_.size());
  crypto_auth_hmacsha512256_update(&state, reinterpret_cast<const unsigned char*>(kDomain),
                                   sizeof kDomain);  // with its NUL
  crypto_auth_hmacsha512256_update(&state, mission_.id.data(), mission_.id.size());
  crypto_auth_hmacsha512256_update(&state, reinterpret_cast<const unsigned char*>(channel.c_str()),
                                   channel.size() + 1);
  crypto_auth_hmacsha512256_update(&state, data, size - kTagBytes);
  crypto_auth_hmacsha512256_final(&state, out);
  sodium_memzero(&state, sizeof state);
}

void Authenticator::sign(const std::string& channel, uint8_t* data, size_t size) const {
  if (size < kTagBytes) throw std::invalid_argument("packet shorter than its tag");
  mac(channel, data, size, data + size - kTagBytes);
}

bool Authenticator::verify(const std::string& channel, const uint8_t* data, size_t size) const {
  if (size < kTagBytes) return false;
  uint8_t expected[kTagBytes];
  mac(channel, data, size, expected);
  const bool ok = crypto_verify_32(expected, data + size - kTagBytes) == 0;
  sodium_memzero(expected, sizeof expected);
  return ok;
}

}  // namespace team
}  // namespace unik
