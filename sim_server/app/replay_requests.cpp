// Replay requests (HISTORY, SNAPSHOT, REVERT, REPLAY, TAKEOVER, CLEAR_HISTORY, SAVE, LOAD)
// wired to sim_server/replay's ReplaySystem (the SimLoop's TickHook) when it is part of the
// build (TUNESIM_HAVE_REPLAY); otherwise each gets a "not available in this build" error.
// Every ReplaySystem call runs on the sim thread, inside a posted command.
#include <nlohmann/json.hpp>

#include "sim_server/app/log.hpp"
#include "sim_server/app/message_validation.hpp"
#include "sim_server/app/server.hpp"

#if TUNESIM_HAVE_REPLAY
#include "sim_server/replay/replay_system.hpp"
#include "sim_server/replay/world_processors.hpp"
#endif

namespace tunesim::app {

#if TUNESIM_HAVE_REPLAY

struct ReplayBridge {
  SnapshotRegistry registry;
  std::unique_ptr<ReplaySystem> system;
};

namespace {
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
  j["snapshot_interval_ticks"] = h.snapshot_interval_ticks;
  j["snapshots_compared"] = h.snapshots_compared;
  j["journal_open"] = h.journal_open;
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

std::string Server::init_replay() {
  replay_ = std::make_shared<ReplayBridge>();
  register_world_processors(replay_->registry);
  ReplayConfig config;
  config.track_name = track_->description().name;
  config.track_toml = track_text_;
  config.journal_path = options_.journal_path;
  config.snapshot_interval_ticks = static_cast<uint32_t>(options_.snapshot_interval_ticks);
  if (!options_.inject_desync.empty()) {
    auto f = parse_fault_injection(options_.inject_desync, replay_->registry);
    if (auto* e = std::get_if<FaultInjectionError>(&f)) return "inject-desync = '" + options_.inject_desync + "': " + e->message;
    config.inject_desync = std::get<FaultInjection>(f);
  }
  if (auto e = validate_replay_config(config, replay_->registry); !e.empty()) return "replay: " + e;
  replay_->system = std::make_unique<ReplaySystem>(*loop_, replay_->registry, config);
  loop_->set_hook(replay_->system.get());
  replay_->system->set_desync_callback([this](const DesyncReport& d) {
    log_warn("replay desync: " + d.summary());
    publish_sim_event(20, "DESYNC", static_cast<double>(d.first_diverging_tick), desync_json(d));
    request_state_publish();
  });
  // The sim thread is not running yet: this thread owns the loop for now.
  if (options_.record) {
    const ReplayOutcome o = replay_->system->set_recording(true);
    if (!o.ok()) return "replay: " + o.error;
  }
  return "";
}

bool Server::handle_replay_request(const tunesim::request_t& r) {
  using R = tunesim::request_t;
  if (r.kind < R::HISTORY || r.kind > R::LOAD) return false;
  loop_->post([this, r](SimLoop& loop) {
    ReplaySystem& rs = *replay_->system;
    ReplayOutcome o;
    switch (r.kind) {
      case R::HISTORY: {
        const HistoryInfo h = rs.history_info();
        reply_ok(r, static_cast<int64_t>(loop.world().tick), history_json(h).dump(-1, ' ', false, nlohmann::json::error_handler_t::replace));
        return;
      }
      case R::SNAPSHOT: o = rs.snapshot_now(); break;
      case R::REVERT: o = rs.revert(static_cast<uint64_t>(r.tick)); break;
      case R::REPLAY: {
        std::optional<uint64_t> from, to;
        if (r.from_tick >= 0) from = static_cast<uint64_t>(r.from_tick);
        if (r.to_tick >= 0) to = static_cast<uint64_t>(r.to_tick);
        o = rs.replay(from, to);
        if (o.ok()) loop.play();
        break;
      }
      case R::TAKEOVER:
        o = rs.takeover();
        if (o.ok()) publish_sim_event(22, "TAKEOVER", static_cast<double>(loop.world().tick), "");
        break;
      case R::CLEAR_HISTORY: o = rs.clear_history(); break;
      case R::SAVE: o = rs.save(r.text); break;
      case R::LOAD: o = rs.load(r.text); break;
      default: break;
    }
    if (!o.ok()) {
      ++stats_.rejected;
      reply_error(r, std::string(request_kind_name(r.kind)) + ": " + o.error);
      return;
    }
    request_state_publish();
    nlohmann::ordered_json j;
    j["tick"] = o.tick;
    if (r.kind == R::SAVE || r.kind == R::LOAD) {
      j["bytes"] = o.bytes;
      j["path"] = r.text;
    }
    j["warning"] = o.warning;
    j["history"] = history_json(rs.history_info());
    reply_ok(r, static_cast<int64_t>(o.tick), j.dump(-1, ' ', false, nlohmann::json::error_handler_t::replace));
  });
  return true;
}

int8_t Server::replay_mode_on_sim_thread() const {
  if (!replay_ || !replay_->system) return 0;
  return static_cast<int8_t>(replay_->system->mode());
}

void Server::refresh_replay_json() {
  if (!replay_ || !replay_->system) return;
  loop_->post([this](SimLoop&) {
    std::string j = history_json(replay_->system->history_info()).dump(-1, ' ', false, nlohmann::json::error_handler_t::replace);
    std::lock_guard<std::mutex> lock(summary_mutex_);
    replay_json_ = std::move(j);
  });
}

void Server::stop_replay() {
  if (replay_ && replay_->system) replay_->system->flush_journal();
}

#else  // no replay system in this build

struct ReplayBridge {};

std::string Server::init_replay() {
  if (!options_.inject_desync.empty())
    return "inject-desync = '" + options_.inject_desync + "': replay is not available in this build";
  std::lock_guard<std::mutex> lock(summary_mutex_);
  replay_json_ = "{\"available\": false}";
  return "";
}

bool Server::handle_replay_request(const tunesim::request_t& r) {
  using R = tunesim::request_t;
  if (r.kind < R::HISTORY || r.kind > R::LOAD) return false;
  ++stats_.rejected;
  reply_error(r, std::string(request_kind_name(r.kind)) + ": not available in this build (no replay system)");
  return true;
}

int8_t Server::replay_mode_on_sim_thread() const { return 0; }
void Server::refresh_replay_json() {}
void Server::stop_replay() {}

#endif

}  // namespace tunesim::app
