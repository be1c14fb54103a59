#include "sim_server/tuning/clearance.hpp"

#include "sim_server/tuning/parameter_table.hpp"

namespace tunesim {

BodyClearance body_clearance(const DesignerParams& d, double g) {
  const auto& b = d.body;
  BodyClearance c;
  c.static_tyre_deflection_m = (b.car_mass_kg / 4.0 + b.wheel_mass_kg) * g / d.tyre.contact_stiffness_n_per_m;
  c.wheel_centre_height_m = d.tyre.radius_m - c.static_tyre_deflection_m;
  const double half_height = b.body_height_m / 2.0;
  c.com_height_idle_m = c.wheel_centre_height_m + d.suspension.grounded_length_m - b.mount_height_above_com_m;
  c.com_height_full_compression_m = c.wheel_centre_height_m + d.suspension.min_length_m - b.mount_height_above_com_m;
  c.underside_idle_m = c.com_height_idle_m - half_height;
  c.underside_full_compression_m = c.com_height_full_compression_m - half_height;
  c.touch_length_m = half_height + b.mount_height_above_com_m - c.wheel_centre_height_m;
  c.touches_at_rest = c.underside_idle_m <= 0;
  c.scrapes_at_full_compression = c.underside_full_compression_m <= 0;
  return c;
}

namespace {

// How the clearance is made up, for messages.
std::string breakdown(const DesignerParams& d, const BodyClearance& c, double com_height_m, double length_m,
                      const char* length_key) {
  return "centre of mass " + format_short(com_height_m) +
         " m above the ground = tyre.radius_m " + format_short(d.tyre.radius_m) + " - static tyre deflection " +
         format_short(c.static_tyre_deflection_m) + " + " + length_key + " " + format_short(length_m) +
         " - body.mount_height_above_com_m " + format_short(d.body.mount_height_above_com_m) +
         ", minus half of body.body_height_m " + format_short(d.body.body_height_m);
}

}  // namespace

std::string clearance_remedies(const DesignerParams& d, double needed_m, const char* length_key) {
  const std::string n = format_short(needed_m);
  const double length_m =
      std::string(length_key) == "suspension.grounded_length_m" ? d.suspension.grounded_length_m : d.suspension.min_length_m;
  std::string text = "raise " + std::string(length_key) + " by more than " + n + " m (now " + format_short(length_m) + ")";
  if (std::string(length_key) == "suspension.grounded_length_m") {
    text += " (inside [min_length_m, max_length_m]; a longer grounded length stiffens the spring, "
            "k = car_mass g / (4 (rest length - grounded_length)))";
  } else {
    text += " (a shorter travel: the bump stop moves up)";
  }
  text += ", or lower body.mount_height_above_com_m by more than " + n + " m (now " +
          format_short(d.body.mount_height_above_com_m) + "), or lower body.body_height_m by more than " +
          format_short(2 * needed_m) + " m (now " + format_short(d.body.body_height_m) +
          "), or raise tyre.radius_m by more than " + n + " m (now " + format_short(d.tyre.radius_m) + ")";
  return text;
}

std::vector<Error> validate_clearance(const DesignerParams& d, double g) {
  const BodyClearance c = body_clearance(d, g);
  if (!c.touches_at_rest) return {};
  Error e;
  e.field = "body.ground_clearance_at_rest_m";
  e.value = format_short(c.underside_idle_m);
  e.range = "> 0 m";
  e.message = "the body would sit in the road at rest: its underside is " + format_short(-c.underside_idle_m) +
              " m below the ground (" + breakdown(d, c, c.com_height_idle_m, d.suspension.grounded_length_m, "suspension.grounded_length_m") +
              "); " + clearance_remedies(d, -c.underside_idle_m, "suspension.grounded_length_m");
  return {e};
}

}  // namespace tunesim
