#include "sim_server/replay/snapshot_processor.hpp"

namespace tunesim {

Result<void> SnapshotRegistry::add(std::unique_ptr<SnapshotProcessor> processor) {
  if (!processor) return error("snapshot registry: null processor");
  if (processor->name().empty()) return Error{"snapshot registry: processor name is empty", "name", "", "not empty"};
  if (find(processor->name()) >= 0)
    return Error{"snapshot registry: component '" + processor->name() + "' is already registered", "name",
                 processor->name(), "a name not yet registered"};
  processors_.push_back(std::move(processor));
  return {};
}

int SnapshotRegistry::find(std::string_view name) const {
  for (size_t i = 0; i < processors_.size(); ++i)
    if (processors_[i]->name() == name) return static_cast<int>(i);
  return -1;
}

size_t SnapshotRegistry::total_bytes() const {
  size_t n = 0;
  for (const auto& p : processors_) n += p->byte_size();
  return n;
}

}  // namespace tunesim
