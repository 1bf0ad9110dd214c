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

namespace unik::team {

static_assert(TeamKey::kBytes == crypto_auth_hmacsha512256_KEYBYTES, "team key size");
static_assert(kTagBytes == crypto_auth_hmacsha512256_BYTES, "tag size");
static_assert(TeamKey::kBytes >= crypto_generichash_KEYBYTES_MIN, "team key as BLAKE2b key");
static_assert(kSignatureBytes == crypto_sign_BYTES, "signature size");
static_assert(RobotKey::kSeedBytes == crypto_sign_SEEDBYTES, "robot key seed size");
static_assert(sizeof(PublicKey) == crypto_sign_PUBLICKEYBYTES, "public key size");
static_assert(kReceiverMacBytes >= crypto_generichash_BYTES_MIN, "receiver MAC as BLAKE2b output");

namespace {
// Domain separation: a tag made for this protocol means nothing elsewhere.
constexpr char kDomain[] = "unik_search.lcm.v2";
constexpr char kMissionKeyDomain[] = "unik_search.mission_key.v2";
// v2: the mission authority's public key added (v1 is refused by name).
constexpr char kMissionMagicV1[] = "unik-mission-v1";
constexpr char kMissionMagic[] = "unik-mission-v2";
constexpr char kRosterSignatureDomain[] = "unik_search.roster_signature.v1";
constexpr char kSignatureDomain[] = "unik_search.robot_signature.v1";
constexpr char kRosterKeyDomain[] = "unik_search.roster_key.v1";
// v1: robots; v2: observers too; v3: operators and a version. This build
// reads v3 only (earlier ones refuse it by its first line).
constexpr char kRosterMagicV1[] = "unik-roster-v1";
constexpr char kRosterMagicV2[] = "unik-roster-v2";
constexpr char kRosterMagic[] = "unik-roster-v3";
constexpr char kPublicKeyMagic[] = "unik-robot-public-key-v1";
constexpr char kObserverPublicKeyMagic[] = "unik-observer-public-key-v1";
constexpr char kOperatorPublicKeyMagic[] = "unik-operator-public-key-v1";
constexpr char kAuthorityPublicKeyMagic[] = "unik-authority-public-key-v1";
constexpr char kPairKeyDomain[] = "unik_search.pair_key.v1";
constexpr char kReceiverMacDomain[] = "unik_search.receiver_mac.v1";
constexpr size_t kMaxRosterBytes = 1 << 20;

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

void initSodium() {
  if (sodium_init() < 0) throw std::runtime_error("libsodium failed to initialize");
}

std::string modeText(mode_t mode) {
  char text[8];
  std::snprintf(text, sizeof text, "%04o", static_cast<unsigned>(mode & 07777));
  return text;
}
}  // namespace

std::string toHex(const uint8_t* data, size_t size) {
  static const char digits[] = "0123456789abcdef";
  std::string hex;
  for (size_t i = 0; i < size; ++i) {
    hex += digits[data[i] >> 4];
    hex += digits[data[i] & 15];
  }
  return hex;
}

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

bool parseHexKey(const std::string& text, const std::string& what, const std::string& where,
                 const std::string& hint, std::array<uint8_t, 32>* bytes, std::string* error) {
  constexpr size_t kKeyBytes = 32;
  const size_t digits = 2 * kKeyBytes;
  const bool newline = text.size() == digits + 1 && text.back() == '\n';
  if (text.size() != digits && !newline) {
    *error = what + " " + where + " holds " + std::to_string(text.size()) + " bytes (" +
             (text.size() < digits ? "too short" : "too long") +
             "); a key file is exactly 64 hex digits and an optional newline (" + hint + ")";
    return false;
  }
  std::array<uint8_t, kKeyBytes> parsed{};
  size_t bad = 0;
  const bool hex = decodeHex(text.data(), kKeyBytes, parsed.data(), &bad);
  const bool zero = hex && sodium_is_zero(parsed.data(), kKeyBytes);
  if (hex && !zero) *bytes = parsed;
  sodium_memzero(parsed.data(), parsed.size());
  if (!hex) {
    *error = what + " " + where + " has a non-hex character at offset " + std::to_string(bad);
    return false;
  }
  if (zero) {
    *error = what + " " + where + " holds an all-zero key";
    return false;
  }
  return true;
}

bool loadHexKey(const std::string& path, const std::string& what, bool secret, const std::string& hint,
                std::array<uint8_t, 32>* bytes, std::string* error) {
  std::string text;
  // Any small file is read, so that parseHexKey() names what is wrong with it.
  if (!readCheckedFile(path, what, 4096, secret, &text, error)) {
    if (path.empty() || error->find(std::strerror(ENOENT)) != std::string::npos) *error += " (" + hint + ")";
    return false;
  }
  const bool ok = parseHexKey(text, what, path, hint, bytes, error);
  sodium_memzero(&text[0], text.size());
  return ok;
}

namespace {
constexpr char kTeamKeyHint[] = "create one with: scripts/run unik_keygen team FILE";
constexpr char kRobotKeyHint[] = "create one with: scripts/run unik_keygen robot FILE";
constexpr char kObserverKeyHint[] = "create one with: scripts/run unik_keygen observer FILE";
constexpr char kOperatorKeyHint[] = "create one with: scripts/run unik_keygen operator FILE";
constexpr char kAuthorityKeyHint[] = "create one with: scripts/run unik_keygen authority FILE";
constexpr KeyRole kRoles[] = {KeyRole::kRobot, KeyRole::kObserver, KeyRole::kOperator, KeyRole::kAuthority};

const char* roleName(KeyRole role) {
  switch (role) {
    case KeyRole::kRobot: return "robot";
    case KeyRole::kObserver: return "observer";
    case KeyRole::kOperator: return "operator";
    case KeyRole::kAuthority: break;
  }
  return "authority";
}
const char* roleArticle(KeyRole role) {
  switch (role) {
    case KeyRole::kRobot: return "a robot";
    case KeyRole::kObserver: return "an observer";
    case KeyRole::kOperator: return "an operator";
    case KeyRole::kAuthority: break;
  }
  return "the mission authority";
}
const char* publicKeyMagic(KeyRole role) {
  switch (role) {
    case KeyRole::kRobot: return kPublicKeyMagic;
    case KeyRole::kObserver: return kObserverPublicKeyMagic;
    case KeyRole::kOperator: return kOperatorPublicKeyMagic;
    case KeyRole::kAuthority: break;
  }
  return kAuthorityPublicKeyMagic;
}
const char* keyHint(KeyRole role) {
  switch (role) {
    case KeyRole::kRobot: return kRobotKeyHint;
    case KeyRole::kObserver: return kObserverKeyHint;
    case KeyRole::kOperator: return kOperatorKeyHint;
    case KeyRole::kAuthority: break;
  }
  return kAuthorityKeyHint;
}
}  // namespace

bool TeamKey::parse(const std::string& text, const std::string& where, TeamKey* key, std::string* error) {
  return parseHexKey(text, "team key file", where, kTeamKeyHint, &key->bytes_, error);
}

bool TeamKey::load(const std::string& path, TeamKey* key, std::string* error) {
  return loadHexKey(path, "team key file", true, kTeamKeyHint, &key->bytes_, error);
}

bool TeamKey::generate(const std::string& path, std::string* error) {
  initSodium();
  TeamKey key;
  randombytes_buf(key.bytes_.data(), key.bytes_.size());
  std::string hex = toHex(key.bytes_.data(), kBytes) + "\n";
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

std::string Mission::idHex() const { return toHex(id.data(), id.size()); }

std::string Mission::text() const {
  return std::string(kMissionMagic) + " " + idHex() + " " + std::to_string(not_before_utime) + " " +
         std::to_string(not_after_utime) + " " + toHex(authority.data(), authority.size()) + "\n";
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
  std::string magic, hex, authority_hex, extra;
  long long not_before = 0, not_after = 0;
  const std::string make = "scripts/run unik_keygen authority AUTHORITY (kept offline), then scripts/run "
                           "unik_keygen mission FILE --authority AUTHORITY.pub";
  const std::string format = std::string("; the format is one line: ") + kMissionMagic +
                             " <32 hex digits> <not_before_utime> <not_after_utime> <authority public key, 64 hex "
                             "digits> (create one with: " + make + ")";
  if (body.compare(0, sizeof kMissionMagicV1, std::string(kMissionMagicV1) + " ") == 0) {
    *error = "mission file " + where + " is a " + kMissionMagicV1 + " mission of an earlier build (no mission "
             "authority: anyone with the team key could make its rosters); refusing it: make a new one with: " + make;
    return false;
  }
  if (body.find('\n') != std::string::npos || !(in >> magic >> hex >> not_before >> not_after >> authority_hex) ||
      (in >> extra) || magic != kMissionMagic) {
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
  if (!parseHexKey(authority_hex, "mission file", where + " (its authority public key)", make, &parsed.authority,
                   error)) {
    return false;
  }
  *mission = parsed;
  return true;
}

bool Mission::load(const std::string& path, Mission* mission, std::string* error) {
  std::string text;
  if (!readCheckedFile(path, "mission file", 256, false, &text, error)) return false;
  return parse(text, path, mission, error);
}

Mission Mission::fresh(int64_t now_us, double duration_s, const PublicKey& authority) {
  initSodium();
  Mission m;
  m.authority = authority;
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

RobotKey::~RobotKey() { sodium_memzero(secret_.data(), secret_.size()); }

RobotKey RobotKey::fromSeed(const std::array<uint8_t, kSeedBytes>& seed) {
  initSodium();
  RobotKey key;
  crypto_sign_seed_keypair(key.public_.data(), key.secret_.data(), seed.data());
  return key;
}

bool RobotKey::load(const std::string& path, RobotKey* key, std::string* error, KeyRole role) {
  std::array<uint8_t, kSeedBytes> seed{};
  if (!loadHexKey(path, std::string(roleName(role)) + " key file", true, keyHint(role), &seed, error)) {
    return false;
  }
  *key = fromSeed(seed);
  sodium_memzero(seed.data(), seed.size());
  return true;
}

bool RobotKey::loadPublic(const std::string& path, PublicKey* key, std::string* error, KeyRole role) {
  const std::string what = std::string(roleName(role)) + " public key file";
  const std::string hint = std::string("the FILE.pub that scripts/run unik_keygen ") + roleName(role) + " FILE writes";
  std::string text;
  if (!readCheckedFile(path, what, 4096, false, &text, error)) return false;
  // Its own header: a secret key file (64 bare hex digits) given by mistake
  // is refused, never copied into a roster that every robot receives; so is
  // the public key of another role (a robot is never listed as an observer
  // or an operator: a robot key never signs commands).
  const std::string magic = std::string(publicKeyMagic(role)) + " ";
  if (text.compare(0, magic.size(), magic) != 0) {
    std::string other_magic;
    KeyRole other = role;
    for (KeyRole r : kRoles) {
      const std::string m = std::string(publicKeyMagic(r)) + " ";
      if (r != role && text.compare(0, m.size(), m) == 0) {
        other = r;
        other_magic = m;
      }
    }
    sodium_memzero(&text[0], text.size());
    *error = what + " " + path +
             (!other_magic.empty() ? std::string(" is the public key of ") + roleArticle(other) + " ('" +
                                         other_magic + "...'), not of " + roleArticle(role) + " (give " + hint + ")"
                                   : " does not start with '" + magic + "' (is it the secret key? give " + hint + ")");
    return false;
  }
  return parseHexKey(text.substr(magic.size()), what, path, hint, key, error);
}

bool RobotKey::generate(const std::string& secret_path, const std::string& public_path, std::string* error,
                        KeyRole role) {
  initSodium();
  std::array<uint8_t, kSeedBytes> seed{};
  randombytes_buf(seed.data(), seed.size());
  const RobotKey key = fromSeed(seed);
  std::string hex = toHex(seed.data(), seed.size()) + "\n";
  sodium_memzero(seed.data(), seed.size());
  const bool ok = writeNewPrivateFile(secret_path, hex, error) &&
                  writeNewPrivateFile(public_path,
                                      std::string(publicKeyMagic(role)) + " " +
                                          toHex(key.public_.data(), key.public_.size()) + "\n",
                                      error);
  sodium_memzero(&hex[0], hex.size());
  if (!ok) *error = std::string(roleName(role)) + " key: " + *error;
  return ok;
}

void RobotKey::sign(const uint8_t* message, size_t size, uint8_t* out) const {
  crypto_sign_detached(out, nullptr, message, size, secret_.data());
}

bool RobotKey::pairKey(int me, int other, const PublicKey& other_public, const uint8_t* mission_id,
                       size_t mission_bytes, std::array<uint8_t, 32>* out) const {
  uint8_t own_curve[crypto_scalarmult_curve25519_BYTES], other_curve[crypto_scalarmult_curve25519_BYTES];
  uint8_t shared[crypto_scalarmult_BYTES];
  bool ok = crypto_sign_ed25519_pk_to_curve25519(other_curve, other_public.data()) == 0 &&
            crypto_sign_ed25519_sk_to_curve25519(own_curve, secret_.data()) == 0 &&
            crypto_scalarmult(shared, own_curve, other_curve) == 0;  // -1: a low-order point
  if (ok) {
    // Both (id, roster key) in id order: the two robots hash the same bytes.
    const bool me_first = me < other;
    const int ids[2] = {me_first ? me : other, me_first ? other : me};
    const PublicKey* keys[2] = {me_first ? &public_ : &other_public, me_first ? &other_public : &public_};
    crypto_generichash_state state;
    crypto_generichash_init(&state, shared, sizeof shared, out->size());
    crypto_generichash_update(&state, reinterpret_cast<const unsigned char*>(kPairKeyDomain), sizeof kPairKeyDomain);
    crypto_generichash_update(&state, mission_id, mission_bytes);
    for (int k = 0; k < 2; ++k) {
      const uint8_t id[2] = {static_cast<uint8_t>(static_cast<uint16_t>(ids[k]) >> 8), static_cast<uint8_t>(ids[k])};
      crypto_generichash_update(&state, id, sizeof id);
      crypto_generichash_update(&state, keys[k]->data(), keys[k]->size());
    }
    crypto_generichash_final(&state, out->data(), out->size());
    sodium_memzero(&state, sizeof state);
  }
  sodium_memzero(own_curve, sizeof own_curve);
  sodium_memzero(shared, sizeof shared);
  return ok;
}

namespace {
// The roster's MAC key: BLAKE2b-256 keyed with the team key over a domain
// string and the mission id, so a roster of another mission never verifies.
void rosterTag(const TeamKey& team_key, const Mission& mission, const std::string& body, uint8_t* tag) {
  initSodium();
  uint8_t key[crypto_auth_hmacsha512256_KEYBYTES];
  crypto_generichash_state state;
  crypto_generichash_init(&state, team_key.bytes().data(), TeamKey::kBytes, sizeof key);
  crypto_generichash_update(&state, reinterpret_cast<const unsigned char*>(kRosterKeyDomain), sizeof kRosterKeyDomain);
  crypto_generichash_update(&state, mission.id.data(), mission.id.size());
  crypto_generichash_final(&state, key, sizeof key);
  crypto_auth_hmacsha512256(tag, reinterpret_cast<const unsigned char*>(body.data()), body.size(), key);
  sodium_memzero(key, sizeof key);
  sodium_memzero(&state, sizeof state);
}

std::string rosterBody(const Mission& mission, const Roster& roster) {
  std::string body = std::string(kRosterMagic) + " " + mission.idHex() + " " + std::to_string(roster.version) + "\n";
  for (const auto& [robot, key] : roster.keys) {
    body += "robot " + std::to_string(robot) + " " + toHex(key.data(), key.size()) + "\n";
  }
  for (const auto& [n, key] : roster.observers) {
    body += "observer " + std::to_string(n) + " " + toHex(key.data(), key.size()) + "\n";
  }
  for (const auto& [n, key] : roster.operators) {
    body += "operator " + std::to_string(n) + " " + toHex(key.data(), key.size()) + "\n";
  }
  return body;
}
}  // namespace

const PublicKey* Roster::find(int robot) const {
  auto it = keys.find(robot);
  return it == keys.end() ? nullptr : &it->second;
}

const PublicKey* Roster::findOperator(int n) const {
  auto it = operators.find(n);
  return it == operators.end() ? nullptr : &it->second;
}

bool Roster::operatorOf(const PublicKey& key, int* n) const {
  for (const auto& [number, k] : operators) {
    if (k != key) continue;
    *n = number;
    return true;
  }
  return false;
}

bool Roster::holderOf(const PublicKey& key, int* id) const {
  for (const auto& [robot, k] : keys) {
    if (k != key) continue;
    *id = robot;
    return true;
  }
  for (const auto& [n, k] : observers) {
    if (k != key) continue;
    *id = observerReceiverId(n);
    return true;
  }
  return false;
}

namespace {
// What the mission authority signs: domain (with its NUL), mission id, the
// roster's text before its signature line.
std::string rosterSignedMessage(const Mission& mission, const std::string& signed_text) {
  return std::string(kRosterSignatureDomain, sizeof kRosterSignatureDomain) +
         std::string(mission.id.begin(), mission.id.end()) + signed_text;
}
}  // namespace

std::string Roster::text(const TeamKey& team_key, const Mission& mission, const RobotKey& authority) const {
  if (authority.publicKey() != mission.authority) {
    throw std::invalid_argument("the authority key given is not the mission's authority (" +
                                toHex(mission.authority.data(), mission.authority.size()) + ")");
  }
  const std::string body = rosterBody(mission, *this);
  uint8_t tag[crypto_auth_hmacsha512256_BYTES];
  rosterTag(team_key, mission, body, tag);
  const std::string tagged = body + "tag " + toHex(tag, sizeof tag) + "\n";
  const std::string message = rosterSignedMessage(mission, tagged);
  uint8_t signature[kSignatureBytes];
  authority.sign(reinterpret_cast<const uint8_t*>(message.data()), message.size(), signature);
  return tagged + "signature " + toHex(signature, sizeof signature) + "\n";
}

bool Roster::parse(const std::string& text, const std::string& where, const TeamKey& team_key,
                   const Mission& mission, Roster* roster, std::string* error) {
  const std::string make = "scripts/run unik_keygen roster FILE --key TEAM_KEY --mission MISSION --authority-key "
                           "AUTHORITY ID=ROBOT.pub... --operator OPERATOR.pub [--observer OBSERVER.pub]";
  const std::string format = std::string("; the format is a line '") + kRosterMagic +
                             " <mission id> <version>', one line 'robot <id> <64 hex digits>' per robot, "
                             "'observer <n> <64 hex digits>' per observer, 'operator <n> <64 hex digits>' per "
                             "operator, a line 'tag <64 hex digits>' and a last line 'signature <128 hex digits>' "
                             "(create one with: " + make + ")";
  const std::string name = "roster file " + where;
  std::vector<std::string> lines;
  size_t start = 0;
  while (start < text.size()) {
    const size_t end = text.find('\n', start);
    if (end == std::string::npos) {
      lines.push_back(text.substr(start));
      break;
    }
    lines.push_back(text.substr(start, end - start));
    start = end + 1;
  }
  if (lines.size() < 3) {
    *error = name + " is not a roster (" + std::to_string(lines.size()) + " lines)" + format;
    return false;
  }
  // The last line: the mission authority's signature of every byte before it.
  std::string text_signed;
  uint8_t signature[kSignatureBytes];
  {
    std::istringstream last(lines.back());
    std::string word, signature_hex, more;
    size_t bad_digit = 0;
    const bool signed_line = (last >> word >> signature_hex) && !(last >> more) && word == "signature" &&
                             signature_hex.size() == 2 * sizeof signature &&
                             decodeHex(signature_hex.data(), sizeof signature, signature, &bad_digit);
    const std::string first = lines.front().substr(0, lines.front().find(' '));
    if (!signed_line && first == kRosterMagic) {
      *error = name + " has no valid last line 'signature <128 hex digits>' (a roster not signed by the mission "
               "authority is refused)" + format;
      return false;
    }
    if (signed_line) {
      text_signed = text.substr(0, text.size() - lines.back().size() - (text.back() == '\n' ? 1 : 0));
      lines.pop_back();
    }
  }
  std::istringstream head(lines.front());
  std::string magic, hex, extra;
  long long version = 0;
  head >> magic;
  if (magic == kRosterMagicV1 || magic == kRosterMagicV2) {
    *error = name + " is a " + magic + " roster of an earlier build (no operator keys: anyone holding the team "
             "key could send operator commands); refusing it: make a " + kRosterMagic + " roster with: " + make;
    return false;
  }
  if (magic != kRosterMagic || !(head >> hex >> version) || (head >> extra)) {
    *error = name + " is not a roster" + format;
    return false;
  }
  Roster parsed;
  if (!Mission::parseId(hex, &parsed.mission_id, error)) {
    *error = name + ": " + *error;
    return false;
  }
  if (parsed.mission_id != mission.id) {
    Mission other;
    other.id = parsed.mission_id;
    *error = name + " is the roster of mission " + other.idHex() + ", not of this mission " + mission.idHex() +
             "; refusing it (make one for this mission: " + make + ")";
    return false;
  }
  if (version < 1) {
    *error = name + ": version " + std::to_string(version) + " is not >= 1" + format;
    return false;
  }
  parsed.version = version;
  std::map<PublicKey, std::string> seen_keys;  // key -> "robot 2" / "observer 1" / "operator 1"
  for (size_t i = 1; i + 1 < lines.size(); ++i) {
    std::istringstream in(lines[i]);
    std::string word, key_hex;
    long long id = -1;
    const std::string line = name + " line " + std::to_string(i + 1);
    if (!(in >> word >> id >> key_hex) || (in >> extra) ||
        (word != "robot" && word != "observer" && word != "operator")) {
      *error = line + " is not 'robot <id> <64 hex digits>', 'observer <n> ...' nor 'operator <n> ...'" + format;
      return false;
    }
    const bool robot = word == "robot";
    const long long lowest = robot ? 0 : 1, highest = robot ? 32767 : word == "observer" ? kMaxReceivers : kMaxOperators;
    if (id < lowest || id > highest) {
      *error = line + ": " + word + (robot ? " id " : " number ") + std::to_string(id) + " is outside [" +
               std::to_string(lowest) + ", " + std::to_string(highest) + "]";
      return false;
    }
    const std::string holder = word + " " + std::to_string(id);
    PublicKey key{};
    if (!parseHexKey(key_hex, "public key of " + holder, "in " + line,
                     std::string("the FILE.pub of scripts/run unik_keygen ") + word + " FILE", &key, error)) {
      return false;
    }
    std::map<int, PublicKey>& role = robot ? parsed.keys : word == "observer" ? parsed.observers : parsed.operators;
    if (role.count(static_cast<int>(id))) {
      *error = line + ": " + holder + " is listed twice";
      return false;
    }
    if (seen_keys.count(key)) {
      *error = line + ": " + holder + " has the public key of " + seen_keys[key] +
               " (every robot, observer and operator needs its own key: a robot or observer key never signs "
               "operator commands)";
      return false;
    }
    seen_keys[key] = holder;
    role[static_cast<int>(id)] = key;
  }
  std::istringstream tail(lines.back());
  std::string tag_hex;
  uint8_t tag[crypto_auth_hmacsha512256_BYTES];
  size_t bad = 0;
  if (!(tail >> magic >> tag_hex) || (tail >> extra) || magic != "tag" || tag_hex.size() != 2 * sizeof tag ||
      !decodeHex(tag_hex.data(), sizeof tag, tag, &bad)) {
    *error = name + " has no valid last line 'tag <64 hex digits>' (unsigned roster refused)" + format;
    return false;
  }
  const std::string body = text_signed.substr(0, text_signed.size() - lines.back().size() - 1);
  uint8_t expected[crypto_auth_hmacsha512256_BYTES];
  rosterTag(team_key, mission, body, expected);
  const bool ok = crypto_verify_32(expected, tag) == 0;
  sodium_memzero(expected, sizeof expected);
  if (!ok) {
    *error = name + ": its tag does not verify with this team key for mission " + mission.idHex() +
             " (made with another team key, or edited); refusing it";
    return false;
  }
  const std::string message = rosterSignedMessage(mission, text_signed);
  if (sodium_is_zero(mission.authority.data(), mission.authority.size()) ||
      crypto_sign_verify_detached(signature, reinterpret_cast<const unsigned char*>(message.data()), message.size(),
                                  mission.authority.data()) != 0) {
    *error = name + ": its signature does not verify under the mission authority's key " +
             toHex(mission.authority.data(), mission.authority.size()) +
             " (made without the authority's secret key, e.g. with the team key alone, or edited); refusing it";
    return false;
  }
  *roster = parsed;
  return true;
}

bool Roster::load(const std::string& path, const TeamKey& team_key, const Mission& mission, Roster* roster,
                  std::string* error) {
  std::string text;
  if (!readCheckedFile(path, "roster file", kMaxRosterBytes, false, &text, error)) return false;
  return parse(text, path, team_key, mission, roster, error);
}

bool Roster::generate(const std::string& path, const Roster& roster, const TeamKey& team_key,
                      const Mission& mission, const RobotKey& authority, std::string* error) {
  if (authority.publicKey() != mission.authority) {
    *error = "roster: the authority key given is not the one mission " + mission.idHex() + " names";
    return false;
  }
  if (!writeNewPrivateFile(path, roster.text(team_key, mission, authority), error)) {
    *error = "roster: " + *error;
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

Authenticator::Authenticator(const TeamKey& team_key, const Mission& mission, const Roster& roster,
                             const std::map<int, RobotKey>& own_keys, const RobotKey* observer_key)
    : Authenticator(team_key, mission) {
  if (roster.mission_id != mission.id) {
    throw std::invalid_argument("the roster belongs to another mission than " + mission.idHex());
  }
  for (const auto& [robot, key] : own_keys) {
    const PublicKey* listed = roster.find(robot);
    if (!listed) {
      throw std::invalid_argument("robot " + std::to_string(robot) + " has no public key in the roster (not in "
                                  "this mission's team, or revoked)");
    }
    if (*listed != key.publicKey()) {
      int holder = 0;
      const bool observer = roster.holderOf(key.publicKey(), &holder) && holder < 0;
      throw std::invalid_argument("the robot key given for robot " + std::to_string(robot) +
                                  " is not the one the roster lists for it (" +
                                  (observer ? "it is observer " + std::to_string(-holder) + "'s key" :
                                              std::string("another robot's key file?")) + ")");
    }
  }
  if (observer_key) {
    int holder = 0;
    if (!roster.holderOf(observer_key->publicKey(), &holder)) {
      throw std::invalid_argument("the observer key given is not listed in the roster (add its .pub: "
                                  "unik_keygen roster ... --observer FILE.pub)");
    }
    if (holder >= 0) {
      throw std::invalid_argument("the observer key given is robot " + std::to_string(holder) +
                                  "'s key in the roster; an observer needs its own (unik_keygen observer FILE)");
    }
    observer_id_ = holder;
  }
  const size_t receivers = roster.keys.size() - (roster.keys.empty() ? 0 : 1) + roster.observers.size();
  if ((!own_keys.empty() || observer_key) && receivers > static_cast<size_t>(kMaxReceivers)) {
    throw std::invalid_argument("the roster lists " + std::to_string(roster.keys.size()) + " robots and " +
                                std::to_string(roster.observers.size()) +
                                " observers; a packet carries receiver MACs for at most " +
                                std::to_string(kMaxReceivers) + " teammates and observers (robots - 1 + observers)");
  }
  has_roster_ = true;
  roster_ = roster;
  own_keys_ = own_keys;
  // Receiver ids and keys: observers (-n) first, then robots (the map order of receiversOf).
  std::map<int, PublicKey> members;
  for (const auto& [n, key] : roster_.observers) members[observerReceiverId(n)] = key;
  for (const auto& [robot, key] : roster_.keys) members[robot] = key;
  auto derive = [&](int me, const RobotKey& key, bool robots_only) {
    for (const auto& [other, other_public] : members) {
      if (other == me || (robots_only && other < 0)) continue;
      std::array<uint8_t, 32> pair{};
      if (key.pairKey(me, other, other_public, mission.id.data(), mission.id.size(), &pair)) {
        pair_keys_[{me, other}] = pair;
      }
      sodium_memzero(pair.data(), pair.size());
    }
  };
  for (const auto& [me, key] : own_keys_) derive(me, key, false);
  // An observer shares a key with robots only: observers never send.
  if (observer_key) derive(observer_id_, *observer_key, true);
}

Authenticator::~Authenticator() {
  sodium_memzero(mission_key_.data(), mission_key_.size());
  for (auto& entry : pair_keys_) sodium_memzero(entry.second.data(), entry.second.size());
}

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

std::string senderCheckFailure(RejectReason reason) {
  switch (reason) {
    case RejectReason::kBadMac: return "the tag does not verify with this mission's key";
    case RejectReason::kBadLength: return "its receiver MACs do not fit its size";
    case RejectReason::kBadReceiverMac:
      return "this robot's receiver MAC does not verify (not made by the robot it names)";
    case RejectReason::kNotInRoster: return "the robot it names has no public key in the roster";
    default: break;
  }
  return "not signed by the roster's key of the robot it names";
}

void Authenticator::signedMessage(const std::string& channel, const uint8_t* data, size_t signature_offset,
                                  std::vector<uint8_t>* out) const {
  out->clear();
  out->reserve(sizeof kSignatureDomain + mission_.id.size() + channel.size() + 1 + signature_offset);
  out->insert(out->end(), kSignatureDomain, kSignatureDomain + sizeof kSignatureDomain);  // with its NUL
  out->insert(out->end(), mission_.id.begin(), mission_.id.end());
  out->insert(out->end(), channel.c_str(), channel.c_str() + channel.size() + 1);
  out->insert(out->end(), data, data + signature_offset);
}

const std::array<uint8_t, 32>* Authenticator::pairKey(int a, int b) const {
  auto it = pair_keys_.find({a, b});
  if (it == pair_keys_.end()) it = pair_keys_.find({b, a});
  return it == pair_keys_.end() ? nullptr : &it->second;
}

std::vector<int> Authenticator::receiversOf(int sender) const {
  std::vector<int> out;
  if (!own_keys_.count(sender)) return out;
  for (const auto& entry : pair_keys_) {
    if (entry.first.first == sender) out.push_back(entry.first.second);  // map order: by id
  }
  return out;
}

namespace {
// D: BLAKE2b-256 of the domain, the mission id, the channel and every byte
// before the receiver MACs (the signature included).
void receiverDigest(const std::string& channel, const uint8_t* mission_id, size_t mission_bytes,
                    const uint8_t* data, size_t receivers_offset, uint8_t digest[crypto_generichash_BYTES]) {
  crypto_generichash_state state;
  crypto_generichash_init(&state, nullptr, 0, crypto_generichash_BYTES);
  crypto_generichash_update(&state, reinterpret_cast<const unsigned char*>(kReceiverMacDomain),
                            sizeof kReceiverMacDomain);  // with its NUL
  crypto_generichash_update(&state, mission_id, mission_bytes);
  crypto_generichash_update(&state, reinterpret_cast<const unsigned char*>(channel.c_str()), channel.size() + 1);
  crypto_generichash_update(&state, data, receivers_offset);
  crypto_generichash_final(&state, digest, crypto_generichash_BYTES);
}

// One entry: BLAKE2b-128 keyed with the pairwise key over both ids and D.
void macOfDigest(const std::array<uint8_t, 32>& key, int sender, int receiver,
                 const uint8_t digest[crypto_generichash_BYTES], uint8_t out[kReceiverMacBytes]) {
  const uint8_t ids[4] = {static_cast<uint8_t>(static_cast<uint16_t>(sender) >> 8), static_cast<uint8_t>(sender),
                          static_cast<uint8_t>(static_cast<uint16_t>(receiver) >> 8),
                          static_cast<uint8_t>(receiver)};
  crypto_generichash_state state;
  crypto_generichash_init(&state, key.data(), key.size(), kReceiverMacBytes);
  crypto_generichash_update(&state, ids, sizeof ids);
  crypto_generichash_update(&state, digest, crypto_generichash_BYTES);
  crypto_generichash_final(&state, out, kReceiverMacBytes);
  sodium_memzero(&state, sizeof state);
}
}  // namespace

bool Authenticator::receiverMac(const std::string& channel, const uint8_t* data, size_t size, int sender,
                                int receiver, uint8_t out[kReceiverMacBytes]) const {
  const std::array<uint8_t, 32>* key = pairKey(sender, receiver);
  TeamTrailer trailer;
  if (!key || sender == receiver || !teamTrailer(data, size, &trailer)) return false;
  uint8_t digest[crypto_generichash_BYTES];
  receiverDigest(channel, mission_.id.data(), mission_.id.size(), data, trailer.receivers, digest);
  macOfDigest(*key, sender, receiver, digest, out);
  return true;
}

void Authenticator::signTeamPacket(const std::string& channel, uint8_t* data, size_t size) const {
  TeamTrailer trailer;
  if (!teamTrailer(data, size, &trailer)) {
    throw std::invalid_argument("team packet too short for its header, signature, receiver MACs and tag");
  }
  const int robot = packetRobotId(data);
  signAs(robot, channel, data, trailer.signature, data + trailer.signature);
  // Hash once, then a short MAC per receiver: a sender with 15 teammates
  // hashes its packet once, not 15 times.
  uint8_t digest[crypto_generichash_BYTES];
  receiverDigest(channel, mission_.id.data(), mission_.id.size(), data, trailer.receivers, digest);
  for (int i = 0; i < trailer.count; ++i) {
    uint8_t* entry = data + trailer.receivers + kReceiverEntryBytes * static_cast<size_t>(i);
    const int receiver = static_cast<int16_t>(static_cast<uint16_t>(readBigEndian(entry, 2)));
    const std::array<uint8_t, 32>* pair = receiver != robot ? pairKey(robot, receiver) : nullptr;
    if (!pair) {
      throw std::invalid_argument("cannot write robot " + std::to_string(robot) + "'s receiver MAC for robot " +
                                  std::to_string(receiver) + ": no pairwise key of the two (not in the roster?)");
    }
    macOfDigest(*pair, robot, receiver, digest, entry + 2);
  }
  sign(channel, data, size);
}

bool Authenticator::verifyTeamPacket(const std::string& channel, const uint8_t* data, size_t size,
                                     RejectReason* reason, int receiver) const {
  if (size < kMinTeamPacketBytes || !verify(channel, data, size)) {
    *reason = RejectReason::kBadMac;
    return false;
  }
  return verifySender(channel, data, size, receiver, reason);
}

bool Authenticator::verifySender(const std::string& channel, const uint8_t* data, size_t size, int receiver,
                                 RejectReason* reason, SenderCheck* how) const {
  TeamTrailer trailer;
  if (!teamTrailer(data, size, &trailer)) {
    *reason = RejectReason::kBadLength;
    return false;
  }
  const int sender = packetRobotId(data);
  // Only a roster robot sends: an observer (receiver id -n), which shares
  // pairwise keys with every robot, never gets its packets accepted.
  if (!has_roster_ || !roster_.find(sender)) {
    *reason = RejectReason::kNotInRoster;
    return false;
  }
  if (receiver != sender && holdsKeyOf(receiver) && pairKey(sender, receiver)) {
    for (int i = 0; i < trailer.count; ++i) {
      const uint8_t* entry = data + trailer.receivers + kReceiverEntryBytes * static_cast<size_t>(i);
      if (static_cast<int16_t>(static_cast<uint16_t>(readBigEndian(entry, 2))) != receiver) continue;
      uint8_t expected[kReceiverMacBytes];
      receiverMac(channel, data, size, sender, receiver, expected);
      const bool ok = crypto_verify_16(expected, entry + 2) == 0;
      sodium_memzero(expected, sizeof expected);
      if (!ok) {
        *reason = RejectReason::kBadReceiverMac;
        return false;
      }
      if (how) *how = SenderCheck::kReceiverMac;
      return true;
    }
  }
  if (!verifySignature(channel, data, size, reason)) return false;
  if (how) *how = SenderCheck::kSignature;
  return true;
}

bool Authenticator::lacksExpectedEntry(const uint8_t* data, size_t size, int receiver) const {
  TeamTrailer trailer;
  if (!teamTrailer(data, size, &trailer)) return false;  // verifySender refuses it cheaply
  const int sender = packetRobotId(data);
  if (receiver == sender || !holdsKeyOf(receiver) || !has_roster_ || !roster_.find(sender) ||
      !pairKey(sender, receiver)) {
    return false;
  }
  for (int i = 0; i < trailer.count; ++i) {
    const uint8_t* entry = data + trailer.receivers + kReceiverEntryBytes * static_cast<size_t>(i);
    if (static_cast<int16_t>(static_cast<uint16_t>(readBigEndian(entry, 2))) == receiver) return false;
  }
  return true;
}

bool Authenticator::verifySignature(const std::string& channel, const uint8_t* data, size_t size,
                                    RejectReason* reason) const {
  TeamTrailer trailer;
  if (!teamTrailer(data, size, &trailer)) {
    *reason = RejectReason::kBadLength;
    return false;
  }
  return verifySignatureOf(packetRobotId(data), channel, data, trailer.signature, data + trailer.signature, reason);
}

void Authenticator::signAs(int robot, const std::string& channel, const uint8_t* data, size_t signed_bytes,
                           uint8_t* signature) const {
  auto key = own_keys_.find(robot);
  if (key == own_keys_.end()) {
    throw std::invalid_argument("cannot sign as robot " + std::to_string(robot) + ": no secret key of it here");
  }
  std::vector<uint8_t> message;
  signedMessage(channel, data, signed_bytes, &message);
  key->second.sign(message.data(), message.size(), signature);
}

bool Authenticator::verifySignatureOf(int robot, const std::string& channel, const uint8_t* data,
                                      size_t signed_bytes, const uint8_t* signature, RejectReason* reason) const {
  const PublicKey* key = has_roster_ ? roster_.find(robot) : nullptr;
  if (!key) {
    *reason = RejectReason::kNotInRoster;
    return false;
  }
  thread_local std::vector<uint8_t> message;  // no allocation per packet on the network thread
  signedMessage(channel, data, signed_bytes, &message);
  if (crypto_sign_verify_detached(signature, message.data(), message.size(), key->data()) != 0) {
    *reason = RejectReason::kBadSignature;
    return false;
  }
  return true;
}

}  // namespace unik::team
