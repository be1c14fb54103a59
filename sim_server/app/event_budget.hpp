#pragma once
// Keeps the EVENTS channel under a message rate whatever the car does: a token bucket of
// messages (rate_hz sustained, burst deep) on the publishing side. A tick whose events find no
// token waits, and its events go out with the next message (each then names its own tick in
// `text`, e.g. {"tick":1234}); at most max_held events wait, later ones are dropped and counted.
// Wall time decides only when a message leaves; the sim and its recording never see it.
#include <cstddef>
#include <cstdint>
#include <optional>

#include <tunesim/events_t.hpp>

namespace tunesim::app {

class EventBudget {
 public:
  explicit EventBudget(double rate_hz = 100, double burst = 10, size_t max_held = 1000);
  // Sim thread. The message to publish now (held events first), or nothing (ev is held).
  std::optional<tunesim::events_t> offer(tunesim::events_t&& ev, int64_t now_ns);
  // Sim thread, every update: the held events once a token is back.
  std::optional<tunesim::events_t> flush(int64_t now_ns);
  // Events dropped because max_held were already waiting (since the last call).
  int64_t take_dropped();
  size_t held() const { return held_.events.size(); }

 private:
  bool take_token(int64_t now_ns);
  void hold(tunesim::events_t&& ev);

  double rate_hz_, burst_;
  size_t max_held_;
  double tokens_;
  int64_t last_ns_ = 0;
  tunesim::events_t held_{};  // tick / sim_time_s of the newest held tick
  int64_t dropped_ = 0;
};

}  // namespace tunesim::app
