#include "clients/mcap/lcm_json_schema.hpp"

#include <limits>

namespace tunesim::mcap_log {

using ojson = nlohmann::ordered_json;

const std::set<std::string>& transport_only_members() {
  static const std::set<std::string> k = {"auth_counter", "auth_tag"};
  return k;
}

namespace {

ojson integer(int64_t lo, int64_t hi) { return ojson{{"type", "integer"}, {"minimum", lo}, {"maximum", hi}}; }

ojson scalar_schema(const msgs::LcmSchema& schema, const std::string& type);

ojson struct_schema(const msgs::LcmSchema& schema, const msgs::LcmStruct& st, bool top) {
  ojson props = ojson::object();
  ojson required = ojson::array();
  for (const msgs::LcmMember& m : st.members) {
    if (top && transport_only_members().count(m.name)) continue;
    ojson s = scalar_schema(schema, m.type);
    for (auto d = m.dims.rbegin(); d != m.dims.rend(); ++d) {
      ojson a = {{"type", "array"}, {"items", std::move(s)}};
      if (!d->variable) {
        const int64_t n = std::stoll(d->size);
        a["minItems"] = n;
        a["maxItems"] = n;
      }
      s = std::move(a);
    }
    props[m.name] = std::move(s);
    required.push_back(m.name);
  }
  ojson out = {{"title", st.full_name}, {"type", "object"}, {"properties", std::move(props)},
               {"required", std::move(required)}};
  return out;
}

ojson scalar_schema(const msgs::LcmSchema& schema, const std::string& type) {
  if (type == "int8_t") return integer(-128, 127);
  if (type == "int16_t") return integer(-32768, 32767);
  if (type == "int32_t") return integer(std::numeric_limits<int32_t>::min(), std::numeric_limits<int32_t>::max());
  if (type == "int64_t")
    return integer(std::numeric_limits<int64_t>::min(), std::numeric_limits<int64_t>::max());
  if (type == "byte") return integer(0, 255);
  if (type == "float" || type == "double") return ojson{{"type", "number"}};
  if (type == "boolean") return ojson{{"type", "boolean"}};
  if (type == "string") return ojson{{"type", "string"}};
  const msgs::LcmStruct* st = schema.find(type);
  return st ? struct_schema(schema, *st, false) : ojson{};
}

}  // namespace

ojson lcm_json_schema(const msgs::LcmSchema& schema, const std::string& type_name) {
  const msgs::LcmStruct* st = schema.find(type_name);
  if (!st) return nullptr;
  ojson s = {{"$schema", "https://json-schema.org/draft/2020-12/schema"}};
  s.update(struct_schema(schema, *st, true));
  return s;
}

Result<void> lcm_message_json(const msgs::LcmSchema& schema, const uint8_t* data, size_t size, ojson& out,
                              std::string* type_name) {
  auto j = schema.decode(data, size, type_name, std::numeric_limits<size_t>::max());
  if (!j) return j.error();
  for (const std::string& k : transport_only_members()) j->erase(k);
  out = std::move(*j);
  return {};
}

}  // namespace tunesim::mcap_log
