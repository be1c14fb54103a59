#include "msgs/lcm_schema.hpp"

#include <cctype>
#include <cstring>
#include <limits>
#include <regex>
#include <stdexcept>

namespace tunesim::msgs {
namespace {

const char* const kPrimitives[] = {"int8_t", "int16_t", "int32_t", "int64_t", "byte",
                                   "float",  "double",  "string",  "boolean"};

struct Token {
  std::string text;
  int line = 0;
};

std::vector<Token> tokenize(const std::string& s, std::map<int, std::string>* line_comments) {
  std::vector<Token> out;
  int line = 1;
  size_t i = 0;
  while (i < s.size()) {
    char c = s[i];
    if (c == '\n') { ++line; ++i; continue; }
    if (std::isspace(static_cast<unsigned char>(c))) { ++i; continue; }
    if (c == '/' && i + 1 < s.size() && s[i + 1] == '/') {
      const size_t from = i;
      while (i < s.size() && s[i] != '\n') ++i;
      (*line_comments)[line] += s.substr(from + 2, i - from - 2);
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

// The limit a member's comment states, -1 when none (see LcmMember::max_value).
int64_t comment_limit(const std::string& type, const std::string& comment) {
  static const std::regex range(R"(\[\s*-?[0-9]+\s*,\s*([0-9]+(\s*\*\s*[0-9]+)*)\s*\])");
  static const std::regex at_most(R"(at most ([0-9]+))");
  static const std::regex chars(R"([0-9]+\.\.([0-9]+) chars)");
  std::smatch m;
  if (type == "string") {
    if (std::regex_search(comment, m, chars)) return std::stoll(m[1].str());
    return -1;
  }
  if (type != "int8_t" && type != "int16_t" && type != "int32_t" && type != "int64_t") return -1;
  if (std::regex_search(comment, m, range)) {
    int64_t v = 1;
    std::string expr = m[1].str();
    for (size_t at = 0; at < expr.size();) {
      size_t star = expr.find('*', at);
      if (star == std::string::npos) star = expr.size();
      const int64_t f = std::stoll(expr.substr(at, star - at));
      if (f != 0 && v > std::numeric_limits<int64_t>::max() / f) return -1;
      v *= f;
      at = star + 1;
    }
    return v;
  }
  if (std::regex_search(comment, m, at_most)) return std::stoll(m[1].str());
  return -1;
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
  std::map<int, std::string> line_comments;
  std::vector<Token> t = tokenize(text, &line_comments);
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
        if (i < t.size()) {
          auto c = line_comments.find(t[i].line);
          if (c != line_comments.end()) m.max_value = comment_limit(type, c->second);
        }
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
  return compile();
}

std::string LcmSchema::compile() {
  compiled_.clear();
  std::map<std::string, int> index;
  for (const auto& [name, st] : structs_) {
    index[name] = static_cast<int>(compiled_.size());
    compiled_.push_back({});
  }
  static const std::map<std::string, Compiled::Kind> kinds = {
      {"int8_t", Compiled::I8},  {"int16_t", Compiled::I16}, {"int32_t", Compiled::I32},
      {"int64_t", Compiled::I64}, {"float", Compiled::F32},  {"double", Compiled::F64},
      {"string", Compiled::STR}, {"boolean", Compiled::BOOL}, {"byte", Compiled::BYTE}};
  for (const auto& [name, st] : structs_) {
    Compiled& c = compiled_[static_cast<size_t>(index[name])];
    c.full_name = name;
    c.fingerprint = fingerprints_.at(name);
    std::map<std::string, size_t> member_at;
    int slots = 0;
    for (const LcmMember& m : st.members) {
      Compiled::Member cm;
      cm.name = m.name;
      cm.max_value = m.max_value;
      auto k = kinds.find(m.type);
      if (k != kinds.end()) {
        cm.kind = k->second;
      } else {
        cm.kind = Compiled::STRUCT;
        cm.sub = index.at(m.type);
      }
      for (const LcmDimension& d : m.dims) {
        Compiled::Dim cd;
        if (!d.variable) {
          cd.fixed = std::stoll(d.size);
        } else {
          auto at = member_at.find(d.size);
          if (at == member_at.end())
            return "struct " + name + ": array " + m.name + " is sized by " + d.size + ", not an earlier member";
          Compiled::Member& sizer = c.members[at->second];
          if (sizer.kind != Compiled::I8 && sizer.kind != Compiled::I16 && sizer.kind != Compiled::I32 &&
              sizer.kind != Compiled::I64)
            return "struct " + name + ": array " + m.name + " is sized by " + d.size + ", not an integer";
          if (!sizer.dims.empty())
            return "struct " + name + ": array " + m.name + " is sized by the array " + d.size;
          if (sizer.slot < 0) {
            if (slots == kMaxSlots) return "struct " + name + ": more than 16 array size members";
            sizer.slot = slots++;
          }
          cd.slot = sizer.slot;
        }
        cm.dims.push_back(cd);
      }
      member_at[m.name] = c.members.size();
      c.members.push_back(std::move(cm));
    }
  }
  // Smallest encodings, innermost first (the schema has no cycles: compute_hash would loop).
  static const size_t prim_bytes[] = {1, 2, 4, 8, 4, 8, 5, 1, 1};
  for (size_t pass = 0; pass < compiled_.size(); ++pass) {
    for (Compiled& c : compiled_) {
      size_t total = 0;
      for (const Compiled::Member& m : c.members) {
        size_t n = 1;
        for (const Compiled::Dim& d : m.dims) n = d.fixed < 0 ? 0 : n * static_cast<size_t>(d.fixed);
        const size_t each = m.kind == Compiled::STRUCT ? compiled_[static_cast<size_t>(m.sub)].min_bytes
                                                       : prim_bytes[m.kind];
        total += n * each;
      }
      c.min_bytes = total;
    }
  }
  return {};
}

int LcmSchema::type_index(const std::string& type_name) const {
  for (size_t k = 0; k < compiled_.size(); ++k) {
    const std::string& full = compiled_[k].full_name;
    const size_t dot = full.rfind('.');
    if (full == type_name || (dot != std::string::npos && full.compare(dot + 1, std::string::npos, type_name) == 0))
      return static_cast<int>(k);
  }
  return -1;
}

namespace {

using Compiled = LcmSchema::Compiled;

// Walks an encoding without building anything; every read is bounds-checked first.
struct Checker {
  const std::vector<Compiled>& types;
  const uint8_t* p;
  size_t size;
  size_t pos = 0;
  Error* err;

  size_t remaining() const { return size - pos; }
  bool fail(const std::string& what) {
    *err = error(what);
    return false;
  }
  // A length or size out of its range: the parts too, for callers that report them apart.
  bool fail_range(const std::string& what, const std::string& field, int64_t value, const std::string& range) {
    *err = Error{what, field, std::to_string(value), range};
    return false;
  }
  bool truncated(const std::string& field, size_t need) {
    return fail(field + ": needs " + std::to_string(need) + " bytes at byte " + std::to_string(pos) + ", only " +
                std::to_string(remaining()) + " remain");
  }
  int64_t read_int(size_t n) {
    uint64_t v = 0;
    for (size_t k = 0; k < n; ++k) v = (v << 8) | p[pos + k];
    pos += n;
    const int shift = static_cast<int>(64 - 8 * n);  // sign-extend from n bytes
    return static_cast<int64_t>(v << shift) >> shift;
  }

  bool strings(const std::string& field, int64_t count, int64_t max_chars) {
    for (int64_t k = 0; k < count; ++k) {
      if (remaining() < 4) return truncated(field + " length", 4);
      const int64_t len = read_int(4);  // counts the terminating NUL
      if (len < 1)
        return fail_range(field + " length = " + std::to_string(len) + " out of range [1, 2^31) (counts the NUL)",
                          field + " length", len, "[1, 2^31)");
      if (static_cast<uint64_t>(len) > remaining())
        return fail_range(field + " length = " + std::to_string(len) + " exceeds the " + std::to_string(remaining()) +
                              " bytes that remain",
                          field + " length", len, "[1, " + std::to_string(remaining()) + "]");
      // LCM strings are C strings: lcm-gen's decoder keeps bytes after an embedded NUL (and any
      // last byte), its encoder stops at the first NUL, so such a string would not survive a
      // round trip (and a path would be cut short). Both are malformed.
      const uint8_t* chars = p + pos;
      if (chars[len - 1] != 0) return fail(field + " is not NUL-terminated");
      if (const void* nul = std::memchr(chars, 0, static_cast<size_t>(len - 1)))
        return fail(field + " contains a NUL byte at character " +
                    std::to_string(static_cast<const uint8_t*>(nul) - chars));
      if (max_chars >= 0 && len - 1 > max_chars)
        return fail_range(field + " length = " + std::to_string(len - 1) + " characters out of range [0, " +
                              std::to_string(max_chars) + "]",
                          field + " length", len - 1, "[0, " + std::to_string(max_chars) + "]");
      pos += static_cast<size_t>(len);
    }
    return true;
  }

  bool structure(const Compiled& st, const std::string& prefix, int depth) {
    if (depth > 32) return fail(prefix + ": nested too deeply");
    int64_t slots[LcmSchema::kMaxSlots] = {};
    static const size_t prim_bytes[] = {1, 2, 4, 8, 4, 8, 0, 1, 1};
    for (const Compiled::Member& m : st.members) {
      const std::string field = prefix.empty() ? m.name : prefix + "." + m.name;
      // Elements in this member: the product of its dimensions, each checked against the bytes left.
      uint64_t count = 1;  // every element takes at least one byte, so count <= remaining()
      for (const Compiled::Dim& d : m.dims) {
        const int64_t n = d.fixed >= 0 ? d.fixed : slots[d.slot];
        if (n > 0 && count > remaining() / static_cast<uint64_t>(n))
          return fail(field + " size = " + std::to_string(n) + " cannot fit in the " + std::to_string(remaining()) +
                      " bytes that remain");
        count *= static_cast<uint64_t>(n);
      }
      if (m.kind == Compiled::STR) {
        if (count > remaining() / 4)
          return fail(field + ": " + std::to_string(count) + " strings cannot fit in the " +
                      std::to_string(remaining()) + " bytes that remain");
        if (!strings(field, static_cast<int64_t>(count), m.max_value)) return false;
        continue;
      }
      if (m.kind == Compiled::STRUCT) {
        const Compiled& sub = types[static_cast<size_t>(m.sub)];
        if (sub.min_bytes > 0 && count > remaining() / sub.min_bytes)
          return fail(field + ": " + std::to_string(count) + " elements of at least " + std::to_string(sub.min_bytes) +
                      " bytes cannot fit in the " + std::to_string(remaining()) + " bytes that remain");
        for (uint64_t k = 0; k < count; ++k) {
          const std::string name = m.dims.empty() ? field : field + "[" + std::to_string(k) + "]";
          if (!structure(sub, name, depth + 1)) return false;
        }
        continue;
      }
      const size_t each = prim_bytes[m.kind];
      if (count > remaining() / each) return truncated(field, static_cast<size_t>(count) * each);
      if (m.slot >= 0) {  // an array size: checked against the schema's limit before any use
        const int64_t v = read_int(each);
        const int64_t hi = m.max_value >= 0 ? m.max_value : std::numeric_limits<int32_t>::max();
        if (v < 0 || v > hi)
          return fail_range(field + " = " + std::to_string(v) + " out of range [0, " + std::to_string(hi) + "]", field,
                            v, "[0, " + std::to_string(hi) + "]");
        slots[m.slot] = v;
        continue;
      }
      pos += static_cast<size_t>(count) * each;
    }
    return true;
  }
};

}  // namespace

Result<void> LcmSchema::check_index(int type_index, const uint8_t* data, size_t size) const {
  if (type_index < 0 || static_cast<size_t>(type_index) >= compiled_.size()) return error("unknown message type");
  const Compiled& st = compiled_[static_cast<size_t>(type_index)];
  if (data == nullptr || size < 8)
    return error(st.full_name + ": " + std::to_string(size) + " bytes, shorter than the 8-byte fingerprint");
  uint64_t fp = 0;
  for (size_t k = 0; k < 8; ++k) fp = (fp << 8) | data[k];
  if (fp != st.fingerprint) {
    char buf[80];
    std::snprintf(buf, sizeof buf, "fingerprint 0x%016llx is not %s's 0x%016llx", static_cast<unsigned long long>(fp),
                  st.full_name.c_str(), static_cast<unsigned long long>(st.fingerprint));
    return error(buf);
  }
  Error err;
  Checker c{compiled_, data, size, 8, &err};
  if (!c.structure(st, st.full_name, 0)) return err;
  if (c.pos != size)
    return error(st.full_name + ": " + std::to_string(size - c.pos) + " trailing bytes after " + std::to_string(c.pos));
  return {};
}

Result<void> LcmSchema::check(const std::string& type_name, const uint8_t* data, size_t size) const {
  return check_index(type_index(type_name), data, size);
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

Result<nlohmann::ordered_json> LcmSchema::decode(const uint8_t* data, size_t size, std::string* type_name,
                                                 size_t max_bytes_shown) const {
  std::string err;
  Reader r{data, size};
  if (!r.need(8, &err)) return error(err);
  uint64_t fp = r.be(8);
  const LcmStruct* st = find_by_fingerprint(fp);
  if (!st) {
    char buf[40];
    std::snprintf(buf, sizeof buf, "0x%016llx", static_cast<unsigned long long>(fp));
    return error(std::string("unknown fingerprint ") + buf);
  }
  if (type_name) *type_name = st->full_name;
  if (auto checked = check(st->full_name, data, size); !checked) return checked.error();  // the one checked path first
  Decoder d{*this, r, &err, max_bytes_shown};
  nlohmann::ordered_json out;
  if (!d.structure(*st, out)) return error(err);
  if (r.pos != size)
    return error(std::to_string(size - r.pos) + " trailing bytes after a " + st->full_name + " of " +
                 std::to_string(r.pos) + " bytes");
  return out;
}

}  // namespace tunesim::msgs
