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

void add_quad(SurfaceMesh& m, const SurfaceVertex& a, const SurfaceVertex& b, const SurfaceVertex& c,
              const SurfaceVertex& d) {  // a-b along one edge, c-d the opposite edge, same order
  const uint32_t base = static_cast<uint32_t>(m.vertices.size());
  m.vertices.insert(m.vertices.end(), {a, b, c, d});
  m.indices.insert(m.indices.end(), {base, base + 2, base + 1, base + 1, base + 2, base + 3});
}

// Everything beyond the road: the embankment ramps (edge down/up to the ground at the foot), a
// flat skirt past each foot, and the ground as tiles wherever a tile lies wholly on the ground
// (so the ground never covers a road sunk below it); the skirts are wider than a tile's
// diagonal, so they close the gaps between the tiles and the feet. Ground is flat at
// ground_z_m; uv = world xy, so overlapping ground pieces shade identically.
void add_world_beyond_road(const Track& track, const std::vector<double>& us, const SceneGeometryOptions& options,
                           const Vec3& lo, const Vec3& hi, SurfaceMesh& out) {
  const double gz = track.ground_z_m();
  constexpr double kTile = 8.0, kSkirt = 12.0;
  for (double side : {-1.0, 1.0}) {
    for (size_t i = 0; i + 1 < us.size(); ++i) {
      const double ua = us[i], ub = (i + 2 == us.size()) ? 0.0 : us[i + 1];
      const EdgeSample a = track.edge(ua, side), b = track.edge(ub, side);
      const Vec3 fa(a.edge_m.x() + a.ramp_width_m * a.outward.x(), a.edge_m.y() + a.ramp_width_m * a.outward.y(), gz);
      const Vec3 fb(b.edge_m.x() + b.ramp_width_m * b.outward.x(), b.edge_m.y() + b.ramp_width_m * b.outward.y(), gz);
      if (a.ramp_width_m > 1e-3 || b.ramp_width_m > 1e-3) {
        // Ramp normal: T x D (D = outward + rise z), up; T from the edge line.
        const Vec3 t = (b.edge_m - a.edge_m).normalized();
        Vec3 n = t.cross(a.outward + a.ramp_rise * Vec3::UnitZ());
        if (n.z() < 0) n = -n;
        n.normalize();
        add_quad(out, vertex(a.edge_m, n, a.edge_m.x(), a.edge_m.y()), vertex(b.edge_m, n, b.edge_m.x(), b.edge_m.y()),
                 vertex(fa, n, fa.x(), fa.y()), vertex(fb, n, fb.x(), fb.y()));
      }
      const Vec3 up(0, 0, 1);
      const Vec3 sa = fa + kSkirt * a.outward, sb = fb + kSkirt * b.outward;
      add_quad(out, vertex(fa, up, fa.x(), fa.y()), vertex(fb, up, fb.x(), fb.y()), vertex(sa, up, sa.x(), sa.y()),
               vertex(sb, up, sb.x(), sb.y()));
    }
  }
  // Ground tiles over the track's box grown by a margin; a big ring of four quads beyond it.
  const double margin = 40.0;
  const double x0 = std::floor((lo.x() - margin) / kTile) * kTile, y0 = std::floor((lo.y() - margin) / kTile) * kTile;
  const int nx = static_cast<int>(std::ceil((hi.x() + margin - x0) / kTile));
  const int ny = static_cast<int>(std::ceil((hi.y() + margin - y0) / kTile));
  auto on_ground = [&](double x, double y) { return track.project(Vec3(x, y, gz + 1.0)).piece == SurfacePiece::Ground; };
  const Vec3 up(0, 0, 1);
  for (int j = 0; j < ny; ++j)
    for (int i = 0; i < nx; ++i) {
      const double xa = x0 + i * kTile, ya = y0 + j * kTile, xb = xa + kTile, yb = ya + kTile;
      if (!(on_ground(xa, ya) && on_ground(xb, ya) && on_ground(xa, yb) && on_ground(xb, yb) &&
            on_ground(0.5 * (xa + xb), 0.5 * (ya + yb))))
        continue;
      add_quad(out, vertex(Vec3(xa, ya, gz), up, xa, ya), vertex(Vec3(xb, ya, gz), up, xb, ya),
               vertex(Vec3(xa, yb, gz), up, xa, yb), vertex(Vec3(xb, yb, gz), up, xb, yb));
    }
  const double x1 = x0 + nx * kTile, y1 = y0 + ny * kTile, far = options.plane_half_size_m;
  const double X0 = x0 - far, X1 = x1 + far, Y0 = y0 - far, Y1 = y1 + far;
  auto rect = [&](double ax, double ay, double bx, double by) {
    add_quad(out, vertex(Vec3(ax, ay, gz), up, ax, ay), vertex(Vec3(bx, ay, gz), up, bx, ay),
             vertex(Vec3(ax, by, gz), up, ax, by), vertex(Vec3(bx, by, gz), up, bx, by));
  };
  rect(X0, Y0, X1, y0);
  rect(X0, y1, X1, Y1);
  rect(X0, y0, x0, y1);
  rect(x1, y0, X1, y1);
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
  g.track = std::make_shared<const Track>(track);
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
  // The road mesh covers the drivable width and the shoulders (kerbs drawn on their first metre).
  const double v_max = track.road_half_width_m();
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
  add_world_beyond_road(track, us, options, lo, hi, g.ground);
  return g;
}

}  // namespace tunesim
