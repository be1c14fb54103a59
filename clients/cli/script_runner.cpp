#include "clients/cli/script_runner.hpp"

#include <chrono>
#include <cstdio>
#include <filesystem>
#include <iostream>
#include <thread>

#include "clients/cli/duration_text.hpp"
#include "clients/cli/output.hpp"
#include "clients/cli/signals.hpp"
#include "clients/cli/state_view.hpp"

#include "sim_server/config/data_path.hpp"
#include "sim_server/config/track_file.hpp"
#include "sim_server/driver/path_follower.hpp"


namespace tunesim::cli {

std::string resolve_data_path(const std::string& path, const std::string& script_dir) {
  namespace fs = std::filesystem;
  if (fs::path(path).is_absolute() || fs::exists(path)) return path;
  if (fs::path p = fs::path(script_dir) / path; fs::exists(p)) return p.string();
  // Scripts live in clients/scripts: data/ is two levels up.
  fs::path up = fs::path(script_dir) / ".." / ".." / path;
  if (fs::exists(up)) return up.lexically_normal().string();
  // data/...: the programs' default data (sim_server/config/data_path.hpp).
  if (path.rfind("data/", 0) == 0) return default_data_path(path.substr(5));
  return path;
}

namespace {

LapSample lap_sample(const tunesim::state_t& s) {
  LapSample l;
  l.tick = s.tick;
  l.sim_time_s = s.sim_time_s;
  l.speed_m_per_s = s.speed_m_per_s;
  l.gear = s.gear;
  for (int w = 0; w < 4; ++w) {
    l.compression[w] = s.wheels[w].suspension_compression;
    l.airborne[w] = s.wheels[w].airborne;
    l.sliding[w] = s.wheels[w].sliding;
  }
  l.blocker_hits = s.blocker_hits;
  l.damper_clamp_hits = s.damper_clamp_hits;
  return l;
}

class Runner {
 public:
  Runner(const Script& script, Client& client, const ScriptRunOptions& opts)
      : script_(script), client_(client), opts_(opts) {}

  ScriptRunResult run() {
    track_path_ = opts_.track_override.empty() ? "data/tracks/gym.toml" : opts_.track_override;
    auto first = client_.wait_state(-1, client_.options().timeout_s);
    if (!first) {
      result_.error = script_.origin + ": timeout: no STATE on " + client_.channel(channels::kState) + " within " +
                      decimal_text(client_.options().timeout_s) + " s; is tunesim-server running?";
      if (const std::string why = client_.auth_error(); !why.empty()) result_.error = script_.origin + ": " + why;
      result_.exit_code = kExitTimeout;
      return result_;
    }
    result_.origin_tick = first->tick;
    for (const ScriptStep& step : script_.steps) {
      if (stop_requested()) {
        fail(step, "interrupted", kExitFailed);
        break;
      }
      if (!run_step(step)) break;
    }
    if (result_.error.empty()) result_.ok = true;
    if (auto s = client_.latest_state()) result_.end_tick = s->tick;
    return result_;
  }

 private:
  std::string where(const ScriptStep& step) const { return script_.origin + ":" + std::to_string(step.line); }

  bool fail(const ScriptStep& step, const std::string& what, int code) {
    result_.error = where(step) + ": " + what;
    result_.exit_code = code;
    record(step, {{"ok", false}, {"error", what}});
    return false;
  }

  void record(const ScriptStep& step, nlohmann::json j) {
    j["line"] = step.line;
    if (step.at_tick) j["at"] = *step.at_tick;
    if (!j.contains("ok")) j["ok"] = true;
    if (auto s = client_.latest_state()) j["state_tick"] = s->tick;
    result_.steps.push_back(j);
  }

  void echo(const std::string& text) {
    if (opts_.echo) {
      auto s = client_.latest_state();
      std::printf("[tick %8lld] %s\n", s ? static_cast<long long>(s->tick) : -1LL, text.c_str());
      std::fflush(stdout);
    }
  }

  // Waits until STATE shows tick >= target; fails if the tick stops advancing for --timeout.
  bool wait_for_tick(const ScriptStep& step, int64_t target, std::optional<double> total_timeout_s) {
    const double stall_s = client_.options().timeout_s;
    auto start = std::chrono::steady_clock::now();
    auto last_progress = start;
    int64_t last_tick = -1;
    while (true) {
      auto s = client_.wait_state(last_tick, 0.05);
      auto now = std::chrono::steady_clock::now();
      if (s) {
        if (s->tick >= target) return true;
        if (s->tick != last_tick) last_progress = now;
        last_tick = s->tick;
      }
      if (stop_requested()) return fail(step, "interrupted", kExitFailed);
      if (std::chrono::duration<double>(now - last_progress).count() > stall_s) {
        auto latest = client_.latest_state();
        std::string why = latest && latest->paused ? " (the server is paused)" : "";
        return fail(step, "timeout: tick stopped at " + std::to_string(last_tick) + " waiting for tick " +
                              std::to_string(target) + why,
                    kExitTimeout);
      }
      if (total_timeout_s && std::chrono::duration<double>(now - start).count() > *total_timeout_s)
        return fail(step, "timeout: tick " + std::to_string(target) + " not reached within " +
                              decimal_text(*total_timeout_s) + " s (at " + std::to_string(last_tick) + ")",
                    kExitTimeout);
    }
  }

  bool run_step(const ScriptStep& step) {
    if (step.at_tick && !wait_for_tick(step, result_.origin_tick + *step.at_tick, std::nullopt)) return false;
    switch (step.kind) {
      case StepKind::Track:
        track_path_ = opts_.track_override.empty() ? step.text : opts_.track_override;
        record(step, {{"step", "track"}, {"path", track_path_}});
        return true;
      case StepKind::Print:
        if (opts_.echo) std::printf("%s\n", step.text.c_str());
        record(step, {{"step", "print"}, {"text", step.text}});
        return true;
      case StepKind::Input:
      case StepKind::Event: {
        auto ack = client_.send_input(step.input, true);
        if (!ack) return fail(step, ack.error().message, kExitTimeout);
        if (!ack->ok) return fail(step, "input rejected: " + ack->error, kExitFailed);
        echo("input applied at tick " + std::to_string(ack->applied_tick));
        record(step, {{"step", step.kind == StepKind::Input ? "input" : "event"},
                      {"seq", ack->seq},
                      {"applied_tick", ack->applied_tick},
                      {"attempts", ack->attempts}});
        return true;
      }
      case StepKind::Request: {
        std::string name;
        for (const std::string& w : step.request_words) name += (name.empty() ? "" : " ") + w;
        auto reply = client_.request(step.request);
        if (!reply) return fail(step, reply.error().message, kExitTimeout);
        nlohmann::json j = reply_to_json(name, *reply);
        j["step"] = "request";
        if (!reply->ok) {
          result_.steps.push_back(j);
          return fail(step, "request " + name + ": server error: " + reply->error, kExitFailed);
        }
        echo("request " + name + ": ok (tick " + std::to_string(reply->tick) + ")");
        record(step, j);
        return true;
      }
      case StepKind::WaitTicks: {
        auto s = client_.latest_state();
        int64_t from = s ? s->tick : result_.origin_tick;
        if (!wait_for_tick(step, from + step.ticks, step.timeout_s)) return false;
        record(step, {{"step", "wait ticks"}, {"ticks", step.ticks}, {"from_tick", from}});
        return true;
      }
      case StepKind::WaitSeconds: {
        auto end = std::chrono::steady_clock::now() + std::chrono::duration<double>(step.seconds);
        while (std::chrono::steady_clock::now() < end && !stop_requested())
          std::this_thread::sleep_for(std::chrono::milliseconds(10));
        record(step, {{"step", "wait seconds"}, {"seconds", step.seconds}});
        return true;
      }
      case StepKind::Expect: {
        if (!client_.wait_state(-1, client_.options().timeout_s))
          return fail(step, "timeout: no STATE for expect", kExitTimeout);
        const auto m = client_.latest_state_message();
        const tunesim::state_t* s = &m->state;
        auto v = json_path_number(message_to_json(m->encoded), step.text);
        if (!v) return fail(step, v.error().message, kExitFailed);
        bool pass = compare(*v, step.op, step.value);
        char buf[256];
        std::snprintf(buf, sizeof buf, "expect %s %s %g: %s = %.9g at tick %lld", step.text.c_str(),
                      to_string(step.op), step.value, step.text.c_str(), *v, static_cast<long long>(s->tick));
        if (!pass) return fail(step, std::string(buf) + " FAILED", kExitFailed);
        echo(std::string(buf) + " ok");
        record(step, {{"step", "expect"}, {"field", step.text}, {"value", *v}, {"tick", s->tick}});
        return true;
      }
      case StepKind::Summary: {
        if (!last_summary_) return fail(step, "summary: no drive step ran before it", kExitFailed);
        if (opts_.echo) std::printf("%s", last_summary_->to_text().c_str());
        record(step, {{"step", "summary"}});
        return true;
      }
      case StepKind::DriveLap:
      case StepKind::DriveTicks:
        return drive(step);
    }
    return true;
  }

  bool drive(const ScriptStep& step) {
    if (!track_ || loaded_track_path_ != track_path_) {
      std::string path = resolve_data_path(track_path_, opts_.script_dir);
      auto loaded = load_track_file(path);
      if (auto* e = loaded.if_error()) return fail(step, "track: " + e->message, kExitFailed);
      track_ = std::make_unique<Track>(std::move(*loaded));
      follower_ = std::make_unique<PathFollower>(*track_);
      loaded_track_path_ = track_path_;
    }
    const bool lap = step.kind == StepKind::DriveLap;
    const double total_timeout_s = step.timeout_s.value_or(opts_.drive_timeout_s);
    const double stall_s = client_.options().timeout_s;
    LapSummary summary;
    summary.set_lap(lap);
    client_.take_events();
    client_.set_state_queue(true);
    auto start = std::chrono::steady_clock::now();
    auto last_state = start;
    std::optional<double> progress_base;
    int64_t start_tick = -1;
    int64_t inputs_sent = 0;
    bool done = false;
    std::string error;
    int code = kExitOk;
    echo(lap ? "drive lap on " + loaded_track_path_ : "drive ticks " + std::to_string(step.ticks));
    while (!done) {
      auto s = client_.pop_state(0.05);
      auto now = std::chrono::steady_clock::now();
      for (const tunesim::events_t& ev : client_.take_events())
        for (const tunesim::event_t& e : ev.events) summary.add_event(e.name);
      if (stop_requested()) {
        error = "interrupted";
        code = kExitFailed;
        break;
      }
      if (std::chrono::duration<double>(now - start).count() > total_timeout_s) {
        error = "timeout: drive did not finish within " + decimal_text(total_timeout_s) + " s";
        code = kExitTimeout;
        break;
      }
      if (!s) {
        if (std::chrono::duration<double>(now - last_state).count() > stall_s) {
          auto latest = client_.latest_state();
          error = std::string("timeout: no STATE for ") + decimal_text(stall_s) + " s while driving" +
                  (latest && latest->paused ? " (the server is paused)" : "");
          code = kExitTimeout;
          break;
        }
        continue;
      }
      last_state = now;
      if (start_tick < 0) start_tick = s->tick;
      CarState car;
      car.chassis.position_m = Vec3(s->position_m[0], s->position_m[1], s->position_m[2]);
      car.chassis.orientation =
          Quat(s->orientation_wxyz[0], s->orientation_wxyz[1], s->orientation_wxyz[2], s->orientation_wxyz[3]);
      car.chassis.velocity_m_per_s = Vec3(s->velocity_m_per_s[0], s->velocity_m_per_s[1], s->velocity_m_per_s[2]);
      InputValues v = follower_->drive(observe(car));
      if (!progress_base) progress_base = follower_->progress_m();
      double driven_m = follower_->progress_m() - *progress_base;
      summary.add(lap_sample(*s));
      summary.set_distance_m(driven_m);
      if (lap && driven_m >= track_->length_m()) {
        summary.set_completed(true);
        done = true;
        break;
      }
      if (!lap && s->tick - start_tick >= step.ticks) {
        summary.set_completed(true);
        done = true;
        break;
      }
      InputSpec in;
      in.throttle = v.throttle;
      in.brake = v.brake;
      in.steer = v.steer;
      in.handbrake = v.handbrake;
      auto sent = client_.send_input(in, false);
      if (!sent) {
        error = sent.error().message;
        code = kExitTransport;
        break;
      }
      ++inputs_sent;
    }
    client_.set_state_queue(false);
    // Lift off and brake so the car does not keep the last throttle.
    InputSpec release;
    release.throttle = 0;
    release.brake = 1;
    release.steer = 0;
    release.handbrake = 0;
    // Best effort: the drive's own outcome is what the step reports.
    (void)client_.send_input(release, true);
    last_summary_ = summary;
    nlohmann::json sj = summary.to_json();
    sj["track"] = loaded_track_path_;
    sj["track_length_m"] = track_->length_m();
    sj["inputs_sent"] = inputs_sent;
    result_.summaries.push_back(sj);
    if (!done) return fail(step, error.empty() ? "drive failed" : error, code == kExitOk ? kExitFailed : code);
    echo(lap ? "lap completed" : "drive finished");
    record(step, {{"step", lap ? "drive lap" : "drive ticks"}, {"summary", sj}});
    return true;
  }

  const Script& script_;
  Client& client_;
  const ScriptRunOptions& opts_;
  ScriptRunResult result_;
  std::string track_path_;
  std::string loaded_track_path_;
  std::optional<LapSummary> last_summary_;
  std::unique_ptr<Track> track_;
  std::unique_ptr<PathFollower> follower_;
};

}  // namespace

ScriptRunResult run_script(const Script& script, Client& client, const ScriptRunOptions& opts) {
  return Runner(script, client, opts).run();
}

}  // namespace tunesim::cli
