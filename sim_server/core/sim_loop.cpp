#include "sim_server/core/sim_loop.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>

#include "sim_server/core/world_step.hpp"

namespace tunesim {

namespace {
constexpr int64_t kMaxLatenessBeforeReanchorNs = 100'000'000;  // 100 ms behind: stop catching up
}

const char* to_string(RunMode m) { return msgs::run_mode_name(static_cast<int32_t>(m)).data(); }

std::optional<RunMode> run_mode_from_string(std::string_view name) {
  const auto mode = msgs::run_mode_from_name(name);
  if (!mode) return std::nullopt;
  return static_cast<RunMode>(*mode);
}

SimLoop::SimLoop(World world, const Track& track, Clock& clock)
    : world_(std::move(world)), track_(track), clock_(clock) {
  live_.values = world_.input;
}

void SimLoop::post(Command cmd) {
  {
    std::lock_guard<std::mutex> lock(queue_mutex_);
    queue_.push_back(std::move(cmd));
  }
  queue_cv_.notify_one();
}

size_t SimLoop::queue_depth() const {
  std::lock_guard<std::mutex> lock(queue_mutex_);
  return queue_.size();
}

void SimLoop::drain_commands() {
  {
    std::lock_guard<std::mutex> lock(queue_mutex_);
    if (queue_.empty()) return;
    const size_t n = std::min(queue_.size(), max_commands_per_update_);
    draining_.assign(std::make_move_iterator(queue_.begin()), std::make_move_iterator(queue_.begin() + static_cast<std::ptrdiff_t>(n)));
    queue_.erase(queue_.begin(), queue_.begin() + static_cast<std::ptrdiff_t>(n));
  }
  for (auto& cmd : draining_) {
    const size_t events_before = live_.events.size();
    cmd(*this);
    neutral_inputs_after_reset(events_before);
    ++stats_.commands;
  }
  draining_.clear();
}

void SimLoop::neutral_inputs_after_reset(size_t events_before) {
  // A reset queued by this command puts the held values to neutral; later commands may set them
  // again before the tick. The values a tick applies are recorded, so replay needs nothing more.
  for (size_t i = std::min(events_before, live_.events.size()); i < live_.events.size(); ++i) {
    if (live_.events[i] == InputEvent::ResetCar) {
      live_.values = InputValues{};
      return;
    }
  }
}

int64_t SimLoop::tick_period_ns() const {
  const double factor = mode_ == RunMode::Factor ? speed_factor_ : 1.0;
  return static_cast<int64_t>(std::llround(world_.params.tick_dt_s * 1e9 / factor));
}

void SimLoop::reanchor(int64_t now_ns) {
  anchor_ns_ = now_ns;
  anchor_tick_ = 0;
  next_deadline_ns_ = now_ns;
  anchored_ = true;
}

bool SimLoop::tick_due(int64_t now_ns) {
  if (paused_) {
    if (steps_pending_ == 0) return false;
    --steps_pending_;
    return true;
  }
  if (mode_ == RunMode::AsFastAsPossible) return true;
  if (!anchored_) reanchor(now_ns);
  if (now_ns < next_deadline_ns_) return false;
  stats_.last_lateness_ns = now_ns - next_deadline_ns_;
  if (stats_.last_lateness_ns > kMaxLatenessBeforeReanchorNs) {
    ++stats_.deadline_resets;
    reanchor(now_ns);
  }
  ++anchor_tick_;
  next_deadline_ns_ = anchor_ns_ + static_cast<int64_t>(anchor_tick_) * tick_period_ns();
  return true;
}

int SimLoop::update() {
  ++stats_.updates;
  const int64_t now = clock_.now_ns();  // time system
  const bool due = tick_due(now);       // fixed-rate system
  drain_commands();                     // input system: runs whether paused or not
  if (hook_) hook_->on_update(*this, live_);
  int ticks = 0;
  if (due) {
    TickInputs tick_inputs;
    tick_inputs.values = live_.values;
    tick_inputs.events.swap(live_.events);
    tick_inputs.tuning.swap(live_.tuning);
    live_.tuning.reset();
    if (hook_) hook_->before_tick(*this, tick_inputs);
    step_world(world_, track_, tick_inputs, report_);  // gameplay / physics
    if (hook_) hook_->after_tick(*this, report_);
    ++stats_.ticks;
    for (TickPublisher* p : publishers_) p->on_tick(*this, tick_inputs, report_);
    if (!on_next_tick_.empty()) {
      std::vector<std::function<void(uint64_t)>> acks;
      acks.swap(on_next_tick_);
      for (auto& fn : acks) fn(world_.tick);
    }
    ticks = 1;
  }
  for (TickPublisher* p : publishers_) p->on_update(*this);
  return ticks;
}

void SimLoop::run(const std::atomic<bool>& stop) {
  while (!stop.load(std::memory_order_relaxed)) {
    update();
    // Rate limiter.
    if (paused_ && steps_pending_ == 0) {
      std::unique_lock<std::mutex> lock(queue_mutex_);
      queue_cv_.wait_for(lock, std::chrono::milliseconds(2), [&] { return !queue_.empty(); });
      continue;
    }
    if (paused_ || mode_ == RunMode::AsFastAsPossible) continue;
    clock_.sleep_until_ns(next_deadline_ns_);
  }
}

void SimLoop::pause() { paused_ = true; }

void SimLoop::play() {
  paused_ = false;
  steps_pending_ = 0;
  anchored_ = false;
}

void SimLoop::step(uint64_t n) {
  paused_ = true;
  steps_pending_ += n;
}

void SimLoop::set_run_mode(RunMode mode, double speed_factor) {
  mode_ = mode;
  speed_factor_ = mode == RunMode::Factor ? speed_factor : 1.0;
  anchored_ = false;
}

}  // namespace tunesim
