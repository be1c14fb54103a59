#include "sim_server/physics/tick_inputs.hpp"

namespace tunesim {

const char* to_string(SimEventKind k) {
  switch (k) {
    case SimEventKind::GearShift: return "gear_shift";
    case SimEventKind::BlockerHit: return "blocker_hit";
    case SimEventKind::GripLost: return "grip_lost";
    case SimEventKind::GripRegained: return "grip_regained";
    case SimEventKind::DamperClamp: return "damper_clamp";
    case SimEventKind::NewtonNotConverged: return "newton_not_converged";
    case SimEventKind::CarReset: return "car_reset";
    case SimEventKind::TuningApplied: return "tuning_applied";
    case SimEventKind::StateNotFinite: return "state_not_finite";
    case SimEventKind::NewtonConverged: return "newton_converged";
    case SimEventKind::DamperClampEnded: return "damper_clamp_ended";
    case SimEventKind::BlockerContactEnded: return "blocker_contact_ended";
  }
  return "unknown";
}

}  // namespace tunesim
