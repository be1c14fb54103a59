#include "sim_server/tuning/tool/tuning_plot.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <sstream>

namespace tunesim {
namespace {

using plot::quoted;

std::string num(double v, const char* fmt = "%.9g") {
  char buf[64];
  std::snprintf(buf, sizeof buf, fmt, v);
  return buf;
}

void write_regime(std::ostringstream& out, const char* series, const RegimeReport& r) {
  out << "# " << series << " (k " << num(r.quarter_car.spring_n_per_m) << " N/m, c "
      << num(r.quarter_car.damper_n_s_per_m) << " N s/m)\n";
  for (const auto& m : r.modes)
    out << num(m.z_re) << " " << num(m.z_im) << " " << num(m.rk4_amplification) << " " << m.label << "\n";
  out << "\n\n";
}

// Bounds of the full panel: the RK4 region (-2.79 .. 0.6 by +-2.83), widened to every point.
struct Axes {
  double x0 = -3.2, x1 = 0.8, y0 = -3.2, y1 = 3.2;
};

// The region shaded (|R| <= 1 on gnuplot's '++' sample grid) and outlined (a contour table), then
// the five series of modes.dat with their conjugates mirrored (no second legend entry); effective
// quarter-car modes are labelled when |z| >= label_min (the rest crowd the origin: the zoom shows them).
std::string modes_plot(const std::string& region_table, double label_min, double label_max) {
  struct Series {
    int index;
    const char* title;
    const char* style;
  };
  static const Series series[] = {
      {0, "requested, normal regime", "pt 6 ps 1.6 lc rgb '#1f77b4' lw 1.5"},
      {1, "effective, normal regime", "pt 7 ps 0.9 lc rgb '#1f77b4'"},
      {2, "requested, compressed regime", "pt 8 ps 1.6 lc rgb '#d62728' lw 1.5"},
      {3, "effective, compressed regime", "pt 9 ps 0.9 lc rgb '#d62728'"},
      {4, "tyre treads (effective)", "pt 2 ps 1.2 lc rgb '#2ca02c' lw 1.5"},
  };
  std::ostringstream g;
  g << "plot '++' using 1:2:(R($1, $2) <= 1 ? 1 : 0) with image notitle, " << quoted(region_table)
    << " using 1:2 with lines lc rgb '#4a6fa5' lw 2 title '|R(z)| = 1, stable inside (shaded)'";
  for (const auto& se : series) {
    g << ", 'modes.dat' index " << se.index << " using 1:2 with points " << se.style << " title " << quoted(se.title)
      << ", 'modes.dat' index " << se.index << " using 1:(-$2) with points " << se.style << " notitle";
    if (se.index == 1 || se.index == 3)
      g << ", 'modes.dat' index " << se.index << " using 1:2:(abs($1 + $2*{0,1}) >= " << num(label_min)
        << " && abs($1 + $2*{0,1}) <= " << num(label_max)
        << " ? stringcolumn(4) : '') with labels offset char 0.6, char 0.7 left font 'sans,8' tc rgb '#333333' notitle";
  }
  g << "\n";
  return g.str();
}

}  // namespace

StepResponse tuning_step_response(const SolveResult& r, double gravity_m_per_s2) {
  const RegimeReport& normal = r.stability.effective.normal;
  const double dt = r.physics.tick_dt_s > 0 ? r.physics.tick_dt_s : kDefaultTickDtS;
  double slowest_decay_per_s = 0;
  for (const auto& m : normal.modes) {
    const double decay = -m.eigenvalue_re_per_s;
    if (decay > 0 && (slowest_decay_per_s == 0 || decay < slowest_decay_per_s)) slowest_decay_per_s = decay;
  }
  const double duration = slowest_decay_per_s > 0 ? std::clamp(8.0 / slowest_decay_per_s, 0.5, 60.0) : 60.0;
  return quarter_car_step_response(normal.quarter_car, gravity_m_per_s2, dt, duration);
}

plot::GnuplotJob tuning_plot_job(const std::string& title, const SolveResult& r, double gravity_m_per_s2,
                                 int width_px, int height_px) {
  plot::GnuplotJob job;
  job.width_px = width_px;
  job.height_px = height_px;
  const StabilityReport& s = r.stability;

  std::ostringstream modes;
  modes << "# z = lambda dt of each mode at dt " << num(s.tick_dt_s) << " s: z_re z_im |R(z)| label\n";
  write_regime(modes, "requested normal", s.requested.normal);
  write_regime(modes, "effective normal", s.effective.normal);
  write_regime(modes, "requested compressed", s.requested.compressed);
  write_regime(modes, "effective compressed", s.effective.compressed);
  modes << "# tread (effective)\n";
  Axes ax;
  auto widen = [&](double re, double im) {
    ax.x0 = std::min(ax.x0, 1.1 * re);
    ax.x1 = std::max(ax.x1, 1.1 * re);
    ax.y1 = std::max(ax.y1, 1.1 * std::abs(im));
    ax.y0 = -ax.y1;
  };
  for (const auto& t : s.tread)
    for (const auto& m : t.modes) {
      modes << num(m.z_re) << " " << num(m.z_im) << " " << num(m.rk4_amplification) << " " << t.name << "\n";
      widen(m.z_re, m.z_im);
    }
  modes << "\n\n";
  // The zoom: around the slow modes (|z| < 0.05), or the origin at +-0.05.
  double slow = 0;
  for (const ParameterSetStability* set : {&s.requested, &s.effective})
    for (const RegimeReport* reg : {&set->normal, &set->compressed})
      for (const auto& m : reg->modes) {
        widen(m.z_re, m.z_im);
        const double mag = std::hypot(m.z_re, m.z_im);
        if (mag < 0.05) slow = std::max(slow, mag);
      }
  const double zoom = slow > 0 ? 1.6 * slow : 0.05;
  job.data_files.emplace_back("modes.dat", modes.str());

  const StepResponse step = tuning_step_response(r, gravity_m_per_s2);
  std::ostringstream sd;
  sd << "# quarter car set down on the road (effective normal regime, RK4 at dt " << num(step.dt_s)
     << " s): t_s body_m wheel_m\n";
  for (size_t i = 0; i < step.time_s.size(); ++i)
    sd << num(step.time_s[i]) << " " << num(step.body_m[i]) << " " << num(step.wheel_m[i]) << "\n";
  job.data_files.emplace_back("step.dat", sd.str());

  std::ostringstream g;
  // |R(z)| on a grid -> its level-1 contour, one table per panel.
  g << "R(x, y) = abs(1 + (x + y*{0,1}) + (x + y*{0,1})**2/2 + (x + y*{0,1})**3/6 + (x + y*{0,1})**4/24)\n"
    << "set contour base\nset cntrparam levels discrete 1\nunset surface\nset view map\nset isosamples 300, 300\n"
    << "set table 'region.dat'\nsplot [" << num(ax.x0) << ":" << num(ax.x1) << "][" << num(ax.y0) << ":"
    << num(ax.y1) << "] R(x, y)\nunset table\n"
    << "set table 'region_zoom.dat'\nsplot [" << num(-zoom) << ":" << num(0.25 * zoom) << "][" << num(-zoom) << ":"
    << num(zoom) << "] R(x, y)\nunset table\n"
    << "unset contour\nset surface\nunset view\n";
  g << "set multiplot title " << quoted(title) << " font 'sans,11'\n"
    << "set grid front\nset size ratio -1\nset isosamples 400, 400\n"
    << "set palette defined (0 'white', 1 '#dbe5f4')\nset cbrange [0:1]\nunset colorbox\n";
  g << "set origin 0, 0.42\nset size 0.4, 0.55\nset key off\n"
    << "set xlabel 'Re(lambda dt)'\nset ylabel 'Im(lambda dt)'\n"
    << "set title " << quoted("RK4 stability region, modes at dt " + num(s.tick_dt_s) + " s") << "\n"
    << "set xrange [" << num(ax.x0) << ":" << num(ax.x1) << "]\nset yrange [" << num(ax.y0) << ":" << num(ax.y1)
    << "]\n"
    << modes_plot("region.dat", 0.15, 1e9);
  g << "set origin 0.37, 0.42\nset size 0.63, 0.55\nset key outside right top box font 'sans,9'\n"
    << "set title " << quoted("zoom on the origin: the body (ride) modes") << "\n"
    << "set xrange [" << num(-zoom) << ":" << num(0.25 * zoom) << "]\nset yrange [" << num(-zoom) << ":" << num(zoom)
    << "]\n"
    << modes_plot("region_zoom.dat", 0, zoom);
  // Step response, displacements in mm.
  const double final_body_mm = 1000 * step.body_final_m, final_wheel_mm = 1000 * step.wheel_final_m;
  const double band_mm = step.settle_band * std::abs(final_body_mm);
  g << "set origin 0, 0\nset size 1, 0.42\nset size noratio\nset autoscale\nset grid back\n"
    << "set key inside right center box opaque font 'sans,9'\n"
    << "set xlabel 't (s)'\nset ylabel 'displacement from the unloaded position (mm)'\n"
    << "set title " << quoted("step response: quarter car set down on the road (linear, effective normal regime, "
                              "ride zeta " + num(s.ride_damping_ratio, "%.3f") + ", f " +
                              num(s.ride_frequency_hz, "%.2f") + " Hz)")
    << "\n";
  std::string settle_text = "not settled within " + num(step.duration_s, "%.3g") + " s";
  if (step.body_settle_time_s >= 0) {
    settle_text = "body settles (+-2 %) at " + num(step.body_settle_time_s, "%.3f") + " s";
    g << "set arrow 1 from " << num(step.body_settle_time_s) << ", graph 0 to " << num(step.body_settle_time_s)
      << ", graph 1 nohead lc rgb '#555555' dt 2 lw 1.5\n"
      << "set label 1 " << quoted(settle_text) << " at " << num(step.body_settle_time_s) << ", graph 0.6 offset char 0.5, 0 "
      << "font 'sans,9'\n";
  }
  const std::string overshoot_text = "overshoot " + num(100 * step.body_overshoot, "%.1f") + " % at " +
                                     num(step.body_peak_time_s, "%.3f") + " s";
  if (step.body_overshoot > 0)
    g << "set label 2 " << quoted(overshoot_text) << " at " << num(step.body_peak_time_s) << ", "
      << num(1000 * step.body_peak_m) << " offset char 1, char -0.8 font 'sans,9' point pt 7 ps 1.2 lc rgb '#d62728'\n";
  g << "plot 'step.dat' using 1:($2*1000) with lines lc rgb '#1f77b4' lw 2 title 'body', "
    << "'step.dat' using 1:($3*1000) with lines lc rgb '#ff7f0e' lw 2 title 'wheel', "
    << num(final_body_mm) << " with lines lc rgb '#1f77b4' dt 3 title " << quoted("body final " + num(final_body_mm, "%.1f") + " mm")
    << ", " << num(final_body_mm - band_mm) << " with lines lc rgb '#999999' dt 2 title '+-2 % band', "
    << num(final_body_mm + band_mm) << " with lines lc rgb '#999999' dt 2 notitle, "
    << num(final_wheel_mm) << " with lines lc rgb '#ff7f0e' dt 3 title " << quoted("wheel final " + num(final_wheel_mm, "%.1f") + " mm")
    << "\n";
  g << "unset multiplot\n";
  job.script = g.str();
  return job;
}

Result<void> plot_tuning(const std::string& png_path, const std::string& title, const SolveResult& r,
                        double gravity_m_per_s2, int width_px, int height_px) {
  return plot::run_gnuplot(tuning_plot_job(title, r, gravity_m_per_s2, width_px, height_px), png_path);
}

}  // namespace tunesim
