#pragma once
// The tuning in force as the daemon serves it: designer parameters, revision, TOML and derived
// JSON. Retunes are validated + solved here (transport thread); the physics parameters are then
// handed to the sim thread, which applies them at the next tick boundary. Thread-safe.
#include <cstdint>
#include <mutex>
#include <string>
#include <vector>

#include <tunesim/tuning_t.hpp>

#include "sim_server/physics/car_params.hpp"
#include "sim_server/tuning/designer_params.hpp"
#include "sim_server/util/result.hpp"

namespace tunesim::app {

// An accepted retune.
struct TuningChange {
  DesignerParams designer;
  PhysicsParams physics;
  std::vector<std::string> warnings;  // binding damper clamps etc.
  int64_t revision = 0;               // assigned when accepted
};

class TuningService {
 public:
  // path: tuning file; when it is missing and !path_given, the built-in defaults are used.
  // The error names the file, key, value and range.
  Result<void> load_initial(const std::string& path, bool path_given, double dt_s);
  // A full designer TOML document / "key=value" pairs applied on top of the latest accepted tuning.
  // Accepted changes become the latest (revision + 1); rejected ones change nothing, and their
  // error lists every problem (each naming key, value, range), joined by "; ".
  Result<TuningChange> accept_toml(const std::string& text, const std::string& source);
  Result<TuningChange> accept_assignments(const std::string& text, const std::string& source);
  // The sim thread applied revision at tick.
  void mark_applied(int64_t revision, int64_t tick);
  // The sim thread runs with physics that did not come from accept(): a loaded replay file, a
  // revert to an earlier state, a replayed retune, a takeover. When they differ from the
  // tuning in force they become it (revision + 1, applied at tick, derived JSON of physics);
  // the designer parameters stay the last accepted ones, marked as not describing the physics
  // (replay files hold physics only). Returns true when something changed.
  bool adopt_physics(const PhysicsParams& physics, const std::string& source, int64_t tick);

  PhysicsParams initial_physics() const;
  int64_t revision() const;
  int64_t applied_revision() const;
  tunesim::tuning_t message() const;
  std::string get_json() const;  // GET_TUNING payload

 private:
  Result<TuningChange> accept(DesignerParams designer, const std::string& source);
  mutable std::mutex mutex_;
  double dt_s_ = 0.001;
  DesignerParams designer_;
  PhysicsParams physics_;
  std::string derived_json_ = "{}";
  std::string source_;
  std::vector<std::string> warnings_;
  bool designer_in_force_ = true;  // false after adopt_physics(): designer_ no longer derives physics_
  int64_t revision_ = 0;
  int64_t applied_revision_ = 0;
  int64_t applied_tick_ = 0;
};

// Physics parameters as a flat JSON object {"suspension.damper_n_s_per_m": ..., ...}.
std::string physics_params_json(const PhysicsParams& p, const std::vector<std::string>& binding_limits, bool forced);

}  // namespace tunesim::app
