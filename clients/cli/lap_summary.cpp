#include "clients/cli/lap_summary.hpp"

#include <algorithm>
#include <cstdio>

namespace tunesim::cli {
namespace {
const char* const kWheelNames[kSummaryWheels] = {"FL", "FR", "RL", "RR"};
}

void LapSummary::add(const LapSample& s) {
  if (samples_ == 0) {
    first_ = s;
    max_gear_ = s.gear;
    max_compression_ = s.compression;
  } else if (s.gear != last_.gear) {
    ++gear_shifts_;
  }
  ++samples_;
  max_speed_ = std::max(max_speed_, s.speed_m_per_s);
  speed_sum_ += s.speed_m_per_s;
  max_gear_ = std::max(max_gear_, s.gear);
  for (int w = 0; w < kSummaryWheels; ++w) {
    max_compression_[w] = std::max(max_compression_[w], s.compression[w]);
    airborne_[w] += s.airborne[w] ? 1 : 0;
    sliding_[w] += s.sliding[w] ? 1 : 0;
  }
  last_ = s;
}

nlohmann::ordered_json LapSummary::to_json() const {
  nlohmann::ordered_json j;
  j["kind"] = lap_ ? "lap" : "ticks";
  j["completed"] = completed_;
  j["lap_time_s"] = lap_time_s();
  j["ticks"] = ticks();
  j["start_tick"] = samples_ ? first_.tick : 0;
  j["end_tick"] = samples_ ? last_.tick : 0;
  j["distance_m"] = distance_m_;
  j["max_speed_m_per_s"] = max_speed_;
  j["mean_speed_m_per_s"] = samples_ ? speed_sum_ / double(samples_) : 0.0;
  j["gear_shifts"] = gear_shifts_;
  j["max_gear"] = max_gear_;
  j["blocker_hits"] = samples_ ? last_.blocker_hits - std::min(first_.blocker_hits, last_.blocker_hits) : 0;
  j["damper_clamp_hits"] =
      samples_ ? last_.damper_clamp_hits - std::min(first_.damper_clamp_hits, last_.damper_clamp_hits) : 0;
  nlohmann::ordered_json wheels = nlohmann::ordered_json::array();
  for (int w = 0; w < kSummaryWheels; ++w)
    wheels.push_back({{"wheel", kWheelNames[w]},
                      {"max_compression", max_compression_[w]},
                      {"airborne_fraction", airborne_fraction(w)},
                      {"sliding_fraction", sliding_fraction(w)}});
  j["wheels"] = wheels;
  j["events"] = event_counts_;
  j["state_samples"] = samples_;
  return j;
}

std::string LapSummary::to_text() const {
  char buf[256];
  std::string out;
  std::snprintf(buf, sizeof buf, "%s %s: %.3f s (%lld ticks, %.1f m)\n", lap_ ? "lap" : "drive",
                completed_ ? "completed" : "NOT completed",
                lap_time_s(), static_cast<long long>(ticks()), distance_m_);
  out += buf;
  std::snprintf(buf, sizeof buf, "speed: max %.2f m/s (%.1f km/h), mean %.2f m/s\n", max_speed_, max_speed_ * 3.6,
                samples_ ? speed_sum_ / double(samples_) : 0.0);
  out += buf;
  auto j = to_json();
  std::snprintf(buf, sizeof buf, "gear shifts: %lld (max gear %d), blocker hits: %lld, damper clamp hits: %lld\n",
                static_cast<long long>(gear_shifts_), max_gear_, static_cast<long long>(j["blocker_hits"].get<int64_t>()),
                static_cast<long long>(j["damper_clamp_hits"].get<int64_t>()));
  out += buf;
  out += "wheel  max compression  airborne  sliding\n";
  for (int w = 0; w < kSummaryWheels; ++w) {
    std::snprintf(buf, sizeof buf, "%-5s  %15.3f  %7.1f%%  %6.1f%%\n", kWheelNames[w], max_compression_[w],
                  100 * airborne_fraction(w), 100 * sliding_fraction(w));
    out += buf;
  }
  if (!event_counts_.empty()) {
    out += "events:";
    for (const auto& [name, n] : event_counts_) out += " " + name + "=" + std::to_string(n);
    out += "\n";
  }
  std::snprintf(buf, sizeof buf, "(%lld STATE samples)\n", static_cast<long long>(samples_));
  out += buf;
  return out;
}

}  // namespace tunesim::cli
