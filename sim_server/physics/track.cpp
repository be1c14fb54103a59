#include "sim_server/physics/track.hpp"

#include <algorithm>
#include <cassert>
#include <cmath>

namespace tunesim {
namespace {

const Vec3 kUp{0, 0, 1};

double smoothstep(double x, double* dx) {
  if (x <= 0) { *dx = 0; return 0; }
  if (x >= 1) { *dx = 0; return 1; }
  *dx = 6 * x * (1 - x);
  return x * x * (3 - 2 * x);
}

}  // namespace

Track::Track(TrackDescription description) : desc_(std::move(description)) {
  if (desc_.flat_plane) {
    length_m_ = 0;
  } else {
    Vec3 pos{0, 0, 0};
    double heading = 0;
    double u = 0;
    for (const auto& seg : desc_.segments) {
      frames_.push_back({u, pos, heading, std::cos(heading), std::sin(heading)});
      if (seg.kind == TrackSegment::Kind::Straight) {
        pos += seg.length_m * Vec3(std::cos(heading), std::sin(heading), 0);
      } else {
        const double k = seg.turn_sign / seg.radius_m;
        const double h1 = heading + k * seg.length_m;
        pos += Vec3(std::sin(h1) - std::sin(heading), -(std::cos(h1) - std::cos(heading)), 0) / k;
        heading = h1;
      }
      u += seg.length_m;
    }
    length_m_ = u;
    closure_error_m_ = pos.norm();
    closure_heading_error_rad_ = std::remainder(heading, 2 * kPi);
    for (TrackBump& b : desc_.bumps) b.u_m = wrap_u(b.u_m);
  }
  for (Bollard b : desc_.bollards) {
    b.position_m = surface(b.u_m, b.v_m).position_m;
    bollards_.push_back(b);
  }
  for (const auto& w : desc_.walls) {
    const double span = w.u_end_m - w.u_start_m;
    const int pieces = std::max(1, static_cast<int>(std::ceil(std::abs(span) / 2.0)));
    for (int i = 0; i < pieces; ++i) {
      const double ua = w.u_start_m + span * i / pieces;
      const double ub = w.u_start_m + span * (i + 1) / pieces;
      WallPiece piece;
      piece.a_m = surface(ua, w.v_m).position_m;
      piece.b_m = surface(ub, w.v_m).position_m;
      piece.height_m = w.height_m;
      const Vec3 d = piece.b_m - piece.a_m;
      Vec3 n(-d.y(), d.x(), 0);  // left of the wall's direction
      n.normalize();
      // Face the centre line: a wall on the left (v > 0) of the direction of travel faces right.
      const Vec3 to_centre = surface(0.5 * (ua + ub), 0).position_m - piece.a_m;
      if (n.dot(to_centre) < 0) n = -n;
      piece.normal_xy = n;
      piece.min_xy_m = piece.a_m.cwiseMin(piece.b_m);
      piece.max_xy_m = piece.a_m.cwiseMax(piece.b_m);
      wall_pieces_.push_back(piece);
    }
  }
}

Track Track::flat_ground() {
  TrackDescription d;
  d.name = "flat_ground";
  d.flat_plane = true;
  d.half_width_m = 1000;
  return Track(d);
}

double Track::wrap_u(double u_m) const {
  if (desc_.flat_plane || length_m_ <= 0) return u_m;
  if (u_m >= 0 && u_m < length_m_) return u_m;
  double w = std::fmod(u_m, length_m_);
  if (w < 0) w += length_m_;
  return w;
}

int Track::segment_index(double u) const {
  // Few segments: a linear scan is deterministic and fast enough.
  int i = static_cast<int>(frames_.size()) - 1;
  while (i > 0 && frames_[i].u_start_m > u) --i;
  return i;
}

double Track::bank_at(int segment, double s, double* dbank_du) const {
  const TrackSegment& seg = desc_.segments[segment];
  *dbank_du = 0;
  if (seg.kind != TrackSegment::Kind::Arc || seg.bank_rad == 0) return 0;
  const double signed_bank = seg.bank_rad * seg.turn_sign;
  const double t = std::max(seg.bank_transition_m, 1e-6);
  double d_in, d_out;
  const double in = smoothstep(s / t, &d_in);
  const double out = smoothstep((seg.length_m - s) / t, &d_out);
  const double ramp = std::min(in, out);
  const double dramp = in < out ? d_in / t : -d_out / t;
  *dbank_du = signed_bank * dramp;
  return signed_bank * ramp;
}

double Track::bump_at(double u, double* dbump_du) const {
  double h = 0, dh = 0;
  for (const auto& b : desc_.bumps) {
    double x = u - b.u_m;  // u is wrapped; bumps may sit across the start line
    if (!desc_.flat_plane && x < 0) x += length_m_;
    if (x <= 0 || x >= b.length_m) continue;
    const double w = 2 * kPi / b.length_m;
    h += 0.5 * b.height_m * (1 - std::cos(w * x));
    dh += 0.5 * b.height_m * w * std::sin(w * x);
  }
  *dbump_du = dh;
  return h;
}

CentrelineSample Track::centreline(double u_m) const {
  double cos_h, sin_h;
  int segment;
  double s_in_segment;
  return centreline_frame(u_m, cos_h, sin_h, segment, s_in_segment);
}

CentrelineSample Track::centreline_frame(double u_m, double& cos_h, double& sin_h, int& segment,
                                         double& s_in_segment) const {
  CentrelineSample c;
  if (desc_.flat_plane) {
    c.position_m = Vec3(u_m, 0, 0);
    cos_h = 1;
    sin_h = 0;
    segment = -1;
    s_in_segment = u_m;
    return c;
  }
  const double u = wrap_u(u_m);
  const int i = segment_index(u);
  const SegmentFrame& f = frames_[i];
  const TrackSegment& seg = desc_.segments[i];
  const double s = u - f.u_start_m;
  segment = i;
  s_in_segment = s;
  if (seg.kind == TrackSegment::Kind::Straight) {
    c.heading_rad = f.heading_rad;
    cos_h = f.cos_heading;
    sin_h = f.sin_heading;
    c.position_m = f.position_m + s * Vec3(cos_h, sin_h, 0);
  } else {
    const double k = seg.turn_sign / seg.radius_m;
    c.heading_rad = f.heading_rad + k * s;
    c.curvature_per_m = k;
    cos_h = std::cos(c.heading_rad);
    sin_h = std::sin(c.heading_rad);
    c.position_m = f.position_m + Vec3(sin_h - f.sin_heading, -(cos_h - f.cos_heading), 0) / k;
  }
  double dbank;
  c.bank_rad = bank_at(i, s, &dbank);
  return c;
}

SurfaceSample Track::surface(double u_m, double v_m) const {
  SurfaceSample out;
  u_m = wrap_u(u_m);
  double db;
  const double b = bump_at(u_m, &db);
  if (desc_.flat_plane) {
    out.position_m = Vec3(u_m, v_m, b);
    out.du = Vec3(1, 0, db);
    out.dv = Vec3(0, 1, 0);
    out.normal = out.du.cross(out.dv).normalized();
    return out;
  }
  double cos_h, sin_h, s;
  int i;
  const CentrelineSample c = centreline_frame(u_m, cos_h, sin_h, i, s);
  double dphi;
  const double phi = bank_at(i, s, &dphi);
  const double k = c.curvature_per_m;
  const Vec3 T(cos_h, sin_h, 0);
  const Vec3 N(-T.y(), T.x(), 0);
  const double cp = phi == 0 ? 1.0 : std::cos(phi), sp = phi == 0 ? 0.0 : std::sin(phi);
  const Vec3 L = cp * N - sp * kUp;
  const Vec3 U = sp * N + cp * kUp;
  const Vec3 dL = -dphi * U - k * cp * T;
  const Vec3 dU = dphi * L - k * sp * T;
  out.position_m = c.position_m + v_m * L + b * U;
  out.du = T + v_m * dL + db * U + b * dU;
  out.dv = L;
  out.normal = out.du.cross(out.dv).normalized();
  return out;
}

ClosestPoint Track::closest_point(const Vec3& p, double u0, double v0, double tolerance_m,
                                  uint32_t max_iterations) const {
  ClosestPoint cp;
  double u = u0, v = v0;
  SurfaceSample s = surface(u, v);
  for (uint32_t it = 0; it < max_iterations; ++it) {
    // Gauss-Newton on f(u, v) = |S(u, v) - p|^2 / 2: (J^T J) delta = -J^T r.
    const Vec3 r = s.position_m - p;
    const double a11 = s.du.dot(s.du), a12 = s.du.dot(s.dv), a22 = s.dv.dot(s.dv);
    const double g1 = s.du.dot(r), g2 = s.dv.dot(r);
    const double det = a11 * a22 - a12 * a12;
    double du = -(a22 * g1 - a12 * g2) / det;
    double dv = -(a11 * g2 - a12 * g1) / det;
    const double step_limit_m = 5.0;  // keeps a bad start from jumping across the circuit
    const double step = std::sqrt(du * du + dv * dv);
    if (step > step_limit_m) { du *= step_limit_m / step; dv *= step_limit_m / step; }
    u += du;
    v += dv;
    cp.iterations = it + 1;
    s = surface(u, v);
    if (step < tolerance_m) { cp.converged = true; break; }
  }
  cp.u_m = wrap_u(u);
  cp.v_m = v;
  cp.point_m = s.position_m;
  cp.normal = s.normal;
  cp.signed_distance_m = (p - s.position_m).dot(s.normal);
  return cp;
}

ClosestPoint Track::project(const Vec3& p) const {
  if (desc_.flat_plane) return closest_point(p, p.x(), p.y());
  double best_u = 0, best_d2 = 1e300;
  const int samples = std::max(8, static_cast<int>(length_m_ / 1.0));
  for (int i = 0; i < samples; ++i) {
    const double u = length_m_ * i / samples;
    const Vec3 c = centreline(u).position_m;
    const double d2 = (c.x() - p.x()) * (c.x() - p.x()) + (c.y() - p.y()) * (c.y() - p.y());
    if (d2 < best_d2) { best_d2 = d2; best_u = u; }
  }
  const CentrelineSample c = centreline(best_u);
  const Vec3 N(-std::sin(c.heading_rad), std::cos(c.heading_rad), 0);
  const double v = (p - c.position_m).dot(N);
  return closest_point(p, best_u, v);
}

Vec3 Track::start_position_m() const {
  if (desc_.flat_plane) return desc_.start_position_m;
  return surface(0, 0).position_m;
}

double Track::start_heading_rad() const {
  return desc_.flat_plane ? 0.0 : centreline(0).heading_rad;
}

}  // namespace tunesim
