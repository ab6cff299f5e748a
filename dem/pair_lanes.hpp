#pragma once
// Sphere–sphere contacts evaluated in batches (private to the engine, dem/sim_pairs.cpp): the
// contact law of dem/contact.hpp (JKR or Hertz normal, viscoelastic damping, Mindlin with the
// Coulomb cap) and the sds rolling law, written over structure-of-arrays lanes so that the
// compiler runs several contacts in one SIMD register (SSE: 2, AVX2: 4; the AVX2 clone is chosen
// at run time). The scalar laws stay the reference: every operation is the same IEEE operation
// in the same order as evaluate() and rolling_torques(), no fused multiply-add, so a contact gets
// the same bits either way (tests/dem/test_pair_lanes.cpp). Why: the scalar contact is a chain of
// dependent square roots and divisions (the JKR Newton steps, the rotations and caps); in lanes
// the chains of several contacts overlap (dem/PERFORMANCE.md "Contacts in lanes").
//
// A batch holds contacts of one pair type (one PairConstants); the caller fills the inputs of
// entries [0, n), calls evaluate_contact_lanes, and reads the outputs and the new history.
#include <Eigen/Geometry>
#include <cstddef>
#include <vector>

#include "dem/materials.hpp"
#include "dem/particles.hpp"

namespace auger::dem {

/// The per-entry fields of a ContactLanes batch.
enum LaneField : int {
  // inputs: geometry (d = x_i − x_j, r2 = |d|²), radii, body masses
  kDx,
  kDy,
  kDz,
  kR2,
  kRi,
  kRj,
  kMi,
  kMj,
  // velocities and angular velocities of i and j
  kVix,
  kViy,
  kViz,
  kVjx,
  kVjy,
  kVjz,
  kWix,
  kWiy,
  kWiz,
  kWjx,
  kWjy,
  kWjz,
  // rolling (sds) only: centre of i, clump flags (1: member) and clump centres of mass, 1/I
  kXix,
  kXiy,
  kXiz,
  kCli,
  kCix,
  kCiy,
  kCiz,
  kClj,
  kCjx,
  kCjy,
  kCjz,
  kInvIi,
  kInvIj,
  // history in and out: ξ, θ_r, JKR contact radius, touching (0/1)
  kHxx,
  kHxy,
  kHxz,
  kHrx,
  kHry,
  kHrz,
  kHa,
  kHt,
  // outputs: active (0/1), force on i, a_i × F, rolling torque on i, torque on j
  kAct,
  kFx,
  kFy,
  kFz,
  kTax,
  kTay,
  kTaz,
  kTbx,
  kTby,
  kTbz,
  kTjx,
  kTjy,
  kTjz,
  // work between the passes
  kNx,
  kNy,
  kNz,
  kOv,
  kRs,
  kInvR,
  kMs,
  kLi,
  kLj,
  kVrx,
  kVry,
  kVrz,
  kS,
  kDone,
  kFallback,
  kState,
  kEl,
  kFn,
  kFtx,
  kFty,
  kFtz,
  kSpx,
  kSpy,
  kSpz,
  kCap,
  kFlag,
  kLimit,
  kLaneFields
};

/// A batch of contacts as structure of arrays (field f of entry e at (*this)[f][e]), of a fixed
/// capacity: the field offsets are constants of the code that fills it.
class ContactLanes {
 public:
  /// Entries per batch; also the doubles from one field to the next (11 cache lines: an odd
  /// number, so that one entry's fields spread over the sets of the L1 cache).
  static constexpr int kCapacity = 88;
  ContactLanes() : data_(static_cast<std::size_t>(kLaneFields) * kCapacity, 0.0) {}
  double* operator[](int f) { return data_.data() + static_cast<std::size_t>(f) * kCapacity; }
  const double* operator[](int f) const {
    return data_.data() + static_cast<std::size_t>(f) * kCapacity;
  }

 private:
  std::vector<double> data_;
};

/// One thread's batch in the pair loop: the lanes and, per touching pair of the rows in the
/// batch, its list index, partner and lane (−1: evaluated by the scalar law when the forces are
/// added). Aligned to a cache line: the threads' batches sit side by side in one vector.
struct alignas(64) PairBatch {
  ContactLanes lanes;
  std::vector<int> k, j, lane;
};

/// Whether evaluate_contact_lanes computes this pair type's law: JKR or Hertz normal (not EEPA),
/// rolling friction off or the sds law.
inline bool lanes_evaluate(const PairConstants& pc) {
  return !pc.eepa && (!(pc.mu_r > 0) || pc.rolling == RollingModel::sds);
}

/// The contact law of entries [0, n) of `b` (all of pair type `pc`, lanes_evaluate(pc)), step
/// dt_s: evaluate() of dem/contact.hpp and, where pc.mu_r > 0, rolling_torques() (sds) with the
/// same operations in the same order. Outputs kAct..kTjz and the history fields updated:
/// kTax.. = a_i × F, kTbx.. = the rolling torque on i (0 without rolling), kTj.. = a_j × (−F)
/// plus the rolling torque on j, where a_i = −(r_i − δ/2) n and a_j = (r_j − δ/2) n.
void evaluate_contact_lanes(ContactLanes& b, int n, const PairConstants& pc, double dt_s);

/// rotate_free (dem/clump.hpp) of the n clumps q[0..n), several at once in SIMD lanes, with the
/// same operations in the same order (the same bits; tests/dem/test_pair_lanes.cpp).
void rotate_free_lanes(Eigen::Quaterniond* q, const Vector3* l_world, const Vector3* inertia, int n,
                       double dt_s);

/// ClumpArrays::omega (dem/particles.hpp) of the n clumps: ω = q · ((q̄ · L) ⊘ I) into w[0..n),
/// several at once in SIMD lanes with the same operations in the same order (the same bits).
void omega_lanes(const Eigen::Quaterniond* q, const Vector3* l_world, const Vector3* inertia, int n,
                 Vector3* w);

}  // namespace auger::dem
