#include "sim_server/replay/snapshot.hpp"

#include <cstring>

#include <zlib.h>

namespace tunesim {

uint32_t whole_crc(std::span<const uint32_t> crcs) {
  uint32_t c = 0;
  for (uint32_t v : crcs) {
    const uint8_t le[4] = {uint8_t(v), uint8_t(v >> 8), uint8_t(v >> 16), uint8_t(v >> 24)};
    c = static_cast<uint32_t>(::crc32_z(c, le, 4));
  }
  return c;
}

void compute_crcs(const SnapshotRegistry& registry, Snapshot& s) {
  s.crc.tick = s.tick;
  s.crc.components.resize(registry.size());
  for (size_t i = 0; i < registry.size(); ++i) s.crc.components[i] = static_cast<uint32_t>(::crc32_z(0, s.image(i).data(), s.image(i).size()));
  s.crc.whole = whole_crc(s.crc.components);
}

void take_snapshot(const SnapshotRegistry& registry, const World& world, Snapshot& out) {
  const size_t n = registry.size();
  const bool reuse = out.offsets.size() == n + 1 && out.crc.components.size() == n &&
                     out.bytes.size() == registry.total_bytes();
  if (!reuse) {
    out.bytes.clear();
    out.offsets.resize(n + 1);
    for (size_t i = 0; i < n; ++i) {
      out.offsets[i] = static_cast<uint32_t>(out.bytes.size());
      registry.at(i).save(world, out.bytes);
    }
    out.offsets[n] = static_cast<uint32_t>(out.bytes.size());
    out.tick = world.tick;
    compute_crcs(registry, out);
    return;
  }
  // Same layout as the snapshot out already holds: only components whose image changed are
  // copied and CRC'd again (the CRCs always describe the bytes they sit beside).
  thread_local std::vector<uint8_t> image;
  for (size_t i = 0; i < n; ++i) {
    image.clear();
    registry.at(i).save(world, image);
    uint8_t* at = out.bytes.data() + out.offsets[i];
    if (std::memcmp(at, image.data(), image.size()) == 0) continue;
    std::memcpy(at, image.data(), image.size());
    out.crc.components[i] = static_cast<uint32_t>(::crc32_z(0, image.data(), image.size()));
  }
  out.tick = out.crc.tick = world.tick;
  out.crc.whole = whole_crc(out.crc.components);
}

Result<void> restore_snapshot(const SnapshotRegistry& registry, const Snapshot& snap, World& world) {
  if (snap.offsets.size() != registry.size() + 1) {
    const std::string count = std::to_string(snap.offsets.empty() ? 0 : snap.offsets.size() - 1);
    return Error{"snapshot of tick " + std::to_string(snap.tick) + " has " + count + " components, registry has " +
                     std::to_string(registry.size()),
                 "component_count", count, std::to_string(registry.size())};
  }
  for (size_t i = 0; i < registry.size(); ++i)
    if (auto loaded = registry.at(i).load(snap.image(i), world); !loaded) return loaded;
  return {};
}

std::vector<FieldDiff> diff_snapshots(const SnapshotRegistry& registry, const Snapshot& a, const Snapshot& b) {
  std::vector<FieldDiff> out;
  for (size_t i = 0; i < registry.size(); ++i) {
    auto d = registry.at(i).diff(a.image(i), b.image(i));
    out.insert(out.end(), d.begin(), d.end());
  }
  return out;
}

std::vector<std::string> differing_components(const SnapshotRegistry& registry, const SnapshotCrc& a,
                                              const SnapshotCrc& b) {
  std::vector<std::string> out;
  for (size_t i = 0; i < registry.size() && i < a.components.size() && i < b.components.size(); ++i)
    if (a.components[i] != b.components[i]) out.push_back(registry.at(i).name());
  return out;
}

}  // namespace tunesim
