#include "clients/cli/state_view.hpp"

#include <cmath>
#include <cstdio>

#include "clients/cli/output.hpp"
#include "msgs/run_modes.hpp"

namespace tunesim::cli {

std::string state_panel(const tunesim::state_t& s) {
  static const char* const replay[] = {"live", "recording", "replaying"};
  static const char* const wheels[] = {"FL", "FR", "RL", "RR"};
  char buf[256];
  std::string out;
  std::snprintf(buf, sizeof buf, "tick %lld   t = %.3f s   %s   mode %s x%.2f   %s   tuning rev %lld\n",
                static_cast<long long>(s.tick), s.sim_time_s, s.paused ? "PAUSED" : "playing",
                msgs::run_mode_name(s.run_mode).data(), s.speed_factor,
                s.replay_mode >= 0 && s.replay_mode <= 2 ? replay[s.replay_mode] : "?",
                static_cast<long long>(s.tuning_revision));
  out += buf;
  std::snprintf(buf, sizeof buf, "speed %6.2f m/s (%6.1f km/h)  forward %6.2f m/s   gear %d%s  %5.0f rpm  %s\n",
                s.speed_m_per_s, s.speed_m_per_s * 3.6, s.forward_speed_m_per_s, s.gear,
                s.gear != s.target_gear ? (" -> " + std::to_string(s.target_gear)).c_str() : "", s.engine_rpm,
                s.auto_gearbox ? "auto" : "manual");
  out += buf;
  std::snprintf(buf, sizeof buf, "position (%8.2f, %8.2f, %6.3f) m   yaw %7.2f deg\n", s.position_m[0], s.position_m[1],
                s.position_m[2], s.yaw_rad * 180.0 / M_PI);
  out += buf;
  std::snprintf(buf, sizeof buf, "inputs: throttle %.2f  brake %.2f  steer %+.2f  handbrake %.2f\n", s.throttle,
                s.brake, s.steer, s.handbrake);
  out += buf;
  out += "wheel  length m  compr.  contact  sliding  normal N  slip ratio  slip angle\n";
  for (int w = 0; w < 4; ++w) {
    const tunesim::wheel_t& wh = s.wheels[w];
    std::snprintf(buf, sizeof buf, "%-5s  %8.3f  %6.3f  %-7s  %-7s  %8.0f  %10.3f  %7.2f deg\n", wheels[w],
                  wh.suspension_length_m, wh.suspension_compression, wh.in_contact ? "yes" : "AIR",
                  wh.sliding ? "SLIDE" : "-", wh.normal_force_n, wh.slip_ratio, wh.slip_angle_rad * 180.0 / M_PI);
    out += buf;
  }
  std::snprintf(buf, sizeof buf, "blocker hits %lld%s   damper clamp hits %lld\n",
                static_cast<long long>(s.blocker_hits), s.blocker_contact ? " (touching)" : "",
                static_cast<long long>(s.damper_clamp_hits));
  out += buf;
  return out;
}

Result<double> json_path_number(const nlohmann::ordered_json& root, const std::string& path) {
  auto fail = [&](const std::string& why, const std::string& range) {
    return Error{"field = '" + path + "'" + why, "field", path, range};
  };
  const nlohmann::ordered_json* j = &root;
  size_t i = 0;
  while (i < path.size()) {
    if (path[i] == '.') { ++i; continue; }
    if (path[i] == '[') {
      size_t close = path.find(']', i);
      if (close == std::string::npos) return fail(": missing ']'", "NAME, NAME[INDEX], NAME.NAME");
      size_t idx = std::strtoul(path.substr(i + 1, close - i - 1).c_str(), nullptr, 10);
      if (!j->is_array() || idx >= j->size())
        return fail(": index " + std::to_string(idx) + " out of range",
                    j->is_array() ? "[0, " + std::to_string(j->size()) + ")" : "an array");
      j = &(*j)[idx];
      i = close + 1;
      continue;
    }
    size_t end = path.find_first_of(".[", i);
    std::string key = path.substr(i, end == std::string::npos ? std::string::npos : end - i);
    if (!j->is_object() || !j->contains(key)) return fail(": no member '" + key + "'", "a member of the message");
    j = &(*j)[key];
    i = end == std::string::npos ? path.size() : end;
  }
  if (j->is_boolean()) return j->get<bool>() ? 1.0 : 0.0;
  if (j->is_number()) return j->get<double>();
  return fail(" is not a number or boolean", "a number or boolean");
}

}  // namespace tunesim::cli
