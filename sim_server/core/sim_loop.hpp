#pragma once
// The tick loop of the seed, as an ordered pipeline run by the one thread that owns the world:
//   time -> fixed-rate -> input -> replay hook -> gameplay/physics -> publish -> rate limiter.
// Other threads never touch the world: they post() commands, which the input system runs in
// arrival order at the start of the next update (whether paused or not). A command that queues a
// ResetCar event also puts the held input values to neutral (throttle, brake, steer, handbrake 0):
// reset means the car at rest with nobody pressing anything; values set by later commands stand.
#include <atomic>
#include <condition_variable>
#include <cstdint>
#include <deque>
#include <functional>
#include <mutex>
#include <optional>
#include <string_view>
#include <vector>

#include "msgs/run_modes.hpp"
#include "sim_server/core/clock.hpp"
#include "sim_server/physics/tick_inputs.hpp"
#include "sim_server/core/world.hpp"
#include "sim_server/physics/track.hpp"

namespace tunesim {

// Values and names are the wire's (MODE_* in msgs/request_t.lcm, msgs/run_modes.hpp).
enum class RunMode : uint8_t {
  RealTime = wire::request_t::MODE_REALTIME,     // one tick per dt of wall time
  Factor = wire::request_t::MODE_FACTOR,         // one tick per dt / speed_factor of wall time (0.25 = quarter speed)
  AsFastAsPossible = wire::request_t::MODE_MAX,  // no rate limit
};
const char* to_string(RunMode m);  // "realtime", "factor", "max"
std::optional<RunMode> run_mode_from_string(std::string_view name);

class SimLoop;

// The replay system plugs in here; core knows nothing about history or files.
class TickHook {
 public:
  virtual ~TickHook() = default;
  // Every update, whether a tick happens or not, after commands ran: may edit the live inputs
  // (e.g. clear events the replay owns) and record events that the next tick will apply.
  virtual void on_update(SimLoop& loop, TickInputs& live) {}
  // Just before a tick: record, or override the inputs from history.
  virtual void before_tick(SimLoop& loop, TickInputs& tick_inputs) {}
  // Just after a tick (world.tick is the tick just simulated): snapshot / compare.
  virtual void after_tick(SimLoop& loop, TickReport& report) {}
};

// Publishing (STATE, EVENTS) plugs in here.
class TickPublisher {
 public:
  virtual ~TickPublisher() = default;
  virtual void on_tick(const SimLoop& loop, const TickInputs& applied, const TickReport& report) {}
  virtual void on_update(const SimLoop& loop) {}
};

// Rate statistics for STATUS.
struct LoopStats {
  uint64_t ticks = 0;
  uint64_t updates = 0;
  uint64_t commands = 0;
  uint64_t deadline_resets = 0;  // fell so far behind that the schedule was re-anchored
  int64_t last_lateness_ns = 0;  // tick start minus its deadline (real-time / factor modes)
};

class SimLoop {
 public:
  using Command = std::function<void(SimLoop&)>;

  SimLoop(World world, const Track& track, Clock& clock);

  // Thread-safe. Runs cmd on the sim thread at the start of the next update (or a later one
  // when more than max_commands_per_update() wait: order is kept, the tick is never held up).
  void post(Command cmd);
  size_t queue_depth() const;
  // Bound on the commands one update runs, so a burst cannot stretch one tick (>= 1).
  static constexpr size_t kDefaultMaxCommandsPerUpdate = 512;
  void set_max_commands_per_update(size_t n) { max_commands_per_update_ = n < 1 ? 1 : n; }
  size_t max_commands_per_update() const { return max_commands_per_update_; }

  // Sim thread. One pass of the pipeline; returns the number of ticks simulated (0 or 1).
  int update();
  // Sim thread. Updates until stop is set; sleeps as the run mode says.
  void run(const std::atomic<bool>& stop);

  // --- for commands (sim thread only) ---
  void pause();
  void play();
  void step(uint64_t n);  // while paused, simulate n more ticks, as fast as possible
  void set_run_mode(RunMode mode, double speed_factor = 1.0);
  TickInputs& live_inputs() { return live_; }
  // Called with the tick that applied everything posted so far (acknowledgements).
  void after_next_tick(std::function<void(uint64_t tick)> fn) { on_next_tick_.push_back(std::move(fn)); }

  bool paused() const { return paused_; }
  uint64_t steps_pending() const { return steps_pending_; }
  RunMode run_mode() const { return mode_; }
  double speed_factor() const { return speed_factor_; }
  const World& world() const { return world_; }
  World& mutable_world() { return world_; }  // replay revert / load, sim thread only
  const Track& track() const { return track_; }
  const LoopStats& stats() const { return stats_; }
  Clock& clock() { return clock_; }
  // Wall time (ns) at which the next tick is due in the rate-limited modes.
  int64_t next_deadline_ns() const { return next_deadline_ns_; }

  void set_hook(TickHook* hook) { hook_ = hook; }
  void add_publisher(TickPublisher* p) { publishers_.push_back(p); }

 private:
  void drain_commands();
  // After a command: if it queued a ResetCar event, the held input values become neutral.
  void neutral_inputs_after_reset(size_t events_before);
  bool tick_due(int64_t now_ns);
  void reanchor(int64_t now_ns);
  int64_t tick_period_ns() const;

  World world_;
  const Track& track_;
  Clock& clock_;
  TickHook* hook_ = nullptr;
  std::vector<TickPublisher*> publishers_;

  mutable std::mutex queue_mutex_;
  std::condition_variable queue_cv_;
  std::deque<Command> queue_;
  std::vector<Command> draining_;
  size_t max_commands_per_update_ = kDefaultMaxCommandsPerUpdate;

  TickInputs live_;
  TickReport report_;
  std::vector<std::function<void(uint64_t)>> on_next_tick_;

  bool paused_ = false;
  uint64_t steps_pending_ = 0;
  RunMode mode_ = RunMode::RealTime;
  double speed_factor_ = 1.0;
  int64_t anchor_ns_ = 0;        // wall time of tick anchor_tick_
  uint64_t anchor_tick_ = 0;
  int64_t next_deadline_ns_ = 0;
  bool anchored_ = false;
  LoopStats stats_;
};

}  // namespace tunesim
