#pragma once
// Statistics of a driven stretch (normally one lap) accumulated from the STATE samples a client
// receives, plus EVENTS counts. Fractions are over received samples (STATE rate, default 100 Hz).
#include <array>
#include <cstdint>
#include <map>
#include <string>

#include <nlohmann/json.hpp>

namespace tunesim::cli {

constexpr int kSummaryWheels = 4;  // 0 FL, 1 FR, 2 RL, 3 RR

// What the summary needs from one STATE.
struct LapSample {
  int64_t tick = 0;
  double sim_time_s = 0;
  double speed_m_per_s = 0;
  int32_t gear = 0;
  std::array<double, kSummaryWheels> compression{};  // 0 extended .. 1 bump stop
  std::array<bool, kSummaryWheels> airborne{};
  std::array<bool, kSummaryWheels> sliding{};
  int64_t blocker_hits = 0;       // counter since car reset
  int64_t damper_clamp_hits = 0;  // counter since car reset
};

class LapSummary {
 public:
  void add(const LapSample& s);
  void add_event(const std::string& name) { ++event_counts_[name]; }
  void set_distance_m(double d) { distance_m_ = d; }
  void set_completed(bool c) { completed_ = c; }
  // false for a fixed number of ticks ("drive ticks N"): the text then says "drive", not "lap".
  void set_lap(bool lap) { lap_ = lap; }

  int64_t samples() const { return samples_; }
  double lap_time_s() const { return samples_ ? last_.sim_time_s - first_.sim_time_s : 0; }
  int64_t ticks() const { return samples_ ? last_.tick - first_.tick : 0; }
  double max_speed_m_per_s() const { return max_speed_; }
  int64_t gear_shifts() const { return gear_shifts_; }
  double max_compression(int w) const { return max_compression_[w]; }
  double airborne_fraction(int w) const { return samples_ ? double(airborne_[w]) / double(samples_) : 0; }
  double sliding_fraction(int w) const { return samples_ ? double(sliding_[w]) / double(samples_) : 0; }

  nlohmann::ordered_json to_json() const;
  std::string to_text() const;  // a human-readable table

 private:
  int64_t samples_ = 0;
  LapSample first_, last_;
  double max_speed_ = 0;
  double speed_sum_ = 0;
  int64_t gear_shifts_ = 0;
  int32_t max_gear_ = 0;
  std::array<double, kSummaryWheels> max_compression_{};
  std::array<int64_t, kSummaryWheels> airborne_{};
  std::array<int64_t, kSummaryWheels> sliding_{};
  std::map<std::string, int64_t> event_counts_;
  double distance_m_ = 0;
  bool completed_ = false;
  bool lap_ = true;
};

}  // namespace tunesim::cli
