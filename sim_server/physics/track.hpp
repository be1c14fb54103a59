#pragma once
// The track: a surface S(u, v) parametrised by arc length u along a closed centreline (or a
// flat plane), plus blockers. Immutable after construction; built from data/tracks/*.toml by
// sim_server/config. Surface: S(u,v) = C(u) + v L(u) + b(u) U(u), with C the centreline,
// L = cos(phi) N - sin(phi) z the banked lateral direction (N = left normal, phi = signed bank,
// positive raises the right side), U = T x L the unbumped surface normal, b(u) a cosine bump.
#include <string>
#include <vector>

#include "sim_server/core/math.hpp"

namespace tunesim {

struct TrackSegment {
  enum class Kind { Straight, Arc };
  Kind kind = Kind::Straight;
  double length_m = 0;        // arc length along the centreline
  double radius_m = 0;        // arcs only, > 0
  double turn_sign = 1;       // arcs only: +1 left, -1 right
  double bank_rad = 0;        // arcs only: outside of the turn raised by this angle
  double bank_transition_m = 0;  // bank ramps (smoothstep) over this length inside both ends
};

// Cosine bump across the whole width: height h * (1 - cos(2 pi (u - u0) / length)) / 2.
struct TrackBump {
  double u_m = 0;
  double length_m = 1;
  double height_m = 0;
};

// Vertical cylinder standing on the surface.
struct Bollard {
  double u_m = 0, v_m = 0, radius_m = 0.3, height_m = 1.0;
  Vec3 position_m{0, 0, 0};  // world position of the base centre (filled by Track)
};

// Vertical wall along the track at lateral offset v from u0 to u1, approximated by straight
// pieces; normal_xy points to the side the car is on.
struct WallPiece {
  Vec3 a_m{0, 0, 0}, b_m{0, 0, 0};
  Vec3 normal_xy{0, 1, 0};
  double height_m = 1.0;
  Vec3 min_xy_m{0, 0, 0}, max_xy_m{0, 0, 0};  // bounding box of a and b
};
struct TrackWall {
  double u_start_m = 0, u_end_m = 0, v_m = 0, height_m = 1.0;
};

struct TrackDescription {
  std::string name = "unnamed";
  bool flat_plane = false;     // infinite plane z = 0 with u = x, v = y (mirror symmetric)
  double half_width_m = 6.0;   // drivable half width (for rendering and the driver)
  std::vector<TrackSegment> segments;
  std::vector<TrackBump> bumps;
  std::vector<Bollard> bollards;
  std::vector<TrackWall> walls;
  Vec3 start_position_m{0, 0, 0};  // filled for planes; loops start at C(0)
};

struct SurfaceSample {
  Vec3 position_m;
  Vec3 du;      // dS/du
  Vec3 dv;      // dS/dv
  Vec3 normal;  // unit normal (du x dv normalised), pointing up
};

struct CentrelineSample {
  Vec3 position_m;
  double heading_rad = 0;     // direction of travel
  double curvature_per_m = 0; // signed, + = turning left
  double bank_rad = 0;        // signed bank phi(u)
};

struct ClosestPoint {
  double u_m = 0, v_m = 0;
  Vec3 point_m{0, 0, 0};
  Vec3 normal{0, 0, 1};
  double signed_distance_m = 0;  // along the normal, > 0 above the surface
  uint32_t iterations = 0;
  bool converged = false;
};

class Track {
 public:
  explicit Track(TrackDescription description);
  static Track flat_ground();

  const TrackDescription& description() const { return desc_; }
  bool is_loop() const { return !desc_.flat_plane; }
  double length_m() const { return length_m_; }
  double half_width_m() const { return desc_.half_width_m; }

  CentrelineSample centreline(double u_m) const;
  SurfaceSample surface(double u_m, double v_m) const;
  // Wraps u into [0, length) on loops; identity on planes.
  double wrap_u(double u_m) const;

  // Closest surface point to p by Gauss-Newton on (u, v), starting from (u0, v0).
  // Stops when the step is below tolerance_m or after max_iterations.
  ClosestPoint closest_point(const Vec3& p, double u0, double v0, double tolerance_m = 1e-10,
                             uint32_t max_iterations = 20) const;
  // Cold start: coarse search along the centreline, then closest_point().
  ClosestPoint project(const Vec3& p) const;

  const std::vector<Bollard>& bollards() const { return bollards_; }
  const std::vector<WallPiece>& wall_pieces() const { return wall_pieces_; }
  // Start pose for the car: position on the surface and heading at u = 0.
  Vec3 start_position_m() const;
  double start_heading_rad() const;
  // How far the end of the last segment misses the start (loops must close).
  double closure_error_m() const { return closure_error_m_; }
  double closure_heading_error_rad() const { return closure_heading_error_rad_; }

 private:
  struct SegmentFrame {  // centreline state at a segment's start
    double u_start_m;
    Vec3 position_m;
    double heading_rad;
    double cos_heading, sin_heading;
  };
  CentrelineSample centreline_frame(double u_m, double& cos_h, double& sin_h, int& segment,
                                    double& s_in_segment) const;
  int segment_index(double u_wrapped) const;
  double bank_at(int segment, double s_in_segment, double* dbank_du) const;
  double bump_at(double u, double* dbump_du) const;

  TrackDescription desc_;
  std::vector<SegmentFrame> frames_;
  std::vector<Bollard> bollards_;
  std::vector<WallPiece> wall_pieces_;
  double length_m_ = 0;
  double closure_error_m_ = 0;
  double closure_heading_error_rad_ = 0;
};

}  // namespace tunesim
