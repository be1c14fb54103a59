#pragma once
// LCM struct -> JSON Schema, and encoded LCM message -> JSON, both from the run-time schema
// parser (msgs/lcm_schema.hpp), so every channel's field names (with their units) are those of
// msgs/*.lcm and no type is written by hand. Integers carry their type's range; fixed-size
// arrays their length; nested structs are inlined with their LCM name as title.
#include <cstdint>
#include <set>
#include <string>

#include <nlohmann/json.hpp>

#include "msgs/lcm_schema.hpp"
#include "sim_server/util/result.hpp"

namespace tunesim::mcap_log {

// Top-level members left out of schemas and messages: authentication, not data.
const std::set<std::string>& transport_only_members();

// JSON Schema (draft 2020-12) of the named struct (full or short name); null if unknown.
nlohmann::ordered_json lcm_json_schema(const msgs::LcmSchema& schema, const std::string& type_name);

// The encoded message as JSON (checked first; byte arrays in full), without the transport-only
// members, into out. The Error says what is wrong with the bytes; *type_name gets its type.
Result<void> lcm_message_json(const msgs::LcmSchema& schema, const uint8_t* data, size_t size,
                             nlohmann::ordered_json& out, std::string* type_name = nullptr);

}  // namespace tunesim::mcap_log
