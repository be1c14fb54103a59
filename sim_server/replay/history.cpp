#include "sim_server/replay/history.hpp"

#include <algorithm>
#include <cassert>
#include <cstring>

#include "sim_server/replay/tick_codec.hpp"

namespace tunesim {

TickHash tick_hash_of(const SnapshotCrc& crc) {
  TickHash h;
  h.whole = crc.whole;
  h.components.reserve(crc.components.size());
  for (uint32_t c : crc.components) h.components.push_back(static_cast<uint16_t>(c & 0xFFFF));
  return h;
}

void History::clear() {
  active_ = false;
  origin_tick_ = first_tick_ = tick_count_ = 0;
  component_count_ = 0;
  stream_.clear();
  index_.clear();
  index_.shrink_to_fit();
  index_dropped_ = 0;
  hash_segments_.clear();
  hash_segments_live_ = 0;
  snapshot_crcs_.clear();
  snapshot_crcs_.shrink_to_fit();
}

void History::reset(uint64_t first_tick, const InputValues& values_at_first, const TickHash& hash_at_first) {
  clear();
  active_ = true;
  origin_tick_ = first_tick_ = first_tick;
  component_count_ = hash_at_first.components.size();
  values_first_ = values_last_ = values_at_first;
  uint8_t* slot = hash_slot(0);
  std::memcpy(slot, &hash_at_first.whole, 4);
  for (size_t i = 0; i < component_count_; ++i) std::memcpy(slot + 4 + 2 * i, &hash_at_first.components[i], 2);
}

uint8_t* History::hash_slot(uint64_t index) {
  const uint64_t per = hashes_per_segment();
  const uint64_t seg = index / per;
  while (hash_segments_.size() <= seg) {
    hash_segments_.push_back(std::make_unique<uint8_t[]>(SegmentedBytes::kSegmentBytes));
    ++hash_segments_live_;
  }
  return hash_segments_[seg].get() + (index % per) * hash_record_size();
}

const uint8_t* History::hash_slot(uint64_t index) const {
  const uint64_t per = hashes_per_segment();
  return hash_segments_[index / per].get() + (index % per) * hash_record_size();
}

TickHash History::hash_at(uint64_t tick) const {
  assert(tick >= first_tick_ && tick <= last_tick());
  const uint8_t* slot = hash_slot(tick - origin_tick_);
  TickHash h;
  std::memcpy(&h.whole, slot, 4);
  h.components.resize(component_count_);
  for (size_t i = 0; i < component_count_; ++i) std::memcpy(&h.components[i], slot + 4 + 2 * i, 2);
  return h;
}

uint32_t History::whole_hash_at(uint64_t tick) const {
  uint32_t w;
  assert(tick >= first_tick_ && tick <= last_tick());
  std::memcpy(&w, hash_slot(tick - origin_tick_), 4);
  return w;
}

void History::append(const TickInputs& inputs, const TickHash& hash_after) {
  assert(active_ && hash_after.components.size() == component_count_);
  scratch_.clear();
  TickCodec::instance().encode(values_last_, inputs, scratch_);
  if (tick_count_ % kIndexEveryTicks == 0)
    index_.push_back(IndexEntry{last_tick() + 1, stream_.reserve_record(scratch_.size()), values_last_});
  stream_.append(scratch_.data(), scratch_.size());
  values_last_ = inputs.values;
  ++tick_count_;
  uint8_t* slot = hash_slot(tick_count_);
  std::memcpy(slot, &hash_after.whole, 4);
  for (size_t i = 0; i < component_count_; ++i) std::memcpy(slot + 4 + 2 * i, &hash_after.components[i], 2);
}

Result<void> History::append_encoded(const uint8_t* record, size_t size, const TickHash& hash_after) {
  if (hash_after.components.size() != component_count_)
    return Error{"tick hash has the wrong component count", "tick_hash.component_count",
                 std::to_string(hash_after.components.size()), std::to_string(component_count_)};
  TickInputs in;
  const Result<size_t> decoded = TickCodec::instance().decode(record, size, values_last_, in);
  if (!decoded) return decoded.error();
  const size_t n = *decoded;
  if (n != size)
    return Error{"tick record is " + std::to_string(size) + " bytes, decoded " + std::to_string(n), "tick.record_length",
                 std::to_string(size), std::to_string(n)};
  append(in, hash_after);
  return {};
}

uint64_t History::record_end(uint64_t pos) const { return stream_.segment_data_end(pos); }

History::Cursor History::cursor_at(uint64_t tick) const {
  assert(tick > first_tick_ && tick <= last_tick() + 1);
  Cursor c;
  if (tick == last_tick() + 1) {
    c.next_tick_ = tick;
    c.pos_ = stream_.end();
    c.values_ = values_last_;
    return c;
  }
  const IndexEntry& e = index_[(tick - origin_tick_ - 1) / kIndexEveryTicks - index_dropped_];
  c.next_tick_ = e.tick;
  c.pos_ = e.pos;
  c.values_ = e.before;
  TickInputs tmp;
  while (c.next_tick_ < tick) read(c, tmp);
  return c;
}

void History::read(Cursor& c, TickInputs& out) const {
  assert(c.next_tick_ <= last_tick());
  const uint64_t pos = stream_.normalize(c.pos_);
  // Records in the stream were encoded here or checked by append_encoded: decoding cannot fail.
  const Result<size_t> decoded = TickCodec::instance().decode(stream_.at(pos), record_end(pos) - pos, c.values_, out);
  assert(decoded.ok());
  const size_t n = decoded.ok() ? *decoded : 0;
  c.pos_ = pos + n;
  c.values_ = out.values;
  ++c.next_tick_;
}

InputValues History::values_at(uint64_t tick) const {
  if (tick == first_tick_) return values_first_;
  return cursor_at(tick + 1).values();
}

void History::encoded_record(uint64_t tick, std::vector<uint8_t>& out) const {
  Cursor c = cursor_at(tick);
  TickInputs in;
  TickCodec::instance().encode(c.values(), (read(c, in), in), out);
}

void History::add_snapshot_crc(const SnapshotCrc& crc) {
  if (!snapshot_crcs_.empty() && snapshot_crcs_.back().tick >= crc.tick) {
    if (snapshot_crcs_.back().tick == crc.tick) snapshot_crcs_.back() = crc;
    return;
  }
  snapshot_crcs_.push_back(crc);
}

const SnapshotCrc* History::snapshot_crc_at(uint64_t tick) const {
  auto it = std::lower_bound(snapshot_crcs_.begin(), snapshot_crcs_.end(), tick,
                             [](const SnapshotCrc& c, uint64_t t) { return c.tick < t; });
  return (it != snapshot_crcs_.end() && it->tick == tick) ? &*it : nullptr;
}

void History::cut_after(uint64_t tick) {
  assert(active_ && tick >= first_tick_ && tick <= last_tick());
  if (tick == last_tick()) return;
  const Cursor c = cursor_at(tick + 1);
  stream_.truncate(c.pos_);
  values_last_ = c.values_;
  tick_count_ = tick - origin_tick_;
  while (!index_.empty() && index_.back().tick > tick) index_.pop_back();
  const uint64_t keep = tick_count_ / hashes_per_segment() + 1;
  for (uint64_t i = keep; i < hash_segments_.size(); ++i) hash_segments_live_ -= hash_segments_[i] ? 1 : 0;
  hash_segments_.resize(keep);
  while (!snapshot_crcs_.empty() && snapshot_crcs_.back().tick > tick) snapshot_crcs_.pop_back();
}

void History::drop_before(uint64_t tick) {
  assert(active_ && tick >= first_tick_ && tick <= last_tick());
  if (tick == first_tick_) return;
  values_first_ = values_at(tick);
  first_tick_ = tick;
  // Keep the index block that holds the record of tick + 1 (cursor_at starts there) and the
  // stream segments from its position on.
  const uint64_t keep_block = (tick - origin_tick_) / kIndexEveryTicks;
  while (!index_.empty() && index_dropped_ < keep_block) {
    index_.pop_front();
    ++index_dropped_;
  }
  stream_.release_before(index_.empty() ? stream_.end() : index_.front().pos);
  const uint64_t keep_hash_segment = (tick - origin_tick_) / hashes_per_segment();
  for (uint64_t i = 0; i < keep_hash_segment && i < hash_segments_.size(); ++i)
    if (hash_segments_[i]) {
      hash_segments_[i].reset();
      --hash_segments_live_;
    }
  auto keep = std::lower_bound(snapshot_crcs_.begin(), snapshot_crcs_.end(), tick,
                               [](const SnapshotCrc& c, uint64_t t) { return c.tick < t; });
  snapshot_crcs_.erase(snapshot_crcs_.begin(), keep);
  if (snapshot_crcs_.capacity() > 2 * snapshot_crcs_.size() + 64) snapshot_crcs_.shrink_to_fit();
}

uint64_t History::memory_bytes() const {
  // Component CRCs: every record holds component_count_ of them (a running sum would be a
  // second copy of that fact).
  return stream_.memory_bytes() + index_.size() * sizeof(IndexEntry) +
         hash_segments_live_ * SegmentedBytes::kSegmentBytes + hash_segments_.capacity() * sizeof(void*) +
         snapshot_crcs_.capacity() * sizeof(SnapshotCrc) + snapshot_crcs_.size() * component_count_ * 4;
}

// ---------------------------------------------------------------- keyframes

void KeyframeStore::clear() {
  frames_.clear();
  levels_.clear();
  for (auto& s : by_level_) s.clear();
  memory_bytes_ = 0;
}

int KeyframeStore::level_of(uint64_t tick, bool pinned) const {
  if (pinned) return 64;
  if (interval_ == 0 || tick % interval_ != 0) return 0;
  const uint64_t k = tick / interval_;
  if (k == 0) return 64;
  int level = 1;
  for (uint64_t v = k; (v & 1) == 0 && level < 63; v >>= 1) ++level;
  return level;
}

void KeyframeStore::put(const Snapshot& snap, bool pinned) {
  if (auto it = frames_.find(snap.tick); it != frames_.end()) {
    memory_bytes_ -= it->second.memory_bytes();
    by_level_[levels_[snap.tick]].erase(snap.tick);
    frames_.erase(it);
  }
  Snapshot copy;
  copy.tick = snap.tick;
  copy.bytes.assign(snap.bytes.begin(), snap.bytes.end());
  copy.offsets.assign(snap.offsets.begin(), snap.offsets.end());
  copy.crc = snap.crc;
  copy.crc.components.shrink_to_fit();
  memory_bytes_ += copy.memory_bytes() + 64;  // + map node
  const int level = level_of(snap.tick, pinned || frames_.empty());
  levels_[snap.tick] = level;
  by_level_[level].insert(snap.tick);
  frames_.emplace(snap.tick, std::move(copy));
}

const Snapshot* KeyframeStore::at_or_before(uint64_t tick) const {
  auto it = frames_.upper_bound(tick);
  if (it == frames_.begin()) return nullptr;
  return &std::prev(it)->second;
}

const Snapshot* KeyframeStore::find(uint64_t tick) const {
  auto it = frames_.find(tick);
  return it == frames_.end() ? nullptr : &it->second;
}

bool KeyframeStore::pinned(uint64_t tick) const {
  auto it = levels_.find(tick);
  return it != levels_.end() && it->second == 64;
}

void KeyframeStore::cut_after(uint64_t tick) {
  while (!frames_.empty() && frames_.rbegin()->first > tick) {
    auto it = std::prev(frames_.end());
    memory_bytes_ -= it->second.memory_bytes() + 64;
    by_level_[levels_[it->first]].erase(it->first);
    levels_.erase(it->first);
    frames_.erase(it);
  }
}

void KeyframeStore::drop_before(uint64_t tick) {
  while (!frames_.empty() && frames_.begin()->first < tick) {
    auto it = frames_.begin();
    memory_bytes_ -= it->second.memory_bytes() + 64;
    by_level_[levels_[it->first]].erase(it->first);
    levels_.erase(it->first);
    frames_.erase(it);
  }
  if (auto it = levels_.find(tick); it != levels_.end() && it->second != 64) {  // the new first keyframe stays
    by_level_[it->second].erase(tick);
    it->second = 64;
    by_level_[64].insert(tick);
  }
}

size_t KeyframeStore::enforce_budget(uint64_t budget) {
  size_t evicted = 0;
  while (memory_bytes_ > budget && frames_.size() > 2) {
    const uint64_t newest = frames_.rbegin()->first;
    bool done = false;
    for (int level = 0; level < 64 && !done; ++level) {
      for (uint64_t t : by_level_[level]) {
        if (t == newest) continue;
        auto it = frames_.find(t);
        memory_bytes_ -= it->second.memory_bytes() + 64;
        frames_.erase(it);
        levels_.erase(t);
        by_level_[level].erase(t);
        done = true;
        break;
      }
    }
    if (!done) break;
    ++evicted;
  }
  return evicted;
}

}  // namespace tunesim
