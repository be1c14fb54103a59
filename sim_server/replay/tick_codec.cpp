#include "sim_server/replay/tick_codec.hpp"

#include <cassert>
#include <cstring>

namespace tunesim {
namespace {
constexpr uint8_t kEventsFlag = 1u << 6;
constexpr uint8_t kTuningFlag = 1u << 7;
}  // namespace

TickCodec::TickCodec()
    : values_(FieldLayout::build<InputValues>([](InputValues& v, auto&& visit) { for_each_field(v, visit); })),
      tuning_(FieldLayout::build<PhysicsParams>([](PhysicsParams& p, auto&& visit) { for_each_field(p, visit); })) {
  assert(values_.fields().size() <= 6);
}

const TickCodec& TickCodec::instance() {
  static const TickCodec codec;
  return codec;
}

size_t TickCodec::max_record_size() const { return 1 + values_.image_size() + 1 + 255 + tuning_.image_size(); }

void TickCodec::values_image(const InputValues& v, std::vector<uint8_t>& out) const { values_.save(&v, out); }

InputValues TickCodec::values_from_image(const uint8_t* image) const {
  InputValues v;
  values_.load({image, values_.image_size()}, &v);
  return v;
}

void TickCodec::encode(const InputValues& previous, const TickInputs& in, std::vector<uint8_t>& out) const {
  uint8_t prev[64], cur[64];
  values_.save_to(&previous, prev);
  values_.save_to(&in.values, cur);

  const size_t flags_at = out.size();
  out.push_back(0);
  uint8_t flags = 0;
  const auto& fields = values_.fields();
  for (size_t i = 0; i < fields.size(); ++i) {
    const size_t off = fields[i].image_offset, n = field_type_size(fields[i].type);
    if (std::memcmp(prev + off, cur + off, n) != 0) {
      flags |= uint8_t(1u << i);
      out.insert(out.end(), cur + off, cur + off + n);
    }
  }
  if (!in.events.empty()) {
    flags |= kEventsFlag;
    const size_t n = in.events.size() > 255 ? 255 : in.events.size();
    out.push_back(uint8_t(n));
    for (size_t i = 0; i < n; ++i) out.push_back(static_cast<uint8_t>(in.events[i]));
  }
  if (in.tuning) {
    flags |= kTuningFlag;
    tuning_.save(&*in.tuning, out);
  }
  out[flags_at] = flags;
}

Result<size_t> TickCodec::decode(const uint8_t* data, size_t size, const InputValues& previous,
                                 TickInputs& out) const {
  size_t pos = 0;
  auto fits = [&](size_t n) { return pos + n <= size; };
  auto short_of = [&](size_t n, const char* what, const char* field) {
    return Error{std::string("tick record byte ") + std::to_string(pos) + ": " + what + " needs " + std::to_string(n) +
                     " bytes, " + std::to_string(size - pos) + " left",
                 std::string("tick.record.") + field, std::to_string(size - pos) + " bytes left",
                 "at least " + std::to_string(n) + " bytes"};
  };
  if (!fits(1)) return short_of(1, "flags", "flags");
  const uint8_t flags = data[pos++];
  const auto& fields = values_.fields();
  if ((flags & ~(kEventsFlag | kTuningFlag)) >> fields.size())
    return Error{"tick record byte 0: flags " + std::to_string(flags) + " has unknown bits", "tick.record.flags",
                 std::to_string(flags), "bits 0-" + std::to_string(fields.size() - 1) + ", 6 and 7"};
  uint8_t cur[64];
  values_.save_to(&previous, cur);
  for (size_t i = 0; i < fields.size(); ++i) {
    if (!(flags & (1u << i))) continue;
    const size_t n = field_type_size(fields[i].type);
    if (!fits(n)) return short_of(n, "input value", "value");
    std::memcpy(cur + fields[i].image_offset, data + pos, n);
    pos += n;
  }
  out.values = values_from_image(cur);
  out.events.clear();
  out.tuning.reset();
  if (flags & kEventsFlag) {
    if (!fits(1)) return short_of(1, "event count", "event_count");
    const size_t n = data[pos++];
    if (!fits(n)) return short_of(n, "events", "events");
    for (size_t i = 0; i < n; ++i) {
      const uint8_t e = data[pos + i];
      if (e < kInputEventMin || e > kInputEventMax) {
        const std::string range = "[" + std::to_string(kInputEventMin) + ", " + std::to_string(kInputEventMax) + "]";
        return Error{"tick record byte " + std::to_string(pos + i) + ": event code " + std::to_string(e) + " outside " +
                         range,
                     "tick.record.event", std::to_string(e), range};
      }
      out.events.push_back(static_cast<InputEvent>(e));
    }
    pos += n;
  }
  if (flags & kTuningFlag) {
    if (!fits(tuning_.image_size())) return short_of(tuning_.image_size(), "tuning", "tuning");
    std::span<const uint8_t> img(data + pos, tuning_.image_size());
    if (auto checked = tuning_.check(img); !checked) {
      Error e = checked.error();
      e.message = "tick record byte " + std::to_string(pos) + ": tuning " + e.message;
      e.field = "tick.record.tuning." + e.field;
      return e;
    }
    PhysicsParams p;
    tuning_.load(img, &p);
    out.tuning = p;
    pos += tuning_.image_size();
  }
  return pos;
}

}  // namespace tunesim
