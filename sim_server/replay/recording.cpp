#include "sim_server/replay/recording.hpp"

#include <zlib.h>

#include "sim_server/replay/build_fingerprint.hpp"

namespace tunesim {

const char* build_fingerprint() { return TUNESIM_BUILD_FINGERPRINT_TEXT; }

BuildOrigin build_origin(const std::string& fingerprint) {
  BuildOrigin o;
  // Fields are "; key value" pairs; the value runs to the next ';' or the end.
  auto field = [&](const std::string& key, std::string& out) {
    const std::string tag = "; " + key + " ";
    const size_t at = fingerprint.rfind(tag);
    if (at == std::string::npos) return;
    const size_t begin = at + tag.size();
    const size_t end = fingerprint.find(';', begin);
    out = fingerprint.substr(begin, end == std::string::npos ? std::string::npos : end - begin);
  };
  field("arch", o.arch);
  field("math", o.math);
  return o;
}

bool cpu_has_fma() {
#if defined(__x86_64__) || defined(__i386__)
  return __builtin_cpu_supports("fma");
#elif defined(__aarch64__)
  return true;  // FMA is part of the base AArch64 instruction set
#else
  return false;
#endif
}

std::vector<ComponentInfo> component_table(const SnapshotRegistry& registry) {
  std::vector<ComponentInfo> t;
  for (size_t i = 0; i < registry.size(); ++i) {
    const auto& p = registry.at(i);
    std::string joined;
    for (const auto& n : p.field_names()) joined += n + "\n";
    t.push_back(ComponentInfo{p.name(), static_cast<uint32_t>(p.byte_size()),
                              static_cast<uint32_t>(::crc32_z(0, reinterpret_cast<const Bytef*>(joined.data()), joined.size()))});
  }
  return t;
}

Result<void> check_component_table(const std::vector<ComponentInfo>& file, const SnapshotRegistry& registry) {
  const auto mine = component_table(registry);
  if (file.size() != mine.size())
    return Error{"components: file has " + std::to_string(file.size()) + " components, this build has " +
                     std::to_string(mine.size()),
                 "components", std::to_string(file.size()), std::to_string(mine.size())};
  for (size_t i = 0; i < mine.size(); ++i) {
    const std::string at = "components[" + std::to_string(i) + "]";
    if (file[i].name != mine[i].name)
      return Error{at + ": file has '" + file[i].name + "', this build has '" + mine[i].name + "'", at + ".name",
                   file[i].name, mine[i].name};
    if (file[i].byte_size != mine[i].byte_size || file[i].layout_crc != mine[i].layout_crc)
      return Error{at + " (" + mine[i].name + "): file layout is " + std::to_string(file[i].byte_size) +
                       " bytes, this build's is " + std::to_string(mine[i].byte_size) + " bytes" +
                       (file[i].layout_crc != mine[i].layout_crc ? " with different fields" : ""),
                   at + ".layout", std::to_string(file[i].byte_size) + " bytes",
                   std::to_string(mine[i].byte_size) + " bytes"};
  }
  return {};
}

}  // namespace tunesim
