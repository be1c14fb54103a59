#pragma once
// Ground clearance of the body box, worked from the designer parameters (flat ground, car level):
//   static tyre deflection  d  = (M/4 + m_w) g / kt      (the tyre carries a quarter of the body
//                                                        and its own wheel)
//   wheel centre height        = r - d
//   centre-of-mass height   h(L) = r - d + L - z_mount   (the mount sits z_mount above the centre
//                                                        of mass, the wheel L below the mount)
//   body underside          u(L) = h(L) - body_height / 2 (the box is centred on the centre of mass)
// at idle L = grounded_length, at full compression L = min_length (static tyre deflection in both:
// the figure is the geometry of the travel, not a dynamic load case). The body touches the road
// when u <= 0. The body reaches the road at suspension length L_touch = body_height/2 + z_mount -
// (r - d), so raising grounded_length (or min_length) above it, lowering the mount or the body box,
// or a larger tyre radius, each give clearance.
#include <string>
#include <vector>

#include "sim_server/tuning/designer_params.hpp"
#include "sim_server/tuning/validation.hpp"

namespace tunesim {

struct BodyClearance {
  double static_tyre_deflection_m = 0;        // (M/4 + m_w) g / kt
  double wheel_centre_height_m = 0;           // r - d
  double com_height_idle_m = 0;               // h(grounded_length)
  double com_height_full_compression_m = 0;   // h(min_length)
  double underside_idle_m = 0;                // u(grounded_length); <= 0: the body sits in the road
  double underside_full_compression_m = 0;    // u(min_length); <= 0: the body scrapes when bottomed
  double touch_length_m = 0;                  // L_touch: suspension length at which u = 0
  bool touches_at_rest = false;               // underside_idle_m <= 0
  bool scrapes_at_full_compression = false;   // underside_full_compression_m <= 0
};

BodyClearance body_clearance(const DesignerParams& designer, double gravity_m_per_s2);

// One error when the body would touch the ground at rest (empty otherwise), naming the four
// parameters that set the clearance and the direction to change each.
std::vector<Error> validate_clearance(const DesignerParams& designer, double gravity_m_per_s2);

// The four ways to gain needed_m of clearance (length_key: the suspension length that sets it,
// "suspension.grounded_length_m" at rest or "suspension.min_length_m" at full compression).
std::string clearance_remedies(const DesignerParams& designer, double needed_m, const char* length_key);

}  // namespace tunesim
