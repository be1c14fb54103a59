#include "sim_server/replay/replay_system.hpp"

#include <algorithm>

#include "sim_server/replay/replay_engine.hpp"
#include "sim_server/replay/byte_io.hpp"
#include "sim_server/replay/error_context.hpp"
#include "sim_server/replay/journal_file.hpp"
#include "sim_server/replay/replay_file.hpp"
#include "sim_server/replay/tick_codec.hpp"

namespace tunesim {

const char* to_string(ReplayMode m) {
  switch (m) {
    case ReplayMode::Live: return "live";
    case ReplayMode::Recording: return "recording";
    case ReplayMode::Replaying: return "replaying";
  }
  return "unknown";
}

namespace {
// "field: value outside range", with the parts filled in.
template <typename V>
Error outside(const std::string& field, V value, const std::string& range) {
  return Error{field + ": " + std::to_string(value) + " outside " + range, field, std::to_string(value), range};
}
}  // namespace

Result<void> validate_replay_config(const ReplayConfig& c, const SnapshotRegistry& registry) {
  if (c.snapshot_interval_ticks < 1 || c.snapshot_interval_ticks > 1000000)
    return outside("snapshot_interval_ticks", c.snapshot_interval_ticks, "[1, 1000000]");
  if (c.history_budget_bytes < (8ull << 20) || c.history_budget_bytes > (64ull << 30))
    return outside("history_budget_bytes", c.history_budget_bytes, "[8388608, 68719476736]");
  if (c.keyframe_budget_bytes < (1ull << 20) || c.keyframe_budget_bytes > c.history_budget_bytes) {
    Error e = outside("keyframe_budget_bytes", c.keyframe_budget_bytes,
                      "[1048576, " + std::to_string(c.history_budget_bytes) + "]");
    e.message += " (history_budget_bytes)";
    return e;
  }
  if (c.journal_flush_interval_ns < 1000000 || c.journal_flush_interval_ns > 100000000)
    return outside("journal_flush_interval_ns", c.journal_flush_interval_ns, "[1000000, 100000000]");
  if (c.journal_keyframe_every_snapshots < 1 || c.journal_keyframe_every_snapshots > 1000000)
    return outside("journal_keyframe_every_snapshots", c.journal_keyframe_every_snapshots, "[1, 1000000]");
  if (c.journal_sync_interval_ms < 1 || c.journal_sync_interval_ms > 60000)
    return outside("journal_sync_interval_ms", c.journal_sync_interval_ms, "[1, 60000]");
  if (c.save_keyframe_every_snapshots < 1 || c.save_keyframe_every_snapshots > 1000000)
    return outside("save_keyframe_every_snapshots", c.save_keyframe_every_snapshots, "[1, 1000000]");
  if (c.inject_desync) return validate_fault_injection(*c.inject_desync, registry);
  return {};
}

struct ReplaySystem::Impl {
  Impl(SimLoop& l, const SnapshotRegistry& r, ReplayConfig c) : loop(l), reg(r), cfg(std::move(c)) {
    fault = cfg.inject_desync;
  }

  SimLoop& loop;
  const SnapshotRegistry& reg;
  ReplayConfig cfg;
  Recording rec;
  ReplayMode mode = ReplayMode::Live;
  bool recording_enabled = false;

  // recording
  TickInputs pending;
  Snapshot scratch;
  uint64_t snapshots_recorded = 0;
  uint64_t ticks_dropped = 0;

  // replaying
  bool replay_active = false;  // false once stopped (desync, reached replay_to)
  uint64_t replay_to = 0;
  World last_verified{};
  uint64_t compared = 0;
  History::Cursor cursor;
  bool cursor_valid = false;
  std::optional<FaultInjection> fault;
  std::optional<DesyncReport> desync;
  std::function<void(const DesyncReport&)> on_desync;

  // journal
  JournalFile journal;
  bool journal_in_sync = false;  // the journal file holds exactly the in-memory history
  std::vector<uint8_t> journal_buf, journal_keyframes;
  TickChunkBuilder tick_chunk;
  size_t journal_crcs_sent = 0;
  int64_t last_flush_ns = 0;
  std::string journal_error;

  const History& history() const { return rec.history; }

  ReplayDone done(std::string warning = {}, uint64_t bytes = 0) const {
    return ReplayDone{loop.world().tick, bytes, std::move(warning)};
  }
  static Error error(std::string message) { return tunesim::error(std::move(message)); }

  // ---------------------------------------------------------------- journal
  void journal_fail(const Error& e) {
    journal_error = e.message;
    journal.close();
    journal_in_sync = false;
  }

  // Writes the whole in-memory history as a fresh journal.
  void journal_rewrite() {
    journal_in_sync = false;
    if (cfg.journal_path.empty() || !rec.history.active()) return;
    if (auto opened = journal.open(cfg.journal_path); !opened) return journal_fail(opened.error());
    const History& h = rec.history;
    std::vector<uint8_t> buf;
    RecordingHeader header = rec.header;
    header.journal = true;
    header.first_tick = h.first_tick();
    append_file_start(buf);
    append_head_chunk(header, *rec.keyframes.find(h.first_tick()), buf);
    append_tick_chunks(h, 0, buf);  // all ticks in one TICK chunk
    if (!h.snapshot_crcs().empty()) append_snapshot_crcs_chunk(h.snapshot_crcs(), 0, h.snapshot_crcs().size(), buf);
    for (const auto& [t, snap] : rec.keyframes.frames())
      if (t != h.first_tick()) append_keyframe_chunk(snap, rec.keyframes.pinned(t), buf);
    if (auto written = journal.write(buf); !written) return journal_fail(written.error());
    journal_crcs_sent = h.snapshot_crcs().size();
    tick_chunk.start(h.last_tick() + 1, h.values_at(h.last_tick()), h.component_count());
    journal_keyframes.clear();
    journal_in_sync = true;
    last_flush_ns = loop.clock().now_ns();
  }

  void journal_flush() {
    if (!journal.is_open() || !journal_in_sync) return;
    journal_buf.clear();
    if (!tick_chunk.empty()) tick_chunk.finish(journal_buf);
    const auto& crcs = rec.history.snapshot_crcs();
    if (journal_crcs_sent < crcs.size()) {
      append_snapshot_crcs_chunk(crcs, journal_crcs_sent, crcs.size(), journal_buf);
      journal_crcs_sent = crcs.size();
    }
    journal_buf.insert(journal_buf.end(), journal_keyframes.begin(), journal_keyframes.end());
    journal_keyframes.clear();
    if (!journal_buf.empty())
      if (auto written = journal.write(journal_buf); !written) journal_fail(written.error());
    last_flush_ns = loop.clock().now_ns();
  }

  void journal_cut(uint64_t tick) {
    if (!journal.is_open() || !journal_in_sync) return journal_rewrite();
    journal_flush();
    std::vector<uint8_t> payload, buf;
    ByteWriter(payload).put<uint64_t>(tick);
    append_chunk(kChunkCut, payload, buf);
    if (auto written = journal.write(buf); !written) return journal_fail(written.error());
    journal_crcs_sent = rec.history.snapshot_crcs().size();
    tick_chunk.start(tick + 1, rec.history.values_at(tick), rec.history.component_count());
  }

  // ---------------------------------------------------------------- recording
  void start_history_here() {
    const World& w = loop.world();
    take_snapshot(reg, w, scratch);
    rec = Recording{};
    rec.header.tick_dt_s = w.params.tick_dt_s;
    rec.header.snapshot_interval_ticks = cfg.snapshot_interval_ticks;
    rec.header.first_tick = w.tick;
    rec.header.track_name = cfg.track_name;
    rec.header.track_toml = cfg.track_toml;
    rec.header.build_fingerprint = build_fingerprint();
    rec.header.components = component_table(reg);
    rec.keyframes.set_interval(cfg.snapshot_interval_ticks);
    rec.keyframes.put(scratch, true);
    rec.history.reset(w.tick, w.input, tick_hash_of(scratch.crc));
    rec.history.add_snapshot_crc(scratch.crc);
    snapshots_recorded = 0;
    journal_crcs_sent = 0;
    journal_rewrite();
  }

  void record_tick() {
    const World& w = loop.world();
    take_snapshot(reg, w, scratch);
    const TickHash hash = tick_hash_of(scratch.crc);
    rec.history.append(pending, hash);
    if (journal_in_sync) tick_chunk.add(rec.history.last_record(), hash);
    if (w.tick % cfg.snapshot_interval_ticks == 0) {
      rec.history.add_snapshot_crc(scratch.crc);
      rec.keyframes.put(scratch, false);
      rec.keyframes.enforce_budget(cfg.keyframe_budget_bytes);
      if (journal_in_sync && ++snapshots_recorded % cfg.journal_keyframe_every_snapshots == 0)
        append_keyframe_chunk(scratch, false, journal_keyframes);
    }
    // Where a hash segment starts, a keyframe: the history can later start here, freeing the
    // segment before it (one state per ~50k ticks, within the keyframe budget).
    if (rec.history.starts_hash_segment(w.tick)) rec.keyframes.put(scratch, true);
    enforce_history_budget();  // every tick: a new 1 MiB segment may come at any tick
    pending = TickInputs{};
  }

  // Past the total budget, the oldest ticks go: up to the keyframe where the second oldest
  // hash segment starts (which becomes the history's start), until the history fits. Whole 1 MiB
  // segments are freed, nothing is copied, and the kept range is unchanged.
  void enforce_history_budget() {
    History& h = rec.history;
    while (h.memory_bytes() + rec.keyframes.memory_bytes() > cfg.history_budget_bytes) {
      const uint64_t first = h.first_tick();
      auto it = rec.keyframes.frames().lower_bound(h.next_segment_tick());
      if (it == rec.keyframes.frames().end() || it->first >= h.last_tick()) return;  // keep the newest stretch
      const uint64_t start = it->first;
      h.drop_before(start);
      rec.keyframes.drop_before(start);
      rec.header.first_tick = start;
      ticks_dropped += start - first;
    }
  }

  // ---------------------------------------------------------------- replaying
  void enter_replay(uint64_t to) {
    mode = ReplayMode::Replaying;
    replay_active = true;
    replay_to = to;
    last_verified = loop.world();
    compared = 0;
    cursor_valid = false;
  }

  void replay_tick_done() {
    World& w = loop.mutable_world();
    apply_fault(reg, fault ? &*fault : nullptr, w);
    if (!replay_active) return;
    if (const SnapshotCrc* crc = rec.history.snapshot_crc_at(w.tick)) {
      take_snapshot(reg, w, scratch);
      ++compared;
      if (scratch.crc.whole == crc->whole) {
        last_verified = w;
        if (!rec.keyframes.find(w.tick)) {  // verified: keep it for later scrubs
          rec.keyframes.put(scratch, false);
          rec.keyframes.enforce_budget(cfg.keyframe_budget_bytes);
        }
      } else {
        desync = localise_desync(reg, loop.track(), rec, last_verified, scratch, fault ? &*fault : nullptr);
        replay_active = false;
        loop.pause();
        if (on_desync) on_desync(*desync);
        return;
      }
    }
    if (w.tick >= replay_to) {
      replay_active = false;
      loop.pause();
    }
  }
};

ReplaySystem::ReplaySystem(SimLoop& loop, const SnapshotRegistry& registry, ReplayConfig config)
    : impl_(std::make_unique<Impl>(loop, registry, std::move(config))) {
  impl_->journal.set_sync(impl_->cfg.journal_sync, impl_->cfg.journal_sync_interval_ms);
}

ReplaySystem::~ReplaySystem() { impl_->journal_flush(); }

ReplayMode ReplaySystem::mode() const { return impl_->mode; }
bool ReplaySystem::recording_enabled() const { return impl_->recording_enabled; }
bool ReplaySystem::journal_open() const { return impl_->journal.is_open(); }
const std::optional<DesyncReport>& ReplaySystem::last_desync() const { return impl_->desync; }
void ReplaySystem::set_desync_callback(std::function<void(const DesyncReport&)> cb) { impl_->on_desync = std::move(cb); }
void ReplaySystem::flush_journal() { impl_->journal_flush(); }

HistoryInfo ReplaySystem::history_info() const {
  const Impl& m = *impl_;
  HistoryInfo i;
  i.mode = m.mode;
  i.recording_enabled = m.recording_enabled;
  i.has_history = m.rec.history.active();
  i.first_tick = m.rec.history.first_tick();
  i.last_tick = m.rec.history.last_tick();
  i.current_tick = m.loop.world().tick;
  i.replay_to_tick = m.mode == ReplayMode::Replaying ? m.replay_to : 0;
  i.snapshot_count = m.rec.history.snapshot_crcs().size();
  i.keyframe_count = m.rec.keyframes.count();
  i.memory_bytes = m.rec.history.memory_bytes() + m.rec.keyframes.memory_bytes();
  i.budget_bytes = m.cfg.history_budget_bytes;
  i.ticks_dropped = m.ticks_dropped;
  i.snapshot_interval_ticks = m.rec.history.active() ? m.rec.header.snapshot_interval_ticks : m.cfg.snapshot_interval_ticks;
  i.snapshots_compared = m.compared;
  i.journal_open = m.journal.is_open();
  i.journal_bytes = m.journal.bytes_written();
  i.journal_syncs = m.journal.syncs();
  i.journal_error = m.journal_error;
  return i;
}

Result<ReplayDone> ReplaySystem::set_recording(bool on) {
  Impl& m = *impl_;
  m.recording_enabled = on;
  if (m.mode == ReplayMode::Replaying) return m.done(on ? "recording resumes at takeover" : "");
  if (!on) {
    m.journal_flush();
    m.mode = ReplayMode::Live;
    return m.done();
  }
  if (m.mode == ReplayMode::Recording) return m.done();
  std::string warning;
  const History& h = m.rec.history;
  if (h.active() && h.last_tick() == m.loop.world().tick &&
      h.whole_hash_at(h.last_tick()) == (take_snapshot(m.reg, m.loop.world(), m.scratch), m.scratch.crc.whole)) {
    if (!m.journal_in_sync) m.journal_rewrite();
  } else {
    if (h.active())
      warning = "history restarted at tick " + std::to_string(m.loop.world().tick) + " (the world moved on from tick " +
                std::to_string(h.last_tick()) + " while recording was off)";
    m.start_history_here();
  }
  m.mode = ReplayMode::Recording;
  return m.done(warning);
}

Result<ReplayDone> ReplaySystem::snapshot_now() {
  Impl& m = *impl_;
  const World& w = m.loop.world();
  const History& h = m.rec.history;
  if (m.mode == ReplayMode::Live) return m.error("snapshot: mode is live (recording is off); nothing to snapshot into");
  if (!h.active() || w.tick < h.first_tick() || w.tick > h.last_tick())
    return m.error("snapshot: tick " + std::to_string(w.tick) + " outside history [" + std::to_string(h.first_tick()) +
                   ", " + std::to_string(h.last_tick()) + "]");
  take_snapshot(m.reg, w, m.scratch);
  if (m.scratch.crc.whole != h.whole_hash_at(w.tick))
    return m.error("snapshot: state at tick " + std::to_string(w.tick) + " differs from the recorded one (desync); not stored");
  m.rec.keyframes.put(m.scratch, true);
  if (m.mode == ReplayMode::Recording) {
    m.rec.history.add_snapshot_crc(m.scratch.crc);
    if (m.journal_in_sync) append_keyframe_chunk(m.scratch, true, m.journal_keyframes);
  }
  return m.done();
}

Result<ReplayDone> ReplaySystem::revert(uint64_t tick) {
  Impl& m = *impl_;
  const History& h = m.rec.history;
  if (!h.active()) return m.error("revert.tick: no history (recording is off and nothing was loaded)");
  if (tick < h.first_tick() || tick > h.last_tick())
    return m.error("revert.tick: " + std::to_string(tick) + " outside history [" + std::to_string(h.first_tick()) + ", " +
                   std::to_string(h.last_tick()) + "]");
  if (m.mode == ReplayMode::Recording) m.journal_flush();
  World w = m.loop.world();
  if (auto sought = seek(m.reg, m.loop.track(), m.rec, tick, w, &m.rec.keyframes); !sought) {
    Error e = with_context("revert.", sought.error());
    if (!e.field.empty()) e.field = "revert." + e.field;
    return e;
  }
  m.rec.keyframes.enforce_budget(m.cfg.keyframe_budget_bytes);
  m.loop.mutable_world() = w;
  m.enter_replay(h.last_tick());
  return m.done();
}

Result<ReplayDone> ReplaySystem::replay(std::optional<uint64_t> from, std::optional<uint64_t> to) {
  Impl& m = *impl_;
  const History& h = m.rec.history;
  if (!h.active()) return m.error("replay: no history (recording is off and nothing was loaded)");
  const uint64_t f = from.value_or(h.first_tick());
  const uint64_t t = to.value_or(h.last_tick());
  if (f < h.first_tick() || f > h.last_tick())
    return m.error("replay.from: " + std::to_string(f) + " outside history [" + std::to_string(h.first_tick()) + ", " +
                   std::to_string(h.last_tick()) + "]");
  if (t < f || t > h.last_tick())
    return m.error("replay.to: " + std::to_string(t) + " outside [" + std::to_string(f) + ", " +
                   std::to_string(h.last_tick()) + "]");
  Result<ReplayDone> r = revert(f);
  if (!r) return r;
  m.replay_to = t;
  if (t == f) m.replay_active = false;
  return r;
}

Result<ReplayDone> ReplaySystem::takeover() {
  Impl& m = *impl_;
  if (m.mode != ReplayMode::Replaying)
    return m.error(std::string("takeover: mode is ") + to_string(m.mode) + ", allowed only while replaying");
  const World& w = m.loop.world();
  History& h = m.rec.history;
  std::string warning;
  take_snapshot(m.reg, w, m.scratch);
  const bool in_history = w.tick >= h.first_tick() && w.tick <= h.last_tick();
  if (in_history && m.scratch.crc.whole == h.whole_hash_at(w.tick)) {
    h.cut_after(w.tick);
    m.rec.keyframes.cut_after(w.tick);
    m.journal_crcs_sent = std::min(m.journal_crcs_sent, h.snapshot_crcs().size());
    if (m.recording_enabled) m.journal_cut(w.tick);
    else m.journal_in_sync = false;  // the journal still holds the cut ticks: rewrite when recording resumes
  } else {
    warning = "takeover: the state at tick " + std::to_string(w.tick) +
              " is not the recorded one; history restarted at this tick";
    if (m.recording_enabled) m.start_history_here();
    else m.rec = Recording{};
  }
  m.replay_active = false;
  m.mode = m.recording_enabled ? ReplayMode::Recording : ReplayMode::Live;
  m.loop.live_inputs().values = w.input;
  m.loop.live_inputs().events.clear();
  m.loop.live_inputs().tuning.reset();
  return m.done(warning);
}

Result<ReplayDone> ReplaySystem::clear_history() {
  Impl& m = *impl_;
  m.rec = Recording{};
  m.replay_active = false;
  m.desync.reset();
  m.compared = 0;
  if (m.recording_enabled) {
    m.start_history_here();
    m.mode = ReplayMode::Recording;
  } else {
    m.journal.close();
    m.journal_in_sync = false;
    m.mode = ReplayMode::Live;
  }
  return m.done();
}

Result<ReplayDone> ReplaySystem::save(const std::string& path) {
  Impl& m = *impl_;
  if (path.empty()) return m.error("save.path: empty");
  if (!m.rec.history.active()) return m.error("save: history is empty (recording is off and nothing was loaded)");
  auto written = write_recording(path, m.rec, m.cfg.save_keyframe_every_snapshots);
  if (auto* e = written.if_error()) return *e;
  return m.done({}, *written);
}

Result<ReplayDone> ReplaySystem::serialize(std::vector<uint8_t>& out) {
  Impl& m = *impl_;
  if (!m.rec.history.active()) return m.error("save: history is empty (recording is off and nothing was loaded)");
  if (auto s = serialize_recording(m.rec, out, m.cfg.save_keyframe_every_snapshots); !s) return s.error();
  return m.done({}, out.size());
}

Result<ReplayDone> ReplaySystem::load(const std::string& path) {
  Impl& m = *impl_;
  if (path.empty()) return m.error("load.path: empty");
  auto loaded = read_recording(path, m.reg);
  if (auto* e = loaded.if_error()) return m.error("load: " + e->message);
  return adopt(std::move(*loaded), path);
}

Result<ReplayDone> ReplaySystem::adopt(LoadedRecording lr, const std::string& path) {
  Impl& m = *impl_;
  std::string warning;
  for (const auto& w : lr.warnings) warning += (warning.empty() ? "" : "; ") + w;
  if (!m.cfg.track_toml.empty() && lr.recording.header.track_toml != m.cfg.track_toml)
    return m.error("load: " + path + " was recorded on track '" + lr.recording.header.track_name +
                   "' whose track file differs from this server's track '" + m.cfg.track_name + "'");
  World w = m.loop.world();
  if (auto sought = seek(m.reg, m.loop.track(), lr.recording, lr.recording.history.first_tick(), w); !sought)
    return with_context("load: ", sought.error());
  if (m.mode == ReplayMode::Recording) m.journal_flush();
  m.journal.close();
  m.journal_in_sync = false;
  m.rec = std::move(lr.recording);
  m.rec.keyframes.enforce_budget(m.cfg.keyframe_budget_bytes);
  m.desync.reset();
  m.loop.mutable_world() = w;
  m.enter_replay(m.rec.history.last_tick());
  return m.done(warning, lr.file_bytes);
}

Result<ReplayDone> ReplaySystem::set_fault_injection(std::optional<FaultInjection> fault) {
  Impl& m = *impl_;
  if (fault)
    if (auto v = validate_fault_injection(*fault, m.reg); !v) return v.error();
  m.fault = std::move(fault);
  return m.done();
}

void ReplaySystem::on_update(SimLoop& loop, TickInputs& live) {
  Impl& m = *impl_;
  if (m.mode == ReplayMode::Replaying) {
    live.events.clear();
    live.tuning.reset();
  }
  if (m.journal_in_sync && loop.clock().now_ns() - m.last_flush_ns >= m.cfg.journal_flush_interval_ns) m.journal_flush();
}

void ReplaySystem::before_tick(SimLoop& loop, TickInputs& in) {
  Impl& m = *impl_;
  if (m.mode == ReplayMode::Recording) {
    m.pending = in;
    return;
  }
  if (m.mode != ReplayMode::Replaying) return;
  const uint64_t k = loop.world().tick + 1;
  const History& h = m.rec.history;
  if (h.active() && k > h.first_tick() && k <= h.last_tick()) {
    if (!m.cursor_valid || m.cursor.next_tick() != k) {
      m.cursor = h.cursor_at(k);
      m.cursor_valid = true;
    }
    h.read(m.cursor, in);
  } else {
    in.values = loop.world().input;
    in.events.clear();
    in.tuning.reset();
  }
}

void ReplaySystem::after_tick(SimLoop& loop, TickReport& report) {
  Impl& m = *impl_;
  if (m.mode == ReplayMode::Recording) m.record_tick();
  else if (m.mode == ReplayMode::Replaying) m.replay_tick_done();
  if (m.journal_in_sync && loop.clock().now_ns() - m.last_flush_ns >= m.cfg.journal_flush_interval_ns) m.journal_flush();
}

}  // namespace tunesim
