#pragma once
// A manoeuvre: a standard test drive with measured outcomes, as read from data/manoeuvres/*.toml
// (format: data/manoeuvres/README.md; loader: sim_server/config/manoeuvre_file.hpp). Settings
// only: what the runner (runner.hpp) does and which metrics (metrics.hpp) it reports.
#include <string>
#include <vector>

#include "sim_server/physics/input.hpp"

namespace tunesim {

// Inputs over time: at at_s the values become `values` (step), or reach them there after a
// linear ramp from the previous key's values at its time (linear). Before the first key: neutral.
struct InputKey {
  double at_s = 0;
  InputValues values;
  bool linear = false;
};

enum class StartAt { TrackStart, Centreline };
enum class DriverMode { Inputs, HoldSpeed, PathFollower };

struct ManoeuvreStart {
  StartAt at = StartAt::TrackStart;
  double u_m = 0, v_m = 0;          // centreline: where the car is placed at rest
  double raise_m = 0;               // then lifted this far (world z), struts as at rest: wheels in the air
  double extend_m = 0;              // then lifted this far with the struts extended as far: wheels on the ground
  double speed_m_per_s = 0;         // moving forward at this speed, wheels rolling
  double design_speed_multiple = 0; // > 0: speed = multiple x sqrt(g R tan(bank)) at u (banked arcs)
  bool match_curvature = false;     // yaw rate = speed x centreline curvature at u
};

struct ManoeuvreDriver {
  DriverMode mode = DriverMode::Inputs;
  double target_speed_m_per_s = -1;  // hold_speed (< 0: the start speed) / path_follower (< 0: the start speed, from rest 30 m/s)
  double max_lateral_accel_m_per_s2 = 6;  // path_follower's cornering-speed limit
  double speed_gain = 0.5;           // throttle / brake per m/s of speed error
};

struct ManoeuvreStop {
  double duration_s = 10;           // never longer than this
  bool lap_completed = false;       // path_follower: stop when it completed a lap
  double speed_above_m_per_s = 0;   // > 0: stop once the forward speed reaches it
  double speed_below_m_per_s = 0;   // > 0: stop once the forward speed falls to it
};

struct ManoeuvreMeasure {
  double from_s = 0;                // window metrics count from here (the settling before is not counted)
  double band_m = 0.001;            // settle band on the body height
  double final_window_s = 0.5;      // the last part of the run that gives "final" values
  double target_speed_m_per_s = 27.777777777777779;  // 100 km/h, launch
  double step_s = 0;                // step steer: when the steer steps
  double wheelspin_slip_ratio = 0.1;   // a driven wheel spins when its slip ratio exceeds this
  double lockup_slip_ratio = -0.9;     // a wheel is locked when its slip ratio is below this
};

struct Manoeuvre {
  std::string name;
  std::string description;
  std::string track;                // as written: a name in data/tracks or a path
  std::string track_path;           // resolved by the loader
  ManoeuvreStart start;
  ManoeuvreDriver driver;
  std::vector<InputKey> inputs;     // strictly increasing at_s
  ManoeuvreStop stop;
  ManoeuvreMeasure measure;
  std::vector<std::string> metrics; // names from metric_names.hpp, in report order
};

}  // namespace tunesim
