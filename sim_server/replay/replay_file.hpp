#pragma once
// Replay files and the crash-safe journal (layout in FORMAT.md): magic, format version, then
// chunks [u32 type][u32 length][payload][u32 CRC-32 of type, length and payload].
#include <cstdint>
#include <string>
#include <variant>
#include <vector>

#include "sim_server/replay/recording.hpp"
#include "sim_server/util/result.hpp"

namespace tunesim {

// Chunk types (four ASCII characters, little-endian u32).
constexpr uint32_t chunk_type(const char (&s)[5]) {
  return uint32_t(uint8_t(s[0])) | uint32_t(uint8_t(s[1])) << 8 | uint32_t(uint8_t(s[2])) << 16 |
         uint32_t(uint8_t(s[3])) << 24;
}
constexpr uint32_t kChunkHead = chunk_type("HEAD");
constexpr uint32_t kChunkKeyframe = chunk_type("KEYF");
constexpr uint32_t kChunkSnapshotCrcs = chunk_type("SNAP");
constexpr uint32_t kChunkTicks = chunk_type("TICK");
constexpr uint32_t kChunkCut = chunk_type("CUTH");
constexpr uint32_t kChunkEnd = chunk_type("ENDF");
constexpr char kReplayMagic[8] = {'T', 'U', 'N', 'E', 'S', 'I', 'M', 'R'};

// Chunk payload encoders (append a whole chunk, CRC included, to out).
void append_chunk(uint32_t type, const std::vector<uint8_t>& payload, std::vector<uint8_t>& out);
void append_file_start(std::vector<uint8_t>& out);
void append_head_chunk(const RecordingHeader& header, const Snapshot& start, std::vector<uint8_t>& out);
void append_keyframe_chunk(const Snapshot& snap, bool pinned, std::vector<uint8_t>& out);
void append_snapshot_crcs_chunk(const std::vector<SnapshotCrc>& crcs, size_t begin, size_t end, std::vector<uint8_t>& out);

// Accumulates tick records and hashes for one TICK chunk.
class TickChunkBuilder {
 public:
  void start(uint64_t first_tick, const InputValues& values_before, size_t component_count);
  void add(const std::vector<uint8_t>& record, const TickHash& hash_after);
  bool empty() const { return count_ == 0; }
  uint64_t next_tick() const { return first_tick_ + count_; }
  void finish(std::vector<uint8_t>& out);  // appends the chunk; builder becomes empty

 private:
  uint64_t first_tick_ = 0;
  uint32_t count_ = 0;
  size_t component_count_ = 0;
  std::vector<uint8_t> values_before_, records_, hashes_;
};

// TICK chunks for the history's ticks first_tick + 1 .. last_tick, re-encoded from its records,
// each holding at most ticks_per_chunk ticks (0: all in one chunk). Shared by save and the
// journal rewrite. Returns the number of chunks appended (0 for a history without ticks).
uint64_t append_tick_chunks(const History& h, uint32_t ticks_per_chunk, std::vector<uint8_t>& out);

// The whole file in memory (what write_recording writes).
Result<void> serialize_recording(const Recording& rec, std::vector<uint8_t>& out, uint32_t keyframe_every_snapshots = 1);
// Whole-file writer: atomically (temp file + rename). Keeps pinned keyframes and those on every
// keyframe_every_snapshots-th snapshot tick (1 = all retained). The bytes written, or an error
// that names the path and the system error.
Result<uint64_t> write_recording(const std::string& path, const Recording& rec, uint32_t keyframe_every_snapshots = 1);

struct LoadedRecording {
  Recording recording;
  std::vector<std::string> warnings;  // different build, journal tail ignored, ...
  uint64_t file_bytes = 0;
};
// The error names the file, the offset and what is wrong.
Result<LoadedRecording> read_recording(const std::string& path, const SnapshotRegistry& registry);
Result<LoadedRecording> parse_recording(const std::vector<uint8_t>& bytes, const std::string& origin,
                                        const SnapshotRegistry& registry);

}  // namespace tunesim
