#include "sim_server/transport/dds_sample_codec.hpp"

#include <dds/dds.h>

#include <cstring>

#include "msgs/lcm_schema.hpp"

namespace tunesim::transport {
namespace {

size_t scalar_bytes(DdsKind k) {
  switch (k) {
    case DdsKind::I8: case DdsKind::BOOL: case DdsKind::BYTE: return 1;
    case DdsKind::I16: return 2;
    case DdsKind::I32: case DdsKind::F32: return 4;
    case DdsKind::I64: case DdsKind::F64: return 8;
    case DdsKind::STR: return sizeof(char*);
    case DdsKind::STRUCT: return 0;
  }
  return 0;
}

// Bytes one element takes in the C sample.
size_t element_size(const DdsTypeTable& t, const DdsMember& m) {
  return m.kind == DdsKind::STRUCT ? t.types[m.sub].sample_size : scalar_bytes(m.kind);
}

uint8_t* at(void* base, size_t offset) { return static_cast<uint8_t*>(base) + offset; }
const uint8_t* at(const void* base, size_t offset) { return static_cast<const uint8_t*>(base) + offset; }

// An integer member's value, for the size of a later sequence.
int64_t integer_at(const void* sample, const DdsMember& m) {
  const uint8_t* p = at(sample, m.offset);
  switch (m.kind) {
    case DdsKind::I8: { int8_t v; std::memcpy(&v, p, 1); return v; }
    case DdsKind::I16: { int16_t v; std::memcpy(&v, p, 2); return v; }
    case DdsKind::I32: { int32_t v; std::memcpy(&v, p, 4); return v; }
    case DdsKind::I64: { int64_t v; std::memcpy(&v, p, 8); return v; }
    default: return -1;
  }
}

// Reads the (already checked) LCM encoding into the C sample.
struct FromLcm {
  const DdsTypeTable& t;
  const uint8_t* p;
  size_t size;
  size_t pos = 0;
  Error* err;

  // prefix + "." + m.name names the field; built only for an error message.
  bool element(const DdsMember& m, uint8_t* dst, const std::string& prefix) {
    if (m.kind == DdsKind::STRUCT) return structure(t.types[m.sub], dst, prefix + "." + m.name);
    if (m.kind == DdsKind::STR) {
      uint32_t len = 0;  // counts the NUL; check() made sure it is >= 1 and within the bytes
      for (int k = 0; k < 4; ++k) len = (len << 8) | p[pos++];
      char* s = static_cast<char*>(dds_alloc(len));
      std::memcpy(s, p + pos, len);
      pos += len;
      std::memcpy(dst, &s, sizeof s);
      return true;
    }
    const size_t n = scalar_bytes(m.kind);
    if (m.kind == DdsKind::BOOL && p[pos] > 1) {
      const std::string field = prefix + "." + m.name;
      *err = Error{field + " = " + std::to_string(p[pos]) + " is not a boolean (0 or 1)", field, std::to_string(p[pos]),
                   "0 or 1"};
      return false;
    }
    uint64_t v = 0;
    for (size_t k = 0; k < n; ++k) v = (v << 8) | p[pos + k];
    pos += n;
    switch (n) {  // host order, same bits
      case 1: { const uint8_t b = static_cast<uint8_t>(v); std::memcpy(dst, &b, 1); break; }
      case 2: { const uint16_t b = static_cast<uint16_t>(v); std::memcpy(dst, &b, 2); break; }
      case 4: { const uint32_t b = static_cast<uint32_t>(v); std::memcpy(dst, &b, 4); break; }
      default: std::memcpy(dst, &v, 8);
    }
    return true;
  }

  bool structure(const DdsType& type, uint8_t* base, const std::string& prefix) {
    for (uint32_t i = 0; i < type.member_count; ++i) {
      const DdsMember& m = type.members[i];
      const size_t each = element_size(t, m);
      if (m.sequence) {
        const int64_t n = integer_at(base, type.members[m.size_member]);  // check() bounded it
        auto* seq = reinterpret_cast<dds_sequence_t*>(at(base, m.offset));
        seq->_maximum = seq->_length = static_cast<uint32_t>(n);
        seq->_release = true;
        seq->_buffer = n > 0 ? static_cast<uint8_t*>(dds_alloc(static_cast<size_t>(n) * each)) : nullptr;
        for (int64_t k = 0; k < n; ++k)
          if (!element(m, seq->_buffer + static_cast<size_t>(k) * each, prefix)) return false;
        continue;
      }
      for (uint32_t k = 0; k < m.fixed_count; ++k)
        if (!element(m, at(base, m.offset + k * each), prefix)) return false;
    }
    return true;
  }
};

void free_contents(const DdsTypeTable& t, const DdsType& type, void* base) {
  for (uint32_t i = 0; i < type.member_count; ++i) {
    const DdsMember& m = type.members[i];
    if (m.kind != DdsKind::STR && m.kind != DdsKind::STRUCT) continue;
    const size_t each = element_size(t, m);
    uint8_t* first = at(base, m.offset);
    uint32_t count = m.fixed_count;
    auto* seq = reinterpret_cast<dds_sequence_t*>(first);
    if (m.sequence) {
      first = seq->_buffer;
      count = first ? seq->_length : 0;
    }
    for (uint32_t k = 0; k < count; ++k) {
      uint8_t* e = first + k * each;
      if (m.kind == DdsKind::STRUCT) {
        free_contents(t, t.types[m.sub], e);
      } else {
        char* s;
        std::memcpy(&s, e, sizeof s);
        dds_free(s);
        std::memset(e, 0, sizeof s);
      }
    }
    if (m.sequence && seq->_buffer) {
      dds_free(seq->_buffer);
      seq->_buffer = nullptr;
      seq->_length = seq->_maximum = 0;
    }
  }
  for (uint32_t i = 0; i < type.member_count; ++i) {  // sequences of scalars
    const DdsMember& m = type.members[i];
    if (!m.sequence || m.kind == DdsKind::STR || m.kind == DdsKind::STRUCT) continue;
    auto* seq = reinterpret_cast<dds_sequence_t*>(at(base, m.offset));
    dds_free(seq->_buffer);
    seq->_buffer = nullptr;
    seq->_length = seq->_maximum = 0;
  }
}

// Writes the C sample as LCM fields.
struct ToLcm {
  const DdsTypeTable& t;
  std::vector<uint8_t>& out;

  void be(uint64_t v, size_t n) {
    for (size_t k = 0; k < n; ++k) out.push_back(static_cast<uint8_t>(v >> (8 * (n - 1 - k))));
  }
  void element(const DdsMember& m, const uint8_t* src) {
    if (m.kind == DdsKind::STRUCT) return structure(t.types[m.sub], src);
    if (m.kind == DdsKind::STR) {
      const char* s;
      std::memcpy(&s, src, sizeof s);
      const size_t len = s ? std::strlen(s) : 0;
      be(static_cast<uint32_t>(len + 1), 4);
      out.insert(out.end(), s, s + len);
      out.push_back(0);
      return;
    }
    const size_t n = scalar_bytes(m.kind);
    uint64_t v = 0;
    switch (n) {
      case 1: { uint8_t b; std::memcpy(&b, src, 1); v = m.kind == DdsKind::BOOL ? (b != 0) : b; break; }
      case 2: { uint16_t b; std::memcpy(&b, src, 2); v = b; break; }
      case 4: { uint32_t b; std::memcpy(&b, src, 4); v = b; break; }
      default: std::memcpy(&v, src, 8);
    }
    be(v, n);
  }
  void structure(const DdsType& type, const uint8_t* base) {
    for (uint32_t i = 0; i < type.member_count; ++i) {
      const DdsMember& m = type.members[i];
      const size_t each = element_size(t, m);
      if (m.sequence) {
        const auto* seq = reinterpret_cast<const dds_sequence_t*>(at(base, m.offset));
        const uint32_t n = seq->_buffer ? seq->_length : 0;
        for (uint32_t k = 0; k < n; ++k) element(m, seq->_buffer + static_cast<size_t>(k) * each);
        continue;
      }
      for (uint32_t k = 0; k < m.fixed_count; ++k) element(m, at(base, m.offset + k * each));
    }
  }
};

}  // namespace

Result<void> dds_sample_from_lcm(const DdsType& type, const uint8_t* data, size_t size, void* sample) {
  if (auto checked = msgs::tunesim_schema().check(type.lcm_name, data, size); !checked) return checked;
  Error err;
  FromLcm r{dds_types(), data, size, 8, &err};
  if (!r.structure(type, static_cast<uint8_t*>(sample), type.lcm_name)) return err;
  return {};
}

void dds_free_sample_contents(const DdsType& type, void* sample) { free_contents(dds_types(), type, sample); }

void dds_sample_to_lcm(const DdsType& type, const void* sample, std::vector<uint8_t>* out) {
  out->clear();
  ToLcm w{dds_types(), *out};
  w.be(type.fingerprint, 8);
  w.structure(type, static_cast<const uint8_t*>(sample));
}

}  // namespace tunesim::transport
