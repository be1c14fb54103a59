#include "sim_server/replay/journal_file.hpp"

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cerrno>
#include <chrono>
#include <cstdio>
#include <cstring>

namespace tunesim {

const char* to_string(JournalSync s) {
  switch (s) {
    case JournalSync::Never: return "never";
    case JournalSync::Interval: return "interval";
    case JournalSync::Every: return "every";
  }
  return "?";
}

Result<std::string> move_existing_journal_aside(const std::string& path) {
  auto fail = [&](const std::string& why) { return Error{"journal = '" + path + "': " + why, "journal", path, {}}; };
  struct stat st {};
  if (::lstat(path.c_str(), &st) != 0) {
    if (errno == ENOENT) return std::string();
    return fail(std::string("cannot stat: ") + std::strerror(errno));
  }
  for (int n = 1; n <= 9999; ++n) {
    const std::string aside = path + "." + std::to_string(n);
    if (::renameat2(AT_FDCWD, path.c_str(), AT_FDCWD, aside.c_str(), RENAME_NOREPLACE) == 0) return aside;
    if (errno == EEXIST) continue;
    if (errno == EINVAL || errno == ENOSYS) {  // no RENAME_NOREPLACE here: link + unlink never replaces either
      if (::link(path.c_str(), aside.c_str()) == 0) {
        ::unlink(path.c_str());
        return aside;
      }
      if (errno == EEXIST) continue;
    }
    return fail("cannot move the existing journal to " + aside + ": " + std::strerror(errno));
  }
  return fail(path + ".1 to " + path + ".9999 all exist; move old journals away");
}

JournalFile::~JournalFile() {
  close();
  {
    std::lock_guard<std::mutex> lock(mutex_);
    stop_ = true;
  }
  cv_.notify_all();
  if (syncer_.joinable()) syncer_.join();
}

void JournalFile::set_sync(JournalSync policy, int64_t interval_ms) {
  policy_ = policy;
  interval_ms_ = interval_ms < 1 ? 1 : interval_ms;
}

Result<void> JournalFile::open(const std::string& path) {
  close();
  const int create = created_ ? O_TRUNC : O_EXCL;
  const int fd = ::open(path.c_str(), O_WRONLY | O_CREAT | create | O_NOFOLLOW | O_CLOEXEC, 0600);
  if (fd < 0) {
    if (errno == EEXIST)
      return Error{"journal: " + path + " already exists; an existing journal is never truncated (the daemon moves "
                   "it aside at start)",
                   "journal", path, "a path where no file exists"};
    return Error{"journal: cannot open " + path + ": " + std::strerror(errno), "journal", path, {}};
  }
  if (!created_ && policy_ != JournalSync::Never) {
    // The new directory entry must survive a power loss too.
    const size_t slash = path.find_last_of('/');
    const std::string dir = slash == std::string::npos ? "." : (slash == 0 ? "/" : path.substr(0, slash));
    const int dfd = ::open(dir.c_str(), O_RDONLY | O_DIRECTORY | O_CLOEXEC);
    if (dfd >= 0) {
      ::fsync(dfd);
      ::close(dfd);
    }
  }
  created_ = true;
  if (policy_ == JournalSync::Interval && !syncer_.joinable()) syncer_ = std::thread([this] { sync_loop(); });
  {
    std::lock_guard<std::mutex> lock(mutex_);
    fd_ = fd;
    dirty_ = false;
  }
  path_ = path;
  written_ = 0;
  return {};
}

void JournalFile::close() {
  int fd;
  {
    std::lock_guard<std::mutex> lock(mutex_);
    fd = fd_;
    fd_ = -1;
    dirty_ = false;
  }
  if (fd >= 0) ::close(fd);
}

Result<void> JournalFile::write(const std::vector<uint8_t>& bytes) {
  if (fd_ < 0) return error("journal: not open");
  size_t done = 0;
  while (done < bytes.size()) {
    const ssize_t n = ::write(fd_, bytes.data() + done, bytes.size() - done);
    if (n < 0) {
      if (errno == EINTR) continue;
      return Error{"journal: write to " + path_ + " failed: " + std::strerror(errno), "journal", path_, {}};
    }
    done += size_t(n);
  }
  written_ += bytes.size();
  if (policy_ == JournalSync::Every) {
    if (::fdatasync(fd_) != 0)
      return Error{"journal: fdatasync of " + path_ + " failed: " + std::strerror(errno), "journal", path_, {}};
    std::lock_guard<std::mutex> lock(mutex_);
    ++syncs_;
  } else if (policy_ == JournalSync::Interval) {
    std::lock_guard<std::mutex> lock(mutex_);
    dirty_ = true;
  }
  return {};
}

uint64_t JournalFile::syncs() const {
  std::lock_guard<std::mutex> lock(mutex_);
  return syncs_;
}

void JournalFile::sync_loop() {
  std::unique_lock<std::mutex> lock(mutex_);
  while (!stop_) {
    cv_.wait_for(lock, std::chrono::milliseconds(interval_ms_), [this] { return stop_; });
    if (stop_ || !dirty_ || fd_ < 0) continue;
    // Sync a duplicate outside the lock: the writer never waits for the disk, and a close()
    // meanwhile cannot pull the descriptor away.
    const int dup = ::fcntl(fd_, F_DUPFD_CLOEXEC, 0);
    dirty_ = false;
    if (dup < 0) continue;
    lock.unlock();
    const bool ok = ::fdatasync(dup) == 0;
    ::close(dup);
    lock.lock();
    if (ok) ++syncs_;
  }
}

}  // namespace tunesim
