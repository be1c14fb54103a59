#include "sim_server/physics/track.hpp"

#include <algorithm>
#include <array>
#include <cassert>
#include <cmath>
#include "sim_server/core/det_math.hpp"

namespace tunesim {
namespace {

const Vec3 kUp{0, 0, 1};

double smoothstep(double x, double* dx, double* ddx) {
  if (x <= 0) { *dx = 0; *ddx = 0; return 0; }
  if (x >= 1) { *dx = 0; *ddx = 0; return 1; }
  *dx = 6 * x * (1 - x);
  *ddx = 6 - 12 * x;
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
      SegmentFrame f{u, pos, heading, det::cos(heading), det::sin(heading)};
      if (seg.kind == TrackSegment::Kind::Straight) {
        pos += seg.length_m * Vec3(det::cos(heading), det::sin(heading), 0);
      } else {
        const double k = seg.turn_sign / seg.radius_m;
        const double h1 = heading + k * seg.length_m;
        pos += Vec3(det::sin(h1) - det::sin(heading), -(det::cos(h1) - det::cos(heading)), 0) / k;
        heading = h1;
        f.centre_m = f.position_m + Vec3(-f.sin_heading, f.cos_heading, 0) / k;
        f.r0 = (f.position_m - f.centre_m) / seg.radius_m;
        f.r1 = (pos - f.centre_m) / seg.radius_m;
        f.wide = seg.length_m / seg.radius_m > kPi;
      }
      f.end_m = pos;
      f.end_cos_heading = det::cos(heading);
      f.end_sin_heading = det::sin(heading);
      frames_.push_back(f);
      u += seg.length_m;
    }
    length_m_ = u;
    closure_error_m_ = pos.norm();
    closure_heading_error_rad_ = std::remainder(heading, 2 * kPi);
    for (TrackBump& b : desc_.bumps) b.u_m = wrap_u(b.u_m);
  }
  road_half_width_m_ = desc_.half_width_m + desc_.shoulder_width_m;
  min_edge_offset_m_ = road_half_width_m_;
  if (!desc_.flat_plane) {
    // Sampled every 0.25 m (bumps are >= 1 m long in practice) and kept 5 cm conservative.
    for (double u = 0; u < length_m_; u += 0.25)
      for (double side : {-1.0, 1.0}) min_edge_offset_m_ = std::min(min_edge_offset_m_, edge(u, side).edge_offset_m);
    min_edge_offset_m_ -= 0.05;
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

double Track::bank_at(int segment, double s, double* dbank_du, double* ddbank_du2) const {
  const TrackSegment& seg = desc_.segments[segment];
  *dbank_du = 0;
  if (ddbank_du2) *ddbank_du2 = 0;
  if (seg.kind != TrackSegment::Kind::Arc || seg.bank_rad == 0) return 0;
  const double signed_bank = seg.bank_rad * seg.turn_sign;
  const double t = std::max(seg.bank_transition_m, 1e-6);
  double d_in, d_out, dd_in, dd_out;
  const double in = smoothstep(s / t, &d_in, &dd_in);
  const double out = smoothstep((seg.length_m - s) / t, &d_out, &dd_out);
  const double ramp = std::min(in, out);
  const double dramp = in < out ? d_in / t : -d_out / t;
  *dbank_du = signed_bank * dramp;
  if (ddbank_du2) *ddbank_du2 = signed_bank * (in < out ? dd_in : dd_out) / (t * t);
  return signed_bank * ramp;
}

double Track::bump_at(double u, double* dbump_du, double* ddbump_du2) const {
  double h = 0, dh = 0, ddh = 0;
  for (const auto& b : desc_.bumps) {
    double x = u - b.u_m;  // u is wrapped; bumps may sit across the start line
    if (!desc_.flat_plane && x < 0) x += length_m_;
    if (x <= 0 || x >= b.length_m) continue;
    const double w = 2 * kPi / b.length_m;
    h += 0.5 * b.height_m * (1 - det::cos(w * x));
    dh += 0.5 * b.height_m * w * det::sin(w * x);
    ddh += 0.5 * b.height_m * w * w * det::cos(w * x);
  }
  *dbump_du = dh;
  if (ddbump_du2) *ddbump_du2 = ddh;
  return h;
}

CentrelineSample Track::centreline(double u_m) const {
  double cos_h, sin_h;
  int segment;
  double s_in_segment;
  return centreline_frame(u_m, cos_h, sin_h, segment, s_in_segment);
}

CurvatureBank Track::curvature_bank(double u_m, double* same_for_m) const {
  // The same steps as centreline_frame, so the same bits.
  CurvatureBank c;
  if (desc_.flat_plane) {
    if (same_for_m) *same_for_m = 1e300;
    return c;
  }
  const double u = wrap_u(u_m);
  const int i = segment_index(u);
  const TrackSegment& seg = desc_.segments[i];
  const double s = u - frames_[i].u_start_m;
  if (seg.kind == TrackSegment::Kind::Arc) c.curvature_per_m = seg.turn_sign / seg.radius_m;
  double dbank;
  c.bank_rad = bank_at(i, s, &dbank);
  if (same_for_m) {
    // The curvature holds to the segment's end; a bank only between its two transitions, where
    // both smoothsteps are at 1 (bank_at's ramp is exactly 1 there). The 1 um margin covers the
    // rounding of u + d by callers (~1e-13 m here).
    const double end_s = i + 1 < static_cast<int>(frames_.size()) ? frames_[i + 1].u_start_m - frames_[i].u_start_m
                                                                     : length_m_ - frames_[i].u_start_m;
    double same_to_s = end_s;
    if (seg.kind == TrackSegment::Kind::Arc && seg.bank_rad != 0) {
      const double t = std::max(seg.bank_transition_m, 1e-6);
      same_to_s = s >= 1.000001 * t ? seg.length_m - 1.000001 * t : s;
      same_to_s = std::min(same_to_s, end_s);
    }
    *same_for_m = std::max(0.0, same_to_s - 1e-6 - s);
  }
  return c;
}

CentrelineSample Track::centreline_frame(double u_m, double& cos_h, double& sin_h, int& segment,
                                         double& s_in_segment, bool with_bank) const {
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
    cos_h = det::cos(c.heading_rad);
    sin_h = det::sin(c.heading_rad);
    c.position_m = f.position_m + Vec3(sin_h - f.sin_heading, -(cos_h - f.cos_heading), 0) / k;
  }
  if (with_bank) {
    double dbank;
    c.bank_rad = bank_at(i, s, &dbank);
  }
  return c;
}

Track::Section Track::section(double u_m) const {
  Section x;
  double cos_h, sin_h, s_in;
  int i;
  // The bank with its derivatives is evaluated here, so the frame skips its own.
  const CentrelineSample c = centreline_frame(u_m, cos_h, sin_h, i, s_in, false);
  double dphi, ddphi;
  const double phi = bank_at(i, s_in, &dphi, &ddphi);
  x.b = bump_at(wrap_u(u_m), &x.db, &x.ddb);
  x.k = c.curvature_per_m;
  x.C = c.position_m;
  x.T = Vec3(cos_h, sin_h, 0);
  x.N = Vec3(-sin_h, cos_h, 0);
  const double cp = phi == 0 ? 1.0 : det::cos(phi), sp = phi == 0 ? 0.0 : det::sin(phi);
  x.L = cp * x.N - sp * kUp;
  x.U = sp * x.N + cp * kUp;
  x.dL = -dphi * x.U - x.k * cp * x.T;
  x.dU = dphi * x.L - x.k * sp * x.T;
  // With T' = k N, N' = -k T (k constant within a segment):
  // L'' = -phi'' U - phi' U' + k sin(phi) phi' T - k^2 cos(phi) N,
  // U'' =  phi'' L + phi' L' - k cos(phi) phi' T - k^2 sin(phi) N.
  x.ddL = -ddphi * x.U - dphi * x.dU + x.k * sp * dphi * x.T - x.k * x.k * cp * x.N;
  x.ddU = ddphi * x.L + dphi * x.dL - x.k * cp * dphi * x.T - x.k * x.k * sp * x.N;
  return x;
}

SurfaceSample Track::surface(double u_m, double v_m) const {
  SurfaceSample out;
  u_m = wrap_u(u_m);
  if (desc_.flat_plane) {
    double db;
    const double b = bump_at(u_m, &db);
    out.position_m = Vec3(u_m, v_m, b);
    out.du = Vec3(1, 0, db);
    out.dv = Vec3(0, 1, 0);
    out.normal = out.du.cross(out.dv).normalized();
    return out;
  }
  const Section x = section(u_m);
  out.position_m = x.C + v_m * x.L + x.b * x.U;
  out.du = x.T + v_m * x.dL + x.db * x.U + x.b * x.dU;
  out.dv = x.L;
  out.normal = out.du.cross(out.dv).normalized();
  return out;
}

EdgeSample Track::edge(double u_m, double side) const {
  EdgeSample e;
  const Section x = section(u_m);
  e.edge_m = x.C + side * road_half_width_m_ * x.L + x.b * x.U;
  e.outward = side * x.N;
  e.edge_offset_m = (e.edge_m - x.C).dot(e.outward);
  const double rise = e.edge_m.z() - desc_.ground_z_m;
  e.ramp_width_m = std::abs(rise) / desc_.embankment_slope;
  e.ramp_rise = rise > 0 ? -desc_.embankment_slope : desc_.embankment_slope;
  return e;
}

// S_uu = k N + v L'' + b'' U + 2 b' U' + b U'',  S_uv = L',  S_vv = 0.
Track::PieceSample Track::road_piece(double u, double v) const {
  PieceSample p;
  p.w_max = road_half_width_m_;
  if (desc_.flat_plane) {
    double db, ddb;
    const double b = bump_at(wrap_u(u), &db, &ddb);
    p.position_m = Vec3(wrap_u(u), v, b);
    p.du = Vec3(1, 0, db);
    p.dw = Vec3(0, 1, 0);
    p.normal = Vec3::Zero();
    p.duu = Vec3(0, 0, ddb);
    return p;
  }
  const Section x = section(u);
  p.position_m = x.C + v * x.L + x.b * x.U;
  p.du = x.T + v * x.dL + x.db * x.U + x.b * x.dU;
  p.dw = x.L;
  p.normal = Vec3::Zero();  // filled by the solver for the final point only
  p.duu = x.k * x.N + v * x.ddL + x.ddb * x.U + 2 * x.db * x.dU + x.b * x.ddU;
  p.duw = x.dL;
  return p;
}

// Ramp R(u, t) = E(u) + t w(u) D(u), t in [0, 1] from the edge to the foot (a constant range, so
// the clamp of the solver follows the foot exactly), with E = S(u, side W), D = side N + m z
// (m the signed rise, piecewise constant), w = |E_z - ground| / slope. Then
// R_u = E_u + t (w' D + w D_u), D_u = -side k T, w' = sign(E_z - ground) E_u.z / slope; R_t = w D.
Track::PieceSample Track::ramp_piece(double u, double t, double side) const {
  const Section x = section(u);
  const double W = side * road_half_width_m_;
  const Vec3 E = x.C + W * x.L + x.b * x.U;
  const Vec3 E_u = x.T + W * x.dL + x.db * x.U + x.b * x.dU;
  const double rise = E.z() - desc_.ground_z_m;
  const double m = rise > 0 ? -desc_.embankment_slope : desc_.embankment_slope;
  const double w = std::abs(rise) / desc_.embankment_slope;
  const double w_u = (rise > 0 ? 1.0 : -1.0) * E_u.z() / desc_.embankment_slope;
  const Vec3 D = side * x.N + m * kUp;
  PieceSample s;
  s.position_m = E + t * w * D;
  s.du = E_u + t * (w_u * D - w * side * x.k * x.T);  // D_u = -side k T
  s.dw = w * D;
  s.normal = (side * s.du.cross(D)).normalized();
  s.w_max = 1.0;
  // Second derivatives: E_uu = S_uu(u, side W), D_u = -side k T, D_uu = -side k^2 N,
  // w'' = sign(E_z - ground) E_uu.z / slope; R_uu = E_uu + t (w'' D + 2 w' D_u + w D_uu),
  // R_ut = w' D + w D_u.
  const Vec3 E_uu = x.k * x.N + W * x.ddL + x.ddb * x.U + 2 * x.db * x.dU + x.b * x.ddU;
  const double w_uu = (rise > 0 ? 1.0 : -1.0) * E_uu.z() / desc_.embankment_slope;
  const Vec3 D_u = -side * x.k * x.T, D_uu = -side * x.k * x.k * x.N;
  s.duu = E_uu + t * (w_uu * D + 2 * w_u * D_u + w * D_uu);
  s.duw = w_u * D + w * D_u;
  return s;
}

HorizontalFoot Track::horizontal_foot(const Vec3& p) const {
  HorizontalFoot foot;
  if (desc_.flat_plane) {
    foot.u_m = p.x();
    foot.lateral_m = p.y();
    foot.distance_m = std::abs(p.y());
    return foot;
  }
  // Each segment's nearest point in closed form (no trig); the strictly nearest wins, in order.
  double best_d2 = 1e300;
  int best = 0;
  int best_where = 0;  // 0 start, 1 interior, 2 end
  auto d2xy = [&](const Vec3& q) { return (p.x() - q.x()) * (p.x() - q.x()) + (p.y() - q.y()) * (p.y() - q.y()); };
  for (int i = 0; i < static_cast<int>(frames_.size()); ++i) {
    const SegmentFrame& f = frames_[i];
    const TrackSegment& seg = desc_.segments[i];
    double d2;
    int where;
    if (seg.kind == TrackSegment::Kind::Straight) {
      const double t = (p.x() - f.position_m.x()) * f.cos_heading + (p.y() - f.position_m.y()) * f.sin_heading;
      const double n = -(p.x() - f.position_m.x()) * f.sin_heading + (p.y() - f.position_m.y()) * f.cos_heading;
      if (t <= 0) { d2 = d2xy(f.position_m); where = 0; }
      else if (t >= seg.length_m) { d2 = d2xy(f.end_m); where = 2; }
      else { d2 = n * n; where = 1; }
    } else {
      const double dx = p.x() - f.centre_m.x(), dy = p.y() - f.centre_m.y();
      const double c0 = seg.turn_sign * (f.r0.x() * dy - f.r0.y() * dx);
      const double c1 = seg.turn_sign * (dx * f.r1.y() - dy * f.r1.x());
      const bool inside = f.wide ? !(c0 < 0 && c1 < 0) : (c0 >= 0 && c1 >= 0);
      if (inside) {
        const double rho = std::sqrt(dx * dx + dy * dy);
        d2 = (rho - seg.radius_m) * (rho - seg.radius_m);
        where = 1;
      } else {
        const double a = d2xy(f.position_m), b = d2xy(f.end_m);
        d2 = std::min(a, b);
        where = a <= b ? 0 : 2;
      }
    }
    if (d2 < best_d2) { best_d2 = d2; best = i; best_where = where; }
  }
  const SegmentFrame& f = frames_[best];
  const TrackSegment& seg = desc_.segments[best];
  double s_in = 0;
  const double px = p.x() - f.position_m.x(), py = p.y() - f.position_m.y();
  if (best_where == 0) {
    foot.left = Vec3(-f.sin_heading, f.cos_heading, 0);
    foot.lateral_m = -px * f.sin_heading + py * f.cos_heading;
  } else if (best_where == 2) {
    s_in = seg.length_m;
    foot.left = Vec3(-f.end_sin_heading, f.end_cos_heading, 0);
    foot.lateral_m = -(p.x() - f.end_m.x()) * f.end_sin_heading + (p.y() - f.end_m.y()) * f.end_cos_heading;
  } else if (seg.kind == TrackSegment::Kind::Straight) {
    s_in = px * f.cos_heading + py * f.sin_heading;
    foot.left = Vec3(-f.sin_heading, f.cos_heading, 0);
    foot.lateral_m = -px * f.sin_heading + py * f.cos_heading;
  } else {
    // N points to the centre on a left turn and away from it on a right turn.
    const double dx = p.x() - f.centre_m.x(), dy = p.y() - f.centre_m.y();
    double angle = det::atan2(seg.turn_sign * (f.r0.x() * dy - f.r0.y() * dx), f.r0.x() * dx + f.r0.y() * dy);
    if (angle < 0) angle += 2 * kPi;
    s_in = std::clamp(angle * seg.radius_m, 0.0, seg.length_m);
    const double rho = std::sqrt(dx * dx + dy * dy);
    foot.lateral_m = seg.turn_sign * (seg.radius_m - rho);
    foot.left = rho > 1e-12 ? Vec3(-seg.turn_sign * dx / rho, -seg.turn_sign * dy / rho, 0)
                            : Vec3(-f.sin_heading, f.cos_heading, 0);
  }
  foot.segment = best;
  foot.s_in_segment_m = s_in;
  foot.u_m = wrap_u(f.u_start_m + s_in);
  foot.distance_m = std::sqrt(best_d2);
  return foot;
}

// In closed form at the horizontal foot (no iteration, no trigonometry off banks and bumps):
// road v from lateral = v cos(phi) + b sin(phi), z = -v sin(phi) + b cos(phi); past the edge
// (offset W cos(phi) + side b sin(phi), height -side W sin(phi) + b cos(phi)) the ramp, then ground.
double Track::height_m(double x_m, double y_m) const {
  return height_at_foot_m(horizontal_foot(Vec3(x_m, y_m, 0)));
}

double Track::height_at_foot_m(const HorizontalFoot& foot) const {
  if (desc_.flat_plane) {
    double db;
    return bump_at(foot.u_m, &db);
  }
  double dphi, db;
  const double phi = bank_at(foot.segment, foot.s_in_segment_m, &dphi);
  const double b = bump_at(foot.u_m, &db);
  const double cp = phi == 0 ? 1.0 : det::cos(phi), sp = phi == 0 ? 0.0 : det::sin(phi);
  const double v = (foot.lateral_m - b * sp) / cp;
  const double W = road_half_width_m_;
  if (std::abs(v) <= W) return -v * sp + b * cp;
  const double side = v > 0 ? 1.0 : -1.0;
  const double edge_offset = W * cp + side * b * sp;
  const double edge_z = -side * W * sp + b * cp;
  const double rise = edge_z - desc_.ground_z_m;
  const double width = std::abs(rise) / desc_.embankment_slope;
  const double d = side * foot.lateral_m - edge_offset;
  if (d <= width) return edge_z + (rise > 0 ? -desc_.embankment_slope : desc_.embankment_slope) * std::max(d, 0.0);
  return desc_.ground_z_m;
}

template <class Eval>
ClosestPoint Track::solve_piece(const Vec3& p, double u, double w, double w_lo, const Eval& eval,
                                double tolerance_m, uint32_t max_iterations) const {
  ClosestPoint cp;
  PieceSample s = eval(u, w);
  // Re-evaluated only when the clamp moved w (the same (u, w) gives the same sample).
  const double w_start = std::clamp(w, w_lo, std::max(w_lo, s.w_max));
  if (!(w_start == w)) {
    w = w_start;
    s = eval(u, w);
  }
  for (uint32_t it = 0; it < max_iterations; ++it) {
    // Newton on f(u, w) = |X(u, w) - p|^2 / 2: H delta = -J^T r with H = J^T J + r . X'' (the
    // curvature term makes bumps and arcs converge quadratically; Gauss-Newton, H = J^T J, is
    // only linear there, at a rate ~ distance x curvature). Falls back to Gauss-Newton where H
    // is not positive definite. w is kept in range.
    const Vec3 r = s.position_m - p;
    double a11 = s.du.dot(s.du), a12 = s.du.dot(s.dw);
    const double a22 = s.dw.dot(s.dw);
    const double g1 = s.du.dot(r), g2 = s.dw.dot(r);
    const double h11 = a11 + r.dot(s.duu), h12 = a12 + r.dot(s.duw);
    // On a bound only the u-curvature matters (1-D Newton along the bound).
    const double b11 = h11 > 0 ? h11 : a11, b12 = h11 > 0 ? h12 : a12;
    const bool newton = h11 > 0 && h11 * a22 - h12 * h12 > 0;
    if (newton) { a11 = h11; a12 = h12; }
    const double det = a11 * a22 - a12 * a12;
    if (!std::isfinite(det)) break;
    if (!(det > 1e-18 * a11 * a22)) {
      // The piece has shrunk to a line here (a ramp of no width): its points are the road
      // edge's, which the road piece covers; report this point as final.
      cp.converged = true;
      break;
    }
    double du = -(a22 * g1 - a12 * g2) / det;
    double dw = -(a11 * g2 - a12 * g1) / det;
    const double w_new = std::clamp(w + dw, w_lo, std::max(w_lo, s.w_max));
    const bool clamped = w_new != w + dw;
    if (clamped) {
      // Active bound: the model's minimiser in u with the lateral step fixed.
      dw = w_new - w;
      du = -(g1 + b12 * dw) / b11;
    }
    const double step_limit_m = 5.0;  // keeps a bad start from jumping across the circuit
    const double step = std::sqrt(du * du + dw * dw);
    if (step > step_limit_m) { du *= step_limit_m / step; dw *= step_limit_m / step; }
    cp.iterations = it + 1;
    cp.max_piece_iterations = it + 1;
    // A step below the tolerance is not taken: the point is already that close.
    if (step < tolerance_m) { cp.converged = true; break; }
    u += du;
    w += dw;
    s = eval(u, w);
    // Newton converges quadratically: after a full Newton step below 0.1 sqrt(tolerance) the
    // next one would be below ~curvature x step^2 << tolerance, so it need not be taken.
    if (newton && !clamped && step < 0.1 * std::sqrt(tolerance_m)) { cp.converged = true; break; }
  }
  if (s.normal.squaredNorm() == 0) s.normal = s.du.cross(s.dw).normalized();
  cp.u_m = wrap_u(u);
  cp.v_m = w;
  cp.point_m = s.position_m;
  cp.normal = s.normal;
  // On a bound the closest point may sit on a crease: report the direction to p there.
  const bool on_bound = w <= w_lo + 1e-9 || w >= s.w_max - 1e-9;
  const Vec3 d = p - s.position_m;
  const double dist = d.norm();
  cp.on_edge = on_bound;
  if (on_bound && dist > 1e-9) cp.normal = d / dist * (d.dot(s.normal) >= 0 ? 1.0 : -1.0);
  cp.signed_distance_m = d.dot(cp.normal);
  return cp;
}

ClosestPoint Track::closest_point_plane(const Vec3& p, double u0, double v0, double tolerance_m,
                                        uint32_t max_iterations) const {
  auto eval = [&](double u, double v) {
    PieceSample s = road_piece(u, v);
    s.w_max = 1e300;
    return s;
  };
  return solve_piece(p, u0, v0, -1e300, eval, tolerance_m, max_iterations);
}

ClosestPoint Track::closest_point(const Vec3& p, double u0, double v0, double tolerance_m,
                                  uint32_t max_iterations) const {
  if (desc_.flat_plane) return closest_point_plane(p, u0, v0, tolerance_m, max_iterations);
  return closest_point_at_foot(p, horizontal_foot(p), u0, v0, tolerance_m, max_iterations);
}

ClosestPoint Track::closest_point_at_foot(const Vec3& p, const HorizontalFoot& foot, double u0, double v0,
                                          double tolerance_m, uint32_t max_iterations) const {
  const double W = road_half_width_m_;
  const double side = foot.lateral_m >= 0 ? 1.0 : -1.0;
  const double x = side * foot.lateral_m;  // horizontal distance outwards from the centreline
  const bool warm = std::abs(std::remainder(u0 - foot.u_m, length_m_)) < 1.0;

  auto solve_road = [&]() {
    // Start in the cross-section at the foot, where S(u, .) is the line C + v L + b U: its
    // nearest point to p is v = (p - C).L = lateral cos(phi) - p_z sin(phi) (C_z = 0, U . L = 0),
    // exact wherever the closest point shares p's cross-section (straights and arcs off bumps
    // and bank transitions), so a wheel's search there is one step.
    double dphi;
    const double phi = bank_at(foot.segment, foot.s_in_segment_m, &dphi);
    const double v_start = phi == 0 ? foot.lateral_m : foot.lateral_m * det::cos(phi) - p.z() * det::sin(phi);
    ClosestPoint c = solve_piece(p, foot.u_m, v_start, -W,
                                 [&](double u, double v) { return road_piece(u, v); }, tolerance_m, max_iterations);
    c.piece = SurfacePiece::Road;
    return c;
  };
  ClosestPoint road;
  bool have_road = false;
  // Well inside the road: no other piece can be nearer than the road edge is horizontally.
  if (x < min_edge_offset_m_) {
    road = solve_road();
    have_road = true;
    if (road.converged && x + std::abs(road.signed_distance_m) < min_edge_offset_m_) return road;
  }

  const EdgeSample e = edge(foot.u_m, side);
  const double beyond = x - e.edge_offset_m;  // horizontal distance past the road edge
  const bool has_ramp = e.ramp_width_m > 1e-9;
  // Horizontal distance from p to each piece's footprint; a piece farther than the best
  // distance found cannot hold the closest point.
  struct Candidate { double reach_m; int piece; };
  std::array<Candidate, 3> order{{{std::max(0.0, beyond), 0},
                                  {has_ramp ? std::max({0.0, -beyond, beyond - e.ramp_width_m}) : 1e300, 1},
                                  {std::max(0.0, e.ramp_width_m - beyond), 2}}};
  std::sort(order.begin(), order.end(), [](const Candidate& a, const Candidate& b) {
    return a.reach_m < b.reach_m || (a.reach_m == b.reach_m && a.piece < b.piece);
  });
  ClosestPoint best;
  double best_dist = 1e300;
  uint32_t iterations = 0, max_piece = 0;
  bool converged = true;
  for (const Candidate& c : order) {
    if (c.reach_m >= best_dist || c.reach_m >= 1e299) break;
    ClosestPoint cp;
    if (c.piece == 0) {
      if (!have_road) { road = solve_road(); have_road = true; }
      cp = road;
    } else if (c.piece == 1) {
      const bool use_warm = warm && side * v0 > W;
      const double d0 = use_warm ? side * v0 - W : beyond;
      cp = solve_piece(p, use_warm ? u0 : foot.u_m, d0 / e.ramp_width_m, 0.0,
                       [&](double u, double t) { return ramp_piece(u, t, side); }, tolerance_m, max_iterations);
      cp.v_m = side * (W + cp.v_m * edge(cp.u_m, side).ramp_width_m);
      cp.piece = SurfacePiece::Embankment;
    } else {
      if (beyond < e.ramp_width_m) continue;  // over the ramp or the road: their edges cover it
      cp.u_m = foot.u_m;
      cp.v_m = side * (W + beyond);
      cp.point_m = Vec3(p.x(), p.y(), desc_.ground_z_m);
      cp.normal = kUp;
      cp.signed_distance_m = p.z() - desc_.ground_z_m;
      cp.converged = true;
      cp.piece = SurfacePiece::Ground;
    }
    iterations += cp.iterations;
    max_piece = std::max(max_piece, cp.iterations);
    converged = converged && cp.converged;
    const double dist = (p - cp.point_m).norm();
    if (dist < best_dist) { best_dist = dist; best = cp; }
  }
  if (have_road && best.piece != SurfacePiece::Road && best_dist > 1e299) best = road;
  // Sign from the height field: below the world surface is below, whichever piece is nearest.
  if (best.on_edge) {
    const double below = p.z() < height_at_foot_m(foot) ? -1.0 : 1.0;  // foot depends on x, y only
    if (best.signed_distance_m * below < 0) { best.signed_distance_m = -best.signed_distance_m; best.normal = -best.normal; }
  }
  best.iterations = iterations;
  best.max_piece_iterations = max_piece;
  best.converged = converged;
  return best;
}

ClosestPoint Track::project(const Vec3& p) const {
  return project_at_foot(p, horizontal_foot(p));
}

ClosestPoint Track::project_at_foot(const Vec3& p, const HorizontalFoot& foot) const {
  if (desc_.flat_plane) return closest_point(p, p.x(), p.y());
  // No warm start: a u0 half a lap away is never within 1 m of the horizontal foot.
  return closest_point_at_foot(p, foot, wrap_u(foot.u_m + 0.5 * length_m_), 0.0, 1e-10, 20);
}

Vec3 Track::start_position_m() const {
  if (desc_.flat_plane) return desc_.start_position_m;
  return surface(0, 0).position_m;
}

double Track::start_heading_rad() const {
  return desc_.flat_plane ? 0.0 : centreline(0).heading_rad;
}

}  // namespace tunesim
