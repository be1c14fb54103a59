#include "sim_server/transport/auth.hpp"

#include <errno.h>
#include <fcntl.h>
#include <pwd.h>
#include <sys/stat.h>
#include <time.h>
#include <unistd.h>

#include <openssl/core_names.h>
#include <openssl/crypto.h>
#include <openssl/evp.h>
#include <openssl/params.h>
#include <openssl/rand.h>

#include <cstdlib>
#include <cstring>
#include <stdexcept>

namespace tunesim::transport {

namespace {
constexpr size_t kFingerprintBytes = 8;  // LCM's type hash precedes every message

std::string octal_mode(mode_t m) {
  char buf[8];
  std::snprintf(buf, sizeof buf, "%04o", static_cast<unsigned>(m & 07777));
  return buf;
}

// mkdir -p with 0700 for the directories it creates.
Result<void> make_parents(const std::string& path) {
  for (size_t pos = 1; (pos = path.find('/', pos)) != std::string::npos; ++pos) {
    const std::string dir = path.substr(0, pos);
    if (::mkdir(dir.c_str(), 0700) != 0 && errno != EEXIST)
      return error("key file '" + path + "': cannot create directory '" + dir + "': " + std::strerror(errno));
  }
  return {};
}

Result<void> create_key(const std::string& path) {
  if (auto made = make_parents(path); !made) return made;
  const int fd = ::open(path.c_str(), O_WRONLY | O_CREAT | O_EXCL | O_NOFOLLOW | O_CLOEXEC, 0600);
  if (fd < 0) {
    if (errno == EEXIST) return {};  // someone else made it first: read theirs
    return error("key file '" + path + "': cannot create: " + std::strerror(errno));
  }
  AuthKey key;
  if (RAND_bytes(key.bytes.data(), static_cast<int>(key.bytes.size())) != 1) {
    ::close(fd);
    ::unlink(path.c_str());
    return error("key file '" + path + "': the system random generator failed");
  }
  static const char* hex = "0123456789abcdef";
  std::string text;
  for (uint8_t b : key.bytes) {
    text.push_back(hex[b >> 4]);
    text.push_back(hex[b & 15]);
  }
  text.push_back('\n');
  const bool ok = ::write(fd, text.data(), text.size()) == static_cast<ssize_t>(text.size()) && ::fsync(fd) == 0;
  const int write_errno = errno;
  ::close(fd);
  if (ok) return {};
  ::unlink(path.c_str());
  return error("key file '" + path + "': cannot write: " + std::strerror(write_errno));
}

int hex_value(char c) {
  if (c >= '0' && c <= '9') return c - '0';
  if (c >= 'a' && c <= 'f') return c - 'a' + 10;
  if (c >= 'A' && c <= 'F') return c - 'A' + 10;
  return -1;
}

int64_t read_be64(const uint8_t* p) {
  uint64_t v = 0;
  for (int i = 0; i < 8; ++i) v = (v << 8) | p[i];
  return static_cast<int64_t>(v);
}
void write_be64(uint8_t* p, int64_t value) {
  const auto v = static_cast<uint64_t>(value);
  for (int i = 0; i < 8; ++i) p[i] = static_cast<uint8_t>(v >> (56 - 8 * i));
}
}  // namespace

std::string default_key_path() {
  const char* xdg = std::getenv("XDG_CONFIG_HOME");
  if (xdg && xdg[0] == '/') return std::string(xdg) + "/tunesim/key";
  std::string home;
  if (const char* h = std::getenv("HOME"); h && h[0] == '/') {
    home = h;
  } else if (const passwd* pw = ::getpwuid(::geteuid()); pw && pw->pw_dir) {
    home = pw->pw_dir;
  }
  return home + "/.config/tunesim/key";
}

Result<AuthKey> load_key_file(const std::string& path, bool create_if_missing, bool* created) {
  auto fail = [&](std::string message) { return Error{std::move(message), "key_file", path, {}}; };
  if (created) *created = false;
  if (path.empty() || path.find('\0') != std::string::npos) return fail("key file path is empty");
  int fd = ::open(path.c_str(), O_RDONLY | O_NOFOLLOW | O_CLOEXEC | O_NONBLOCK);
  if (fd < 0 && errno == ENOENT && create_if_missing) {
    struct stat before {};
    const bool existed = ::lstat(path.c_str(), &before) == 0;
    // The same text, with the key file as the field (as every error of this function).
    if (auto made = create_key(path); !made) return fail(made.error().message);
    if (created) *created = !existed;
    fd = ::open(path.c_str(), O_RDONLY | O_NOFOLLOW | O_CLOEXEC | O_NONBLOCK);
  }
  if (fd < 0) {
    const int e = errno;
    if (e == ENOENT)
      return fail("no key file at '" + path +
                  "': tunesim-server creates it on first start on this host; for a server on another host copy its "
                  "key file here or pass --key-file PATH (or --insecure for a server started with --insecure)");
    if (e == ELOOP)
      return fail("key file '" + path + "' is a symbolic link: refused (use the file itself with --key-file)");
    return fail("key file '" + path + "': cannot open: " + std::strerror(e));
  }
  struct stat st {};
  if (::fstat(fd, &st) != 0 || !S_ISREG(st.st_mode)) {
    ::close(fd);
    return fail("key file '" + path + "' is not a regular file: refused");
  }
  if (st.st_uid != ::geteuid()) {
    ::close(fd);
    return fail("key file '" + path + "' is owned by uid " + std::to_string(st.st_uid) + ", not by this user (uid " +
                std::to_string(::geteuid()) + "): refused");
  }
  if (st.st_mode & 077) {
    ::close(fd);
    return fail("key file '" + path + "' has mode " + octal_mode(st.st_mode) +
                ": group or other may read or write it, refused (run: chmod 600 '" + path + "')");
  }
  char buf[130];
  const ssize_t n = ::read(fd, buf, sizeof buf);
  ::close(fd);
  size_t len = n > 0 ? static_cast<size_t>(n) : 0;
  while (len > 0 && (buf[len - 1] == '\n' || buf[len - 1] == '\r')) --len;
  AuthKey key;
  bool ok = len == 2 * kAuthKeyBytes;
  for (size_t i = 0; ok && i < kAuthKeyBytes; ++i) {
    const int hi = hex_value(buf[2 * i]), lo = hex_value(buf[2 * i + 1]);
    ok = hi >= 0 && lo >= 0;
    key.bytes[i] = static_cast<uint8_t>(hi * 16 + lo);
  }
  if (!ok)
    return fail("key file '" + path + "' does not hold a key: expected 64 hex digits (32 bytes), got " +
                std::to_string(len) + " characters");
  return key;
}

const char* auth_reason(AuthCheck c) {
  switch (c) {
    case AuthCheck::Ok: return "";
    case AuthCheck::MissingTag: return "auth.missing_tag";
    case AuthCheck::BadTag: return "auth.bad_tag";
    case AuthCheck::Replayed: return "auth.replayed";
    case AuthCheck::OutOfWindow: return "auth.out_of_window";
    case AuthCheck::BeforeStart: return "auth.before_start";
  }
  return "auth.bad_tag";
}

const char* auth_explanation(AuthCheck c) {
  switch (c) {
    case AuthCheck::Ok: return "authenticated";
    case AuthCheck::MissingTag: return "no authentication tag (sender without a key, or started with --insecure)";
    case AuthCheck::BadTag: return "wrong authentication tag (sender uses another key file, or the bytes were changed)";
    case AuthCheck::Replayed: return "auth_counter not greater than the last one accepted from this sender (replayed)";
    case AuthCheck::OutOfWindow: return "auth_counter more than 30 s away from this host's clock (replayed, or clocks differ)";
    case AuthCheck::BeforeStart:
      return "auth_counter older than this daemon's start (captured before a restart and replayed, or the sender's "
             "clock is behind this host's)";
  }
  return "";
}

int64_t realtime_ns() {
  timespec ts{};
  clock_gettime(CLOCK_REALTIME, &ts);
  return static_cast<int64_t>(ts.tv_sec) * 1000000000LL + ts.tv_nsec;
}

// ---------------------------------------------------------------- MessageAuth

struct MessageAuth::Impl {
  EVP_MAC* mac = nullptr;
  EVP_MAC_CTX* keyed = nullptr;  // HMAC-SHA256 initialised with the key; duplicated per message
};

MessageAuth::MessageAuth(const AuthKey& key) : impl_(std::make_unique<Impl>()) {
  impl_->mac = EVP_MAC_fetch(nullptr, "HMAC", nullptr);
  if (impl_->mac) impl_->keyed = EVP_MAC_CTX_new(impl_->mac);
  char digest[] = "SHA256";
  OSSL_PARAM params[] = {OSSL_PARAM_construct_utf8_string(OSSL_MAC_PARAM_DIGEST, digest, 0), OSSL_PARAM_construct_end()};
  if (!impl_->keyed || EVP_MAC_init(impl_->keyed, key.bytes.data(), key.bytes.size(), params) != 1)
    throw std::runtime_error("OpenSSL: cannot initialise HMAC-SHA256");
}

MessageAuth::~MessageAuth() {
  EVP_MAC_CTX_free(impl_->keyed);
  EVP_MAC_free(impl_->mac);
}

void MessageAuth::mac(const uint8_t* data, size_t size, uint8_t out[kAuthTagBytes]) const {
  static const uint8_t zeros[kAuthTagBytes] = {};
  EVP_MAC_CTX* ctx = EVP_MAC_CTX_dup(impl_->keyed);
  size_t len = 0;
  const bool ok = ctx && EVP_MAC_update(ctx, data, size - kAuthTagBytes) == 1 &&
                  EVP_MAC_update(ctx, zeros, kAuthTagBytes) == 1 && EVP_MAC_final(ctx, out, &len, kAuthTagBytes) == 1 &&
                  len == kAuthTagBytes;
  EVP_MAC_CTX_free(ctx);
  if (!ok) std::memset(out, 0, kAuthTagBytes);  // never matches: verify treats zero as missing
}

bool MessageAuth::sign(uint8_t* data, size_t size, int64_t counter) const {
  if (data == nullptr || size < kFingerprintBytes + kAuthTrailerBytes) return false;
  write_be64(data + size - kAuthTrailerBytes, counter);
  uint8_t tag[kAuthTagBytes];
  mac(data, size, tag);
  std::memcpy(data + size - kAuthTagBytes, tag, kAuthTagBytes);
  return true;
}

AuthCheck MessageAuth::verify(const uint8_t* data, size_t size, int64_t* counter) const {
  if (data == nullptr || size < kFingerprintBytes + kAuthTrailerBytes) return AuthCheck::MissingTag;
  const uint8_t* tag = data + size - kAuthTagBytes;
  if (counter) *counter = read_be64(data + size - kAuthTrailerBytes);
  bool all_zero = true;
  for (size_t i = 0; i < kAuthTagBytes; ++i) all_zero = all_zero && tag[i] == 0;
  if (all_zero) return AuthCheck::MissingTag;
  uint8_t expected[kAuthTagBytes];
  mac(data, size, expected);
  return CRYPTO_memcmp(expected, tag, kAuthTagBytes) == 0 ? AuthCheck::Ok : AuthCheck::BadTag;
}

// ---------------------------------------------------------------- counters and windows

int64_t AuthCounter::next() {
  const int64_t now = realtime_ns();
  int64_t last = last_.load();
  int64_t want;
  do {
    want = now > last ? now : last + 1;
  } while (!last_.compare_exchange_weak(last, want));
  return want;
}

void ReplayWindow::set_start_ns(int64_t start_ns) { start_ns_.store(start_ns); }

AuthCheck ReplayWindow::accept(std::string_view sender, int64_t counter, int64_t now_ns) {
  // Compare as differences of values that are both near now: no overflow for any counter.
  if (counter < now_ns - window_ns_ || counter > now_ns + window_ns_) return AuthCheck::OutOfWindow;
  if (counter <= start_ns_.load()) return AuthCheck::BeforeStart;
  std::lock_guard<std::mutex> lock(mutex_);
  auto it = last_.find(sender);
  if (it != last_.end()) {
    if (counter <= it->second) return AuthCheck::Replayed;
    it->second = counter;
    return AuthCheck::Ok;
  }
  if (last_.size() >= max_senders_) {
    for (auto e = last_.begin(); e != last_.end();) e = e->second < now_ns - window_ns_ ? last_.erase(e) : std::next(e);
    if (last_.size() >= max_senders_) {  // all recent: forget the oldest (its window closes soonest)
      auto oldest = last_.begin();
      for (auto e = last_.begin(); e != last_.end(); ++e)
        if (e->second < oldest->second) oldest = e;
      last_.erase(oldest);
    }
  }
  last_.emplace(std::string(sender), counter);
  return AuthCheck::Ok;
}

size_t ReplayWindow::size() const {
  std::lock_guard<std::mutex> lock(mutex_);
  return last_.size();
}

bool PerKeyRateLimit::allow(std::string_view key, int64_t now_ns) {
  std::lock_guard<std::mutex> lock(mutex_);
  auto it = last_.find(key);
  if (it != last_.end()) {
    if (now_ns - it->second < interval_ns_) return false;
    it->second = now_ns;
    return true;
  }
  if (last_.size() >= max_keys_) last_.clear();
  last_.emplace(std::string(key), now_ns);
  return true;
}

}  // namespace tunesim::transport
