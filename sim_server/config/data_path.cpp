#include "sim_server/config/data_path.hpp"

#include <filesystem>
#include <system_error>

#ifndef TUNESIM_SOURCE_DATA_DIR
#error "TUNESIM_SOURCE_DATA_DIR (the source tree's data/) is set by sim_server/config/CMakeLists.txt"
#endif

namespace tunesim {

namespace fs = std::filesystem;

std::vector<std::string> data_dirs() {
  std::vector<std::string> dirs;
  std::error_code ec;
  const fs::path exe = fs::read_symlink("/proc/self/exe", ec);
  if (!ec) {
    const fs::path bin = exe.parent_path();
    dirs.push_back((bin / "data").string());
    dirs.push_back((bin.parent_path() / "share" / "tunesim" / "data").string());
  }
  dirs.push_back(TUNESIM_SOURCE_DATA_DIR);
  return dirs;
}

std::string default_data_path(const std::string& relative) {
  for (const std::string& dir : data_dirs()) {
    const fs::path p = fs::path(dir) / relative;
    std::error_code ec;
    if (fs::exists(p, ec)) return p.string();
  }
  return (fs::path(TUNESIM_SOURCE_DATA_DIR) / relative).string();
}

}  // namespace tunesim
