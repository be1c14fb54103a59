#include "clients/cli/lcm_schema.hpp"

#include <cctype>
#include <cstring>
#include <stdexcept>

namespace tunesim::cli {
namespace {

const char* const kPrimitives[] = {"int8_t", "int16_t", "int32_t", "int64_t", "byte",
                                   "float",  "double",  "string",  "boolean"};

struct Token {
  std::string text;
  int line = 0;
};

std::vector<Token> tokenize(const std::string& s) {
  std::vector<Token> out;
  int line = 1;
  size_t i = 0;
  while (i < s.size()) {
    char c = s[i];
    if (c == '\n') { ++line; ++i; continue; }
    if (std::isspace(static_cast<unsigned char>(c))) { ++i; continue; }
    if (c == '/' && i + 1 < s.size() && s[i + 1] == '/') {
      while (i < s.size() && s[i] != '\n') ++i;
      continue;
    }
    if (c == '/' && i + 1 < s.size() && s[i + 1] == '*') {
      i += 2;
      while (i + 1 < s.size() && !(s[i] == '*' && s[i + 1] == '/')) {
        if (s[i] == '\n') ++line;
        ++i;
      }
      i += 2;
      continue;
    }
    if (std::strchr("{}[];,=", c)) {
      out.push_back({std::string(1, c), line});
      ++i;
      continue;
    }
    size_t j = i;
    while (j < s.size() && !std::isspace(static_cast<unsigned char>(s[j])) && !std::strchr("{}[];,=/", s[j])) ++j;
    if (j == i) ++j;
    out.push_back({s.substr(i, j - i), line});
    i = j;
  }
  return out;
}

int64_t hash_update(int64_t v, char c) {
  // lcm-gen: v = ((v << 8) ^ (v >> 55)) + c, on a signed 64-bit value (arithmetic shift).
  return static_cast<int64_t>((static_cast<uint64_t>(v) << 8) ^ static_cast<uint64_t>(v >> 55)) + c;
}
int64_t hash_string_update(int64_t v, const std::string& s) {
  v = hash_update(v, static_cast<char>(s.size()));
  for (char c : s) v = hash_update(v, c);
  return v;
}

struct Reader {
  const uint8_t* p;
  size_t size;
  size_t pos = 0;
  bool need(size_t n, std::string* err) {
    if (pos + n > size) {
      *err = "truncated at byte " + std::to_string(pos) + " (need " + std::to_string(n) +
             " more, message is " + std::to_string(size) + " bytes)";
      return false;
    }
    return true;
  }
  uint64_t be(size_t n) {
    uint64_t v = 0;
    for (size_t k = 0; k < n; ++k) v = (v << 8) | p[pos + k];
    pos += n;
    return v;
  }
};

}  // namespace

bool lcm_is_primitive(const std::string& type) {
  for (const char* p : kPrimitives)
    if (type == p) return true;
  return false;
}

std::string LcmSchema::add_text(const std::string& text, const std::string& origin) {
  std::vector<Token> t = tokenize(text);
  size_t i = 0;
  std::string package;
  auto err = [&](const std::string& what) {
    int line = i < t.size() ? t[i].line : (t.empty() ? 1 : t.back().line);
    return origin + ":" + std::to_string(line) + ": " + what;
  };
  auto peek = [&]() -> std::string { return i < t.size() ? t[i].text : std::string(); };
  auto expect = [&](const std::string& s) -> bool {
    if (peek() != s) return false;
    ++i;
    return true;
  };
  while (i < t.size()) {
    if (expect("package")) {
      package = peek();
      ++i;
      if (!expect(";")) return err("expected ';' after package name");
      continue;
    }
    if (!expect("struct")) return err("expected 'package' or 'struct', got '" + peek() + "'");
    LcmStruct st;
    st.package = package;
    st.name = peek();
    ++i;
    st.full_name = package.empty() ? st.name : package + "." + st.name;
    if (!expect("{")) return err("expected '{' after struct " + st.name);
    while (i < t.size() && peek() != "}") {
      if (expect("const")) {
        std::string type = peek();
        ++i;
        for (;;) {
          LcmConstant c;
          c.type = type;
          c.name = peek();
          ++i;
          if (!expect("=")) return err("expected '=' in constant " + c.name);
          c.value = peek();
          ++i;
          st.constants.push_back(c);
          if (expect(",")) continue;
          if (expect(";")) break;
          return err("expected ',' or ';' after constant " + c.name);
        }
        continue;
      }
      std::string type = peek();
      ++i;
      if (!lcm_is_primitive(type) && type.find('.') == std::string::npos && !package.empty())
        type = package + "." + type;
      for (;;) {
        LcmMember m;
        m.type = type;
        m.name = peek();
        ++i;
        if (m.name.empty() || !(std::isalpha(static_cast<unsigned char>(m.name[0])) || m.name[0] == '_'))
          return err("expected a member name, got '" + m.name + "'");
        while (expect("[")) {
          LcmDimension d;
          d.size = peek();
          ++i;
          d.variable = !std::isdigit(static_cast<unsigned char>(d.size[0]));
          if (!expect("]")) return err("expected ']' in member " + m.name);
          m.dims.push_back(d);
        }
        st.members.push_back(m);
        if (expect(",")) continue;
        if (expect(";")) break;
        return err("expected ',' or ';' after member " + m.name);
      }
    }
    if (!expect("}")) return err("missing '}' of struct " + st.name);
    int64_t v = 0x12345678;
    for (const LcmMember& m : st.members) {
      v = hash_string_update(v, m.name);
      if (lcm_is_primitive(m.type)) v = hash_string_update(v, m.type);
      v = hash_update(v, static_cast<char>(m.dims.size()));
      for (const LcmDimension& d : m.dims) {
        v = hash_update(v, static_cast<char>(d.variable ? 1 : 0));
        v = hash_string_update(v, d.size);
      }
    }
    st.base_hash = v;
    structs_[st.full_name] = st;
  }
  return {};
}

uint64_t LcmSchema::compute_hash(const std::string& full_name, std::vector<std::string>& parents) const {
  for (const std::string& p : parents)
    if (p == full_name) return 0;
  const LcmStruct& st = structs_.at(full_name);
  parents.push_back(full_name);
  uint64_t hash = static_cast<uint64_t>(st.base_hash);
  for (const LcmMember& m : st.members)
    if (!lcm_is_primitive(m.type)) hash += compute_hash(m.type, parents);
  parents.pop_back();
  return (hash << 1) + ((hash >> 63) & 1);
}

std::string LcmSchema::finish() {
  for (const auto& [name, st] : structs_)
    for (const LcmMember& m : st.members)
      if (!lcm_is_primitive(m.type) && !structs_.count(m.type))
        return "struct " + name + ": member " + m.name + " has unknown type " + m.type;
  by_fingerprint_.clear();
  fingerprints_.clear();
  for (const auto& [name, st] : structs_) {
    std::vector<std::string> parents;
    uint64_t fp = compute_hash(name, parents);
    fingerprints_[name] = fp;
    by_fingerprint_[fp] = name;
  }
  return {};
}

std::optional<uint64_t> LcmSchema::fingerprint(const std::string& full_name) const {
  auto it = fingerprints_.find(full_name);
  if (it == fingerprints_.end()) return std::nullopt;
  return it->second;
}

const LcmStruct* LcmSchema::find_by_fingerprint(uint64_t fp) const {
  auto it = by_fingerprint_.find(fp);
  return it == by_fingerprint_.end() ? nullptr : &structs_.at(it->second);
}

const LcmStruct* LcmSchema::find(const std::string& name) const {
  auto it = structs_.find(name);
  if (it != structs_.end()) return &it->second;
  for (const auto& [full, st] : structs_)
    if (st.name == name) return &st;
  return nullptr;
}

namespace {

struct Decoder {
  const LcmSchema& schema;
  Reader& r;
  std::string* err;
  size_t max_bytes_shown;

  bool scalar(const std::string& type, nlohmann::ordered_json& out) {
    if (type == "int8_t" || type == "boolean" || type == "byte") {
      if (!r.need(1, err)) return false;
      uint8_t b = static_cast<uint8_t>(r.be(1));
      if (type == "boolean") out = b != 0;
      else if (type == "byte") out = b;
      else out = static_cast<int8_t>(b);
      return true;
    }
    if (type == "int16_t") {
      if (!r.need(2, err)) return false;
      out = static_cast<int16_t>(r.be(2));
      return true;
    }
    if (type == "int32_t") {
      if (!r.need(4, err)) return false;
      out = static_cast<int32_t>(r.be(4));
      return true;
    }
    if (type == "int64_t") {
      if (!r.need(8, err)) return false;
      out = static_cast<int64_t>(r.be(8));
      return true;
    }
    if (type == "float") {
      if (!r.need(4, err)) return false;
      uint32_t u = static_cast<uint32_t>(r.be(4));
      float f;
      std::memcpy(&f, &u, 4);
      out = static_cast<double>(f);
      return true;
    }
    if (type == "double") {
      if (!r.need(8, err)) return false;
      uint64_t u = r.be(8);
      double d;
      std::memcpy(&d, &u, 8);
      out = d;
      return true;
    }
    if (type == "string") {
      if (!r.need(4, err)) return false;
      int32_t len = static_cast<int32_t>(r.be(4));
      if (len < 1) {
        *err = "string length " + std::to_string(len) + " at byte " + std::to_string(r.pos - 4) +
               " (must be >= 1, counting the NUL)";
        return false;
      }
      if (!r.need(static_cast<size_t>(len), err)) return false;
      out = std::string(reinterpret_cast<const char*>(r.p + r.pos), static_cast<size_t>(len - 1));
      r.pos += static_cast<size_t>(len);
      return true;
    }
    return structure(schema.structs().at(type), out);
  }

  bool array(const LcmMember& m, size_t dim, const nlohmann::ordered_json& obj, nlohmann::ordered_json& out) {
    if (dim == m.dims.size()) return scalar(m.type, out);
    const LcmDimension& d = m.dims[dim];
    int64_t n = 0;
    if (d.variable) {
      if (!obj.contains(d.size) || !obj[d.size].is_number_integer()) {
        *err = "array " + m.name + " sized by missing member " + d.size;
        return false;
      }
      n = obj[d.size].get<int64_t>();
    } else {
      n = std::stoll(d.size);
    }
    if (n < 0) {
      *err = "array " + m.name + " has negative size " + std::to_string(n);
      return false;
    }
    if (dim + 1 == m.dims.size() && (m.type == "byte" || m.type == "int8_t") &&
        static_cast<size_t>(n) > max_bytes_shown) {
      if (!r.need(static_cast<size_t>(n), err)) return false;
      r.pos += static_cast<size_t>(n);
      out = nlohmann::ordered_json{{"bytes", n}};
      return true;
    }
    out = nlohmann::ordered_json::array();
    for (int64_t k = 0; k < n; ++k) {
      nlohmann::ordered_json e;
      if (!array(m, dim + 1, obj, e)) return false;
      out.push_back(std::move(e));
    }
    return true;
  }

  bool structure(const LcmStruct& st, nlohmann::ordered_json& out) {
    out = nlohmann::ordered_json::object();
    for (const LcmMember& m : st.members) {
      nlohmann::ordered_json v;
      if (!array(m, 0, out, v)) return false;
      out[m.name] = std::move(v);
    }
    return true;
  }
};

}  // namespace

std::optional<nlohmann::ordered_json> LcmSchema::decode(const uint8_t* data, size_t size, std::string* type_name,
                                                std::string* error, size_t max_bytes_shown) const {
  std::string local;
  std::string* err = error ? error : &local;
  Reader r{data, size};
  if (!r.need(8, err)) return std::nullopt;
  uint64_t fp = r.be(8);
  const LcmStruct* st = find_by_fingerprint(fp);
  if (!st) {
    char buf[40];
    std::snprintf(buf, sizeof buf, "0x%016llx", static_cast<unsigned long long>(fp));
    *err = std::string("unknown fingerprint ") + buf;
    return std::nullopt;
  }
  if (type_name) *type_name = st->full_name;
  Decoder d{*this, r, err, max_bytes_shown};
  nlohmann::ordered_json out;
  if (!d.structure(*st, out)) return std::nullopt;
  if (r.pos != size) {
    *err = std::to_string(size - r.pos) + " trailing bytes after a " + st->full_name + " of " +
           std::to_string(r.pos) + " bytes";
    return std::nullopt;
  }
  return out;
}

}  // namespace tunesim::cli
