#include "sim_server/study/metrics.hpp"

#include <algorithm>
#include <cassert>
#include <cmath>
#include <limits>

namespace tunesim {
namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

struct View {
  const Manoeuvre& m;
  const Trace& tr;
  const PhysicsParams& p;
  double end_s() const { return tr.samples.empty() ? 0 : tr.samples.back().t_s; }
  bool in_window(const TraceSample& s) const { return s.t_s > m.measure.from_s; }
  bool in_final(const TraceSample& s) const { return s.t_s > end_s() - m.measure.final_window_s; }
  size_t window_count() const {
    size_t n = 0;
    for (const auto& s : tr.samples) n += in_window(s);
    return n;
  }
  template <class F>
  double max_over_window(F f, double none = kNaN) const {
    double best = -std::numeric_limits<double>::infinity();
    for (const auto& s : tr.samples)
      if (in_window(s)) best = std::max(best, f(s));
    return std::isinf(best) ? none : best;
  }
  template <class F>
  double final_mean(F f) const {
    double sum = 0;
    size_t n = 0;
    for (const auto& s : tr.samples)
      if (in_final(s)) sum += f(s), ++n;
    return n ? sum / static_cast<double>(n) : kNaN;
  }
  double final_height() const { return final_mean([](const TraceSample& s) { return s.height_m; }); }
  double airborne_ticks(int wheel) const {
    double n = 0;
    for (const auto& s : tr.samples) n += in_window(s) && !s.in_contact[wheel];
    return n;
  }
  double airborne_fraction(int wheel) const {
    const size_t n = window_count();
    return n ? airborne_ticks(wheel) / static_cast<double>(n) : kNaN;
  }
  double first_time(bool (*pred)(const TraceSample&, double), double arg) const {
    for (const auto& s : tr.samples)
      if (pred(s, arg)) return s.t_s;
    return kNaN;
  }
  // Ticks (as time) in the window for which pred holds.
  template <class F>
  double time_where(F pred) const {
    double n = 0;
    for (const auto& s : tr.samples) n += in_window(s) && pred(s);
    return n * tr.tick_dt_s;
  }
  double compression(const TraceSample& s, int i) const {
    const SuspensionParams& sp = p.suspension;
    return (sp.max_length_m - s.suspension_length_m[i]) / (sp.max_length_m - sp.min_length_m);
  }
  double yaw_after_step(double& peak) const {
    peak = -std::numeric_limits<double>::infinity();
    const double steady = final_mean([](const TraceSample& s) { return s.yaw_rate_rad_per_s; });
    const double sign = steady < 0 ? -1 : 1;
    for (const auto& s : tr.samples)
      if (s.t_s > m.measure.step_s) peak = std::max(peak, sign * s.yaw_rate_rad_per_s);
    peak *= sign;
    return steady;
  }
};

}  // namespace

double compute_metric(const std::string& name, const Manoeuvre& m, const Trace& tr, const PhysicsParams& p) {
  const View v{m, tr, p};
  const double dt = tr.tick_dt_s;
  static const char* wheel_names[kWheelCount] = {"front_left", "front_right", "rear_left", "rear_right"};
  for (int i = 0; i < kWheelCount; ++i) {
    if (name == std::string("airborne_time_") + wheel_names[i] + "_s") return v.airborne_ticks(i) * dt;
    if (name == std::string("airborne_") + wheel_names[i] + "_fraction") return v.airborne_fraction(i);
  }
  if (name == "sit_height_error_m")
    return v.final_mean([](const TraceSample& s) {
             return (s.suspension_length_m[0] + s.suspension_length_m[1] + s.suspension_length_m[2] + s.suspension_length_m[3]) / 4;
           }) - p.suspension.grounded_length_m;
  if (name == "settle_time_s") {
    const double z = v.final_height();
    double first = kNaN, last = kNaN;
    if (m.measure.from_s <= 0 && std::abs(tr.start_height_m - z) > m.measure.band_m) first = 0;
    for (const auto& s : tr.samples) {
      if (!v.in_window(s) || std::abs(s.height_m - z) <= m.measure.band_m) continue;
      if (std::isnan(first)) first = s.t_s - dt;
      last = s.t_s;
    }
    return std::isnan(first) ? 0 : last - first;
  }
  if (name == "overshoot_m" || name == "overshoot_fraction") {
    const double z = v.final_height();
    double low = z;
    for (const auto& s : tr.samples) low = std::min(low, s.height_m);
    const double over = z - low;
    if (name == "overshoot_m") return over;
    const double drop = tr.start_height_m - z;
    return drop > 0 ? over / drop : kNaN;
  }
  if (name == "max_compression_fraction")
    return v.max_over_window([&](const TraceSample& s) {
      double c = v.compression(s, 0);
      for (int i = 1; i < kWheelCount; ++i) c = std::max(c, v.compression(s, i));
      return c;
    });
  if (name == "airborne_worst_wheel_fraction") {
    double worst = 0;
    for (int i = 0; i < kWheelCount; ++i) worst = std::max(worst, v.airborne_fraction(i));
    return worst;
  }
  if (name == "peak_vertical_accel_m_per_s2")
    return v.max_over_window([](const TraceSample& s) { return std::abs(s.vertical_accel_m_per_s2); });
  if (name == "grip_losses_count") {
    double n = 0;
    for (const auto& s : tr.samples) n += v.in_window(s) ? s.grip_losses : 0;
    return n;
  }
  if (name == "sliding_fraction") {
    const size_t n = v.window_count();
    const double t = v.time_where([](const TraceSample& s) { return s.sliding[0] || s.sliding[1] || s.sliding[2] || s.sliding[3]; });
    return n ? t / dt / static_cast<double>(n) : kNaN;
  }
  if (name == "min_normal_force_n")
    return -v.max_over_window([](const TraceSample& s) {
      return -std::min(std::min(s.normal_force_n[0], s.normal_force_n[1]), std::min(s.normal_force_n[2], s.normal_force_n[3]));
    });
  if (name == "time_0_100_s")
    return v.first_time([](const TraceSample& s, double target) { return s.speed_m_per_s >= target; }, m.measure.target_speed_m_per_s);
  if (name == "max_pitch_rad") return v.max_over_window([](const TraceSample& s) { return std::abs(s.pitch_rad); });
  if (name == "max_roll_rad") return v.max_over_window([](const TraceSample& s) { return std::abs(s.roll_rad); });
  if (name == "wheelspin_time_s") {
    const double th = m.measure.wheelspin_slip_ratio;
    return v.time_where([th](const TraceSample& s) { return s.slip_ratio[2] > th || s.slip_ratio[3] > th; });
  }
  if (name == "max_slip_ratio")
    return v.max_over_window([](const TraceSample& s) {
      return std::max(std::max(s.slip_ratio[0], s.slip_ratio[1]), std::max(s.slip_ratio[2], s.slip_ratio[3]));
    });
  if (name == "stopping_distance_m") return tr.samples.empty() ? 0 : tr.samples.back().distance_m;
  if (name == "stopping_time_s" || name == "duration_s") return v.end_s();
  if (name == "mean_deceleration_m_per_s2") {
    if (tr.samples.empty()) return kNaN;
    return (tr.start_speed_m_per_s - tr.samples.back().speed_m_per_s) / v.end_s();
  }
  if (name == "lockup_time_s") {
    const double th = m.measure.lockup_slip_ratio;
    return v.time_where([th](const TraceSample& s) {
      return s.slip_ratio[0] < th || s.slip_ratio[1] < th || s.slip_ratio[2] < th || s.slip_ratio[3] < th;
    });
  }
  if (name == "yaw_rate_rise_time_s") {
    double peak = 0;
    const double steady = v.yaw_after_step(peak);
    double t10 = kNaN, t90 = kNaN;
    for (const auto& s : tr.samples) {
      if (s.t_s <= m.measure.step_s) continue;
      const double f = s.yaw_rate_rad_per_s / steady;
      if (std::isnan(t10) && f >= 0.1) t10 = s.t_s;
      if (std::isnan(t90) && f >= 0.9) t90 = s.t_s;
    }
    return t90 - t10;
  }
  if (name == "yaw_rate_overshoot_fraction") {
    double peak = 0;
    const double steady = v.yaw_after_step(peak);
    return (peak - steady) / steady;
  }
  if (name == "steady_yaw_rate_rad_per_s") return v.final_mean([](const TraceSample& s) { return s.yaw_rate_rad_per_s; });
  if (name == "lap_time_s") return tr.lap_completed ? tr.lap_time_s : kNaN;
  if (name == "clamp_hit_ticks") return static_cast<double>(tr.damper_clamp_ticks);
  if (name == "max_contact_iterations")
    return v.max_over_window([](const TraceSample& s) { return static_cast<double>(s.max_newton_iterations); });
  if (name == "contact_failures_count") return tr.newton_failures;
  if (name == "min_speed_m_per_s") return -v.max_over_window([](const TraceSample& s) { return -s.speed_m_per_s; });
  if (name == "max_speed_m_per_s") return v.max_over_window([](const TraceSample& s) { return s.speed_m_per_s; });
  assert(false && "metric not in metric_names.hpp");
  return kNaN;
}

MetricValues compute_metrics(const Manoeuvre& m, const Trace& trace, const PhysicsParams& params) {
  MetricValues out;
  out.reserve(m.metrics.size());
  for (const std::string& name : m.metrics) out.emplace_back(name, compute_metric(name, m, trace, params));
  return out;
}

}  // namespace tunesim
