#pragma once
// The crash-safe replay journal as a file: append-only, whole chunks handed to the kernel with
// one write() per flush, so a killed process (kill -9) leaves every flushed chunk intact. What
// reaches the disk before a power loss depends on the sync policy:
//   Never     the kernel writes back when it likes (Linux: dirty pages older than ~30 s);
//   Interval  a background thread fdatasync()s every interval (default 100 ms) when data was
//             written since its last sync: a power loss loses at most about one interval;
//   Every     fdatasync() after every write, on the writing (sim) thread: nothing written is
//             lost, at the cost of a disk flush (often milliseconds) per flush of the journal.
#include <condition_variable>
#include <cstdint>
#include <mutex>
#include <string>
#include <thread>
#include <vector>

#include "sim_server/util/result.hpp"

namespace tunesim {

enum class JournalSync : uint8_t { Never = 0, Interval = 1, Every = 2 };
const char* to_string(JournalSync s);

// An existing file at path is renamed to the first free path.N (N = 1, 2, ... 9999), never
// replaced. The path it was moved to (empty when nothing was there), or an error that names the
// paths and the system error.
Result<std::string> move_existing_journal_aside(const std::string& path);

class JournalFile {
 public:
  JournalFile() = default;
  JournalFile(const JournalFile&) = delete;
  JournalFile& operator=(const JournalFile&) = delete;
  ~JournalFile();
  // interval_ms in [1, 60000] (Interval only). Call before open().
  void set_sync(JournalSync policy, int64_t interval_ms);
  // The first open in a process creates path and refuses one that exists (O_EXCL: see
  // move_existing_journal_aside); later opens start this process's own journal over. Symlinks
  // are not followed. Ok, or an Error naming the path (field "journal") and the system error.
  Result<void> open(const std::string& path);
  void close();
  bool is_open() const { return fd_ >= 0; }
  Result<void> write(const std::vector<uint8_t>& bytes);  // one whole flush, or the system error
  uint64_t bytes_written() const { return written_; }
  uint64_t syncs() const;  // fdatasync calls that completed
  const std::string& path() const { return path_; }

 private:
  void sync_loop();
  int fd_ = -1;  // written by the owner thread only; read by the syncer under mutex_
  uint64_t written_ = 0;
  std::string path_;
  bool created_ = false;
  JournalSync policy_ = JournalSync::Interval;
  int64_t interval_ms_ = 100;
  mutable std::mutex mutex_;
  std::condition_variable cv_;
  bool dirty_ = false;
  bool stop_ = false;
  uint64_t syncs_ = 0;
  std::thread syncer_;
};

}  // namespace tunesim
