#pragma once
// The metrics of a manoeuvre run, computed from its trace (metric_names.hpp lists them with
// what each measures). Pure functions of the trace: same trace, same bytes.
#include <string>
#include <utility>
#include <vector>

#include "sim_server/physics/car_params.hpp"
#include "sim_server/study/manoeuvre.hpp"
#include "sim_server/study/trace.hpp"

namespace tunesim {

using MetricValues = std::vector<std::pair<std::string, double>>;  // in the manoeuvre's order

// NaN where a metric is undefined for the run (e.g. time_0_100_s when the speed was never reached).
MetricValues compute_metrics(const Manoeuvre& m, const Trace& trace, const PhysicsParams& params);
double compute_metric(const std::string& name, const Manoeuvre& m, const Trace& trace, const PhysicsParams& params);

}  // namespace tunesim
