// The tunesim message schemas (msgs/*.lcm, embedded at build time) as an LcmSchema.
#include <stdexcept>
#include <utility>
#include <vector>

#include "msgs/lcm_schema.hpp"

namespace tunesim::msgs {

const std::vector<std::pair<const char*, const char*>>& embedded_lcm_schemas();

const LcmSchema& tunesim_schema() {
  static const LcmSchema schema = [] {
    LcmSchema s;
    for (const auto& [name, text] : embedded_lcm_schemas()) {
      std::string err = s.add_text(text, std::string("msgs/") + name);
      if (!err.empty()) throw std::runtime_error(err);
    }
    std::string err = s.finish();
    if (!err.empty()) throw std::runtime_error(err);
    return s;
  }();
  return schema;
}

}  // namespace tunesim::msgs
