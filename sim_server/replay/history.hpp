#pragma once
// Recorded history of one session: the tick records of ticks (first_tick, last_tick] (what each
// tick consumed, only changed values), a state hash after every tick (whole CRC-32 plus the low
// 16 bits of each component's CRC-32, used to localise desyncs), and the snapshot CRC records
// of every snapshot tick. Keyframes (full states) live in KeyframeStore. Under a memory budget
// the oldest ticks are dropped (drop_before): first_tick moves forward, what is kept is unchanged.
#include <cstdint>
#include <deque>
#include <map>
#include <memory>
#include <set>
#include <string>
#include <vector>

#include "sim_server/physics/tick_inputs.hpp"
#include "sim_server/replay/segmented_bytes.hpp"
#include "sim_server/replay/snapshot.hpp"

namespace tunesim {

struct TickHash {
  uint32_t whole = 0;
  std::vector<uint16_t> components;
  bool operator==(const TickHash&) const = default;
};
TickHash tick_hash_of(const SnapshotCrc& crc);

class History {
 public:
  static constexpr uint64_t kIndexEveryTicks = 256;

  // Starts an empty history at first_tick whose state has the given input values and hash.
  void reset(uint64_t first_tick, const InputValues& values_at_first, const TickHash& hash_at_first);
  void clear();
  bool active() const { return active_; }
  uint64_t first_tick() const { return first_tick_; }
  uint64_t last_tick() const { return origin_tick_ + tick_count_; }
  size_t component_count() const { return component_count_; }

  // Appends the record of tick last_tick() + 1 and the hash of the state after it.
  void append(const TickInputs& inputs, const TickHash& hash_after);
  // Encoded bytes of the record the last append() stored.
  const std::vector<uint8_t>& last_record() const { return scratch_; }
  // Appends an already encoded record (from a file). Ok, or an Error naming the problem.
  Result<void> append_encoded(const uint8_t* record, size_t size, const TickHash& hash_after);
  // Hash of the state at tick (first_tick <= tick <= last_tick).
  TickHash hash_at(uint64_t tick) const;
  uint32_t whole_hash_at(uint64_t tick) const;

  // Sequential reader of tick records starting at a tick.
  class Cursor {
   public:
    uint64_t next_tick() const { return next_tick_; }
    const InputValues& values() const { return values_; }
   private:
    friend class History;
    uint64_t next_tick_ = 0;
    uint64_t pos_ = 0;
    InputValues values_;
  };
  // Cursor whose next record is that of tick `tick` (first_tick < tick <= last_tick + 1).
  Cursor cursor_at(uint64_t tick) const;
  // Reads the record of cursor.next_tick() (must be <= last_tick) and advances.
  void read(Cursor& cursor, TickInputs& out) const;
  // Input values in force at a state tick.
  InputValues values_at(uint64_t tick) const;
  // Encoded bytes of the record of tick (for files).
  void encoded_record(uint64_t tick, std::vector<uint8_t>& out) const;

  // Snapshot CRC records, ascending ticks.
  void add_snapshot_crc(const SnapshotCrc& crc);
  const SnapshotCrc* snapshot_crc_at(uint64_t tick) const;
  const std::vector<SnapshotCrc>& snapshot_crcs() const { return snapshot_crcs_; }

  // Drops every tick after `tick` (first_tick <= tick <= last_tick).
  void cut_after(uint64_t tick);
  // Drops every tick before `tick` (first_tick <= tick <= last_tick): tick becomes first_tick.
  // Memory is freed a segment at a time (SegmentedBytes), so the bytes go down in 1 MiB steps.
  void drop_before(uint64_t tick);
  // The smallest tick whose drop_before() frees the oldest per-tick hash segment (the largest
  // part of the history: one 1 MiB segment holds 1 MiB / (4 + 2 * components) ticks).
  uint64_t next_segment_tick() const {
    const uint64_t per = hashes_per_segment();
    return origin_tick_ + ((first_tick_ - origin_tick_) / per + 1) * per;
  }
  // True when the hash of tick is the first of a hash segment (a tick next_segment_tick() returns).
  bool starts_hash_segment(uint64_t tick) const { return (tick - origin_tick_) % hashes_per_segment() == 0; }
  uint64_t memory_bytes() const;

 private:
  struct IndexEntry {
    uint64_t tick;       // record tick
    uint64_t pos;        // record position in stream_
    InputValues before;  // values in force before the record
  };
  uint64_t hash_record_size() const { return 4 + 2 * component_count_; }
  uint64_t hashes_per_segment() const { return SegmentedBytes::kSegmentBytes / hash_record_size(); }
  uint8_t* hash_slot(uint64_t index);
  const uint8_t* hash_slot(uint64_t index) const;
  uint64_t record_end(uint64_t pos) const;

  bool active_ = false;
  uint64_t origin_tick_ = 0;  // first tick since reset(): hash slots and index blocks count from it
  uint64_t first_tick_ = 0;   // >= origin_tick_ once older ticks are dropped
  uint64_t tick_count_ = 0;   // ticks (origin_tick_, last_tick]
  size_t component_count_ = 0;
  InputValues values_first_;
  InputValues values_last_;
  SegmentedBytes stream_;
  std::deque<IndexEntry> index_;               // every kIndexEveryTicks records
  uint64_t index_dropped_ = 0;                 // entries popped from the front of index_
  std::vector<std::unique_ptr<uint8_t[]>> hash_segments_;  // null once dropped
  uint64_t hash_segments_live_ = 0;
  std::vector<SnapshotCrc> snapshot_crcs_;
  std::vector<uint8_t> scratch_;
};

// Full states by tick, bounded by a byte budget. Past the budget the oldest keyframe of the
// lowest thinning level is evicted first; level = number of trailing zero bits of
// tick / interval, so old regions keep every 2nd, then every 4th ... keyframe (the interval
// doubles as old keyframes are evicted). The first keyframe, the newest and pinned ones stay.
class KeyframeStore {
 public:
  void clear();
  void set_interval(uint32_t interval_ticks) { interval_ = interval_ticks; }
  // Stores a copy; pinned keyframes (explicit snapshot requests, history start) are never thinned.
  void put(const Snapshot& snap, bool pinned);
  // Latest keyframe at or before tick, or null.
  const Snapshot* at_or_before(uint64_t tick) const;
  const Snapshot* find(uint64_t tick) const;
  bool pinned(uint64_t tick) const;
  void cut_after(uint64_t tick);
  // Drops the keyframes before tick; the one at tick (the history's new start) becomes pinned.
  void drop_before(uint64_t tick);
  // Evicts until memory_bytes() <= budget (or nothing evictable is left). Returns evictions.
  size_t enforce_budget(uint64_t budget_bytes);
  size_t count() const { return frames_.size(); }
  uint64_t memory_bytes() const { return memory_bytes_; }
  const std::map<uint64_t, Snapshot>& frames() const { return frames_; }

 private:
  int level_of(uint64_t tick, bool pinned) const;
  std::map<uint64_t, Snapshot> frames_;
  std::map<uint64_t, int> levels_;
  std::vector<std::set<uint64_t>> by_level_ = std::vector<std::set<uint64_t>>(65);
  uint64_t memory_bytes_ = 0;
  uint32_t interval_ = 100;
};

}  // namespace tunesim
