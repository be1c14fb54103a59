#pragma once
// Shared by the study tests: the shipped manoeuvres and the default tuning, loaded from the source tree.
#include <gtest/gtest.h>

#include <string>
#include <variant>

#include "sim_server/config/manoeuvre_setup.hpp"
#include "sim_server/study/metrics.hpp"
#include "sim_server/study/runner.hpp"
#include "sim_server/tuning/solver.hpp"

namespace tunesim::testing {

inline std::string manoeuvre_dir() { return std::string(TUNESIM_SOURCE_DIR) + "/data/manoeuvres"; }

inline ManoeuvreSetup shipped(const std::string& name) {
  auto s = load_manoeuvre_setup(name, manoeuvre_dir());
  if (auto* e = s.if_error()) {
    ADD_FAILURE() << e->message;
    std::abort();
  }
  return std::move(*s);
}

inline PhysicsParams default_physics() { return solve(default_designer_params()).physics; }

struct Evaluated {
  Trace trace;
  MetricValues metrics;
  double metric(const std::string& name) const {
    for (const auto& [n, v] : metrics)
      if (n == name) return v;
    ADD_FAILURE() << "metric " << name << " not computed";
    return 0;
  }
};

inline Evaluated evaluate(const ManoeuvreSetup& s, const PhysicsParams& p) {
  Result<Trace> r = run_manoeuvre(s.manoeuvre, s.track, p);
  EXPECT_TRUE(r) << r.error().message;
  Evaluated e{r ? std::move(*r) : Trace{}, {}};
  e.metrics = compute_metrics(s.manoeuvre, e.trace, p);
  return e;
}

}  // namespace tunesim::testing
