#pragma once
// Runs a manoeuvre in-process on a fresh World: as fast as the physics goes, no clock, no
// threads, nothing but the manoeuvre, the track and the tuning, so the same inputs give the
// same trace bit for bit.
#include <atomic>
#include <string>

#include "sim_server/core/world.hpp"
#include "sim_server/driver/path_follower.hpp"
#include "sim_server/physics/car_params.hpp"
#include "sim_server/physics/track.hpp"
#include "sim_server/study/manoeuvre.hpp"
#include "sim_server/study/trace.hpp"
#include "sim_server/util/result.hpp"

namespace tunesim {

// Input values at time t_s from the keys (step / linear, see InputKey).
InputValues scheduled_inputs(const std::vector<InputKey>& keys, double t_s);

// The trace, or an Error: a start the track cannot give (design speed on an unbanked piece, a
// centreline start on a plane's far side), naming the manoeuvre key (field).
// cancel (may be null) is polled every 1024 ticks: set, the run stops with the Error "cancelled".
// inputs (may be null) receives each tick's input values, in tick order (for benchmarks that
// replay a run's ticks without its driver).
Result<Trace> run_manoeuvre(const Manoeuvre& m, const Track& track, const PhysicsParams& params,
                            const std::atomic<bool>* cancel = nullptr, std::vector<InputValues>* inputs = nullptr);

// Puts w's car where manoeuvre m starts (pose, speed, yaw rate); returns the start speed (m/s),
// or the Error run_manoeuvre reports.
Result<double> place_car(const Manoeuvre& m, const Track& track, World& w);

// The path follower's settings for manoeuvre m (its target speed, or the start speed).
DriverSettings follower_settings(const Manoeuvre& m, const PhysicsParams& params, double start_speed_m_per_s);

}  // namespace tunesim
