// The Coulomb cap of the tangential force (`pairs.<name>.tangential_cap`, dem/contact.hpp
// MindlinTangential; dem/CONTACT_LAWS.md "Coulomb cap"): "total" holds spring + damping to
// μs·F (LAMMPS), "spring" only the spring (LIGGGHTS 3.8), so a contact that forms while sliding
// carries the damping force c_t v_t in its first step.
#include <gtest/gtest.h>

#include <cmath>
#include <numbers>

#include "dem/contact.hpp"

namespace auger::dem {
namespace {

constexpr double kR = 0.004;
const Material kSoil{"soil", 1.0e6, 0.35, 1570};
const Material kSteel{"steel", 7.94e10, 0.30, 7850};

struct FirstStep {
  Vec3 ft;
  double cap, damping_force;
};
// A 4 mm soil sphere 20 µm into a steel plane, sliding along it at v from its first step.
FirstStep first_step(bool spring_only, double v) {
  PairProperties p{0.2, 0.5, 0.0, 0.0};
  p.tangential_cap_spring = spring_only;
  const PairConstants pc = make_pair_constants(kSoil, kSteel, p);
  const double m = 1570 * 4.0 / 3.0 * std::numbers::pi * kR * kR * kR;
  const ContactGeometry g{Vec3::UnitZ(), 20e-6, kR, m, Vec3(v, 0, 0)};
  ContactHistory h;
  const double dt = 1e-7;  // a tiny first spring increment: the damping dominates
  const ContactResult r = evaluate(HertzMindlin{}, pc, g, h, dt);
  const double a = std::sqrt(kR * 20e-6);
  const double c_t = ViscoelasticDamping{}.tangential_coefficient(pc, a, m);
  const Vec3 ft = r.force_on_i - r.force_on_i.dot(g.n) * g.n;
  return {ft, pc.mu_s * r.rolling_limit_n, c_t * v};
}

TEST(TangentialCap, TotalHoldsSpringAndDampingToTheCoulombLimit) {
  const FirstStep s = first_step(false, 0.05);
  ASSERT_GT(s.damping_force, 2 * s.cap);  // the case is one where the choice matters
  EXPECT_NEAR(s.ft.norm() / s.cap, 1.0, 1e-12);
  EXPECT_LT(s.ft.x(), 0);  // against the sliding
}

TEST(TangentialCap, SpringOnlyLetsTheFirstStepCarryTheDamping) {
  const FirstStep s = first_step(true, 0.05);
  // F_t = −S_t v dt − c_t v with the spring part far below the cap: LIGGGHTS's first step.
  EXPECT_GT(s.ft.norm(), 2 * s.cap);
  EXPECT_NEAR(s.ft.norm() / s.damping_force, 1.0, 1e-3);
}

TEST(TangentialCap, BothAgreeBelowTheLimit) {
  // Slow sliding: spring + damping below the cap, no cap applies to either.
  const FirstStep a = first_step(false, 1e-6), b = first_step(true, 1e-6);
  EXPECT_LT(a.ft.norm(), a.cap);
  EXPECT_EQ(a.ft, b.ft);
}

}  // namespace
}  // namespace auger::dem
