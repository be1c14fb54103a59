#include "sim_server/render/scene_geometry.hpp"

#include <algorithm>
#include <cmath>

namespace tunesim {

namespace {

SurfaceVertex vertex(const Vec3& p, const Vec3& n, double u, double v, double bump_m = 0) {
  SurfaceVertex out;
  out.bump_m = static_cast<float>(bump_m);
  out.position[0] = static_cast<float>(p.x());
  out.position[1] = static_cast<float>(p.y());
  out.position[2] = static_cast<float>(p.z());
  out.normal[0] = static_cast<float>(n.x());
  out.normal[1] = static_cast<float>(n.y());
  out.normal[2] = static_cast<float>(n.z());
  out.uv[0] = static_cast<float>(u);
  out.uv[1] = static_cast<float>(v);
  return out;
}

}  // namespace

SurfaceMesh make_plane_mesh(double cx, double cy, double z, double half) {
  SurfaceMesh m;
  const Vec3 n(0, 0, 1);
  const double xs[2] = {cx - half, cx + half}, ys[2] = {cy - half, cy + half};
  for (int j = 0; j < 2; ++j)
    for (int i = 0; i < 2; ++i) m.vertices.push_back(vertex(Vec3(xs[i], ys[j], z), n, xs[i], ys[j]));
  m.indices = {0, 1, 3, 0, 3, 2};
  return m;
}

SceneGeometry build_scene_geometry(const Track& track, const SceneGeometryOptions& options) {
  SceneGeometry g;
  g.flat_plane = !track.is_loop();
  g.half_width_m = track.half_width_m();
  g.bollards = track.bollards();
  g.walls = track.wall_pieces();
  if (g.flat_plane) {
    const Vec3 start = track.start_position_m();
    g.surface = make_plane_mesh(0, 0, 0, options.plane_half_size_m);
    g.centre_m = start;
    g.radius_m = 100;
    return g;
  }

  const double length = track.length_m();
  const double max_step = std::clamp(options.u_step_m, 0.05, 10.0);
  // Sample positions along u: adaptive to curvature and bumps; the last equals the first (seam).
  std::vector<double> us;
  for (double u = 0; u < length;) {
    us.push_back(u);
    double step = max_step;
    const double k = std::abs(track.centreline(u).curvature_per_m);
    if (k > 1e-9) step = std::min(step, options.max_turn_rad / k);
    for (const TrackBump& b : track.description().bumps) {
      const double b0 = b.u_m - max_step, b1 = b.u_m + b.length_m + max_step;
      if (u + step > b0 && u < b1) step = std::min(step, b.length_m / std::max(2, options.bump_samples));
    }
    u += std::max(step, 0.02);
  }
  if (us.size() < 8) {
    us.clear();
    for (int i = 0; i < 8; ++i) us.push_back(length * i / 8);
  }
  us.push_back(length);
  const int u_count = static_cast<int>(us.size()) - 1;
  const int v_count = std::max(2, options.v_samples);
  const double v_max = g.half_width_m + std::max(0.0, options.kerb_width_m);
  Vec3 lo = Vec3::Constant(1e30), hi = Vec3::Constant(-1e30);
  // u_count + 1 rings so the seam gets its own vertices (u runs 0..length, continuous grid).
  for (int i = 0; i <= u_count; ++i) {
    const double u = us[i];
    const double u_eval = (i == u_count) ? 0.0 : u;
    for (int j = 0; j < v_count; ++j) {
      const double v = -v_max + 2.0 * v_max * j / (v_count - 1);
      const SurfaceSample s = track.surface(u_eval, v);
      // Unbumped surface C + v L, L = cos(phi) N - sin(phi) z (track.hpp); the rest is bump.
      const CentrelineSample c = track.centreline(u_eval);
      const Vec3 left(-std::sin(c.heading_rad), std::cos(c.heading_rad), 0);
      const Vec3 lateral = std::cos(c.bank_rad) * left - std::sin(c.bank_rad) * Vec3::UnitZ();
      const double bump = (s.position_m - (c.position_m + v * lateral)).norm();
      g.surface.vertices.push_back(vertex(s.position_m, s.normal, u, v, bump));
      lo = lo.cwiseMin(s.position_m);
      hi = hi.cwiseMax(s.position_m);
    }
  }
  for (int i = 0; i < u_count; ++i)
    for (int j = 0; j + 1 < v_count; ++j) {
      const uint32_t a = static_cast<uint32_t>(i * v_count + j), b = a + 1;
      const uint32_t c = a + static_cast<uint32_t>(v_count), d = c + 1;
      g.surface.indices.insert(g.surface.indices.end(), {a, c, b, b, c, d});
    }
  g.centre_m = 0.5 * (lo + hi);
  g.radius_m = std::max(10.0, 0.5 * (hi - lo).norm());
  g.ground = make_plane_mesh(g.centre_m.x(), g.centre_m.y(), lo.z() - 0.05,
                             g.radius_m + options.plane_half_size_m);
  return g;
}

}  // namespace tunesim
