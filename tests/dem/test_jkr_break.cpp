// Where a JKR contact ends (`pairs.<name>.jkr_break`, dem/contact_jkr.hpp, dem/CONTACT_LAWS.md
// "JKR break"): EDEM's a_c and LAMMPS's pull-off-force point, their closed forms, and the
// head-on impact of two paper-soil spheres against the cross-check of validation/jkr-impact.
#include <gtest/gtest.h>

#include <cmath>
#include <numbers>

#include "dem/contact.hpp"
#include "dem/scenarios.hpp"

namespace auger::dem {
namespace {

constexpr double kPi = std::numbers::pi;
constexpr double kGamma = 5.85;      // J/m², the paper's soil (Table 10)
constexpr double kEStar = 1.5385e6;  // Pa, E* of two soil spheres (G 1 MPa, ν 0.35)
constexpr double kRStar = 1e-3;      // m, two 2 mm spheres

double break_radius(double u) { return std::cbrt(u * kPi * kGamma * kRStar * kRStar / kEStar); }

TEST(JkrBreak, EdemEndsAtThreeHalvesAndLammpsAtThreeTimesPiGammaR) {
  const double scale = kPi * kGamma * kRStar;
  EXPECT_NEAR(jkr_force(break_radius(kJkrBreakEdemU), kGamma, kEStar, kRStar) / scale, -1.5, 1e-12);
  EXPECT_NEAR(jkr_force(break_radius(kJkrBreakLammpsU), kGamma, kEStar, kRStar) / scale, -3.0,
              1e-12);
  // LAMMPS's point is the zero-load radius a0 (a0³ = 9 π γ R*²/E*) over 4^(1/3) ...
  EXPECT_NEAR(std::pow(break_radius(kJkrBreakLammpsU), 3) * 4,
              9 * kPi * kGamma * kRStar * kRStar / kEStar, 1e-20);
  // ... and ends the contact at 0.48 of EDEM's separation (both on the stable branch).
  const double d_edem = jkr_overlap(break_radius(kJkrBreakEdemU), kGamma, kEStar, kRStar);
  const double d_lammps = jkr_overlap(break_radius(kJkrBreakLammpsU), kGamma, kEStar, kRStar);
  EXPECT_NEAR(d_lammps / d_edem, 0.4824, 1e-3);
  for (double u : {kJkrBreakEdemU, kJkrBreakLammpsU}) {
    const double k = jkr_break_coefficient(kGamma, kEStar, u);
    EXPECT_NEAR(k * std::cbrt(kRStar), jkr_overlap(break_radius(u), kGamma, kEStar, kRStar), 1e-15);
  }
}

TEST(JkrBreak, PairConstantsFollowTheChoice) {
  const Material soil{"soil", 1e6, 0.35, 1570};
  PairProperties p{0.65, 0.36, 0.0, kGamma};
  const PairConstants edem = make_pair_constants(soil, soil, p);
  p.jkr_break = JkrBreak::lammps;
  const PairConstants lammps = make_pair_constants(soil, soil, p);
  EXPECT_NEAR(std::cbrt(lammps.jkr_break_cube / edem.jkr_break_cube), 0.4824, 1e-3);
}

// Relative approach speed 3 m/s, two 2 mm paper-soil spheres, Δt = 1 % of T_R.
ImpactResult paper_soil_impact(JkrBreak b, double speed) {
  ImpactSpec spec;
  spec.sphere = Material{"soil", 1e6, 0.35, 1570};
  spec.pair = PairProperties{0.65, 0.36, 0.0, kGamma};
  spec.pair.jkr_break = b;
  spec.on_wall = false;
  spec.radius_m = 0.002;
  spec.speed_m_s = speed;
  spec.time_step_fraction = 0.01;
  return simulate_impact(spec);
}

TEST(JkrBreak, HeadOnImpactMatchesLammpsWhenItBreaksWhereLammpsDoes) {
  // LAMMPS 20220106 (Debian), pair granular jkr + Tsuji damping with the restitution that gives
  // our damping coefficient, same Δt (validation/jkr-impact/run.sh): e = 0.4264 at 2 m/s,
  // 0.5066 at 3 m/s, 0.5615 at 5 m/s. An independent 1-D integration of the same law
  // (validation/jkr-impact/ode.py, Δt = 0.2 % T_R) gives 0.4249, 0.5068, 0.5609.
  EXPECT_NEAR(paper_soil_impact(JkrBreak::lammps, 2.0).restitution, 0.4264, 0.006);
  EXPECT_NEAR(paper_soil_impact(JkrBreak::lammps, 3.0).restitution, 0.5066, 0.003);
  EXPECT_NEAR(paper_soil_impact(JkrBreak::lammps, 5.0).restitution, 0.5615, 0.003);
  // EDEM's break (the default) against the same 1-D integration: 0.3643, 0.4786, 0.5478.
  EXPECT_NEAR(paper_soil_impact(JkrBreak::edem, 2.0).restitution, 0.3643, 0.006);
  EXPECT_NEAR(paper_soil_impact(JkrBreak::edem, 3.0).restitution, 0.4786, 0.003);
  EXPECT_NEAR(paper_soil_impact(JkrBreak::edem, 5.0).restitution, 0.5478, 0.003);
}

}  // namespace
}  // namespace auger::dem
