// REQUEST handling of the clock, car and tuning kinds (replay kinds: replay_requests.cpp).
// Runs on the bus thread: validated requests become commands posted to the sim thread, which
// replies once the request took effect.
#include <nlohmann/json.hpp>

#include "sim_server/app/log.hpp"
#include "sim_server/app/message_validation.hpp"
#include "sim_server/app/server.hpp"
#include "sim_server/transport/lcm_codec.hpp"

namespace tunesim::app {

namespace {
std::string paused_json(bool paused) {
  nlohmann::ordered_json j;
  j["paused"] = paused;
  return j.dump(-1, ' ', false, nlohmann::json::error_handler_t::replace);
}
}  // namespace

void Server::handle_request(const tunesim::request_t& r) {
  using R = tunesim::request_t;
  switch (r.kind) {
    case R::PAUSE:
      loop_->post([this, r](SimLoop& loop) {
        loop.pause();
        request_state_publish();
        at_end_of_update([this, r](const SimLoop& l) {
          reply_ok(r, static_cast<int64_t>(l.world().tick), paused_json(true));
        });
      });
      return;
    case R::PLAY:
      loop_->post([this, r](SimLoop& loop) {
        loop.play();
        at_end_of_update([this, r](const SimLoop& l) {
          reply_ok(r, static_cast<int64_t>(l.world().tick), paused_json(false));
        });
      });
      return;
    case R::STEP:
      handle_step(r);
      return;
    case R::SET_RUN_MODE:
      loop_->post([this, r](SimLoop& loop) {
        const RunMode mode = static_cast<RunMode>(r.mode);
        loop.set_run_mode(mode, r.factor);
        nlohmann::ordered_json j;
        j["mode"] = to_string(mode);
        j["factor"] = loop.speed_factor();
        reply_ok(r, static_cast<int64_t>(loop.world().tick), j.dump(-1, ' ', false, nlohmann::json::error_handler_t::replace));
      });
      return;
    case R::RESET_CAR:
      // Through the input system, so history records it like any other input event.
      loop_->post([this, r](SimLoop& loop) {
        if (loop.live_inputs().events.size() >= kMaxEventsPerTick) {
          reply_error(r, "request_t.kind = RESET_CAR: " + std::to_string(kMaxEventsPerTick) +
                             " events already wait for the next tick (the most one tick takes); step or play first");
          return;
        }
        loop.live_inputs().events.push_back(InputEvent::ResetCar);
        when_applied(loop, [this, r](uint64_t tick) {
          nlohmann::ordered_json j;
          j["applied_tick"] = tick;
          reply_ok(r, static_cast<int64_t>(tick), j.dump(-1, ' ', false, nlohmann::json::error_handler_t::replace));
        });
      });
      return;
    case R::GET_TUNING:
      reply_ok(r, static_cast<int64_t>(status_.tick()), tuning_.get_json());
      return;
    case R::SET_TUNING:
    case R::SET_TUNING_VALUES:
      handle_tuning_request(r);
      return;
    case R::RUN_MANOEUVRE:
      handle_manoeuvre_request(r);
      return;
    case R::GET_STATUS:
      // Taken on the sim thread, so every field describes the same tick.
      loop_->post([this, r](SimLoop& loop) {
        take_status(loop, false);
        const tunesim::status_t s = status_.latest();
        reply_ok(r, s.tick, status_json(s));
      });
      return;
    default:
      if (handle_replay_request(r)) return;
      reply_error(r, std::string("request_t.kind = ") + std::to_string(r.kind) + " (" + request_kind_name(r.kind) +
                         ") is not handled by this server");
  }
}

void Server::handle_step(const tunesim::request_t& r) {
  loop_->post([this, r](SimLoop& loop) {
    PendingStep p;
    p.request = r;
    p.count = static_cast<uint64_t>(r.count);
    loop.step(p.count);  // pauses first when playing
    pending_steps_.push_back(std::move(p));
  });
}

void Server::answer_finished_steps(const SimLoop& loop) {
  if (pending_steps_.empty()) return;
  const uint64_t tick = loop.world().tick;
  const bool idle = loop.paused() && loop.steps_pending() == 0;
  std::vector<PendingStep> still;
  uint64_t queued = 0;  // steps of earlier pending requests not yet done
  for (auto& p : pending_steps_) {
    if (!p.anchored) {
      // Steps run after any tick that was already due when the command ran.
      p.from_tick = tick;
      p.target_tick = tick + queued + p.count;
      p.anchored = true;
    }
    queued = p.target_tick > tick ? p.target_tick - tick : 0;
    if (tick >= p.target_tick || idle) {
      nlohmann::ordered_json j;
      j["from_tick"] = p.from_tick;
      j["to_tick"] = tick;
      j["count"] = tick - p.from_tick;
      reply_ok(p.request, static_cast<int64_t>(tick), j.dump(-1, ' ', false, nlohmann::json::error_handler_t::replace));
    } else {
      still.push_back(std::move(p));
    }
  }
  pending_steps_.swap(still);
}

void Server::handle_tuning_request(const tunesim::request_t& r) {
  // A replay owns the physics: a retune now would be overridden, so it is refused before it
  // becomes the latest tuning (and again on the sim thread, where the mode is exact).
  if (replaying_now()) return refuse_while_replaying(r);
  const std::string source = "client " + r.client_id + " request " + std::to_string(r.request_id);
  auto accepted = r.kind == tunesim::request_t::SET_TUNING ? tuning_.accept_toml(r.text, source)
                                                           : tuning_.accept_assignments(r.text, source);
  if (auto* e = accepted.if_error()) {
    ++stats_.rejected;
    reply_error(r, e->message);
    return;
  }
  TuningChange change = std::move(*accepted);
  log_info("tuning revision " + std::to_string(change.revision) + " accepted from " + source);
  loop_->post([this, r, change = std::move(change)](SimLoop& loop) {
    if (replay_mode_on_sim_thread() == 2) {
      sync_tuning_in_force(loop, "replay in force at tick " + std::to_string(loop.world().tick));
      return refuse_while_replaying(r);
    }
    loop.live_inputs().tuning = change.physics;
    when_applied(loop, [this, r, revision = change.revision, warnings = change.warnings](uint64_t tick) {
      tuning_.mark_applied(revision, static_cast<int64_t>(tick));
      publish_tuning();
      nlohmann::ordered_json j;
      j["revision"] = revision;
      j["applied_tick"] = tick;
      j["warnings"] = warnings;
      reply_ok(r, static_cast<int64_t>(tick), j.dump(-1, ' ', false, nlohmann::json::error_handler_t::replace));
      request_state_publish();  // STATE carries the tuning revision: a paused client sees it
    });
  });
}

void Server::refuse_while_replaying(const tunesim::request_t& r) {
  ++stats_.rejected;
  stats_.reasons.add(std::string("replaying.") + request_kind_name(r.kind));
  reply(r, false, kNotAppliedWhileReplaying, static_cast<int64_t>(status_.tick()), R"({"applied": false, "reason": "replaying"})");
}

}  // namespace tunesim::app
