// Replay requests (HISTORY, SNAPSHOT, REVERT, REPLAY, TAKEOVER, CLEAR_HISTORY, SAVE, LOAD)
// wired to sim_server/replay's ReplaySystem (the SimLoop's TickHook).
// Every ReplaySystem call runs on the sim thread, inside a posted command. SAVE and LOAD name
// files inside the data directory (data_dir.hpp); their file I/O, parsing and checks run on a
// file worker thread, never on the sim thread: SAVE serializes on the sim thread and writes on
// the worker; LOAD reads, parses and validates on the worker, then hands the parsed session to
// the sim thread in one posted command.
#include <condition_variable>
#include <deque>
#include <nlohmann/json.hpp>
#include <thread>

#include "sim_server/app/data_dir.hpp"
#include "sim_server/app/log.hpp"
#include "sim_server/app/message_validation.hpp"
#include "sim_server/app/server.hpp"
#include "sim_server/tuning/parameter_table.hpp"
#include "sim_server/tuning/physics_validation.hpp"

#include "sim_server/replay/replay_system.hpp"
#include "sim_server/replay/snapshot.hpp"
#include "sim_server/replay/world_processors.hpp"

namespace tunesim::app {

namespace {

// One thread for SAVE / LOAD file work, jobs in arrival order; a full queue refuses new jobs.
class FileWorker {
 public:
  static constexpr size_t kMaxQueued = 4;
  ~FileWorker() { stop(); }
  bool submit(std::function<void()> job) {
    std::lock_guard<std::mutex> lock(mutex_);
    if (stopping_ || jobs_.size() >= kMaxQueued) return false;
    if (!thread_.joinable()) thread_ = std::thread([this] { run(); });
    jobs_.push_back(std::move(job));
    cv_.notify_one();
    return true;
  }
  // Finishes the job under way, drops the queued ones.
  void stop() {
    {
      std::lock_guard<std::mutex> lock(mutex_);
      stopping_ = true;
      jobs_.clear();
    }
    cv_.notify_all();
    if (thread_.joinable()) thread_.join();
  }

 private:
  void run() {
    std::unique_lock<std::mutex> lock(mutex_);
    for (;;) {
      cv_.wait(lock, [this] { return stopping_ || !jobs_.empty(); });
      if (stopping_) return;
      std::function<void()> job = std::move(jobs_.front());
      jobs_.pop_front();
      lock.unlock();
      job();
      lock.lock();
    }
  }
  std::mutex mutex_;
  std::condition_variable cv_;
  std::deque<std::function<void()>> jobs_;
  bool stopping_ = false;
  std::thread thread_;
};

}  // namespace

struct ReplayBridge {
  SnapshotRegistry registry;
  std::unique_ptr<ReplaySystem> system;
  DataDir data_dir;
  std::string data_dir_error;  // why the default data directory is unusable, if it is
  FileWorker worker;
};

namespace {

// Physics a replay file would run the daemon with: the header's step time, every keyframe's
// tuning and every recorded retune, validated like a tuning request (finite, in range, this
// daemon's step time). Worker thread. Ok when the file may run.
Result<void> check_loaded_physics(const Recording& rec, const SnapshotRegistry& registry, double dt_s) {
  auto first_error = [](const std::vector<Error>& errors) {
    std::string s = errors.front().message;
    if (errors.size() > 1) s += " (and " + std::to_string(errors.size() - 1) + " more)";
    return s;
  };
  if (rec.header.tick_dt_s != dt_s)
    return Error{"header.tick_dt_s = " + format_number(rec.header.tick_dt_s) + " s is not allowed: must be " +
                     format_number(dt_s) + " s, this daemon's step time (--dt)",
                 "header.tick_dt_s", format_number(rec.header.tick_dt_s), format_number(dt_s) + " s"};
  World w{};
  for (const auto& [tick, snap] : rec.keyframes.frames()) {
    if (auto restored = restore_snapshot(registry, snap, w); !restored) {
      Error e = restored.error();
      e.message = "keyframe at tick " + std::to_string(tick) + ": " + e.message;
      return e;
    }
    if (auto errors = validate_physics(w.params, dt_s); !errors.empty())
      return error("keyframe at tick " + std::to_string(tick) + ": tuning." + first_error(errors));
  }
  const History& h = rec.history;
  if (h.active() && h.last_tick() > h.first_tick()) {
    History::Cursor c = h.cursor_at(h.first_tick() + 1);
    TickInputs in;
    while (c.next_tick() <= h.last_tick()) {
      const uint64_t tick = c.next_tick();
      h.read(c, in);
      if (!in.tuning) continue;
      if (auto errors = validate_physics(*in.tuning, dt_s); !errors.empty())
        return error("retune recorded at tick " + std::to_string(tick) + ": tuning." + first_error(errors));
    }
  }
  return {};
}

nlohmann::ordered_json history_json(const HistoryInfo& h) {
  nlohmann::ordered_json j;
  j["available"] = true;
  j["mode"] = to_string(h.mode);
  j["recording_enabled"] = h.recording_enabled;
  j["has_history"] = h.has_history;
  j["first_tick"] = h.first_tick;
  j["last_tick"] = h.last_tick;
  j["current_tick"] = h.current_tick;
  j["replay_to_tick"] = h.replay_to_tick;
  j["snapshot_count"] = h.snapshot_count;
  j["keyframe_count"] = h.keyframe_count;
  j["memory_bytes"] = h.memory_bytes;
  j["budget_bytes"] = h.budget_bytes;
  j["ticks_dropped"] = h.ticks_dropped;
  j["snapshot_interval_ticks"] = h.snapshot_interval_ticks;
  j["snapshots_compared"] = h.snapshots_compared;
  j["journal_open"] = h.journal_open;
  j["journal_bytes"] = h.journal_bytes;
  j["journal_syncs"] = h.journal_syncs;
  j["journal_error"] = h.journal_error;
  return j;
}

std::string desync_json(const DesyncReport& d) {
  nlohmann::ordered_json j;
  j["tick"] = d.first_diverging_tick;
  j["detected_at_tick"] = d.detected_at_tick;
  j["last_matching_tick"] = d.last_matching_tick;
  j["component"] = d.components.empty() ? "" : d.components.front();
  j["components"] = d.components;
  nlohmann::ordered_json fields = nlohmann::ordered_json::array();
  for (const auto& f : d.fields)
    fields.push_back({{"component", f.component}, {"field", f.field}, {"recorded", f.recorded}, {"replayed", f.replayed}});
  j["fields"] = fields;
  j["fields_tick"] = d.fields_tick;
  j["fields_exact"] = d.fields_exact;
  j["summary"] = d.summary();
  return j.dump(-1, ' ', false, nlohmann::json::error_handler_t::replace);
}
}  // namespace

Result<void> Server::init_replay() {
  replay_ = std::make_shared<ReplayBridge>();
  register_world_processors(replay_->registry);
  if (auto opened = replay_->data_dir.open(options_.data_dir); !opened) {
    if (options_.data_dir_given) return opened;
    replay_->data_dir_error = opened.error().message;
    log_warn(replay_->data_dir_error + ": SAVE and LOAD are refused until the daemon runs with a usable --data-dir");
  }
  ReplayConfig config;
  config.track_name = track_->description().name;
  config.track_toml = track_text_;
  config.journal_path = options_.journal_path;
  config.journal_sync = options_.journal_fsync == "never"   ? JournalSync::Never
                        : options_.journal_fsync == "every" ? JournalSync::Every
                                                            : JournalSync::Interval;
  config.journal_sync_interval_ms = options_.journal_fsync_interval_ms;
  if (!config.journal_path.empty()) {
    // An earlier run's journal (perhaps the evidence of a crash) is kept, never truncated.
    auto moved = move_existing_journal_aside(config.journal_path);
    if (auto* e = moved.if_error()) return *e;
    const std::string& moved_to = *moved;
    if (!moved_to.empty())
      log_warn("journal: " + config.journal_path + " already existed; kept it as " + moved_to +
               " (`tunesim-replay verify " + moved_to + "` reads it) and started a new journal");
  }
  config.snapshot_interval_ticks = static_cast<uint32_t>(options_.snapshot_interval_ticks);
  config.history_budget_bytes = static_cast<uint64_t>(options_.history_budget_mb) << 20;
  config.keyframe_budget_bytes = config.history_budget_bytes / 4;
  if (!options_.inject_desync.empty()) {
    auto f = parse_fault_injection(options_.inject_desync, replay_->registry);
    if (auto* e = f.if_error())
      return Error{"inject-desync = '" + options_.inject_desync + "': " + e->message, "inject-desync",
                   options_.inject_desync, e->range};
    config.inject_desync = *f;
  }
  if (auto v = validate_replay_config(config, replay_->registry); !v) {
    Error e = v.error();
    e.message = "replay: " + e.message;
    return e;
  }
  replay_->system = std::make_unique<ReplaySystem>(*loop_, replay_->registry, config);
  loop_->set_hook(replay_->system.get());
  replay_->system->set_desync_callback([this](const DesyncReport& d) {
    log_warn("replay desync: " + d.summary());
    publish_sim_event(20, "DESYNC", static_cast<double>(d.first_diverging_tick), desync_json(d));
    request_state_publish();
  });
  // The sim thread is not running yet: this thread owns the loop for now.
  if (options_.record) {
    const auto o = replay_->system->set_recording(true);
    if (auto* e = o.if_error()) return error("replay: " + e->message);
  }
  return {};
}

void Server::sync_tuning_in_force(const SimLoop& loop, const std::string& source) {
  if (tuning_.adopt_physics(loop.world().params, source, static_cast<int64_t>(loop.world().tick))) publish_tuning();
}

void Server::sync_journal_before_acks() {
  if (replay_ && replay_->system) replay_->system->flush_journal();
}

bool Server::journal_open() const { return replay_ && replay_->system && replay_->system->journal_open(); }

namespace {
// A SAVE / LOAD that changed nothing: counted as rejected under its reason, answered with error.
void refuse_file_request(Server& server, const tunesim::request_t& r, const std::string& reason,
                         const std::string& error) {
  server.stats().reasons.add(reason);
  ++server.stats().rejected;
  server.reply_error(r, error);
}
}  // namespace

void Server::handle_save(const tunesim::request_t& r) {
  if (!replay_->data_dir.is_open()) {
    refuse_file_request(*this, r, "rejected.SAVE", "SAVE: " + replay_->data_dir_error);
    return;
  }
  if (auto checked = replay_->data_dir.check_name("request_t.text", r.text); !checked) {
    refuse_file_request(*this, r, "rejected.SAVE", "SAVE: " + checked.error().message);
    return;
  }
  loop_->post([this, r](SimLoop&) {
    auto bytes = std::make_shared<std::vector<uint8_t>>();
    auto serialized = replay_->system->serialize(*bytes);
    if (auto* e = serialized.if_error()) {
      refuse_file_request(*this, r, "rejected.SAVE", "SAVE: " + e->message);
      return;
    }
    const ReplayDone o = *serialized;
    const HistoryInfo info = replay_->system->history_info();
    const bool queued = replay_->worker.submit([this, r, o, bytes, info] {
      if (auto written = replay_->data_dir.write_file("request_t.text", r.text, *bytes, r.overwrite); !written) {
        refuse_file_request(*this, r, "rejected.SAVE", "SAVE: " + written.error().message);
        return;
      }
      nlohmann::ordered_json j;
      j["tick"] = o.tick;
      j["bytes"] = o.bytes;
      j["path"] = r.text;
      j["data_dir"] = replay_->data_dir.path();
      if (!o.warning.empty()) j["warning"] = o.warning;  // absent when there is none
      j["history"] = history_json(info);
      reply_ok(r, static_cast<int64_t>(o.tick), j.dump(-1, ' ', false, nlohmann::json::error_handler_t::replace));
    });
    if (!queued) {
      refuse_file_request(*this, r, "busy.file_worker", "SAVE: busy: " + std::to_string(FileWorker::kMaxQueued) + " file requests are already queued; retry later");
    }
  });
}

void Server::handle_load(const tunesim::request_t& r) {
  if (!replay_->data_dir.is_open()) {
    refuse_file_request(*this, r, "rejected.LOAD", "LOAD: " + replay_->data_dir_error);
    return;
  }
  if (auto checked = replay_->data_dir.check_name("request_t.text", r.text); !checked) {
    refuse_file_request(*this, r, "rejected.LOAD", "LOAD: " + checked.error().message);
    return;
  }
  const bool queued = replay_->worker.submit([this, r] {
    auto fail = [&](const std::string& e) {
      refuse_file_request(*this, r, "rejected.LOAD", "LOAD: " + e);
    };
    auto file = replay_->data_dir.read_file("request_t.text", r.text, static_cast<uint64_t>(options_.max_load_bytes));
    if (auto* e = file.if_error()) return fail(e->message);
    auto parsed = parse_recording(*file, r.text, replay_->registry);
    *file = std::vector<uint8_t>{};
    if (auto* e = parsed.if_error()) return fail(e->message);
    auto loaded = std::make_shared<LoadedRecording>(std::move(*parsed));
    if (auto checked = check_loaded_physics(loaded->recording, replay_->registry, options_.dt_s); !checked)
      return fail(r.text + ": " + checked.error().message);
    loop_->post([this, r, loaded](SimLoop& loop) {
      auto adopted = replay_->system->adopt(std::move(*loaded), r.text);
      if (auto* e = adopted.if_error()) {
        refuse_file_request(*this, r, "rejected.LOAD", "LOAD: " + e->message);
        return;
      }
      const ReplayDone& o = *adopted;
      sync_tuning_in_force(loop, "replay file " + r.text + " at tick " + std::to_string(loop.world().tick));
      note_replay_mode(loop);
      request_state_publish();
      nlohmann::ordered_json j;
      j["tick"] = o.tick;
      j["bytes"] = o.bytes;
      j["path"] = r.text;
      j["data_dir"] = replay_->data_dir.path();
      if (!o.warning.empty()) j["warning"] = o.warning;  // absent when there is none
      j["history"] = history_json(replay_->system->history_info());
      reply_ok(r, static_cast<int64_t>(o.tick), j.dump(-1, ' ', false, nlohmann::json::error_handler_t::replace));
    });
  });
  if (!queued) {
    refuse_file_request(*this, r, "busy.file_worker", "LOAD: busy: " + std::to_string(FileWorker::kMaxQueued) + " file requests are already queued; retry later");
  }
}

bool Server::handle_replay_request(const tunesim::request_t& r) {
  using R = tunesim::request_t;
  if (r.kind < R::HISTORY || r.kind > R::LOAD) return false;
  if (r.kind == R::SAVE) {
    handle_save(r);
    return true;
  }
  if (r.kind == R::LOAD) {
    handle_load(r);
    return true;
  }
  loop_->post([this, r](SimLoop& loop) {
    ReplaySystem& rs = *replay_->system;
    Result<ReplayDone> result = error("unknown replay request kind");
    switch (r.kind) {
      case R::HISTORY: {
        const HistoryInfo h = rs.history_info();
        reply_ok(r, static_cast<int64_t>(loop.world().tick), history_json(h).dump(-1, ' ', false, nlohmann::json::error_handler_t::replace));
        return;
      }
      case R::SNAPSHOT: result = rs.snapshot_now(); break;
      case R::REVERT: result = rs.revert(static_cast<uint64_t>(r.tick)); break;
      case R::REPLAY: {
        std::optional<uint64_t> from, to;
        if (r.from_tick >= 0) from = static_cast<uint64_t>(r.from_tick);
        if (r.to_tick >= 0) to = static_cast<uint64_t>(r.to_tick);
        result = rs.replay(from, to);
        if (result) loop.play();
        break;
      }
      case R::TAKEOVER:
        result = rs.takeover();
        if (result) publish_sim_event(22, "TAKEOVER", static_cast<double>(loop.world().tick), "");
        break;
      case R::CLEAR_HISTORY: result = rs.clear_history(); break;
      default: break;
    }
    if (auto* e = result.if_error()) {
      ++stats_.rejected;
      reply_error(r, std::string(request_kind_name(r.kind)) + ": " + e->message);
      return;
    }
    const ReplayDone& o = *result;
    if (r.kind == R::REVERT || r.kind == R::REPLAY || r.kind == R::TAKEOVER)
      sync_tuning_in_force(loop, std::string(request_kind_name(r.kind)) + " to tick " + std::to_string(loop.world().tick));
    note_replay_mode(loop);
    request_state_publish();
    nlohmann::ordered_json j;
    j["tick"] = o.tick;
    if (!o.warning.empty()) j["warning"] = o.warning;
    // A revert keeps the pause state, like a seek in a player: say what happens next.
    j["paused"] = loop.paused();
    if (r.kind == R::REVERT)
      j["next"] = loop.paused() ? "paused at tick " + std::to_string(o.tick) + ": step or play replays the recorded inputs from here"
                                : "playing on from tick " + std::to_string(o.tick) +
                                      ", replaying the recorded inputs (pause first to inspect a tick; takeover to drive live)";
    j["history"] = history_json(rs.history_info());
    reply_ok(r, static_cast<int64_t>(o.tick), j.dump(-1, ' ', false, nlohmann::json::error_handler_t::replace));
  });
  return true;
}

// The mode the bus threads read (StatusReporter::replaying) changes before the reply goes out, not
// at the end of the update: a client that sends a retune as soon as TAKEOVER is answered must
// find the server live, not be refused as if it still replayed.
void Server::note_replay_mode(SimLoop& loop) { status_.note_update(loop.world().tick, replay_mode_on_sim_thread()); }

int8_t Server::replay_mode_on_sim_thread() const {
  if (!replay_ || !replay_->system) return 0;
  return static_cast<int8_t>(replay_->system->mode());
}

std::string Server::replay_summary_json() const {
  if (!replay_ || !replay_->system) return "{}";
  return history_json(replay_->system->history_info()).dump(-1, ' ', false, nlohmann::json::error_handler_t::replace);
}

void Server::stop_replay() {
  if (replay_) replay_->worker.stop();
  if (replay_ && replay_->system) replay_->system->flush_journal();
}


}  // namespace tunesim::app
