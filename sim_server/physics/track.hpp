#pragma once
// The track: a surface S(u, v) parametrised by arc length u along a closed centreline (or a
// flat plane), plus blockers. Immutable after construction; built from data/tracks/*.toml by
// sim_server/config. Surface: S(u,v) = C(u) + v L(u) + b(u) U(u), with C the centreline,
// L = cos(phi) N - sin(phi) z the banked lateral direction (N = left normal, phi = signed bank,
// positive raises the right side), U = T x L the unbumped surface normal, b(u) a cosine bump.
//
// The world around a loop: the road is S(u, v) for |v| <= W = half_width + shoulder_width only.
// Every cross-section of the world at u lies in the vertical plane through C(u) normal to T(u)
// (L and U are in span(N, z)), so beyond the road edge E(u) = S(u, +-W) the cross-section goes on
// horizontally along +-N: an embankment ramp of slope m (rise over run) from the edge height to
// the ground height (fill where the edge is raised, a cut where it is sunk), then the flat ground
// plane z = ground_z_m. The world is thus a height field over the plane; points are located on it
// by their horizontal foot on the centreline (closed form per segment, global, no iteration).
// Arcs must leave room for the road and the inside ramp (checked by the loader), so the
// parametrisation never crosses an arc centre.
#include <cstdint>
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
  double shoulder_width_m = 2.0;  // paved run-off beyond the half width, banked like the road
  double ground_z_m = 0.0;        // height of the flat ground around a loop
  double embankment_slope = 0.5;  // rise over run of the ramp between road edge and ground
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

// The part of a CentrelineSample that needs no trigonometry.
struct CurvatureBank {
  double curvature_per_m = 0;  // signed, + = turning left
  double bank_rad = 0;         // signed bank phi(u)
};

// Which piece of the world a closest point lies on.
enum class SurfacePiece : uint8_t { Road = 0, Embankment = 1, Ground = 2 };

// Horizontal foot of a point on the centreline: u, and the horizontal lateral offset along N.
struct HorizontalFoot {
  double u_m = 0;
  double lateral_m = 0;   // (p - C(u)) . N, positive to the left
  double distance_m = 0;  // horizontal distance to the centreline
  Vec3 left{0, 1, 0};     // N(u), the horizontal left normal there
  int segment = -1;       // loops: the segment holding u, and u's offset inside it
  double s_in_segment_m = 0;
};

// Cross-section beyond the road edge on one side (side = +1 left, -1 right) at u.
struct EdgeSample {
  Vec3 edge_m{0, 0, 0};      // road edge S(u, side * W)
  Vec3 outward{0, 1, 0};     // side * N, horizontal unit
  double edge_offset_m = 0;  // horizontal offset of the edge from the centreline, along outward
  double ramp_width_m = 0;   // horizontal width of the embankment ramp (0 where edge = ground)
  double ramp_rise = 0;      // dz per metre outward on the ramp (+ slope on a cut, - on a fill)
};

struct ClosestPoint {
  // u along the centreline; v the unified lateral coordinate: the road's v for |v| <= W, and
  // side * (W + horizontal distance beyond the edge) on the embankment and the ground.
  double u_m = 0, v_m = 0;
  Vec3 point_m{0, 0, 0};
  Vec3 normal{0, 0, 1};
  double signed_distance_m = 0;  // along the normal, > 0 above the surface
  uint32_t iterations = 0;  // Newton iterations summed over the pieces searched
  uint32_t max_piece_iterations = 0;  // the most any one piece took
  bool converged = false;
  SurfacePiece piece = SurfacePiece::Road;
  bool on_edge = false;  // on a piece's boundary (a crease): normal is the direction to p
};

class Track {
 public:
  explicit Track(TrackDescription description);
  static Track flat_ground();

  const TrackDescription& description() const { return desc_; }
  bool is_loop() const { return !desc_.flat_plane; }
  double length_m() const { return length_m_; }
  double half_width_m() const { return desc_.half_width_m; }
  // Half width of the road surface: drivable half width plus shoulder.
  double road_half_width_m() const { return road_half_width_m_; }
  double ground_z_m() const { return desc_.ground_z_m; }

  CentrelineSample centreline(double u_m) const;
  // centreline(u)'s curvature and bank, bit for bit, without its position and heading (which
  // cost a sine and a cosine on arcs): for callers that sample the road ahead many times a tick.
  // same_for_m (may be null) receives a length over which they do not change: every u' in
  // [u_m, u_m + same_for_m) gives the same values (conservative: 0 in bank transitions, 1 um
  // short of the stretch's end; infinite on planes).
  CurvatureBank curvature_bank(double u_m, double* same_for_m = nullptr) const;
  SurfaceSample surface(double u_m, double v_m) const;
  // Wraps u into [0, length) on loops; identity on planes.
  double wrap_u(double u_m) const;

  // Closest point of the world (road, embankments, ground) to p. Each piece is solved by
  // Newton (Gauss-Newton where the Hessian is not positive definite) with its lateral parameter clamped to the piece (an active-set step: when the
  // clamp binds, u minimises the same quadratic model with the lateral step fixed); the pieces
  // are tried nearest first and skipped once their horizontal distance exceeds the best found.
  // The road search starts from p's cross-section at its horizontal foot (exact off bumps and
  // bank transitions); (u0, v0) warm-starts the embankment search when within 1 m of the foot.
  // Stops when the step is below tolerance_m (that step is not taken), after a Newton step below
  // 0.1 sqrt(tolerance_m), or after max_iterations per piece. The sign of
  // signed_distance_m says whether p is above the height field; normal points from the surface
  // to p (the piece normal inside a piece, the direction to p on a crease).
  ClosestPoint closest_point(const Vec3& p, double u0, double v0, double tolerance_m = 1e-10,
                             uint32_t max_iterations = 20) const;
  // Cold start (no warm start).
  ClosestPoint project(const Vec3& p) const;
  // Horizontal foot of p on the centreline (loops only): closed form, the nearest segment wins.
  HorizontalFoot horizontal_foot(const Vec3& p) const;
  // The cross-section beyond the road edge at u on side +1 (left) or -1 (right).
  EdgeSample edge(double u_m, double side) const;
  // Height of the world (road, embankment or ground) straight above/below (x, y).
  double height_m(double x_m, double y_m) const;
  // The same from a horizontal foot already found for (x, y) (height_m = height_at_foot_m(foot)).
  double height_at_foot_m(const HorizontalFoot& foot) const;
  // project(p) with p's horizontal foot already found (the same result, one search fewer).
  ClosestPoint project_at_foot(const Vec3& p, const HorizontalFoot& foot) const;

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
    Vec3 end_m{0, 0, 0};     // position at the segment's end
    double end_cos_heading = 1, end_sin_heading = 0;
    Vec3 centre_m{0, 0, 0};  // arcs: centre of the circle
    Vec3 r0{0, 0, 0}, r1{0, 0, 0};  // arcs: unit radial directions at start and end
    bool wide = false;  // arcs: turns by more than pi
  };
  struct Section {  // centreline frame, bank and bump at u, and their u-derivatives
    Vec3 C, T, N, L, U, dL, dU, ddL, ddU;  // ddL, ddU: second u-derivatives
    double b, db, ddb, k;
  };
  Section section(double u_m) const;
  // A piece point with its first derivatives and, where known, the second ones (for Newton's
  // Hessian; zero makes the step Gauss-Newton).
  struct PieceSample { Vec3 position_m, du, dw, normal; double w_max; Vec3 duu{0, 0, 0}, duw{0, 0, 0}; };
  PieceSample road_piece(double u, double v) const;
  PieceSample ramp_piece(double u, double d, double side) const;
  // Gauss-Newton on one piece with w clamped to [0 or -W, w_max(u)]; returns the point.
  template <class Eval>
  ClosestPoint solve_piece(const Vec3& p, double u, double w, double w_lo, const Eval& eval,
                           double tolerance_m, uint32_t max_iterations) const;
  ClosestPoint closest_point_plane(const Vec3& p, double u0, double v0, double tolerance_m,
                                   uint32_t max_iterations) const;
  CentrelineSample centreline_frame(double u_m, double& cos_h, double& sin_h, int& segment,
                                    double& s_in_segment, bool with_bank = true) const;
  ClosestPoint closest_point_at_foot(const Vec3& p, const HorizontalFoot& foot, double u0, double v0,
                                     double tolerance_m, uint32_t max_iterations) const;
  int segment_index(double u_wrapped) const;
  double bank_at(int segment, double s_in_segment, double* dbank_du, double* ddbank_du2 = nullptr) const;
  double bump_at(double u, double* dbump_du, double* ddbump_du2 = nullptr) const;

  TrackDescription desc_;
  std::vector<SegmentFrame> frames_;
  std::vector<Bollard> bollards_;
  std::vector<WallPiece> wall_pieces_;
  double length_m_ = 0;
  double road_half_width_m_ = 0;
  double min_edge_offset_m_ = 0;  // least horizontal offset of a road edge from the centreline
  double closure_error_m_ = 0;
  double closure_heading_error_rad_ = 0;
};

}  // namespace tunesim
