#pragma once
// The daemon's data directory (--data-dir): SAVE and LOAD name files inside it and nowhere else.
// The directory is opened once (O_DIRECTORY); every file is reached with openat() relative to it
// and O_NOFOLLOW, and names are single plain components (no '/', no '..', no NUL), so neither an
// absolute path, a parent reference nor a symlink planted inside can reach another file. Writes
// are atomic: an O_EXCL temp file in the same directory, write, fsync, then renameat (without
// RENAME_NOREPLACE only when the request asks to overwrite). Every refused name gets the same
// message, naming the rule: nothing tells a caller whether a path outside the directory exists.
// Thread-safe after open() (every call works on its own descriptors).
#include <cstdint>
#include <string>
#include <vector>

#include "sim_server/util/result.hpp"

namespace tunesim::app {

// $XDG_DATA_HOME/tunesim, else $HOME/.local/share/tunesim (empty when neither is set).
std::string default_data_dir();

// name as it may be printed in a message: printable ASCII kept, other bytes as \xNN, at most
// 80 bytes of the original shown.
std::string printable_name(const std::string& name);

constexpr size_t kMaxDataFileNameChars = 200;

class DataDir {
 public:
  DataDir() = default;
  DataDir(const DataDir&) = delete;
  DataDir& operator=(const DataDir&) = delete;
  ~DataDir();

  // Creates path (and missing parents) with mode 0700 when missing, then opens it. The error
  // names the option, the path and the system error.
  Result<void> open(const std::string& path);
  bool is_open() const { return fd_ >= 0; }
  const std::string& path() const { return path_; }

  // Ok when name is allowed: 1..200 characters of [A-Za-z0-9._+-], not starting with '.'
  // (so it is one plain component, never '.', '..' or a temp name). field: e.g. "text".
  // Every error's field is `field` and its value the printable name.
  Result<void> check_name(const std::string& field, const std::string& name) const;

  // Reads the regular file name (no symlink, FIFO or device) of at most max_bytes; the size is
  // checked with fstat before anything is read.
  Result<std::vector<uint8_t>> read_file(const std::string& field, const std::string& name, uint64_t max_bytes) const;

  // Writes bytes as name atomically; an existing name is kept and refused unless overwrite.
  Result<void> write_file(const std::string& field, const std::string& name, const std::vector<uint8_t>& bytes,
                          bool overwrite) const;

 private:
  Error refuse(const std::string& field, const std::string& name, const std::string& why) const;
  int fd_ = -1;
  std::string path_;
};

}  // namespace tunesim::app
