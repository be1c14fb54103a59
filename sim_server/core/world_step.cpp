#include "sim_server/core/world_step.hpp"

#include <cmath>

#include "sim_server/physics/car_physics.hpp"

namespace tunesim {

World make_world(const Track& track, const PhysicsParams& params) {
  World w;
  w.params = params;
  reset_car(w, track);
  return w;
}

void reset_car(World& world, const Track& track) {
  world.car = car_at_rest(world.params, track, track.start_position_m(), track.start_heading_rad());
}

namespace {
bool car_is_finite(const CarState& car) {
  bool finite = car.chassis.position_m.allFinite() && car.chassis.velocity_m_per_s.allFinite() &&
                car.chassis.angular_velocity_rad_per_s.allFinite() && car.chassis.orientation.coeffs().allFinite();
  for (const WheelState& w : car.wheels)
    finite = finite && std::isfinite(w.suspension_length_m) && std::isfinite(w.suspension_velocity_m_per_s) &&
             std::isfinite(w.spin_rad_per_s);
  return finite;
}

void record_trails(World& world) {
  TrailState& t = world.trails;
  t.next %= kTrailCapacity;  // a loaded state never writes outside the ring
  for (int i = 0; i < kWheelCount; ++i) {
    const WheelState& w = world.car.wheels[i];
    TrailPoint& pt = t.points[i][t.next];
    pt.airborne = !w.in_contact;
    pt.position_m = w.contact_point_m;
  }
  t.next = (t.next + 1) % kTrailCapacity;
  if (t.count < kTrailCapacity) ++t.count;
}
}  // namespace

void step_world(World& world, const Track& track, const TickInputs& inputs, TickReport& report) {
  report.events.clear();
  if (inputs.tuning) {
    world.params = *inputs.tuning;
    report.events.push_back({SimEventKind::TuningApplied, -1, 0});
  }
  for (InputEvent e : inputs.events) {
    if (e == InputEvent::ResetCar) {
      reset_car(world, track);
      report.events.push_back({SimEventKind::CarReset, -1, 0});
    } else {
      apply_car_event(world.car, world.params, e, report);
    }
  }
  world.input = inputs.values;
  step_car(world.car, world.params, track, world.input, world.params.tick_dt_s, report);
  if (!car_is_finite(world.car)) {  // never publish or integrate NaN: report it and start over
    reset_car(world, track);
    report.events.push_back({SimEventKind::StateNotFinite, -1, 0});
  }
  ++world.tick;
  if (world.tick % kTrailSampleTicks == 0) record_trails(world);
  coalesce_events(world.events, world.tick, world.params.tick_dt_s, world.car.counters.blocker_contact, report);
}

}  // namespace tunesim
