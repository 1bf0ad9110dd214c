#include "unik_search/lcm/auth.hpp"

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>
#include <fstream>
#include <iterator>
#include <stdexcept>
#include <vector>

#include <sodium.h>

#include "unik_search/lcm/packet.hpp"

namespace unik {
namespace team {

static_assert(TeamKey::kBytes == crypto_auth_hmacsha512256_KEYBYTES, "team key size");
static_assert(kTagBytes == crypto_auth_hmacsha512256_BYTES, "tag size");

namespace {
// Domain separation: a tag made for this protocol means nothing elsewhere.
constexpr char kDomain[] = "unik_search.lcm.v1";

int hexValue(char c) {
  if (c >= '0' && c <= '9') return c - '0';
  if (c >= 'a' && c <= 'f') return c - 'a' + 10;
  if (c >= 'A' && c <= 'F') return c - 'A' + 10;
  return -1;
}

void initSodium() {
  if (sodium_init() < 0) throw std::runtime_error("libsodium failed to initialize");
}
}  // namespace

bool TeamKey::load(const std::string& path, TeamKey* key, std::string* error) {
  struct stat st {};
  if (path.empty()) {
    *error = "no team key file given";
    return false;
  }
  if (stat(path.c_str(), &st) != 0) {
    *error = "team key file " + path + ": " + std::strerror(errno) +
             " (create one with: scripts/run unik_lcm_tool keygen " + path + ")";
    return false;
  }
  if (!S_ISREG(st.st_mode)) {
    *error = "team key file " + path + " is not a regular file";
    return false;
  }
  if (st.st_mode & (S_IRWXG | S_IRWXO)) {
    char mode[8];
    std::snprintf(mode, sizeof mode, "%04o", static_cast<unsigned>(st.st_mode & 07777));
    *error = "team key file " + path + " is accessible by group or others (mode " + mode +
             "); refusing it: run chmod 600 " + path;
    return false;
  }
  std::ifstream in(path, std::ios::binary);
  const std::vector<char> text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  if (!in.good() && !in.eof()) {
    *error = "team key file " + path + " could not be read";
    return false;
  }
  TeamKey parsed;
  if (text.size() == kBytes) {
    std::memcpy(parsed.bytes_.data(), text.data(), kBytes);
  } else {
    size_t end = text.size();
    while (end > 0 && (text[end - 1] == '\n' || text[end - 1] == '\r')) --end;
    if (end != 2 * kBytes) {
      *error = "team key file " + path + " holds " + std::to_string(text.size()) +
               " bytes; a key is 64 hex digits or 32 raw bytes (too short or too long)";
      return false;
    }
    for (size_t i = 0; i < kBytes; ++i) {
      const int hi = hexValue(text[2 * i]);
      const int lo = hexValue(text[2 * i + 1]);
      if (hi < 0 || lo < 0) {
        *error = "team key file " + path + " has a non-hex character at offset " +
                 std::to_string(hi < 0 ? 2 * i : 2 * i + 1);
        return false;
      }
      parsed.bytes_[i] = static_cast<uint8_t>(hi * 16 + lo);
    }
  }
  if (sodium_is_zero(parsed.bytes_.data(), kBytes)) {
    *error = "team key file " + path + " holds an all-zero key";
    return false;
  }
  *key = parsed;
  return true;
}

bool TeamKey::generate(const std::string& path, std::string* error) {
  initSodium();
  std::array<uint8_t, kBytes> bytes{};
  randombytes_buf(bytes.data(), bytes.size());
  std::string hex;
  static const char digits[] = "0123456789abcdef";
  for (uint8_t b : bytes) {
    hex += digits[b >> 4];
    hex += digits[b & 15];
  }
  hex += '\n';
  const int fd = ::open(path.c_str(), O_WRONLY | O_CREAT | O_EXCL, 0600);
  if (fd < 0) {
    *error = "cannot create team key file " + path + ": " + std::strerror(errno);
    return false;
  }
  const bool ok = ::write(fd, hex.data(), hex.size()) == static_cast<ssize_t>(hex.size());
  ::close(fd);
  if (!ok) *error = "cannot write team key file " + path;
  return ok;
}

TeamKey TeamKey::fromBytes(const std::array<uint8_t, kBytes>& bytes) {
  TeamKey key;
  key.bytes_ = bytes;
  return key;
}

Authenticator::Authenticator(const TeamKey& key) : key_(key) { initSodium(); }

void Authenticator::mac(const std::string& channel, const uint8_t* data, size_t size,
                        uint8_t* out) const {
  crypto_auth_hmacsha512256_state state;
  crypto_auth_hmacsha512256_init(&state, key_.bytes().data(), TeamKey::kBytes);
  crypto_auth_hmacsha512256_update(&state, reinterpret_cast<const unsigned char*>(kDomain),
                                   sizeof kDomain);  // with its NUL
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
  return crypto_verify_32(expected, data + size - kTagBytes) == 0;
}

}  // namespace team
}  // namespace unik
