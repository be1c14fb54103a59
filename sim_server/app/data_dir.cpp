#include "sim_server/app/data_dir.hpp"

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <atomic>
#include <cerrno>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <optional>

namespace tunesim::app {

namespace {

std::string sys_error(int err) { return std::strerror(err); }

bool allowed_char(char c) {
  return (c >= 'A' && c <= 'Z') || (c >= 'a' && c <= 'z') || (c >= '0' && c <= '9') || c == '.' || c == '_' ||
         c == '-' || c == '+';
}

// mkdir -p with mode 0700 for every directory it creates.
int make_dirs(const std::string& path) {
  if (path.empty()) return ENOENT;
  struct stat st {};
  if (::stat(path.c_str(), &st) == 0) return S_ISDIR(st.st_mode) ? 0 : ENOTDIR;
  const size_t slash = path.find_last_of('/');
  if (slash != std::string::npos && slash > 0)
    if (const int e = make_dirs(path.substr(0, slash)); e != 0) return e;
  if (::mkdir(path.c_str(), 0700) != 0 && errno != EEXIST) return errno;
  return 0;
}

// Writes all of bytes to fd; 0 or errno.
int write_all(int fd, const std::vector<uint8_t>& bytes) {
  size_t done = 0;
  while (done < bytes.size()) {
    const ssize_t n = ::write(fd, bytes.data() + done, bytes.size() - done);
    if (n < 0) {
      if (errno == EINTR) continue;
      return errno;
    }
    done += static_cast<size_t>(n);
  }
  return 0;
}

std::atomic<uint64_t> g_temp_counter{0};

}  // namespace

std::string default_data_dir() {
  if (const char* x = std::getenv("XDG_DATA_HOME"); x && x[0] == '/') return std::string(x) + "/tunesim";
  if (const char* h = std::getenv("HOME"); h && h[0] == '/') return std::string(h) + "/.local/share/tunesim";
  return "";
}

std::string printable_name(const std::string& name) {
  std::string out;
  const size_t shown = name.size() < 80 ? name.size() : 80;
  for (size_t i = 0; i < shown; ++i) {
    const auto c = static_cast<unsigned char>(name[i]);
    if (c >= 0x20 && c < 0x7f && c != '\\' && c != '\'') {
      out += static_cast<char>(c);
    } else {
      char buf[8];
      std::snprintf(buf, sizeof buf, "\\x%02x", c);
      out += buf;
    }
  }
  if (shown < name.size()) out += "... (" + std::to_string(name.size()) + " bytes)";
  return out;
}

DataDir::~DataDir() {
  if (fd_ >= 0) ::close(fd_);
}

Result<void> DataDir::open(const std::string& path) {
  if (path.empty())
    return Error{"data-dir: no directory given and neither XDG_DATA_HOME nor HOME is set (pass --data-dir DIR)",
                 "data-dir", "", "a directory"};
  auto fail = [&](const std::string& why) { return Error{"data-dir = '" + path + "': " + why, "data-dir", path, {}}; };
  if (const int e = make_dirs(path); e != 0) return fail("cannot create: " + sys_error(e));
  const int fd = ::open(path.c_str(), O_RDONLY | O_DIRECTORY | O_CLOEXEC);
  if (fd < 0) return fail("cannot open: " + sys_error(errno));
  if (fd_ >= 0) ::close(fd_);
  fd_ = fd;
  path_ = path;
  return {};
}

Error DataDir::refuse(const std::string& field, const std::string& name, const std::string& why) const {
  return Error{field + " = '" + printable_name(name) + "': " + why, field, printable_name(name), {}};
}

Result<void> DataDir::check_name(const std::string& field, const std::string& name) const {
  bool ok = !name.empty() && name.size() <= kMaxDataFileNameChars && name[0] != '.';
  for (char c : name) ok = ok && allowed_char(c);  // the whole std::string: a NUL byte is refused too
  if (ok) return {};
  const std::string range = "1 to " + std::to_string(kMaxDataFileNameChars) +
                            " characters of A-Z a-z 0-9 . _ + -, not starting with '.'; no '/', '..', NUL";
  Error e = refuse(field, name, "file names must be plain names inside the data directory " + path_ + " (" + range + ")");
  e.range = range;
  return e;
}

Result<std::vector<uint8_t>> DataDir::read_file(const std::string& field, const std::string& name,
                                                uint64_t max_bytes) const {
  if (auto checked = check_name(field, name); !checked) return checked.error();
  // O_NONBLOCK: opening a FIFO must not wait for a writer.
  const int fd = ::openat(fd_, name.c_str(), O_RDONLY | O_NOFOLLOW | O_NONBLOCK | O_NOCTTY | O_CLOEXEC);
  if (fd < 0) {
    const int e = errno;
    if (e == ENOENT) return refuse(field, name, "no such file in the data directory " + path_);
    if (e == ELOOP) return refuse(field, name, "is a symbolic link in the data directory " + path_ + " (links are not followed)");
    return refuse(field, name, "cannot open in the data directory " + path_ + ": " + sys_error(e));
  }
  std::optional<Error> failed;
  std::vector<uint8_t> bytes;
  struct stat st {};
  if (::fstat(fd, &st) != 0) {
    failed = refuse(field, name, "cannot stat: " + sys_error(errno));
  } else if (!S_ISREG(st.st_mode)) {
    failed = refuse(field, name, "is not a regular file");
  } else if (static_cast<uint64_t>(st.st_size) > max_bytes) {
    failed = refuse(field, name,
                    "file is " + std::to_string(st.st_size) + " bytes, more than the load limit of " +
                        std::to_string(max_bytes) + " bytes (--max-load-bytes)");
    failed->range = "at most " + std::to_string(max_bytes) + " bytes (--max-load-bytes)";
  } else {
    bytes.resize(static_cast<size_t>(st.st_size));
    size_t done = 0;
    while (done < bytes.size()) {
      const ssize_t n = ::pread(fd, bytes.data() + done, bytes.size() - done, static_cast<off_t>(done));
      if (n < 0 && errno == EINTR) continue;
      if (n < 0) {
        failed = refuse(field, name, "read failed: " + sys_error(errno));
        break;
      }
      if (n == 0) break;  // shrank while reading: the parser reports the truncation
      done += static_cast<size_t>(n);
    }
    bytes.resize(done);
  }
  ::close(fd);
  if (failed) return *failed;
  return bytes;
}

Result<void> DataDir::write_file(const std::string& field, const std::string& name, const std::vector<uint8_t>& bytes,
                                 bool overwrite) const {
  if (auto checked = check_name(field, name); !checked) return checked;
  if (!overwrite) {
    // Early answer; the rename below is what guarantees it (RENAME_NOREPLACE).
    struct stat st {};
    if (::fstatat(fd_, name.c_str(), &st, AT_SYMLINK_NOFOLLOW) == 0)
      return refuse(field, name, "already exists in the data directory " + path_ + " (set overwrite to replace it)");
  }
  // Temp names start with '.', which check_name() refuses, so no client can name one; O_EXCL
  // with O_NOFOLLOW never opens what is already there (a planted symlink included).
  std::string tmp;
  int fd = -1;
  for (int attempt = 0; attempt < 16 && fd < 0; ++attempt) {
    tmp = "." + name + "." + std::to_string(::getpid()) + "." + std::to_string(g_temp_counter.fetch_add(1)) + ".tmp";
    fd = ::openat(fd_, tmp.c_str(), O_WRONLY | O_CREAT | O_EXCL | O_NOFOLLOW | O_CLOEXEC, 0600);
    if (fd < 0 && errno != EEXIST) break;
  }
  if (fd < 0) return refuse(field, name, "cannot create a temp file in the data directory " + path_ + ": " + sys_error(errno));
  int e = write_all(fd, bytes);
  if (e == 0 && ::fsync(fd) != 0) e = errno;
  if (::close(fd) != 0 && e == 0) e = errno;
  if (e != 0) {
    ::unlinkat(fd_, tmp.c_str(), 0);
    return refuse(field, name, "write failed in the data directory " + path_ + ": " + sys_error(e));
  }
  int rc;
  if (overwrite) {
    rc = ::renameat(fd_, tmp.c_str(), fd_, name.c_str());  // replaces the entry itself, never what a link points to
  } else {
    rc = ::renameat2(fd_, tmp.c_str(), fd_, name.c_str(), RENAME_NOREPLACE);
    if (rc != 0 && (errno == EINVAL || errno == ENOSYS)) {  // file system without RENAME_NOREPLACE
      rc = ::linkat(fd_, tmp.c_str(), fd_, name.c_str(), 0);
      if (rc == 0) ::unlinkat(fd_, tmp.c_str(), 0);
    }
  }
  if (rc != 0) {
    e = errno;
    ::unlinkat(fd_, tmp.c_str(), 0);
    if (e == EEXIST) return refuse(field, name, "already exists in the data directory " + path_ + " (set overwrite to replace it)");
    return refuse(field, name, "cannot rename into place in the data directory " + path_ + ": " + sys_error(e));
  }
  ::fsync(fd_);  // the new directory entry survives a power loss
  return {};
}

}  // namespace tunesim::app
