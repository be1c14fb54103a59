#include "sim_server/physics/blockers.hpp"

#include <algorithm>
#include <cmath>

namespace tunesim {
namespace {

// Penalty contact of one chassis point against a blocker with outward normal n (horizontal).
Vec3 blocker_force(double penetration_m, const Vec3& n, const Vec3& point_velocity) {
  constexpr double kStiffness = 1000000.0;  // N/m
  constexpr double kDamper = 50000.0;       // N s/m
  constexpr double kFriction = 0.3;
  constexpr double kFrictionSlope = 4000.0;  // N per m/s of sliding, regularised Coulomb
  const double vn = point_velocity.dot(n);
  const double fn = std::max(0.0, kStiffness * penetration_m - kDamper * vn);
  Vec3 vt = point_velocity - vn * n;
  vt.z() = 0;
  const double vt_norm = vt.norm();
  Vec3 f = fn * n;
  if (vt_norm > 1e-9) f -= vt * std::min(kFrictionSlope, kFriction * fn / vt_norm);
  return f;
}

void note(BlockerContact* contact, const Vec3& vp, const Vec3& n) {
  if (!contact) return;
  contact->contact = true;
  contact->normal_speed_m_per_s = std::max(contact->normal_speed_m_per_s, -vp.dot(n));
}

void bollard_force(const Bollard& bo, const Vec3& h, const Vec3& pos, const Mat3& R, const Vec3& v, const Vec3& w,
                   Vec3& force, Vec3& torque, BlockerContact* contact) {
  // Closest point of the box's mid-height footprint to the bollard axis, in the body frame.
  const Vec3 rel_body = R.transpose() * (bo.position_m - pos);
  const bool inside = std::abs(rel_body.x()) <= h.x() && std::abs(rel_body.y()) <= h.y();
  Vec3 q_body(std::clamp(rel_body.x(), -h.x(), h.x()), std::clamp(rel_body.y(), -h.y(), h.y()), 0.0);
  Vec3 n;
  double pen;
  if (inside) {
    // A fast hit pushed the axis past the box edge: push out through the nearest edge, so a
    // deep penetration never lets the car through.
    const double exit_x = h.x() - std::abs(rel_body.x()), exit_y = h.y() - std::abs(rel_body.y());
    const double sx = rel_body.x() < 0 ? -1.0 : 1.0, sy = rel_body.y() < 0 ? -1.0 : 1.0;
    Vec3 n_body(0, 0, 0);
    if (exit_x < exit_y) { q_body.x() = sx * h.x(); n_body.x() = -sx; pen = bo.radius_m + exit_x; }
    else { q_body.y() = sy * h.y(); n_body.y() = -sy; pen = bo.radius_m + exit_y; }
    n = R * n_body;
    n.z() = 0;
    n.normalize();
  }
  const Vec3 rq = R * q_body;
  const Vec3 q = pos + rq;
  if (q.z() > bo.position_m.z() + bo.height_m || q.z() < bo.position_m.z() - 0.5) return;
  if (!inside) {
    Vec3 d = q - bo.position_m;
    d.z() = 0;
    const double dist = d.norm();
    if (dist >= bo.radius_m || dist < 1e-12) return;
    n = d / dist;
    pen = bo.radius_m - dist;
  }
  const Vec3 vp = v + w.cross(rq);
  const Vec3 f = blocker_force(pen, n, vp);
  force += f;
  torque += rq.cross(f);
  note(contact, vp, n);
}

// One box corner against a wall piece; adds to f and tau.
void corner_force(const WallPiece& wp, const Vec3& corner_body, const Vec3& pos, const Mat3& R, const Vec3& v,
                  const Vec3& w, Vec3& f, Vec3& tau, BlockerContact* contact) {
  const Vec3 ab = wp.b_m - wp.a_m;
  const double ab2 = ab.x() * ab.x() + ab.y() * ab.y();
  const Vec3 rc = R * corner_body;
  const Vec3 pt = pos + rc;
  const Vec3 ap = pt - wp.a_m;
  const double t = (ap.x() * ab.x() + ap.y() * ab.y()) / ab2;
  if (t < 0 || t > 1) return;
  const double side = ap.x() * wp.normal_xy.x() + ap.y() * wp.normal_xy.y();
  const double pen = -side;
  if (pen <= 0 || pen > 1.0) return;
  const double wall_z = wp.a_m.z() + t * ab.z();
  if (pt.z() > wall_z + wp.height_m) return;
  const Vec3 vp = v + w.cross(rc);
  const Vec3 fc = blocker_force(pen, wp.normal_xy, vp);
  f += fc;
  tau += rc.cross(fc);
  note(contact, vp, wp.normal_xy);
}

void wall_force(const WallPiece& wp, const Vec3& h, const Vec3& pos, const Mat3& R, const Vec3& v, const Vec3& w,
                Vec3& force, Vec3& torque, BlockerContact* contact) {
  for (int xz = 0; xz < 4; ++xz) {
    const double x = (xz & 1) ? h.x() : -h.x(), z = (xz & 2) ? h.z() : -h.z();
    Vec3 f_left(0, 0, 0), t_left(0, 0, 0), f_right(0, 0, 0), t_right(0, 0, 0);
    corner_force(wp, Vec3(x, h.y(), z), pos, R, v, w, f_left, t_left, contact);
    corner_force(wp, Vec3(x, -h.y(), z), pos, R, v, w, f_right, t_right, contact);
    force += f_left + f_right;  // commutative: the mirrored run adds the same pair
    torque += t_left + t_right;
  }
}

}  // namespace

BlockerCandidates find_blocker_candidates(const ChassisState& c, const BodyParams& b, const Track& track) {
  BlockerCandidates out;
  const Vec3 pos = c.position_m;
  const double reach = b.half_extents_m.head<2>().norm() + 3.0;
  const auto& bollards = track.bollards();
  for (int i = 0; i < static_cast<int>(bollards.size()) && out.count < kMaxBlockerCandidates; ++i) {
    const Vec3 d = bollards[i].position_m - pos;
    const double r = reach + bollards[i].radius_m;
    if (d.x() * d.x() + d.y() * d.y() < r * r) out.items[out.count++] = {true, i};
  }
  const auto& walls = track.wall_pieces();
  for (int i = 0; i < static_cast<int>(walls.size()) && out.count < kMaxBlockerCandidates; ++i) {
    // Cheap reject on the piece's bounding box, grown by the reach.
    if (pos.x() < walls[i].min_xy_m.x() - reach || pos.x() > walls[i].max_xy_m.x() + reach ||
        pos.y() < walls[i].min_xy_m.y() - reach || pos.y() > walls[i].max_xy_m.y() + reach)
      continue;
    const Vec3 ab = walls[i].b_m - walls[i].a_m;
    const Vec3 ap = pos - walls[i].a_m;
    const double t = std::clamp((ap.x() * ab.x() + ap.y() * ab.y()) / (ab.x() * ab.x() + ab.y() * ab.y()), 0.0, 1.0);
    const Vec3 cl = walls[i].a_m + t * ab;
    const double dx = pos.x() - cl.x(), dy = pos.y() - cl.y();
    if (dx * dx + dy * dy < reach * reach) out.items[out.count++] = {false, i};
  }
  return out;
}

void blocker_forces(const BlockerCandidates& candidates, const Track& track, const BodyParams& b, const Vec3& pos,
                    const Mat3& R, const Vec3& v, const Vec3& w, Vec3& force, Vec3& torque, BlockerContact* contact) {
  const Vec3 h = b.half_extents_m;
  for (int k = 0; k < candidates.count; ++k) {
    const BlockerCandidate& c = candidates.items[k];
    if (c.is_bollard) bollard_force(track.bollards()[c.index], h, pos, R, v, w, force, torque, contact);
    else wall_force(track.wall_pieces()[c.index], h, pos, R, v, w, force, torque, contact);
  }
}

}  // namespace tunesim
