#pragma once
// Parsing a TOML document for the file loaders: the table, or the syntax error as
// "origin:line:column: what".
#include <string>
#include <toml++/toml.h>

#include "sim_server/util/result.hpp"

namespace tunesim {

Result<toml::table> parse_toml_document(const std::string& text, const std::string& origin);

}  // namespace tunesim
