#pragma once
// Game-agnostic snapshot processors: one per component type of the world. A processor saves its
// component to a fixed number of bytes (little-endian, field by field, never raw struct memory),
// loads it back, diffs two saved images by named field and describes itself. The replay system
// only ever talks to processors through a SnapshotRegistry, so it knows nothing about cars.
#include <cstddef>
#include <cstdint>
#include <memory>
#include <span>
#include <string>
#include <string_view>
#include <vector>

#include "sim_server/core/world.hpp"
#include "sim_server/util/result.hpp"

namespace tunesim {

// One field that differs between two saved images of a component, values printed exactly
// (%.17g for floating point).
struct FieldDiff {
  std::string component;
  std::string field;
  std::string recorded;
  std::string replayed;
};

class SnapshotProcessor {
 public:
  virtual ~SnapshotProcessor() = default;
  // Stable component name used in files, reports and --inject-desync ("chassis", "wheels", ...).
  virtual const std::string& name() const = 0;
  // One line: what the component is, its field count and byte size.
  virtual std::string describe() const = 0;
  // Size in bytes of every image save() produces.
  virtual size_t byte_size() const = 0;
  // Field names in image order.
  virtual const std::vector<std::string>& field_names() const = 0;
  // Appends exactly byte_size() bytes to out.
  virtual void save(const World& world, std::vector<uint8_t>& out) const = 0;
  // Ok, or an Error that names the component, the field / offset and why (size, bool byte not
  // 0/1, non-finite); its field is "component.field". The world is left unchanged on error.
  virtual Result<void> load(std::span<const uint8_t> image, World& world) const = 0;
  // Fields whose bit patterns differ between two images of byte_size() bytes.
  virtual std::vector<FieldDiff> diff(std::span<const uint8_t> recorded,
                                      std::span<const uint8_t> replayed) const = 0;
  // Fault injection: changes one field by a small amount that survives integration
  // (v + |v| 1e-9 + 1e-12 for doubles, +1 for integers, toggles bools). False if no such field.
  virtual bool perturb(World& world, std::string_view field) const = 0;
};

// Ordered set of processors; the order is the order of components in snapshots and files.
class SnapshotRegistry {
 public:
  // Ok, or an Error if the processor is null or its name empty or already registered.
  Result<void> add(std::unique_ptr<SnapshotProcessor> processor);
  size_t size() const { return processors_.size(); }
  const SnapshotProcessor& at(size_t i) const { return *processors_[i]; }
  // Index of the processor with this name, or -1.
  int find(std::string_view name) const;
  // Sum of byte_size() over all processors.
  size_t total_bytes() const;

 private:
  std::vector<std::unique_ptr<SnapshotProcessor>> processors_;
};

}  // namespace tunesim
