// RUN_MANOEUVRE: runs a manoeuvre of data/manoeuvres for the tuning in force, on a copy of the
// world, without touching the live simulation. The sim thread only copies the world (a few KB,
// inside a posted command); loading the manoeuvre and its track and the whole run happen on a
// manoeuvre worker thread at nice +10, so ticks stay on time, and the worker replies with the
// metrics. At most 2 runs wait; more are answered "busy".
#include <condition_variable>
#include <deque>
#include <nlohmann/json.hpp>
#include <sys/resource.h>
#include <sys/syscall.h>
#include <thread>
#include <unistd.h>

#include "sim_server/app/log.hpp"
#include "sim_server/app/server.hpp"
#include "sim_server/config/data_path.hpp"
#include "sim_server/config/manoeuvre_file.hpp"
#include "sim_server/config/manoeuvre_setup.hpp"
#include "sim_server/study/metrics.hpp"
#include "sim_server/study/runner.hpp"


namespace tunesim::app {

struct ManoeuvreBridge {
  static constexpr size_t kMaxQueued = 2;
  std::mutex mutex;
  std::condition_variable cv;
  std::deque<std::function<void()>> jobs;
  bool stopping = false;
  std::atomic<bool> cancel{false};
  std::thread thread;

  bool submit(std::function<void()> job) {
    std::lock_guard<std::mutex> lock(mutex);
    if (stopping || jobs.size() >= kMaxQueued) return false;
    if (!thread.joinable()) thread = std::thread([this] { run(); });
    jobs.push_back(std::move(job));
    cv.notify_one();
    return true;
  }
  void stop() {
    {
      std::lock_guard<std::mutex> lock(mutex);
      stopping = true;
      jobs.clear();
    }
    cancel = true;  // the run under way stops within 1024 ticks
    cv.notify_all();
    if (thread.joinable()) thread.join();
  }
  void run() {
    // Below the sim thread: a run competes for the cores, never for the tick.
    setpriority(PRIO_PROCESS, static_cast<id_t>(syscall(SYS_gettid)), 10);
    std::unique_lock<std::mutex> lock(mutex);
    for (;;) {
      cv.wait(lock, [this] { return stopping || !jobs.empty(); });
      if (stopping) return;
      std::function<void()> job = std::move(jobs.front());
      jobs.pop_front();
      lock.unlock();
      job();
      lock.lock();
    }
  }
};

void Server::init_manoeuvres() { manoeuvres_ = std::make_shared<ManoeuvreBridge>(); }

void Server::handle_manoeuvre_request(const tunesim::request_t& r) {
  if (!is_manoeuvre_name(r.text)) {
    stats_.reasons.add("rejected.RUN_MANOEUVRE");
    ++stats_.rejected;
    reply_error(r, "request_t.text = \"" + r.text.substr(0, 64) +
                       "\" is not a manoeuvre name: 1..64 characters of [A-Za-z0-9_-], a file NAME.toml in " +
                       default_data_path("manoeuvres"));
    return;
  }
  loop_->post([this, r](SimLoop& loop) {
    auto world = std::make_shared<World>(loop.world());  // the copy the run starts from
    const bool queued = manoeuvres_->submit([this, r, world] {
      auto setup = load_manoeuvre_setup(r.text, default_data_path("manoeuvres"));
      if (auto* e = setup.if_error()) {
        stats_.reasons.add("rejected.RUN_MANOEUVRE");
        ++stats_.rejected;
        reply_error(r, "RUN_MANOEUVRE: " + e->message);
        return;
      }
      const ManoeuvreSetup& s = *setup;
      const Result<Trace> ran = run_manoeuvre(s.manoeuvre, s.track, world->params, &manoeuvres_->cancel);
      if (auto* e = ran.if_error()) {
        stats_.reasons.add("rejected.RUN_MANOEUVRE");
        ++stats_.rejected;
        reply_error(r, "RUN_MANOEUVRE: " + r.text + ": " + e->message);
        return;
      }
      const Trace& trace = *ran;
      nlohmann::ordered_json j;
      j["manoeuvre"] = s.manoeuvre.name;
      j["track"] = s.track.description().name;
      j["tuning_tick"] = world->tick;
      j["simulated_s"] = trace.samples.empty() ? 0.0 : trace.samples.back().t_s;
      j["metrics"] = nlohmann::ordered_json::object();
      for (const auto& [name, value] : compute_metrics(s.manoeuvre, trace, world->params))
        j["metrics"][name] = std::isfinite(value) ? nlohmann::ordered_json(value) : nlohmann::ordered_json();
      reply_ok(r, static_cast<int64_t>(world->tick), j.dump(-1, ' ', false, nlohmann::json::error_handler_t::replace));
    });
    if (!queued) {
      stats_.reasons.add("busy.RUN_MANOEUVRE");
      ++stats_.rejected;
      reply_error(r, "RUN_MANOEUVRE: busy: " + std::to_string(ManoeuvreBridge::kMaxQueued) +
                         " manoeuvre runs are already queued; retry later");
    }
  });
}

void Server::stop_manoeuvres() {
  if (manoeuvres_) manoeuvres_->stop();
}

}  // namespace tunesim::app
