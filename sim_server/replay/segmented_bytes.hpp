#pragma once
// Append-only byte storage in fixed 1 MiB segments: growth never copies or doubles, so the
// memory used is what is stored (plus under one segment). A record never straddles segments.
// The oldest segments can be released (release_before): positions stay valid for what is kept.
#include <cassert>
#include <cstdint>
#include <cstring>
#include <memory>
#include <vector>

namespace tunesim {

class SegmentedBytes {
 public:
  static constexpr uint64_t kSegmentBytes = 1u << 20;

  // Position (segment * kSegmentBytes + offset) where the next record of n bytes will start.
  uint64_t reserve_record(size_t n) {
    assert(n <= kSegmentBytes);
    if (segments_.empty() || used_ + n > kSegmentBytes) {
      segments_.push_back(std::make_unique<uint8_t[]>(kSegmentBytes));
      ++live_segments_;
      used_ = 0;
      fill_.push_back(0);
    }
    return (segments_.size() - 1) * kSegmentBytes + used_;
  }
  // Appends a record (call reserve_record(n) first, or directly: it reserves itself).
  uint64_t append(const uint8_t* data, size_t n) {
    const uint64_t pos = reserve_record(n);
    std::memcpy(segments_.back().get() + used_, data, n);
    used_ += n;
    fill_.back() = used_;
    return pos;
  }
  const uint8_t* at(uint64_t pos) const { return segments_[pos / kSegmentBytes].get() + pos % kSegmentBytes; }
  uint8_t* at(uint64_t pos) { return segments_[pos / kSegmentBytes].get() + pos % kSegmentBytes; }
  // Position just past the last record.
  uint64_t end() const { return segments_.empty() ? 0 : (segments_.size() - 1) * kSegmentBytes + used_; }
  // Drops everything at and after pos (a record start or end()).
  void truncate(uint64_t pos) {
    if (pos >= end()) return;
    const size_t seg = pos / kSegmentBytes;
    for (size_t i = seg + 1; i < segments_.size(); ++i) live_segments_ -= segments_[i] ? 1 : 0;
    segments_.resize(seg + 1);
    fill_.resize(seg + 1);
    used_ = pos % kSegmentBytes;
    fill_.back() = used_;
  }
  // The position a record at pos really starts at (skips an unused segment tail).
  uint64_t normalize(uint64_t pos) const {
    const size_t seg = pos / kSegmentBytes;
    if (seg + 1 < segments_.size() && pos % kSegmentBytes >= fill_[seg]) return (seg + 1) * kSegmentBytes;
    return pos;
  }
  // End of the data in pos's segment.
  uint64_t segment_data_end(uint64_t pos) const {
    const size_t seg = pos / kSegmentBytes;
    return seg * kSegmentBytes + (seg < fill_.size() ? fill_[seg] : 0);
  }
  // Frees every segment before the one holding pos (a record start or end()).
  void release_before(uint64_t pos) {
    const size_t seg = pos / kSegmentBytes;
    for (size_t i = released_; i < seg && i < segments_.size(); ++i) {
      segments_[i].reset();
      --live_segments_;
    }
    if (seg > released_) released_ = seg < segments_.size() ? seg : segments_.size();
  }
  void clear() {
    segments_.clear();
    fill_.clear();
    used_ = 0;
    live_segments_ = 0;
    released_ = 0;
  }
  uint64_t memory_bytes() const {
    return live_segments_ * kSegmentBytes + segments_.capacity() * (sizeof(void*) + sizeof(size_t));
  }

 private:
  std::vector<std::unique_ptr<uint8_t[]>> segments_;
  std::vector<size_t> fill_;  // bytes used per segment
  size_t used_ = 0;
  size_t live_segments_ = 0;  // segments not released
  size_t released_ = 0;       // segments [0, released_) are released
};

}  // namespace tunesim
