#pragma once
// Manoeuvre evaluations for Python: the runner and metrics of sim_server/study, called exactly as
// tunesim-eval calls them (load the manoeuvre and its track, solve the tuning, run, compute), so
// the metrics are bit-identical to `tunesim-eval --json`. No Python types here: the binding
// converts, and releases the GIL around evaluate_batch.
#include <array>
#include <string>
#include <vector>

#include "sim_server/study/metrics.hpp"
#include "tuning_spec.hpp"

namespace tunesim::py {

struct EvalJob {
  std::string manoeuvre;  // a name in manoeuvre_dir or a path to a manoeuvre file
  TuningSpec tuning;
};

// Telemetry resampled as report.hpp's CSV does (resample_indices), one array per column.
struct Telemetry {
  std::vector<double> t_s, speed_m_per_s, height_m, pitch_rad, roll_rad, yaw_rate_rad_per_s;
  // Per wheel (front-left, front-right, rear-left, rear-right), row-major samples x 4.
  std::vector<double> compression_fraction, suspension_length_m, normal_force_n;
  std::vector<uint8_t> in_contact, sliding;
};

struct EvalResult {
  std::string manoeuvre;      // the manoeuvre's name
  MetricValues metrics;       // NaN where undefined
  double simulated_s = 0;     // sim time of the last tick
  bool has_telemetry = false;
  Telemetry telemetry;
};

// One result per job, or its Error (the manoeuvre, tuning or start error). rate_hz <= 0: no
// telemetry. threads >= 1 runs the jobs on that many threads; the results do not depend on it
// (each run is a pure function of its job).
std::vector<Result<EvalResult>> evaluate_batch(const std::vector<EvalJob>& jobs, const std::string& manoeuvre_dir,
                                       double rate_hz, int threads);

}  // namespace tunesim::py
