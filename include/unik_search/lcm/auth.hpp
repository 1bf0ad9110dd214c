#pragma once
// Team authentication: a pre-shared 32-byte key and a keyed MAC (libsodium
// crypto_auth, HMAC-SHA-512-256) over the channel name and every byte of a
// packet before its tag, which is the packet's last kTagBytes bytes.
#include <array>
#include <cstddef>
#include <cstdint>
#include <string>

namespace unik {
namespace team {

class TeamKey {
 public:
  static constexpr size_t kBytes = 32;

  // Reads a key file holding 64 hex digits (optionally followed by a newline)
  // or exactly 32 raw bytes. Refuses a missing or non-regular file, a file
  // that group or others may read or write (chmod 600), and a short or long
  // key, with a message naming the file and the fix.
  static bool load(const std::string& path, TeamKey* key, std::string* error);
  // Writes a fresh random key as hex with mode 0600; refuses to overwrite.
  static bool generate(const std::string& path, std::string* error);
  static TeamKey fromBytes(const std::array<uint8_t, kBytes>& bytes);

  const std::array<uint8_t, kBytes>& bytes() const { return bytes_; }

 private:
  std::array<uint8_t, kBytes> bytes_{};
};

class Authenticator {
 public:
  explicit Authenticator(const TeamKey& key);
  // Writes the tag into the last kTagBytes of data (size >= kTagBytes).
  void sign(const std::string& channel, uint8_t* data, size_t size) const;
  // Constant-time check of the tag in the last kTagBytes of data.
  bool verify(const std::string& channel, const uint8_t* data, size_t size) const;

 private:
  void mac(const std::string& channel, const uint8_t* data, size_t size, uint8_t* out) const;
  TeamKey key_;
};

}  // namespace team
}  // namespace unik
