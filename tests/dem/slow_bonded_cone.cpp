// The bonded soil on the virtual cone penetrometer (dem/BONDS.md, "Measurement"): on the
// calibration bed of dem/CONE.md with the paper soil's contact law, a bed bonded after settling
// resists the cone far more than the same bed loose, it breaks most bonds near the cone's path and
// none at the floor, the bonds set the step, and halving that step hardly changes the cone index
// (about 4 min of CPU).
#include <gtest/gtest.h>

#include <string>
#include <vector>

#include "core/config.hpp"
#include "dem/scenario_cone.hpp"
#include "tests/dem/support_cases.hpp"

using namespace auger;
using namespace auger::dem;

namespace {

/// Mean cone index over base depths 0–15 mm (the three 5 mm samples), kPa.
double top_cone_index_kpa(const ConeResult& r) {
  double sum = 0;
  int n = 0;
  for (const auto& s : r.samples)
    if (s.base_depth_m >= 0 && s.base_depth_m <= 0.015) sum += s.cone_index_kpa, ++n;
  return n ? sum / n : 0.0;
}

ConeResult run(std::vector<std::string> extra) {
  // The calibration bed (single 2.5 mm spheres, Ø60 mm, 70 mm deep), paper soil (γ = 5.85 J/m²).
  std::vector<std::string> sets{"pairs.soil_soil.surface_energy_j_m2=5.85", "cone.depth_m=0.015"};
  sets.insert(sets.end(), extra.begin(), extra.end());
  ScenarioOptions opt;
  opt.threads = 1;
  opt.quiet = true;
  return simulate_cone(read_cone(test_support::small_cone(sets)), opt);
}

const std::vector<std::string> kBonds{
    "bonds.enabled=true", "bonds.normal_stiffness_pa_m=5.4e8", "bonds.shear_stiffness_pa_m=2.2e8",
    "bonds.tensile_strength_pa=4e5", "bonds.shear_strength_pa=4e5"};

}  // namespace

TEST(BondedCone, BondsRaiseTheConeIndexBreakNearThePathAndConvergeInTheStep) {
  const ConeResult loose = run({});
  const ConeResult bonded = run(kBonds);
  std::vector<std::string> half = kBonds;
  half.emplace_back("bonds.steps_per_period=20");
  const ConeResult bonded_half = run(half);
  const double q_loose = top_cone_index_kpa(loose), q = top_cone_index_kpa(bonded);
  const double q_half = top_cone_index_kpa(bonded_half);
  EXPECT_GT(q_loose, 0);
  EXPECT_GT(q, 5 * q_loose) << "bonded " << q << " kPa, loose " << q_loose << " kPa";
  EXPECT_NEAR(q_half, q, 0.05 * q) << "the cone index at half the bond step";
  EXPECT_EQ(bonded.bonds["time_step_constraint"], "bonds");
  EXPECT_EQ(loose.bonds["time_step_constraint"],
            "dem.jkr_adhesion_steps");  // the paper soil is JKR
  EXPECT_LT(bonded.time_step_s, loose.time_step_s);
  EXPECT_EQ(bonded_half.time_step_s, 0.5 * bonded.time_step_s);
  // Broken bonds: most near the surface, none in the bottom band (the tip stays 15 mm above it).
  const auto& bands = bonded.bonds["bonds_by_depth"];
  ASSERT_GE(bands.size(), 3u);
  EXPECT_GT(bonded.bonds["bonds_broken"].get<int>(), 0);
  EXPECT_GT(bands.front()["broken_fraction"].get<double>(),
            bands.back()["broken_fraction"].get<double>());
  EXPECT_EQ(bands.back()["broken"].get<int>(), 0);
}
