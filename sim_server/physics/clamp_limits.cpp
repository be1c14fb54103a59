#include "sim_server/physics/clamp_limits.hpp"

#include <algorithm>

namespace tunesim {

double damper_limit_n_s_per_m(double effective_mass_kg, double dt_s) {
  return kDamperLimitZ * effective_mass_kg / dt_s;
}

ClampCheck check_damper(double requested, double effective_mass_kg, double dt_s) {
  ClampCheck c;
  c.requested = requested;
  c.allowed = damper_limit_n_s_per_m(effective_mass_kg, dt_s);
  c.binds = requested > c.allowed;
  c.effective = std::min(requested, c.allowed);
  return c;
}

const char* clamp_name(ClampName c) {
  switch (c) {
    case ClampName::SuspensionDamper: return "suspension_damper";
    case ClampName::CompressedDamper: return "compressed_damper";
    case ClampName::TyreContactDamper: return "tyre_contact_damper";
    case ClampName::TyreLongitudinalSlope: return "tyre_longitudinal_slope";
    case ClampName::TyreLateralSlope: return "tyre_lateral_slope";
  }
  return "unknown";
}

}  // namespace tunesim
