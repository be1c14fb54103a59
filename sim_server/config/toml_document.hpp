#pragma once
// Parsing a TOML document for the file loaders: the table, or the syntax error as
// "origin:line:column: what".
#include <optional>
#include <string>
#include <toml++/toml.h>

namespace tunesim {

std::optional<toml::table> parse_toml_document(const std::string& text, const std::string& origin, std::string& error);

}  // namespace tunesim
