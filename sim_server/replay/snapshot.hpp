#pragma once
// A snapshot: every registered component's image of one world state, with a CRC-32 per
// component and one for the whole (CRC-32 of the component CRCs, little-endian, in order).
#include <cstdint>
#include <span>
#include <string>
#include <vector>

#include "sim_server/replay/snapshot_processor.hpp"

namespace tunesim {

struct SnapshotCrc {
  uint64_t tick = 0;
  uint32_t whole = 0;
  std::vector<uint32_t> components;  // one per registered processor, registry order
  bool operator==(const SnapshotCrc&) const = default;
};

struct Snapshot {
  uint64_t tick = 0;
  std::vector<uint8_t> bytes;     // component images back to back, registry order
  std::vector<uint32_t> offsets;  // registry.size() + 1 offsets into bytes
  SnapshotCrc crc;

  std::span<const uint8_t> image(size_t component) const {
    return {bytes.data() + offsets[component], bytes.data() + offsets[component + 1]};
  }
  size_t memory_bytes() const { return bytes.capacity() + offsets.capacity() * 4 + crc.components.capacity() * 4 + sizeof(*this); }
};

// Fills out from the world; buffers are reused and, when out already holds a snapshot of the
// same layout, unchanged components keep their CRC (only changed images are CRC'd).
void take_snapshot(const SnapshotRegistry& registry, const World& world, Snapshot& out);
// Whole CRC from component CRCs.
uint32_t whole_crc(std::span<const uint32_t> component_crcs);
// Ok, or the Error of the first component that fails to load (world unchanged only if the error
// is in the first component; callers load into a scratch copy).
Result<void> restore_snapshot(const SnapshotRegistry& registry, const Snapshot& snap, World& world);
// Recomputes the CRCs of a snapshot's images (after reading them from a file).
void compute_crcs(const SnapshotRegistry& registry, Snapshot& snap);
// Field differences per component, recorded vs replayed.
std::vector<FieldDiff> diff_snapshots(const SnapshotRegistry& registry, const Snapshot& recorded, const Snapshot& replayed);
// Names of the components whose CRCs differ.
std::vector<std::string> differing_components(const SnapshotRegistry& registry, const SnapshotCrc& recorded,
                                              const SnapshotCrc& replayed);

}  // namespace tunesim
