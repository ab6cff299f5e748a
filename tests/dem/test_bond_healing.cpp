// Healing of bonds under pressure (dem/simulation.hpp BondHealing, dem/BONDS.md "Healing"): a
// pair held at a contact stress heals after the healing time and not before, a stress below the
// threshold or an impact shorter than the healing time never heals, a healed bond breaks at its
// reduced strength by the closed form and heals again when pressed again, and an intact bond is
// never a candidate.
#include <gtest/gtest.h>

#include <cmath>
#include <numbers>

#include "core/error.hpp"
#include "dem/simulation.hpp"
#include "tests/dem/support_bonds.hpp"

using namespace auger;
using namespace auger::dem;

namespace {

constexpr double kR = test_support::kBondTestRadius;
constexpr double kPi = std::numbers::pi;
constexpr double kG = 1e8, kNu = 0.3;      // shear modulus, Poisson ratio
constexpr double kEStar = kG / (1 - kNu);  // E/(2(1 − ν²)) with E = 2G(1 + ν)

int add_soil(Simulation& sim, double density) {
  const int m = sim.add_material(Material{"soil", kG, kNu, density});
  sim.set_pair(m, m, PairProperties{0.5, 0.5, 0.0, 0.0});
  return m;
}

/// The healing stress of two equal spheres at `overlap`: Hertz force over π R̄².
double hertz_stress(double overlap) {
  const double r_star = kR / 2;
  const double f = 4.0 / 3.0 * kEStar * std::sqrt(r_star) * std::pow(overlap, 1.5);
  return f / (kPi * std::pow(0.5 * kR, 2));
}

/// Two spheres so heavy that their contact hardly moves them, overlapping by `overlap`.
void add_heavy_pair(Simulation& sim, double overlap, const Vector3& v0 = Vector3::Zero()) {
  const int m = add_soil(sim, 1e11);
  sim.add_sphere(Vector3(0, 0, 0), kR, m, -v0);
  sim.add_sphere(Vector3(2 * kR - overlap, 0, 0), kR, m, v0);
}

BondHealing healing(double pressure_pa, double time_s, double ratio, double interval_s) {
  BondHealing h;
  h.pressure_pa = pressure_pa;
  h.time_s = time_s;
  h.strength_ratio = ratio;
  h.check_interval_s = interval_s;
  return h;
}

}  // namespace

TEST(BondHealing, APairHeldAboveTheStressHealsAfterTheHealingTimeAndNotBefore) {
  const double dt = 1e-6, overlap = 1e-5, hold = 2e-4, every = 2e-5;
  const double p = hertz_stress(overlap);
  for (const double factor : {0.9, 1.1}) {
    Simulation sim(test_support::no_gravity(dt));
    add_heavy_pair(sim, overlap);
    sim.set_bond_parameters(test_support::stiff_bond_params());
    sim.set_bond_healing(healing(factor * p, hold, 0.5, every));
    std::int64_t healed_at = -1;
    for (int k = 1; k <= 1000 && healed_at < 0; ++k) {
      sim.step();
      if (!sim.bonds().empty()) healed_at = k;
    }
    if (factor > 1) {
      EXPECT_LT(healed_at, 0) << "a pair pressed below the healing stress healed";
      EXPECT_TRUE(sim.heal_candidates().empty());
      continue;
    }
    // First seen pressed at the first check (t = every), healed at the first check at least
    // `hold` later.
    ASSERT_GT(healed_at, 0);
    EXPECT_NEAR(healed_at * dt, every + hold, 0.5 * dt);
    const Bond& b = sim.bonds()[0];
    EXPECT_TRUE(b.state.intact);
    EXPECT_FALSE(b.bed);
    EXPECT_EQ(b.heals, 1);
    EXPECT_EQ(b.strength_scale, 0.5);
    EXPECT_EQ(sim.bonds_healed(), 1);
    EXPECT_TRUE(sim.heal_candidates().empty());
    // Stress-free where it formed, at the middle of the overlap.
    EXPECT_NEAR(b.formed_z_m, 0.0, 1e-15);
    EXPECT_NEAR(b.state.normal_force_n, 0.0, 1e-12);
  }
}

TEST(BondHealing, AnImpactShorterThanTheHealingTimeDoesNotHeal) {
  // Two light spheres meet at 0.2 m/s: the Hertz contact lasts ~ 2.87 (m*²/(R* E*²) v)^(1/5).
  const double dt = 2e-7, v = 0.1;
  const double m = 2500 * 4.0 / 3.0 * kPi * kR * kR * kR;
  const double t_contact =
      2.87 * std::pow(std::pow(m / 2, 2) / (kR / 2 * kEStar * kEStar * 2 * v), 0.2);
  ASSERT_GT(t_contact, 50 * dt);
  for (const double hold : {3 * t_contact, 0.0}) {
    Simulation sim(test_support::no_gravity(dt));
    const int mat = add_soil(sim, 2500);
    sim.add_sphere(Vector3(0, 0, 0), kR, mat, Vector3(v, 0, 0));
    sim.add_sphere(Vector3(2 * kR + 1e-6, 0, 0), kR, mat, Vector3(-v, 0, 0));
    sim.set_bond_parameters(test_support::stiff_bond_params());
    // The impact's peak stress is far above this; a check every 5 steps.
    sim.set_bond_healing(healing(0.01 * hertz_stress(1e-5), hold, 0.5, 5 * dt));
    double peak_overlap = 0;
    for (int k = 0; k < static_cast<int>(4 * t_contact / dt); ++k) {
      sim.step();
      peak_overlap =
          std::max(peak_overlap, 2 * kR - (sim.spheres().x[1] - sim.spheres().x[0]).norm());
    }
    EXPECT_GT(hertz_stress(peak_overlap), 5 * sim.bond_healing().pressure_pa);
    if (hold > 0)
      EXPECT_EQ(sim.bonds_healed(), 0) << "an impact of " << t_contact << " s healed";
    else
      EXPECT_GE(sim.bonds_healed(), 1) << "with no healing time the impact heals";
  }
}

TEST(BondHealing, AHealedBondBreaksAtItsReducedStrengthAndHealsAgainWhenPressed) {
  const double dt = 1e-6, overlap = 1e-5, ratio = 0.4;
  Simulation sim(test_support::no_gravity(dt));
  add_heavy_pair(sim, overlap);
  const BondParameters bp = test_support::stiff_bond_params();
  sim.set_bond_parameters(bp);
  sim.set_bond_healing(healing(0.5 * hertz_stress(overlap), 1e-5, ratio, 5e-6));
  sim.run(50);
  ASSERT_EQ(sim.bonds().size(), 1u);
  ASSERT_TRUE(sim.bonds()[0].state.intact);
  // Pull apart at 1 mm/s each: the healed bond opens from where it formed and breaks where
  // k̄n u reaches ratio · σ̄c (the pull test of an intact bond breaks at σ̄c).
  const double d0 = (sim.spheres().x[1] - sim.spheres().x[0]).norm();
  sim.spheres().v[0] = Vector3(-1e-3, 0, 0);
  sim.spheres().v[1] = Vector3(1e-3, 0, 0);
  double u_break = -1;
  for (int k = 0; k < 40000 && u_break < 0; ++k) {
    sim.step();
    if (!sim.bonds()[0].state.intact)
      u_break = (sim.spheres().x[1] - sim.spheres().x[0]).norm() - d0;
  }
  ASSERT_GT(u_break, 0);
  EXPECT_NEAR(bp.normal_stiffness_pa_m * u_break, ratio * bp.tensile_strength_pa,
              bp.normal_stiffness_pa_m * 2 * 2e-3 * dt);
  EXPECT_EQ(sim.bonds()[0].breaks, 1);
  EXPECT_EQ(sim.bonds()[0].broken_step, sim.step_count());
  // Pushed back into the same overlap it heals again, into the same record.
  sim.spheres().x[1] = sim.spheres().x[0] + Vector3(2 * kR - overlap, 0, 0);
  sim.spheres().v[0] = sim.spheres().v[1] = Vector3::Zero();
  sim.run(60);
  ASSERT_EQ(sim.bonds().size(), 1u);
  EXPECT_TRUE(sim.bonds()[0].state.intact);
  EXPECT_EQ(sim.bonds()[0].heals, 2);
  EXPECT_EQ(sim.bonds_healed(), 2);
}

TEST(BondHealing, AnIntactBondIsNeverACandidateAndBadParametersAreRefused) {
  Simulation sim(test_support::no_gravity(1e-6));
  add_heavy_pair(sim, 1e-5);
  EXPECT_THROW(sim.set_bond_healing(healing(1e3, 1e-5, 0.5, 5e-6)), InputError)
      << "healing needs the bond parameters";
  sim.set_bond_parameters(test_support::stiff_bond_params());
  EXPECT_EQ(sim.form_bonds(0.05), 1u);
  sim.set_bond_healing(healing(1.0, 0.0, 0.5, 1e-6));
  sim.run(100);
  EXPECT_EQ(sim.bonds_healed(), 0);
  EXPECT_TRUE(sim.bonds()[0].bed);
  EXPECT_TRUE(sim.heal_candidates().empty());
  EXPECT_THROW(sim.set_bond_healing(healing(-1, 1e-5, 0.5, 1e-6)), InputError);
  EXPECT_THROW(sim.set_bond_healing(healing(1e3, 1e-5, 0.0, 1e-6)), InputError);
  EXPECT_THROW(sim.set_bond_healing(healing(1e3, 1e-5, 0.5, 0.0)), InputError);
}
