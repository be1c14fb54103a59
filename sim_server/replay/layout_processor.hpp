#pragma once
// A SnapshotProcessor for any plain-data component reachable from the World, driven by its
// FieldLayout (built once from for_each_field).
#include <string>
#include <utility>

#include "sim_server/replay/error_context.hpp"
#include "sim_server/replay/field_layout.hpp"
#include "sim_server/replay/snapshot_processor.hpp"

namespace tunesim {

template <class T>
class LayoutProcessor final : public SnapshotProcessor {
 public:
  using Access = T& (*)(World&);
  LayoutProcessor(std::string name, std::string what, FieldLayout layout, Access access)
      : name_(std::move(name)), what_(std::move(what)), layout_(std::move(layout)), access_(access) {}

  const std::string& name() const override { return name_; }
  std::string describe() const override {
    return name_ + ": " + what_ + " (" + std::to_string(layout_.fields().size()) + " fields, " +
           std::to_string(layout_.image_size()) + " bytes)";
  }
  size_t byte_size() const override { return layout_.image_size(); }
  const std::vector<std::string>& field_names() const override { return layout_.names(); }
  void save(const World& world, std::vector<uint8_t>& out) const override {
    layout_.save(&access_(const_cast<World&>(world)), out);
  }
  Result<void> load(std::span<const uint8_t> image, World& world) const override {
    if (auto checked = layout_.check(image); !checked) {
      Error e = with_context("component " + name_ + ": ", checked.error());
      e.field = name_ + "." + e.field;
      return e;
    }
    layout_.load(image, &access_(world));
    return {};
  }
  std::vector<FieldDiff> diff(std::span<const uint8_t> recorded, std::span<const uint8_t> replayed) const override {
    std::vector<FieldDiff> out;
    if (recorded.size() != layout_.image_size() || replayed.size() != layout_.image_size()) return out;
    for (const auto& f : layout_.fields())
      if (!layout_.same(recorded, replayed, f))
        out.push_back(FieldDiff{name_, f.name, layout_.format(recorded, f), layout_.format(replayed, f)});
    return out;
  }
  bool perturb(World& world, std::string_view field) const override {
    const int i = layout_.find(field);
    if (i < 0) return false;
    layout_.perturb(&access_(world), layout_.fields()[i]);
    return true;
  }

 private:
  std::string name_, what_;
  FieldLayout layout_;
  Access access_;
};

}  // namespace tunesim
