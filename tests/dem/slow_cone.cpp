// Virtual cone penetrometer: small cohesionless runs (zero force before contact, sign and units
// of the cone index, growth with depth; a piston-compacted bed is stronger), and a bed of the
// paper soil in two lifts with the lower one compacted is stronger there, as a slow test (about
// 5 min of CPU).
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <iostream>
#include <numbers>
#include <string>
#include <vector>

#include "core/config.hpp"
#include "core/error.hpp"
#include "dem/scenario_cone.hpp"
#include "meshes/cone.hpp"
#include "tests/dem/support_cases.hpp"

using namespace auger;
using namespace auger::dem;

namespace {

constexpr double kRadius_m = 0.0025;

using auger::dem::test_support::small_cone;

const ConeResult& small_result() {
  static const ConeResult r = [] {
    ScenarioOptions opt;
    opt.threads = 2;
    opt.quiet = true;
    return simulate_cone(read_cone(small_cone()), opt);
  }();
  return r;
}

}  // namespace

TEST(ConeScenario, ZeroForceBeforeContact) {
  const ConeResult& r = small_result();
  ASSERT_GT(r.spheres, 1000u);
  ASSERT_FALSE(std::isnan(r.first_contact_base_depth_m));
  const double h = meshes::ConeGeometry{}.height_m();
  // The first touch is near the surface: no sphere top stands more than a diameter or so above
  // the mean column top, and the tip is in the bed by then.
  const double first_tip = r.first_contact_base_depth_m + h;
  EXPECT_GT(first_tip, -3 * kRadius_m);
  EXPECT_LT(first_tip, 2 * kRadius_m);
  int in_air = 0;
  for (const auto& s : r.samples)
    if (s.tip_depth_m + 0.5 * 0.005 < first_tip) {  // whole interval before the first contact
      EXPECT_EQ(s.cone_force_n, 0.0) << s.tip_depth_m;
      EXPECT_EQ(s.shaft_force_n, 0.0);
      ++in_air;
    }
  EXPECT_GE(in_air, 2);
}

// cone.bed_csv: the prepared bed a run writes is pushed into again without being re-made (same
// spheres, same surface), and the reloaded bed (at rest, without contact history) reads about the
// same cone index.
TEST(ConeScenario, APreparedBedIsPushedAgainFromItsCsv) {
  const std::filesystem::path dir = std::filesystem::temp_directory_path() / "auger_cone_bed_csv";
  std::filesystem::remove_all(dir);
  ScenarioOptions opt;
  opt.threads = 2;
  opt.quiet = true;
  opt.out_dir = dir;
  const ConeResult first = simulate_cone(read_cone(small_cone()), opt);
  ASSERT_TRUE(std::filesystem::is_regular_file(dir / "bed.csv"));
  EXPECT_TRUE(first.bed_csv.empty());
  opt.out_dir.clear();
  const std::string csv = (dir / "bed.csv").string();
  const ConeResult again =
      simulate_cone(read_cone(small_cone({"cone.bed_csv=\"" + csv + "\""})), opt);
  EXPECT_EQ(again.bed_csv, csv);
  EXPECT_EQ(again.spheres, first.spheres);
  EXPECT_EQ(again.particles, first.particles);
  EXPECT_EQ(again.surface_z_m, first.surface_z_m);  // the same positions, to the last bit
  EXPECT_LT(again.steps, first.steps);              // no fill and settling
  auto mean_deep = [](const ConeResult& r) {
    double sum = 0;
    int n = 0;
    for (const auto& s : r.samples)
      if (s.base_depth_m > 0.01) sum += s.cone_index_kpa, ++n;
    return n ? sum / n : 0.0;
  };
  ASSERT_GT(mean_deep(first), 0.0);
  EXPECT_NEAR(mean_deep(again) / mean_deep(first), 1.0, 0.25);
  std::cout << "cone index below 10 mm: prepared " << mean_deep(first) << " kPa, reloaded "
            << mean_deep(again) << " kPa\n";
  std::filesystem::remove_all(dir);
}

TEST(ConeScenario, UnitsAndSignOfTheConeIndex) {
  const ConeResult& r = small_result();
  EXPECT_NEAR(r.base_area_m2, std::numbers::pi * 0.01 * 0.01, 1e-15);
  double deepest = 0;
  for (const auto& s : r.samples) {
    EXPECT_DOUBLE_EQ(s.cone_index_kpa, s.cone_force_n / r.base_area_m2 / 1e3);
    EXPECT_NEAR(s.tip_depth_m - s.base_depth_m, meshes::ConeGeometry{}.height_m(), 1e-12);
    if (s.base_depth_m > 0.01) {
      // The soil resists the downward push: positive force on the cone, positive index.
      EXPECT_GT(s.cone_force_n, 0.0) << s.base_depth_m;
      deepest = s.cone_index_kpa;
    }
  }
  EXPECT_GT(deepest, 0.0);
  EXPECT_GE(r.max_cone_index_kpa, deepest);
  const nlohmann::json j = cone_summary(read_cone(small_cone()), r);
  EXPECT_EQ(j["scenario"], "cone");
  ASSERT_EQ(j["cone_index_profile"].size(), r.samples.size());
  EXPECT_DOUBLE_EQ(j["cone_index_profile"].back()["cone_index_kpa"].get<double>(),
                   r.samples.back().cone_index_kpa);
  EXPECT_DOUBLE_EQ(j["max_cone_index_kpa"].get<double>(), r.max_cone_index_kpa);
}

TEST(ConeScenario, CohesionlessIndexGrowsAboutLinearlyWithDepth) {
  // Cohesionless bearing capacity q_c = γ' z N_q: proportional to the depth once the cone is in.
  const ConeResult& r = small_result();
  std::vector<double> z, q;
  for (const auto& s : r.samples)
    if (s.tip_depth_m > 0.5 * meshes::ConeGeometry{}.height_m()) {
      z.push_back(s.tip_depth_m);
      q.push_back(s.cone_index_kpa);
    }
  ASSERT_GE(z.size(), 6u);
  // Least-squares line and its correlation.
  const double n = static_cast<double>(z.size());
  double mz = 0, mq = 0;
  for (std::size_t k = 0; k < z.size(); ++k) mz += z[k] / n, mq += q[k] / n;
  double szz = 0, sqq = 0, szq = 0;
  for (std::size_t k = 0; k < z.size(); ++k) {
    szz += (z[k] - mz) * (z[k] - mz);
    sqq += (q[k] - mq) * (q[k] - mq);
    szq += (z[k] - mz) * (q[k] - mq);
  }
  const double slope = szq / szz, corr = szq / std::sqrt(szz * sqq);
  EXPECT_GT(slope, 0.0);
  EXPECT_GT(corr, 0.8);
  // Roughly proportional: the line's intercept at the surface is small beside the deepest value.
  const double intercept = mq - slope * mz;
  EXPECT_LT(std::abs(intercept), 0.5 * q.back());
}

namespace {

/// Mean cone index over the samples whose cone base is between the surface and `max_depth_m`.
double mean_index_base_in(const ConeResult& r, double max_depth_m) {
  double sum = 0;
  int n = 0;
  for (const auto& s : r.samples)
    if (s.base_depth_m >= 0 && s.base_depth_m <= max_depth_m) sum += s.cone_index_kpa, ++n;
  return n > 0 ? sum / n : std::nan("");
}

}  // namespace

TEST(ConeScenario, PistonCompactionRaisesTheConeIndex) {
  // The same bed, loaded by a piston to 20 kPa (about 20 times the overburden at its floor),
  // unloaded and removed before the push: denser and stronger than the bed settled by gravity.
  // The compacted surface is lower, so the cone stops 20 mm deep (the tip above the floor).
  constexpr double kPressure_pa = 20000, kDepth_m = 0.02;
  ScenarioOptions opt;
  opt.threads = 2;
  opt.quiet = true;
  const ConeResult c = simulate_cone(
      read_cone(small_cone({"cone.compaction_pressure_pa=20000", "cone.depth_m=0.02"})), opt);
  const ConeResult& loose = small_result();
  EXPECT_EQ(loose.compaction_peak_pa, 0.0);
  EXPECT_EQ(loose.surface_z_settled_m, loose.surface_z_m);
  EXPECT_GE(c.compaction_peak_pa, kPressure_pa);
  EXPECT_GT(c.compaction_hold_pa, 0.5 * kPressure_pa);  // relaxes while held, but stays loaded
  EXPECT_LE(c.compaction_hold_pa, 1.5 * kPressure_pa);
  EXPECT_GT(c.piston_travel_m, 0.0);
  // Same fill (same seed): the piston lowered the surface and densified the core.
  EXPECT_EQ(c.solid_fraction_settled, loose.solid_fraction_settled);
  EXPECT_LT(c.surface_z_m, c.surface_z_settled_m - 0.2 * kRadius_m);
  EXPECT_GT(c.solid_fraction, c.solid_fraction_settled);
  // Still zero before the first contact; then a clearly higher index once the base is in.
  EXPECT_EQ(c.samples.front().cone_force_n, 0.0);
  const double q_loose = mean_index_base_in(loose, kDepth_m),
               q_dense = mean_index_base_in(c, kDepth_m);
  EXPECT_GT(q_dense, 1.2 * q_loose) << q_dense << " vs " << q_loose << " kPa";
}

namespace {

/// Mean cone index over the samples whose cone tip is between `lo_m` and `hi_m` below the surface.
double mean_index_tip_in(const ConeResult& r, double lo_m, double hi_m) {
  double sum = 0;
  int n = 0;
  for (const auto& s : r.samples)
    if (s.tip_depth_m >= lo_m && s.tip_depth_m <= hi_m) sum += s.cone_index_kpa, ++n;
  return n > 0 ? sum / n : std::nan("");
}

}  // namespace

TEST(ConeScenario, LowerLiftCompactedHarderIsStronger) {
  // The small bed of the paper's cohesive soil (γ = 5.85 J/m²; a cohesionless bed forgets most of
  // a piston once unloaded) in two lifts, 40 mm below 30 mm, twice: the lower lift pressed by the
  // piston to 20 kPa, and not pressed at all (the control: same fills, same lifts). The pressed
  // bed reads more with the tip in its lower lift than in its upper one, and clearly more there
  // than the control (measured: ×1.27). Tip depths are taken below each bed's surface, the lift
  // boundary at each bed's own. The cone also feels the pressed lift from the upper one (×1.28 with
  // the tip in the upper half of the upper lift): its zone of influence ahead of the tip, a few
  // cone diameters, is longer than the 1.5 D lift (dem/CONE.md "Lifts"), so no ratio between the
  // zones is asserted.
  ScenarioOptions opt;
  opt.threads = 2;
  opt.quiet = true;
  auto run = [&](const std::string& pressures) {
    return simulate_cone(
        read_cone(small_cone({"pairs.soil_soil.surface_energy_j_m2=5.85",
                              "soil.lifts.thickness_m=[0.04, 0.03]",
                              "soil.lifts.pressure_pa=" + pressures, "cone.depth_m=0.02"})),
        opt);
  };
  const ConeResult c = run("[20000.0, 0.0]");
  const ConeResult u = run("[0.0, 0.0]");
  ASSERT_EQ(c.lifts.size(), 2u);
  ASSERT_EQ(u.lifts.size(), 2u);
  EXPECT_GE(c.lifts[0].piston.peak_pressure_pa, 20000.0);
  EXPECT_GT(c.lifts[0].piston.travel_m, 0.0);
  EXPECT_LT(c.lifts[0].surface_m, c.lifts[0].surface_settled_m);
  EXPECT_EQ(c.lifts[1].piston.steps, 0);  // no piston on the upper lift
  EXPECT_EQ(c.lifts[1].surface_m, c.lifts[1].surface_settled_m);
  EXPECT_EQ(u.lifts[0].piston.steps, 0);
  EXPECT_EQ(c.compaction_peak_pa, 0.0);  // no whole-bed piston
  EXPECT_EQ(c.lifts[0].bodies, u.lifts[0].bodies);
  struct Zones {
    double up, down, upper_m;
  };
  auto zones = [](const ConeResult& r) {
    const double upper =
        r.surface_z_m - r.lifts[0].surface_m;  // the upper lift in the finished bed
    return Zones{mean_index_tip_in(r, 0.5 * upper, upper),
                 mean_index_tip_in(r, upper + 4 * kRadius_m, 1.0), upper};
  };
  const Zones zc = zones(c), zu = zones(u);
  ASSERT_GT(zc.upper_m, 4 * kRadius_m);
  ASSERT_FALSE(std::isnan(zc.up) || std::isnan(zc.down) || std::isnan(zu.up) ||
               std::isnan(zu.down));
  std::cerr << "pressed: " << zc.up << " -> " << zc.down << " kPa (upper lift " << zc.upper_m
            << " m); not pressed: " << zu.up << " -> " << zu.down << " kPa (" << zu.upper_m
            << " m)\n";  // the numbers of dem/CONE.md
  EXPECT_GT(zc.down, zc.up);
  EXPECT_GT(zc.down, 1.15 * zu.down);
}

// The JKR adhesion limit (dem.jkr_adhesion_steps, dem/VALIDATION.md "Time step of the JKR soils"):
// on one bed of the paper soil, the cone index at the default rule and at half its step agree
// within 5 %, and the seed paper's 25 % T_R reads lower (measured 30.6 against 38.4 and 37.1 kPa on
// one thread). About 2 min of one core.
TEST(ConeScenario, TheJkrConeIndexIsConvergedAtTheDefaultStepRule) {
  const std::filesystem::path dir = std::filesystem::temp_directory_path() / "auger_cone_jkr_step";
  std::filesystem::remove_all(dir);
  ScenarioOptions opt;
  opt.threads = 1;
  opt.quiet = true;
  opt.out_dir = dir;
  const std::vector<std::string> paper{"pairs.soil_soil.surface_energy_j_m2=5.85",
                                       "cone.depth_m=0.015"};
  auto with = [&](std::vector<std::string> extra) {
    extra.insert(extra.begin(), paper.begin(), paper.end());
    return small_cone(extra);
  };
  simulate_cone(read_cone(with({"dem.jkr_adhesion_steps=0"})), opt);  // the bed, made at 25 % T_R
  opt.out_dir.clear();
  const std::string bed = "cone.bed_csv=\"" + (dir / "bed.csv").string() + "\"";
  auto q = [](const ConeResult& r) { return mean_index_base_in(r, 0.015); };
  const ConeResult paper_step =
      simulate_cone(read_cone(with({bed, "dem.jkr_adhesion_steps=0"})), opt);
  const ConeResult rule = simulate_cone(read_cone(with({bed})), opt);
  const ConeResult half = simulate_cone(read_cone(with({bed, "dem.jkr_adhesion_steps=6"})), opt);
  EXPECT_EQ(rule.step_constraint, "dem.jkr_adhesion_steps");
  EXPECT_NEAR(half.time_step_s, 0.5 * rule.time_step_s, 1e-15);
  ASSERT_GT(q(rule), 0.0);
  EXPECT_NEAR(q(half) / q(rule), 1.0, 0.05) << q(half) << " vs " << q(rule) << " kPa";
  EXPECT_LT(q(paper_step), 0.9 * q(rule)) << "25 % T_R: " << q(paper_step) << " kPa";
  std::cout << "cone index 0-15 mm: 25 % T_R " << q(paper_step) << " kPa, default rule " << q(rule)
            << " kPa, half " << q(half) << " kPa\n";
  std::filesystem::remove_all(dir);
}
