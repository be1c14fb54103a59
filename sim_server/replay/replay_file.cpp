#include "sim_server/replay/replay_file.hpp"

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>
#include <zlib.h>

#include <cerrno>
#include <cstdio>
#include <cstring>
#include <fstream>

#include "sim_server/replay/byte_io.hpp"
#include "sim_server/replay/error_context.hpp"
#include "sim_server/replay/tick_codec.hpp"

namespace tunesim {
namespace {

std::string type_name(uint32_t t) {
  std::string s;
  for (int i = 0; i < 4; ++i) {
    const char c = char((t >> (8 * i)) & 0xFF);
    s += (c >= 32 && c < 127) ? c : '?';
  }
  return s;
}

void put_snapshot_images(const Snapshot& snap, ByteWriter& w) {
  w.put<uint64_t>(snap.tick);
  const uint32_t n = snap.offsets.empty() ? 0 : uint32_t(snap.offsets.size() - 1);
  w.put<uint32_t>(n);
  for (uint32_t i = 0; i < n; ++i) {
    const auto img = snap.image(i);
    w.put<uint32_t>(uint32_t(img.size()));
    w.bytes(img.data(), img.size());
  }
}

bool get_snapshot_images(ByteReader& r, const SnapshotRegistry& registry, Snapshot& snap) {
  uint32_t n;
  if (!r.get(snap.tick, "keyframe.tick") || !r.get(n, "keyframe.component_count")) return false;
  if (n != registry.size()) {
    r.fail("keyframe.component_count", std::to_string(n) + ", expected " + std::to_string(registry.size()),
           std::to_string(n), std::to_string(registry.size()));
    return false;
  }
  snap.bytes.clear();
  snap.offsets.assign(1, 0);
  for (uint32_t i = 0; i < n; ++i) {
    uint32_t len;
    if (!r.get(len, "keyframe.image_length")) return false;
    if (len != registry.at(i).byte_size()) {
      r.fail("keyframe.image_length",
             std::to_string(len) + " for " + registry.at(i).name() + ", expected " +
                 std::to_string(registry.at(i).byte_size()),
             std::to_string(len), std::to_string(registry.at(i).byte_size()));
      return false;
    }
    const uint8_t* b = r.take(len, "keyframe.image");
    if (!b) return false;
    snap.bytes.insert(snap.bytes.end(), b, b + len);
    snap.offsets.push_back(uint32_t(snap.bytes.size()));
  }
  compute_crcs(registry, snap);
  return true;
}

}  // namespace

void append_chunk(uint32_t type, const std::vector<uint8_t>& payload, std::vector<uint8_t>& out) {
  const size_t start = out.size();
  ByteWriter w(out);
  w.put<uint32_t>(type);
  w.put<uint32_t>(uint32_t(payload.size()));
  w.bytes(payload.data(), payload.size());
  w.put<uint32_t>(static_cast<uint32_t>(::crc32_z(0, out.data() + start, out.size() - start)));
}

void append_file_start(std::vector<uint8_t>& out) {
  out.insert(out.end(), kReplayMagic, kReplayMagic + 8);
  ByteWriter(out).put<uint32_t>(kReplayFormatVersion);
}

void append_head_chunk(const RecordingHeader& h, const Snapshot& start, std::vector<uint8_t>& out) {
  std::vector<uint8_t> p;
  ByteWriter w(p);
  w.put<uint8_t>(h.journal ? 1 : 0);
  w.put<double>(h.tick_dt_s);
  w.put<uint32_t>(h.snapshot_interval_ticks);
  w.put<uint64_t>(h.first_tick);
  w.str(h.track_name);
  w.str(h.track_toml);
  w.str(h.build_fingerprint);
  w.put<uint32_t>(uint32_t(h.components.size()));
  for (const auto& c : h.components) {
    w.str(c.name);
    w.put<uint32_t>(c.byte_size);
    w.put<uint32_t>(c.layout_crc);
  }
  put_snapshot_images(start, w);
  append_chunk(kChunkHead, p, out);
}

void append_keyframe_chunk(const Snapshot& snap, bool pinned, std::vector<uint8_t>& out) {
  std::vector<uint8_t> p;
  ByteWriter w(p);
  w.put<uint8_t>(pinned ? 1 : 0);
  put_snapshot_images(snap, w);
  append_chunk(kChunkKeyframe, p, out);
}

void append_snapshot_crcs_chunk(const std::vector<SnapshotCrc>& crcs, size_t begin, size_t end,
                                std::vector<uint8_t>& out) {
  std::vector<uint8_t> p;
  ByteWriter w(p);
  w.put<uint32_t>(uint32_t(end - begin));
  w.put<uint32_t>(uint32_t(begin < end ? crcs[begin].components.size() : 0));
  for (size_t i = begin; i < end; ++i) {
    w.put<uint64_t>(crcs[i].tick);
    w.put<uint32_t>(crcs[i].whole);
    for (uint32_t c : crcs[i].components) w.put<uint32_t>(c);
  }
  append_chunk(kChunkSnapshotCrcs, p, out);
}

void TickChunkBuilder::start(uint64_t first_tick, const InputValues& before, size_t component_count) {
  first_tick_ = first_tick;
  count_ = 0;
  component_count_ = component_count;
  values_before_.clear();
  TickCodec::instance().values_image(before, values_before_);
  records_.clear();
  hashes_.clear();
}

void TickChunkBuilder::add(const std::vector<uint8_t>& record, const TickHash& h) {
  ByteWriter r(records_);
  r.put<uint16_t>(uint16_t(record.size()));
  r.bytes(record.data(), record.size());
  ByteWriter hw(hashes_);
  hw.put<uint32_t>(h.whole);
  for (uint16_t c : h.components) hw.put<uint16_t>(c);
  ++count_;
}

void TickChunkBuilder::finish(std::vector<uint8_t>& out) {
  std::vector<uint8_t> p;
  ByteWriter w(p);
  w.put<uint64_t>(first_tick_);
  w.put<uint32_t>(count_);
  w.put<uint32_t>(uint32_t(component_count_));
  w.bytes(values_before_.data(), values_before_.size());
  w.bytes(records_.data(), records_.size());
  w.bytes(hashes_.data(), hashes_.size());
  append_chunk(kChunkTicks, p, out);
  first_tick_ += count_;
  count_ = 0;
  records_.clear();
  hashes_.clear();
}

uint64_t append_tick_chunks(const History& h, uint32_t ticks_per_chunk, std::vector<uint8_t>& out) {
  if (h.last_tick() <= h.first_tick()) return 0;
  uint64_t chunks = 0;
  TickChunkBuilder tb;
  History::Cursor c = h.cursor_at(h.first_tick() + 1);
  tb.start(c.next_tick(), c.values(), h.component_count());
  TickInputs in;
  std::vector<uint8_t> record;
  uint32_t in_chunk = 0;
  while (c.next_tick() <= h.last_tick()) {
    const InputValues before = c.values();
    h.read(c, in);
    record.clear();
    TickCodec::instance().encode(before, in, record);
    tb.add(record, h.hash_at(c.next_tick() - 1));
    if (++in_chunk == ticks_per_chunk) {
      tb.finish(out);
      ++chunks;
      in_chunk = 0;
      tb.start(c.next_tick(), c.values(), h.component_count());
    }
  }
  if (!tb.empty()) {
    tb.finish(out);
    ++chunks;
  }
  return chunks;
}

// ------------------------------------------------------------------ write

Result<void> serialize_recording(const Recording& rec, std::vector<uint8_t>& out, uint32_t keyframe_every) {
  const History& h = rec.history;
  if (!h.active()) return error("save: history is empty");
  const Snapshot* start = rec.keyframes.find(h.first_tick());
  if (!start) return error("save: no keyframe at the first tick " + std::to_string(h.first_tick()));
  out.clear();
  std::vector<uint8_t>& buf = out;
  RecordingHeader header = rec.header;
  header.journal = false;
  header.first_tick = h.first_tick();
  append_file_start(buf);
  append_head_chunk(header, *start, buf);
  uint64_t chunks = 1;
  const auto& crcs = h.snapshot_crcs();
  for (size_t i = 0; i < crcs.size(); i += 4096) {
    append_snapshot_crcs_chunk(crcs, i, std::min(crcs.size(), i + 4096), buf);
    ++chunks;
  }
  chunks += append_tick_chunks(h, 4096, buf);
  const uint64_t keyframe_step = uint64_t(rec.header.snapshot_interval_ticks) * (keyframe_every ? keyframe_every : 1);
  for (const auto& [tick, snap] : rec.keyframes.frames()) {
    if (tick == h.first_tick()) continue;
    const bool pinned = rec.keyframes.pinned(tick);
    if (!pinned && tick % keyframe_step != 0) continue;
    append_keyframe_chunk(snap, pinned, buf);
    ++chunks;
  }
  std::vector<uint8_t> end;
  ByteWriter ew(end);
  ew.put<uint64_t>(h.last_tick());
  ew.put<uint64_t>(chunks);
  append_chunk(kChunkEnd, end, buf);
  return {};
}

Result<uint64_t> write_recording(const std::string& path, const Recording& rec, uint32_t keyframe_every) {
  std::vector<uint8_t> bytes;
  if (auto s = serialize_recording(rec, bytes, keyframe_every); !s) return s.error();
  // Atomic and never through a link: an O_EXCL temp file beside path, fsync, rename.
  const std::string tmp = path + "." + std::to_string(::getpid()) + ".tmp";
  const int fd = ::open(tmp.c_str(), O_WRONLY | O_CREAT | O_EXCL | O_NOFOLLOW | O_CLOEXEC, 0600);
  if (fd < 0) return error("save: cannot create " + tmp + ": " + std::strerror(errno));
  size_t done = 0;
  int err = 0;
  while (done < bytes.size() && err == 0) {
    const ssize_t n = ::write(fd, bytes.data() + done, bytes.size() - done);
    if (n < 0 && errno != EINTR) err = errno;
    if (n > 0) done += size_t(n);
  }
  if (err == 0 && ::fsync(fd) != 0) err = errno;
  if (::close(fd) != 0 && err == 0) err = errno;
  if (err != 0) {
    ::unlink(tmp.c_str());
    return error("save: writing " + tmp + " failed: " + std::strerror(err));
  }
  if (std::rename(tmp.c_str(), path.c_str()) != 0) {
    err = errno;
    ::unlink(tmp.c_str());
    return error("save: cannot rename to " + path + ": " + std::strerror(err));
  }
  return uint64_t(bytes.size());
}

// ------------------------------------------------------------------ read

Result<LoadedRecording> read_recording(const std::string& path, const SnapshotRegistry& registry) {
  // Only regular files, read by their size: a FIFO, device or /dev/zero must not stall the
  // sim thread or exhaust memory.
  constexpr uint64_t kMaxFileBytes = 16ull << 30;
  struct stat st {};
  if (::stat(path.c_str(), &st) != 0) return error(path + ": cannot open: " + std::strerror(errno));
  if (!S_ISREG(st.st_mode)) return error(path + ": not a regular file");
  if (static_cast<uint64_t>(st.st_size) > kMaxFileBytes)
    return error(path + ": " + std::to_string(st.st_size) + " bytes is larger than the 16 GiB limit");
  std::ifstream f(path, std::ios::binary);
  if (!f) return error(path + ": cannot open: " + std::strerror(errno));
  std::vector<uint8_t> bytes(static_cast<size_t>(st.st_size));
  f.read(reinterpret_cast<char*>(bytes.data()), static_cast<std::streamsize>(bytes.size()));
  bytes.resize(static_cast<size_t>(f.gcount()));
  return parse_recording(bytes, path, registry);
}

namespace {

// What the chunk readers share while a file is parsed. Each reader returns an Error (without
// the file name) and mirrors the append_*_chunk writer of its chunk type.
struct ChunkReading {
  LoadedRecording& out;
  const SnapshotRegistry& registry;
  const uint8_t* file;  // byte 0 of the file, for offsets of records
  uint64_t chunks = 0;  // chunks read before the current one
  bool have_head = false, have_end = false;
};

// "offset N: what", with the field, value and allowed range it is about.
Error at_offset(uint64_t offset, const std::string& what, std::string field = {}, std::string value = {},
                std::string range = {}) {
  return Error{"offset " + std::to_string(offset) + ": " + what, std::move(field), std::move(value), std::move(range)};
}

std::string history_range(const History& h) {
  return "[" + std::to_string(h.first_tick()) + ", " + std::to_string(h.last_tick()) + "]";
}

Result<void> read_head_chunk(ByteReader& r, size_t off, ChunkReading& st) {
  Recording& rec = st.out.recording;
  RecordingHeader& h = rec.header;
  const SnapshotRegistry& registry = st.registry;
  if (st.have_head) return at_offset(off, "second HEAD chunk", "chunk_type", "HEAD", "one HEAD chunk");
  uint8_t journal = 0;
  uint32_t ncomp = 0;
  r.get(journal, "head.journal") && r.get(h.tick_dt_s, "head.tick_dt_s") &&
      r.get(h.snapshot_interval_ticks, "head.snapshot_interval_ticks") && r.get(h.first_tick, "head.first_tick") &&
      r.str(h.track_name, "head.track_name") && r.str(h.track_toml, "head.track_toml") &&
      r.str(h.build_fingerprint, "head.build_fingerprint") && r.get(ncomp, "head.component_count");
  if (!r.error().empty()) return r.failure();
  h.journal = journal != 0;
  if (ncomp > 1024)
    return at_offset(r.offset(), "head.component_count " + std::to_string(ncomp) + " exceeds 1024",
                     "head.component_count", std::to_string(ncomp), "[0, 1024]");
  for (uint32_t i = 0; i < ncomp && r.error().empty(); ++i) {
    ComponentInfo c;
    r.str(c.name, "head.component.name", 256) && r.get(c.byte_size, "head.component.byte_size") &&
        r.get(c.layout_crc, "head.component.layout_crc");
    h.components.push_back(c);
  }
  if (!r.error().empty()) return r.failure();
  if (!(h.tick_dt_s > 0 && h.tick_dt_s <= 1))
    return at_offset(off + 9, "head.tick_dt_s " + std::to_string(h.tick_dt_s) + " outside (0, 1]", "head.tick_dt_s",
                     std::to_string(h.tick_dt_s), "(0, 1]");
  if (h.snapshot_interval_ticks < 1 || h.snapshot_interval_ticks > 1000000)
    return at_offset(off + 17,
                     "head.snapshot_interval_ticks " + std::to_string(h.snapshot_interval_ticks) +
                         " outside [1, 1000000]",
                     "head.snapshot_interval_ticks", std::to_string(h.snapshot_interval_ticks), "[1, 1000000]");
  if (auto table = check_component_table(h.components, registry); !table)
    return with_context("offset " + std::to_string(off) + ": HEAD ", table.error());
  Snapshot start;
  if (!get_snapshot_images(r, registry, start)) return r.failure();
  if (start.tick != h.first_tick)
    return at_offset(off,
                     "HEAD keyframe tick " + std::to_string(start.tick) + " differs from head.first_tick " +
                         std::to_string(h.first_tick),
                     "keyframe.tick", std::to_string(start.tick), std::to_string(h.first_tick));
  World w{};
  if (auto restored = restore_snapshot(registry, start, w); !restored)
    return with_context("offset " + std::to_string(off) + ": HEAD keyframe: ", restored.error());
  if (w.tick != start.tick)
    return at_offset(off,
                     "HEAD keyframe of tick " + std::to_string(start.tick) + " holds a world at tick " +
                         std::to_string(w.tick),
                     "tick.tick", std::to_string(w.tick), std::to_string(start.tick));
  rec.keyframes.set_interval(h.snapshot_interval_ticks);
  rec.keyframes.put(start, true);
  rec.history.reset(h.first_tick, w.input, tick_hash_of(start.crc));
  if (h.build_fingerprint != build_fingerprint())
    st.out.warnings.push_back("file written by a different build: '" + h.build_fingerprint + "' (this build: '" +
                              build_fingerprint() + "'); verifying anyway");
  st.have_head = true;
  return {};
}

Result<void> read_keyframe_chunk(ByteReader& r, size_t off, ChunkReading& st) {
  Recording& rec = st.out.recording;
  uint8_t pinned;
  Snapshot snap;
  if (!r.get(pinned, "keyframe.pinned") || !get_snapshot_images(r, st.registry, snap)) return r.failure();
  World w{};
  if (auto restored = restore_snapshot(st.registry, snap, w); !restored)
    return with_context("offset " + std::to_string(off) + ": KEYF: ", restored.error());
  if (w.tick != snap.tick)
    return at_offset(off,
                     "KEYF of tick " + std::to_string(snap.tick) + " holds a world at tick " + std::to_string(w.tick),
                     "tick.tick", std::to_string(w.tick), std::to_string(snap.tick));
  if (snap.tick < rec.history.first_tick() || snap.tick > rec.history.last_tick())
    return at_offset(off,
                     "KEYF tick " + std::to_string(snap.tick) + " outside history " + history_range(rec.history),
                     "keyframe.tick", std::to_string(snap.tick), history_range(rec.history));
  rec.keyframes.put(snap, pinned != 0);
  return {};
}

Result<void> read_snapshot_crcs_chunk(ByteReader& r, size_t off, ChunkReading& st) {
  History& history = st.out.recording.history;
  uint32_t n, ncomp;
  if (!r.get(n, "snap.count") || !r.get(ncomp, "snap.component_count")) return r.failure();
  if (n > 0 && ncomp != st.registry.size())
    return at_offset(off + 12,
                     "snap.component_count " + std::to_string(ncomp) + ", expected " +
                         std::to_string(st.registry.size()),
                     "snap.component_count", std::to_string(ncomp), std::to_string(st.registry.size()));
  for (uint32_t i = 0; i < n; ++i) {
    SnapshotCrc c;
    c.components.resize(ncomp);
    if (!r.get(c.tick, "snap.tick") || !r.get(c.whole, "snap.whole_crc")) return r.failure();
    for (auto& v : c.components)
      if (!r.get(v, "snap.component_crc")) return r.failure();
    if (!history.snapshot_crcs().empty() && c.tick <= history.snapshot_crcs().back().tick) {
      const uint64_t previous = history.snapshot_crcs().back().tick;
      return at_offset(r.offset() - 12 - 4 * ncomp,
                       "snap.tick " + std::to_string(c.tick) + " not after the previous record's " +
                           std::to_string(previous),
                       "snap.tick", std::to_string(c.tick), "> " + std::to_string(previous));
    }
    if (whole_crc(c.components) != c.whole)
      return at_offset(r.offset() - 4 * ncomp - 4,
                       "snap.whole_crc of tick " + std::to_string(c.tick) + " is not the CRC of its component CRCs",
                       "snap.whole_crc", std::to_string(c.whole), std::to_string(whole_crc(c.components)));
    history.add_snapshot_crc(c);
  }
  return {};
}

Result<void> read_tick_chunk(ByteReader& r, size_t off, ChunkReading& st) {
  History& history = st.out.recording.history;
  const TickCodec& codec = TickCodec::instance();
  uint64_t first;
  uint32_t n, ncomp;
  if (!r.get(first, "tick.first_tick") || !r.get(n, "tick.count") || !r.get(ncomp, "tick.component_count"))
    return r.failure();
  if (first != history.last_tick() + 1)
    return at_offset(off + 8,
                     "tick.first_tick " + std::to_string(first) + ", expected " +
                         std::to_string(history.last_tick() + 1) + " (ticks must be contiguous)",
                     "tick.first_tick", std::to_string(first), std::to_string(history.last_tick() + 1));
  if (ncomp != st.registry.size())
    return at_offset(off + 20,
                     "tick.component_count " + std::to_string(ncomp) + ", expected " +
                         std::to_string(st.registry.size()),
                     "tick.component_count", std::to_string(ncomp), std::to_string(st.registry.size()));
  const uint8_t* before = r.take(codec.values_image_size(), "tick.values_before");
  if (!before) return r.failure();
  if (uint64_t(n) * (2 + 4 + 2 * uint64_t(ncomp)) > r.remaining())
    return at_offset(off + 16,
                     "tick.count " + std::to_string(n) + " does not fit the chunk's " + std::to_string(r.remaining()) +
                         " remaining bytes",
                     "tick.count", std::to_string(n),
                     "[0, " + std::to_string(r.remaining() / (2 + 4 + 2 * uint64_t(ncomp))) + "]");
  std::vector<std::pair<const uint8_t*, uint16_t>> records(n);
  for (uint32_t i = 0; i < n; ++i) {
    uint16_t len;
    if (!r.get(len, "tick.record_length")) return r.failure();
    const uint8_t* b = r.take(len, "tick.record");
    if (!b) return r.failure();
    records[i] = {b, len};
  }
  const size_t hash_size = 4 + 2 * size_t(ncomp);
  const uint8_t* hashes = r.take(size_t(n) * hash_size, "tick.hashes");
  if (!hashes) return r.failure();
  TickHash th;
  th.components.resize(ncomp);
  for (uint32_t i = 0; i < n; ++i) {
    const uint8_t* hp = hashes + i * hash_size;
    std::memcpy(&th.whole, hp, 4);
    for (uint32_t c = 0; c < ncomp; ++c) std::memcpy(&th.components[c], hp + 4 + 2 * c, 2);
    if (auto appended = history.append_encoded(records[i].first, records[i].second, th); !appended)
      return with_context("offset " + std::to_string(records[i].first - st.file) + ": tick " +
                              std::to_string(first + i) + ": ",
                          appended.error());
  }
  return {};
}

Result<void> read_cut_chunk(ByteReader& r, size_t off, ChunkReading& st) {
  Recording& rec = st.out.recording;
  uint64_t tick;
  if (!r.get(tick, "cut.tick")) return r.failure();
  if (tick < rec.history.first_tick() || tick > rec.history.last_tick())
    return at_offset(off + 8, "cut.tick " + std::to_string(tick) + " outside history " + history_range(rec.history),
                     "cut.tick", std::to_string(tick), history_range(rec.history));
  rec.history.cut_after(tick);
  rec.keyframes.cut_after(tick);
  return {};
}

Result<void> read_end_chunk(ByteReader& r, size_t off, ChunkReading& st) {
  const History& history = st.out.recording.history;
  uint64_t last, count;
  if (!r.get(last, "end.last_tick") || !r.get(count, "end.chunk_count")) return r.failure();
  if (last != history.last_tick())
    return at_offset(off + 8,
                     "end.last_tick " + std::to_string(last) + " but the chunks hold ticks up to " +
                         std::to_string(history.last_tick()),
                     "end.last_tick", std::to_string(last), std::to_string(history.last_tick()));
  if (count != st.chunks)
    return at_offset(off + 16,
                     "end.chunk_count " + std::to_string(count) + " but " + std::to_string(st.chunks) +
                         " chunks precede it",
                     "end.chunk_count", std::to_string(count), std::to_string(st.chunks));
  st.have_end = true;
  return {};
}

using ChunkReader = Result<void> (*)(ByteReader&, size_t, ChunkReading&);

ChunkReader chunk_reader(uint32_t type) {
  switch (type) {
    case kChunkHead: return read_head_chunk;
    case kChunkKeyframe: return read_keyframe_chunk;
    case kChunkSnapshotCrcs: return read_snapshot_crcs_chunk;
    case kChunkTicks: return read_tick_chunk;
    case kChunkCut: return read_cut_chunk;
    case kChunkEnd: return read_end_chunk;
    default: return nullptr;
  }
}

}  // namespace

Result<LoadedRecording> parse_recording(const std::vector<uint8_t>& bytes, const std::string& origin,
                                                               const SnapshotRegistry& registry) {
  auto fail = [&](const std::string& m) { return error(origin + ": " + m); };
  LoadedRecording out;
  out.file_bytes = bytes.size();
  const RecordingHeader& h = out.recording.header;
  if (bytes.size() < 12) return fail("offset 0: file is " + std::to_string(bytes.size()) + " bytes, too short for the 12-byte file start");
  if (std::memcmp(bytes.data(), kReplayMagic, 8) != 0) return fail("offset 0: not a tunesim replay file (magic is not TUNESIMR)");
  uint32_t version;
  std::memcpy(&version, bytes.data() + 8, 4);
  if (version != kReplayFormatVersion)
    return fail("offset 8: format_version " + std::to_string(version) + ", this build reads " + std::to_string(kReplayFormatVersion));

  size_t off = 12;
  ChunkReading st{out, registry, bytes.data()};
  while (off < bytes.size()) {
    if (st.have_end) return fail("offset " + std::to_string(off) + ": data after the END chunk");
    const size_t left = bytes.size() - off;
    uint32_t type = 0, len = 0;
    bool truncated = left < 12;
    if (!truncated) {
      std::memcpy(&type, bytes.data() + off, 4);
      std::memcpy(&len, bytes.data() + off + 4, 4);
      truncated = uint64_t(len) + 12 > left;
    }
    if (truncated) {
      const std::string what = "offset " + std::to_string(off) + ": truncated chunk (" + std::to_string(left) +
                               " bytes left, chunk needs " + (left < 12 ? std::string("at least 12") : std::to_string(uint64_t(len) + 12)) + ")";
      if (st.have_head && h.journal) {
        out.warnings.push_back("journal ends in a partial chunk; " + what + " ignored");
        break;
      }
      return fail(what);
    }
    uint32_t stored_crc;
    std::memcpy(&stored_crc, bytes.data() + off + 8 + len, 4);
    const uint32_t crc = static_cast<uint32_t>(::crc32_z(0, bytes.data() + off, size_t(len) + 8));
    if (crc != stored_crc) {
      char buf[128];
      std::snprintf(buf, sizeof buf, "offset %zu: chunk %s (%u bytes) CRC mismatch: stored %08x, computed %08x", off,
                    type_name(type).c_str(), len, stored_crc, crc);
      return fail(buf);
    }
    ByteReader r(bytes.data() + off + 8, len, off + 8);
    const std::string tname = type_name(type);
    if (!st.have_head && type != kChunkHead) return fail("offset " + std::to_string(off) + ": first chunk is " + tname + ", expected HEAD");
    const ChunkReader read = chunk_reader(type);
    if (!read) return fail("offset " + std::to_string(off) + ": unknown chunk type " + tname);
    if (auto chunk = read(r, off, st); !chunk) return with_context(origin + ": ", chunk.error());
    ++st.chunks;
    off += size_t(len) + 12;
  }
  if (!st.have_head) return fail("offset 12: no HEAD chunk");
  if (!st.have_end && !h.journal)
    return fail("offset " + std::to_string(bytes.size()) + ": file ends without its END chunk (truncated)");
  if (!st.have_end)
    out.warnings.push_back("journal without END chunk: loaded up to tick " + std::to_string(out.recording.history.last_tick()));
  return out;
}

}  // namespace tunesim
