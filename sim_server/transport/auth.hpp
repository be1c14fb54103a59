#pragma once
// Message authentication: a 32-byte secret shared by the daemon and its clients, HMAC-SHA256
// tags (OpenSSL libcrypto) and a replay window. Byte level only: every tunesim message ends
// with `int64_t auth_counter; int8_t auth_tag[32];`, so in the LCM encoding the counter is
// the 8 bytes (big-endian) before the last 32, and the tag is the last 32. The tag is the
// HMAC of the whole encoding with those 32 bytes zero; the counter is covered by it.
#include <array>
#include <atomic>
#include <cstddef>
#include <cstdint>
#include <map>
#include <memory>
#include <mutex>
#include <optional>
#include <string>
#include <string_view>

#include "sim_server/util/result.hpp"

namespace tunesim::transport {

constexpr size_t kAuthKeyBytes = 32;
constexpr size_t kAuthTagBytes = 32;
constexpr size_t kAuthTrailerBytes = 8 + kAuthTagBytes;  // auth_counter + auth_tag
constexpr int64_t kAuthWindowNs = 30LL * 1000000000LL;   // counters within ±30 s of our clock

struct AuthKey {
  std::array<uint8_t, kAuthKeyBytes> bytes{};
};

// $XDG_CONFIG_HOME/tunesim/key, else $HOME/.config/tunesim/key (home from passwd if unset).
std::string default_key_path();

// Reads the key file (64 hex digits, optional newline). With create_if_missing, a missing file
// is created with a fresh random key (RAND_bytes): parent directories 0700, the file 0600 with
// O_EXCL (a concurrent creator wins and its key is read). Refuses a file that is not a regular
// file, not owned by this user, or readable/writable by group or other (the error's field is
// "key_file", its value the path). *created tells whether this call made the file.
Result<AuthKey> load_key_file(const std::string& path, bool create_if_missing, bool* created = nullptr);

enum class AuthCheck { Ok, MissingTag, BadTag, Replayed, OutOfWindow, BeforeStart };
// "auth.missing_tag", "auth.bad_tag", "auth.replayed", "auth.out_of_window",
// "auth.before_start" ("" for Ok).
const char* auth_reason(AuthCheck c);
// One sentence for logs and client errors.
const char* auth_explanation(AuthCheck c);

// CLOCK_REALTIME in ns.
int64_t realtime_ns();

// Signs and verifies message bytes with one key. Thread-safe (const after construction).
class MessageAuth {
 public:
  explicit MessageAuth(const AuthKey& key);
  ~MessageAuth();
  MessageAuth(const MessageAuth&) = delete;
  MessageAuth& operator=(const MessageAuth&) = delete;

  // Writes counter and tag into the trailer of an encoded message; false if size is too small
  // to hold a fingerprint and a trailer.
  bool sign(uint8_t* data, size_t size, int64_t counter) const;
  // Ok, MissingTag (tag all zero or no room for one) or BadTag; *counter gets the trailer's counter.
  AuthCheck verify(const uint8_t* data, size_t size, int64_t* counter = nullptr) const;

 private:
  void mac(const uint8_t* data, size_t size, uint8_t out[kAuthTagBytes]) const;
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

// Counters a sender stamps: its CLOCK_REALTIME in ns, forced strictly increasing. Thread-safe.
class AuthCounter {
 public:
  int64_t next();

 private:
  std::atomic<int64_t> last_{0};
};

// Per-sender replay protection: accepts a counter within ±window of now and greater than the
// last one accepted from that sender. At most max_senders are remembered; entries older than
// the window are forgotten first (the window rejects their counters anyway). Thread-safe.
// The last counters live in memory, so a restarted receiver has forgotten them: with a start
// time set, every counter at or before it is refused too. Senders stamp their clock at sending,
// so nothing sent after the start is lost, and a message captured before a restart can never
// be accepted after it (a sender whose clock is behind ours by d is refused for the first d).
class ReplayWindow {
 public:
  explicit ReplayWindow(int64_t window_ns = kAuthWindowNs, size_t max_senders = 100000)
      : window_ns_(window_ns), max_senders_(max_senders) {}
  // Counters <= start_ns are BeforeStart from now on (the receiver's start, realtime_ns()).
  void set_start_ns(int64_t start_ns);
  // Ok (and records the counter), Replayed, OutOfWindow or BeforeStart (nothing recorded).
  AuthCheck accept(std::string_view sender, int64_t counter, int64_t now_ns);
  size_t size() const;

 private:
  std::atomic<int64_t> start_ns_{INT64_MIN};
  int64_t window_ns_;
  size_t max_senders_;
  mutable std::mutex mutex_;
  std::map<std::string, int64_t, std::less<>> last_;
};

// At most one event per key per interval (e.g. one log line per sender per second). Bounded:
// when full, the table is cleared. Thread-safe.
class PerKeyRateLimit {
 public:
  explicit PerKeyRateLimit(int64_t interval_ns = 1000000000LL, size_t max_keys = 4096)
      : interval_ns_(interval_ns), max_keys_(max_keys) {}
  bool allow(std::string_view key, int64_t now_ns);

 private:
  int64_t interval_ns_;
  size_t max_keys_;
  std::mutex mutex_;
  std::map<std::string, int64_t, std::less<>> last_;
};

}  // namespace tunesim::transport
