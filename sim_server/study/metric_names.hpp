#pragma once
// Every metric a manoeuvre may ask for: name (its unit is the suffix) and what it measures.
// The loader checks names against this list; metrics.cpp computes each of them.
#include <array>
#include <string_view>

namespace tunesim {

struct MetricInfo {
  std::string_view name;
  std::string_view meaning;
};

inline constexpr std::array<MetricInfo, 37> kMetricInfos{{
    {"sit_height_error_m", "mean suspension length over the final window minus grounded_length_m"},
    {"settle_time_s", "first to last tick the body height is outside measure.band_m of its final value"},
    {"overshoot_m", "how far the body height falls below its final value after a drop"},
    {"overshoot_fraction", "overshoot_m over the initial height above the final value"},
    {"max_compression_fraction", "largest (max_length - L) / (max_length - min_length) of any wheel; > 1 past the bump stop"},
    {"airborne_time_front_left_s", "time the front left wheel is off the ground"},
    {"airborne_time_front_right_s", "time the front right wheel is off the ground"},
    {"airborne_time_rear_left_s", "time the rear left wheel is off the ground"},
    {"airborne_time_rear_right_s", "time the rear right wheel is off the ground"},
    {"airborne_front_left_fraction", "share of ticks the front left wheel is off the ground"},
    {"airborne_front_right_fraction", "share of ticks the front right wheel is off the ground"},
    {"airborne_rear_left_fraction", "share of ticks the rear left wheel is off the ground"},
    {"airborne_rear_right_fraction", "share of ticks the rear right wheel is off the ground"},
    {"airborne_worst_wheel_fraction", "the largest of the four airborne fractions"},
    {"peak_vertical_accel_m_per_s2", "largest |vertical acceleration| of the centre of mass"},
    {"grip_losses_count", "times a wheel started sliding (GripLost events)"},
    {"sliding_fraction", "share of ticks at least one wheel slides (friction circle)"},
    {"min_normal_force_n", "smallest normal force of any wheel"},
    {"time_0_100_s", "time until the forward speed reaches measure.target_speed_m_per_s (NaN if never)"},
    {"max_pitch_rad", "largest |pitch| of the body"},
    {"max_roll_rad", "largest |roll| of the body"},
    {"wheelspin_time_s", "time a rear wheel's slip ratio exceeds measure.wheelspin_slip_ratio"},
    {"max_slip_ratio", "largest slip ratio of any wheel"},
    {"stopping_distance_m", "distance driven until the run stopped"},
    {"stopping_time_s", "time until the run stopped"},
    {"mean_deceleration_m_per_s2", "(start speed - end speed) / stopping_time_s"},
    {"lockup_time_s", "time a wheel's slip ratio is below measure.lockup_slip_ratio"},
    {"yaw_rate_rise_time_s", "10 % to 90 % of the steady yaw rate after measure.step_s"},
    {"yaw_rate_overshoot_fraction", "(peak yaw rate - steady yaw rate) / steady yaw rate after the step"},
    {"steady_yaw_rate_rad_per_s", "mean yaw rate over the final window"},
    {"lap_time_s", "time until the path follower completed a lap (NaN if never)"},
    {"clamp_hit_ticks", "ticks a runtime damper clamp bound"},
    {"max_contact_iterations", "most Newton iterations of one wheel's contact search in a tick"},
    {"contact_failures_count", "contact searches that did not converge"},
    {"min_speed_m_per_s", "lowest forward speed"},
    {"max_speed_m_per_s", "highest forward speed"},
    {"duration_s", "simulated time of the run"},
}};

inline bool is_metric_name(std::string_view name) {
  for (const MetricInfo& m : kMetricInfos)
    if (m.name == name) return true;
  return false;
}

}  // namespace tunesim
