#include "sim_server/transport/dds_types.hpp"

#include <cstring>

namespace tunesim::transport {

const DdsType* dds_type_for_channel(std::string_view channel) {
  const size_t slash = channel.rfind('/');
  const std::string_view last = slash == std::string_view::npos ? channel : channel.substr(slash + 1);
  if (last.empty()) return nullptr;
  const DdsTypeTable t = dds_types();
  for (size_t i = 0; i < t.count; ++i)
    if (last == t.types[i].channel) return &t.types[i];
  return nullptr;
}

}  // namespace tunesim::transport
