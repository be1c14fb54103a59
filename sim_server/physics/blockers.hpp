#pragma once
// Blockers (bollards, walls) against the chassis box: penalty spring-damper contacts with
// regularised Coulomb friction, F = max(0, k p - c v_n) n - min(k_f, mu F_n / |v_t|) v_t.
// k = 1e6 N/m, c = 5e4 N s/m (~0.7 of critical for the whole car, c dt / m_eff < 1 for a corner
// hit, m_eff ~ 300 kg), mu = 0.3, k_f = 4000 N s/m.
// Wall corners are summed in mirror pairs (y and -y corners first), so mirrored runs against
// mirrored walls stay mirrored in floating point.
#include <array>

#include "sim_server/physics/car_params.hpp"
#include "sim_server/physics/car_state.hpp"
#include "sim_server/physics/track.hpp"

namespace tunesim {

constexpr int kMaxBlockerCandidates = 16;
struct BlockerCandidate {
  bool is_bollard = false;
  int index = 0;
};
struct BlockerCandidates {
  std::array<BlockerCandidate, kMaxBlockerCandidates> items{};
  int count = 0;
};

// Blockers within reach of the chassis this tick (bounding circle of the box plus 3 m).
BlockerCandidates find_blocker_candidates(const ChassisState& c, const BodyParams& b, const Track& track);

struct BlockerContact {
  bool contact = false;
  double normal_speed_m_per_s = 0;  // largest approach speed among the touching points
};

// Adds the blockers' force and torque about the centre of mass (world frame). contact may be null.
void blocker_forces(const BlockerCandidates& candidates, const Track& track, const BodyParams& b, const Vec3& pos,
                    const Mat3& R, const Vec3& v, const Vec3& w, Vec3& force, Vec3& torque, BlockerContact* contact);

}  // namespace tunesim
