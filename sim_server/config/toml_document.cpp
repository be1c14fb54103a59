#include "sim_server/config/toml_document.hpp"

#include <sstream>

namespace tunesim {

Result<toml::table> parse_toml_document(const std::string& text, const std::string& origin) {
  try {
    return toml::parse(text, origin);
  } catch (const toml::parse_error& e) {
    std::ostringstream o;
    o << origin << ":" << e.source().begin.line << ":" << e.source().begin.column << ": " << e.description();
    return error(o.str());
  }
}

}  // namespace tunesim
