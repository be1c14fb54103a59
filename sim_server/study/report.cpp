#include "sim_server/study/report.hpp"

#include <cmath>
#include <cstdio>
#include <nlohmann/json.hpp>

namespace tunesim {
namespace {

nlohmann::ordered_json metrics_object(const MetricValues& metrics) {
  nlohmann::ordered_json j = nlohmann::ordered_json::object();
  for (const auto& [name, value] : metrics) j[name] = std::isfinite(value) ? nlohmann::ordered_json(value) : nlohmann::ordered_json();
  return j;
}

std::string dump(const nlohmann::ordered_json& j) { return j.dump(2, ' ', false, nlohmann::json::error_handler_t::replace); }

std::string cell(double v) {
  if (!std::isfinite(v)) return "-";
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.6g", v);
  return buf;
}

}  // namespace

std::string metrics_json(const std::string& manoeuvre, const MetricValues& metrics) {
  nlohmann::ordered_json j;
  j["manoeuvre"] = manoeuvre;
  j["metrics"] = metrics_object(metrics);
  return dump(j);
}

void print_metrics_table(std::ostream& out, const std::vector<NamedRun>& runs) {
  if (runs.empty()) return;
  size_t name_w = 6;
  for (const auto& [name, v] : runs[0].metrics) name_w = std::max(name_w, name.size());
  std::vector<std::string> header{"metric"};
  for (const auto& r : runs) header.push_back(r.label);
  for (size_t k = 1; k < runs.size(); ++k) header.push_back("diff " + std::to_string(k + 1) + "-1");
  std::vector<std::vector<std::string>> rows;
  for (size_t i = 0; i < runs[0].metrics.size(); ++i) {
    std::vector<std::string> row{runs[0].metrics[i].first};
    for (const auto& r : runs) row.push_back(cell(r.metrics[i].second));
    for (size_t k = 1; k < runs.size(); ++k) row.push_back(cell(runs[k].metrics[i].second - runs[0].metrics[i].second));
    rows.push_back(std::move(row));
  }
  std::vector<size_t> w(header.size());
  w[0] = name_w;
  for (size_t c = 1; c < header.size(); ++c) {
    w[c] = header[c].size();
    for (const auto& row : rows) w[c] = std::max(w[c], row[c].size());
  }
  auto line = [&](const std::vector<std::string>& row) {
    for (size_t c = 0; c < row.size(); ++c) {
      const std::string pad(w[c] - row[c].size(), ' ');
      out << (c == 0 ? row[c] + pad : "  " + pad + row[c]);
    }
    out << "\n";
  };
  line(header);
  for (const auto& row : rows) line(row);
}

std::string comparison_json(const std::string& manoeuvre, const std::vector<NamedRun>& runs) {
  nlohmann::ordered_json j;
  j["manoeuvre"] = manoeuvre;
  j["runs"] = nlohmann::ordered_json::array();
  for (const auto& r : runs) j["runs"].push_back({{"tuning", r.label}, {"metrics", metrics_object(r.metrics)}});
  j["differences"] = nlohmann::ordered_json::array();
  for (size_t k = 1; k < runs.size(); ++k) {
    MetricValues d;
    for (size_t i = 0; i < runs[k].metrics.size(); ++i)
      d.emplace_back(runs[k].metrics[i].first, runs[k].metrics[i].second - runs[0].metrics[i].second);
    j["differences"].push_back({{"tuning", runs[k].label}, {"minus", runs[0].label}, {"metrics", metrics_object(d)}});
  }
  return dump(j);
}

std::vector<size_t> resample_indices(const Trace& trace, double rate_hz) {
  std::vector<size_t> idx;
  const double period = 1.0 / rate_hz;
  double next = 0;
  for (size_t i = 0; i < trace.samples.size(); ++i) {
    if (trace.samples[i].t_s + 1e-9 < next) continue;
    idx.push_back(i);
    next = (std::floor(trace.samples[i].t_s / period + 1e-9) + 1) * period;
  }
  return idx;
}

void write_telemetry_csv(std::ostream& out, const std::vector<TelemetryRun>& runs, double rate_hz) {
  static const char* wheels[kWheelCount] = {"fl", "fr", "rl", "rr"};
  out << "run,t_s,speed_m_per_s,height_m,pitch_rad,roll_rad,yaw_rate_rad_per_s";
  for (const char* w : wheels)
    out << ",compression_" << w << "_fraction,suspension_length_" << w << "_m,normal_force_" << w << "_n,in_contact_" << w
        << ",sliding_" << w;
  out << "\n";
  char buf[64];
  auto num = [&](double v) {
    std::snprintf(buf, sizeof buf, ",%.9g", v);
    out << buf;
  };
  for (const auto& [label, trace, params] : runs) {
    const SuspensionParams& sp = params->suspension;
    for (size_t i : resample_indices(*trace, rate_hz)) {
      const TraceSample& s = trace->samples[i];
      out << label;
      num(s.t_s);
      num(s.speed_m_per_s);
      num(s.height_m);
      num(s.pitch_rad);
      num(s.roll_rad);
      num(s.yaw_rate_rad_per_s);
      for (int w = 0; w < kWheelCount; ++w) {
        num((sp.max_length_m - s.suspension_length_m[w]) / (sp.max_length_m - sp.min_length_m));
        num(s.suspension_length_m[w]);
        num(s.normal_force_n[w]);
        out << "," << int(s.in_contact[w]) << "," << int(s.sliding[w]);
      }
      out << "\n";
    }
  }
}

}  // namespace tunesim
