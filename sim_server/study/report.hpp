#pragma once
// Metrics and telemetry as text: JSON (exact, shortest round-trip numbers; NaN as null), a
// side-by-side table, and telemetry CSV resampled at a given rate.
#include <ostream>
#include <string>
#include <vector>

#include "sim_server/physics/car_params.hpp"
#include "sim_server/study/metrics.hpp"
#include "sim_server/study/trace.hpp"

namespace tunesim {

// {"manoeuvre": name, "metrics": {name: value, ...}} in the manoeuvre's order.
std::string metrics_json(const std::string& manoeuvre, const MetricValues& metrics);

struct NamedRun {
  std::string label;  // e.g. the tuning file
  MetricValues metrics;
};
// One row per metric, one column per run, then one difference column per run after the first
// (run - first run).
void print_metrics_table(std::ostream& out, const std::vector<NamedRun>& runs);
// The same as one JSON object: {"manoeuvre", "runs": [{"tuning", "metrics"}], "differences": [...]}.
std::string comparison_json(const std::string& manoeuvre, const std::vector<NamedRun>& runs);

// Header + one row per sample at rate_hz (every tick when rate_hz >= 1 / tick_dt): run, t_s,
// speed, height, pitch, roll, yaw rate, then per wheel compression fraction, suspension length,
// normal force, in_contact, sliding.
struct TelemetryRun {
  std::string label;
  const Trace* trace = nullptr;
  const PhysicsParams* params = nullptr;  // the run's travel, for the compression fraction
};
void write_telemetry_csv(std::ostream& out, const std::vector<TelemetryRun>& runs, double rate_hz);

// Indices of the samples taken at rate_hz (the first tick at or after each 1 / rate_hz).
std::vector<size_t> resample_indices(const Trace& trace, double rate_hz);

}  // namespace tunesim
