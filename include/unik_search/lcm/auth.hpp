#pragma once
// Team authentication. A long-lived pre-shared 32-byte team key never signs
// a packet itself: every mission gets a random 128-bit id, and the key that
// signs is derived from the team key and that id (keyed BLAKE2b), so a
// recording of another mission never verifies in this one. Tags are
// HMAC-SHA-512-256 (libsodium crypto_auth) over a domain string, the mission
// id, the channel name and every byte of a packet before its tag (the
// packet's last kTagBytes bytes). Authenticator::sign/verify take any
// channel and byte string, so a new message type (operator commands) reuses
// them as they are; docs/security.md has the threat model.
#include <array>
#include <cstddef>
#include <cstdint>
#include <string>

namespace unik {
namespace team {

// Reads a small file once: opened with O_NOFOLLOW (a symlink is refused),
// then checked on the open descriptor (fstat: a regular file owned by this
// user or root; with `secret`, no permission for group or others), at most
// max_bytes read. `what` names the file in messages ("team key file").
bool readCheckedFile(const std::string& path, const std::string& what, size_t max_bytes, bool secret,
                     std::string* contents, std::string* error);
// Creates `path` with mode 0600 and writes `contents`; refuses to overwrite.
bool writeNewPrivateFile(const std::string& path, const std::string& contents, std::string* error);

class TeamKey {
 public:
  static constexpr size_t kBytes = 32;

  TeamKey() = default;
  TeamKey(const TeamKey& other) = default;
  TeamKey& operator=(const TeamKey& other) = default;
  ~TeamKey();  // wipes the key bytes (sodium_memzero)

  // Reads a key file in its one format: exactly 64 hex digits, optionally
  // followed by one newline (what generate writes). Refuses a symlink, a
  // non-regular file, a file of another user, a file group or others may
  // access (chmod 600), any other content (raw bytes, passphrases, extra
  // lines) and the all-zero key, with a message naming the file and the fix.
  static bool load(const std::string& path, TeamKey* key, std::string* error);
  // Parses the file format above (`where` names the source in messages).
  static bool parse(const std::string& text, const std::string& where, TeamKey* key, std::string* error);
  // Writes a fresh random key as hex with mode 0600; refuses to overwrite.
  static bool generate(const std::string& path, std::string* error);
  static TeamKey fromBytes(const std::array<uint8_t, kBytes>& bytes);

  const std::array<uint8_t, kBytes>& bytes() const { return bytes_; }

 private:
  std::array<uint8_t, kBytes> bytes_{};
};

// A mission: its random id and the time window [not_before, not_after] [us
// since 1970] outside which teammates' timestamps are refused. File format,
// one line: "unik-mission-v1 <32 hex digits> <not_before_utime> <not_after_utime>"
// and an optional newline. Not secret (it travels in every packet), but
// only its owner may write it.
struct Mission {
  static constexpr size_t kIdBytes = 16;
  std::array<uint8_t, kIdBytes> id{};
  int64_t not_before_utime = 0;
  int64_t not_after_utime = 0;

  std::string idHex() const;
  std::string text() const;  // the file format
  bool contains(int64_t utime) const { return utime >= not_before_utime && utime <= not_after_utime; }

  static bool parse(const std::string& text, const std::string& where, Mission* mission, std::string* error);
  // Parses 32 hex digits (a mission id given on a command line).
  static bool parseId(const std::string& hex, std::array<uint8_t, kIdBytes>* id, std::string* error);
  static bool load(const std::string& path, Mission* mission, std::string* error);
  // A fresh random id valid from now_us - 1 h to now_us + duration_s.
  static Mission fresh(int64_t now_us, double duration_s);
  static bool generate(const std::string& path, const Mission& mission, std::string* error);
};

class Authenticator {
 public:
  // Derives the mission key: BLAKE2b-256 keyed with the team key over a
  // domain string and the mission id (crypto_generichash).
  Authenticator(const TeamKey& team_key, const Mission& mission);
  ~Authenticator();  // wipes the mission key
  Authenticator(const Authenticator&) = delete;
  Authenticator& operator=(const Authenticator&) = delete;

  const Mission& mission() const { return mission_; }
  // Writes the tag into the last kTagBytes of data (size >= kTagBytes).
  void sign(const std::string& channel, uint8_t* data, size_t size) const;
  // Constant-time check of the tag in the last kTagBytes of data.
  bool verify(const std::string& channel, const uint8_t* data, size_t size) const;

 private:
  void mac(const std::string& channel, const uint8_t* data, size_t size, uint8_t* out) const;
  Mission mission_;
  std::array<uint8_t, TeamKey::kBytes> mission_key_{};
};

}  // namespace team
}  // namespace unik
