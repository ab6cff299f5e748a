// Soil-bin drilling: a small end-to-end case (signs, units, zero load before contact), the bed
// cache, the sign of the drive torque on a turning mesh, and the [soil] building blocks.
#include <fmt/format.h>
#include <gtest/gtest.h>
#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <map>
#include <numbers>
#include <random>
#include <set>

#include "core/config.hpp"
#include "core/error.hpp"
#include "dem/auger_loads.hpp"
#include "dem/mesh_contact.hpp"
#include "dem/scenario_drill.hpp"
#include "dem/simulation.hpp"
#include "dem/soil.hpp"
#include "dem/time_step.hpp"
#include "io/csv.hpp"
#include "io/vtk.hpp"
#include "meshes/auger.hpp"
#include "meshes/trimesh.hpp"
#include "tests/dem/support_cases.hpp"

using namespace auger;
using namespace auger::dem;
using auger::dem::test_support::small_drill;

namespace {

std::filesystem::path temp_dir(const std::string& name) {
  // The process id keeps two builds running this test at once (several build folders) apart.
  const auto d = std::filesystem::temp_directory_path() /
                 ("auger_test_drill_" + std::to_string(::getpid()) + "_" + name);
  std::filesystem::remove_all(d);
  std::filesystem::create_directories(d);
  return d;
}

}  // namespace

TEST(DrillScenario, SmallCaseSignsUnitsAndZeroBeforeContact) {
  const auto cache = temp_dir("cache");
  const auto out = temp_dir("out");
  const Config cfg = small_drill(cache);
  ScenarioOptions opt;
  opt.threads = 1;
  opt.quiet = true;
  opt.out_dir = out;
  const DrillResult r = simulate_drill(read_drill(cfg), opt);
  ASSERT_GT(r.spheres, 200u);
  ASSERT_FALSE(r.samples.empty());
  // Highest particle top above the measured surface: no sample before the tip reaches it can
  // carry a load, and those loads must be exactly zero (no contact, no force).
  double top = 0;
  int before = 0;
  for (const auto& s : r.samples) {
    if (s.depth_m < -0.006) {  // tip more than two radii above the mean surface
      ++before;
      EXPECT_EQ(s.torque_nm, 0.0) << "t = " << s.t_s;
      EXPECT_EQ(s.blade.fx_n, 0.0);
      EXPECT_EQ(s.blade.fy_n, 0.0);
      EXPECT_EQ(s.blade.fz_n, 0.0);
      EXPECT_EQ(s.auger_fy_n, 0.0);
    }
    top = std::max(top, s.depth_m);
  }
  EXPECT_GE(before, 3);
  EXPECT_NEAR(top, 0.018,
              0.0015);  // the run ends at the target depth (one sample interval of feed)
  // Signs (PHYSICS.md): the soil resists the rotation (M > 0, Fx > 0) and pushes the auger back up.
  const nlohmann::json sum = drill_summary(read_drill(cfg), r);
  EXPECT_GT(sum["mean_torque_nm"].get<double>(), 0.0);
  EXPECT_GT(sum["max_torque_nm"].get<double>(), 0.0);
  EXPECT_GT(sum["max_fx_n"].get<double>(), 0.0);
  double axial = 0;
  for (const auto& s : r.samples) axial += s.auger_fy_n;
  EXPECT_GT(axial, 0.0);
  // Units: P = M ω + Fy v in W; the paper's kW = M n / 9550 with the peak M.
  const double omega = 200.0 * 2 * std::numbers::pi / 60.0;
  for (const auto& s : r.samples)
    EXPECT_NEAR(s.power_w, s.torque_nm * omega + s.blade.fy_n * 0.1, 1e-12);
  EXPECT_NEAR(sum["power_paper_kw"].get<double>(),
              sum["max_torque_nm"].get<double>() * 200.0 / 9550.0, 1e-15);
  EXPECT_TRUE(std::filesystem::exists(out / "drill_series.csv"));
  EXPECT_TRUE(std::filesystem::exists(out / "drill_loads.h5"));
  EXPECT_TRUE(std::filesystem::exists(out / "torque_vs_time.svg"));
  EXPECT_FALSE(r.bed_from_cache);

  // The bed is cached: a second run at another speed reuses it; another radius does not.
  double made = 0;
  bool cached = false;
  const auto again = prepare_bed(read_drill(small_drill(cache, {"drill.speed_rpm=300"})), 1, 1,
                                 true, made, cached);
  EXPECT_TRUE(cached);
  EXPECT_EQ(again, r.bed_csv);
  EXPECT_EQ(made, 0.0);
}

TEST(DrillScenario, TurningMeshFeelsPositiveDriveTorque) {
  // A horizontal steel disc turning clockwise seen from above (−ω e_z, as the auger) under a
  // resting soil sphere: friction drags the sphere along, so the soil resists the rotation and the
  // drive torque M = −(Σ (x − p) × F)·ω̂ is positive, both exactly and from triangle centroids.
  SimulationSettings st;
  st.time_step_s = 2e-5;
  st.skin_m = 0.0005;
  Simulation sim(st);
  Material soil{"soil", 1e6, 0.35, 1570}, steel{"steel", 7.94e10, 0.3, 7850};
  const int ms = sim.add_material(soil), mw = sim.add_material(steel);
  PairProperties p;
  p.restitution = 0.3;
  p.static_friction = 0.5;
  sim.set_pair(ms, ms, p);
  sim.set_pair(ms, mw, p);
  const double r = 0.003;
  sim.add_sphere(Vector3(0.03, 0, r - 1e-6), r, ms);
  MeshWall disc;
  disc.name = "disc";
  disc.mesh = meshes::make_rectangle(Vector3(-0.05, -0.05, 0), Vector3(0.1, 0, 0),
                                     Vector3(0, 0.1, 0), 0.01);
  disc.material = mw;
  disc.motion.axis = Vector3::UnitZ();
  disc.motion.angular_speed_rad_s = -5.0;
  sim.add_mesh(std::move(disc));
  const Vector3 w_hat = -Vector3::UnitZ();
  double m_exact = 0, m_centroid = 0;
  for (int k = 0; k < 200; ++k) {
    sim.step();
    const MeshWall& m = sim.meshes()[0];
    m_exact += -m.torque_nm.dot(w_hat);
    AugerLoadAccumulator acc(m.motion.axis_point(sim.time_s()), w_hat, -Vector3::UnitZ());
    const Eigen::Matrix3d rot = m.motion.rotation(sim.time_s());
    for (std::size_t t = 0; t < m.mesh.triangles.size(); ++t) {
      const auto& tr = m.mesh.triangles[t];
      const Vector3 c =
          (m.mesh.vertices[tr[0]] + m.mesh.vertices[tr[1]] + m.mesh.vertices[tr[2]]) / 3.0;
      acc.add(rot * c, m.load_n[t]);
    }
    m_centroid += acc.loads().torque_nm;
  }
  EXPECT_GT(m_exact, 0.0);
  EXPECT_GT(m_centroid, 0.0);
}

TEST(Soil, LognormalRadiiHaveTheirMedianAndSpread) {
  SoilSpec s;
  s.radius_m = 0.004;
  s.log_sd = 0.3;
  s.truncate_sd = 3.0;
  const auto r = lognormal_radii(s, 20000, 7);
  double mean_log = 0, var_log = 0;
  for (double v : r) mean_log += std::log(v / s.radius_m);
  mean_log /= static_cast<double>(r.size());
  for (double v : r) var_log += std::pow(std::log(v / s.radius_m) - mean_log, 2);
  var_log /= static_cast<double>(r.size() - 1);
  EXPECT_NEAR(mean_log, 0.0, 0.01);  // 4 standard errors: 4 · 0.3 / sqrt(20000) = 0.0085
  EXPECT_NEAR(std::sqrt(var_log), 0.3 * 0.986, 0.006);  // truncation at ±3σ shrinks σ by 1.4 %
  for (double v : r) {
    EXPECT_LE(v, s.max_soil_radius_m() * (1 + 1e-12));
    EXPECT_GE(v, s.min_soil_radius_m() * (1 - 1e-12));
  }
}

TEST(Soil, StoneCountFollowsTheVolumeFraction) {
  SoilSpec s;
  s.radius_m = 0.004;
  s.clump_weights = {1, 0, 0, 0};
  s.stone_fraction = 0.1;
  s.stone_radius_m = 0.0075;
  s.level = false;
  const BedCounts c = bed_counts(s, 0.1);
  const double v_stone = 4.0 / 3.0 * std::numbers::pi * std::pow(s.stone_radius_m, 3);
  const double v_soil = 4.0 / 3.0 * std::numbers::pi * std::pow(s.radius_m, 3);
  const double frac = c.stones * v_stone / (c.stones * v_stone + c.soil_bodies * v_soil);
  EXPECT_NEAR(frac, 0.1, 0.005);
}

TEST(Soil, BadInputNamesTheKey) {
  auto msg = [](std::vector<std::string> sets) {
    try {
      read_soil(Config::from_string("", "test", sets));
    } catch (const InputError& e) {
      return std::string(e.what());
    }
    return std::string();
  };
  EXPECT_NE(msg({"soil.stones.volume_fraction=0.1", "soil.stones.diameter_m=0.006"})
                .find("soil.stones.diameter_m"),
            std::string::npos);
  EXPECT_NE(msg({"soil.clump_weights=[1.0, 1.0]"}).find("soil.clump_weights"), std::string::npos);
  EXPECT_NE(msg({"soil.psd.log_sd=-0.1"}).find("soil.psd.log_sd"), std::string::npos);
}

namespace {

/// Largest overlap (sum of radii − distance, > 0 overlapping) between spheres of different
/// bodies, by a sweep along z; and whether every sphere lies inside the cylinder r < R, z > 0.
struct FillCheck {
  double max_overlap_m = -1;
  bool inside = true;
  double top_m = 0;
};
FillCheck check_fill(const SphereArrays& s, double bin_radius_m) {
  FillCheck c;
  std::vector<std::size_t> idx(s.size());
  for (std::size_t i = 0; i < idx.size(); ++i) idx[i] = i;
  std::sort(idx.begin(), idx.end(),
            [&](std::size_t a, std::size_t b) { return s.x[a].z() < s.x[b].z(); });
  double r_max = 0;
  for (std::size_t i = 0; i < s.size(); ++i) r_max = std::max(r_max, s.radius[i]);
  for (std::size_t a = 0; a < idx.size(); ++a) {
    const std::size_t i = idx[a];
    c.inside = c.inside && s.x[i].head<2>().norm() + s.radius[i] <= bin_radius_m &&
               s.x[i].z() - s.radius[i] >= 0;
    c.top_m = std::max(c.top_m, s.x[i].z() + s.radius[i]);
    for (std::size_t b = a + 1; b < idx.size() && s.x[idx[b]].z() - s.x[i].z() < 2 * r_max; ++b) {
      const std::size_t j = idx[b];
      if (s.clump[i] >= 0 && s.clump[i] == s.clump[j]) continue;
      c.max_overlap_m =
          std::max(c.max_overlap_m, s.radius[i] + s.radius[j] - (s.x[i] - s.x[j]).norm());
    }
  }
  return c;
}

}  // namespace

TEST(Soil, OneLayerOrSeveralBands) {
  // [soil.layer] is the one-band form (the gap module sets soil.layer.top_depth_m as a number);
  // [soil.bands] gives several, each with its modulus and the pair's γ scaled.
  const SoilSpec none = read_soil(Config::from_string("", "test", {}));
  EXPECT_TRUE(none.bands.empty());
  EXPECT_FALSE(none.has_layer());
  const SoilSpec one = read_soil(
      Config::from_string("", "test",
                          {"soil.layer.top_depth_m=0.02", "soil.layer.stiffness_ratio=2.0",
                           "soil.layer.surface_energy_ratio=3.0"}));
  ASSERT_EQ(one.bands.size(), 1u);
  EXPECT_EQ(one.bands[0].top_depth_m, 0.02);
  EXPECT_DOUBLE_EQ(one.bands[0].material.shear_modulus_pa, 2.0 * one.soil.shear_modulus_pa);
  EXPECT_DOUBLE_EQ(one.bands[0].pair.surface_energy_j_m2, 3.0 * one.soil_pair.surface_energy_j_m2);
  const SoilSpec three = read_soil(Config::from_string(
      "", "test",
      {"soil.bands.top_depth_m=[0.01, 0.03, 0.05]", "soil.bands.stiffness_ratio=[1.5, 2.0, 4.0]",
       "soil.bands.surface_energy_ratio=[1.0, 2.0, 0.5]"}));
  ASSERT_EQ(three.bands.size(), 3u);
  EXPECT_EQ(three.bands[2].top_depth_m, 0.05);
  EXPECT_DOUBLE_EQ(three.bands[1].material.shear_modulus_pa, 2.0 * three.soil.shear_modulus_pa);
  EXPECT_DOUBLE_EQ(three.bands[2].material.shear_modulus_pa, 4.0 * three.soil.shear_modulus_pa);
  EXPECT_DOUBLE_EQ(three.bands[2].pair.surface_energy_j_m2,
                   0.5 * three.soil_pair.surface_energy_j_m2);
  EXPECT_NE(three.bands[0].material.name, three.bands[1].material.name);
}

TEST(Soil, BandsAreAssignedByTheDepthOfTheBodyCentre) {
  const SoilSpec s = read_soil(Config::from_string(
      "", "test",
      {"soil.bands.top_depth_m=[0.01, 0.03, 0.05]", "soil.bands.stiffness_ratio=[1.5, 2.0, 4.0]",
       "soil.bands.surface_energy_ratio=[1.0, 2.0, 0.5]", "soil.stones.volume_fraction=0.1"}));
  constexpr double kSurface_m = 0.1;
  EXPECT_EQ(band_at(s, kSurface_m - 0.005, kSurface_m), -1);
  EXPECT_EQ(band_at(s, kSurface_m - 0.02, kSurface_m), 0);
  EXPECT_EQ(band_at(s, kSurface_m - 0.04, kSurface_m), 1);
  EXPECT_EQ(band_at(s, kSurface_m - 0.06, kSurface_m), 2);
  EXPECT_EQ(band_at(s, 0.0, kSurface_m), 2);
  Simulation sim{SimulationSettings{}};
  const int wall = sim.add_material(Material{"steel", 7.94e10, 0.3, 7850});
  const SoilMaterials m = add_soil_materials(sim, s, wall, PairProperties{});
  ASSERT_EQ(m.bands.size(), 3u);
  // A contact with a band body takes the deeper band's γ; soil and stone keep the soil pair's.
  EXPECT_DOUBLE_EQ(sim.pair(m.bands[0], m.bands[2]).gamma_j_m2,
                   s.bands[2].pair.surface_energy_j_m2);
  EXPECT_DOUBLE_EQ(sim.pair(m.bands[1], m.soil).gamma_j_m2, s.bands[1].pair.surface_energy_j_m2);
  EXPECT_DOUBLE_EQ(sim.pair(m.stone, m.bands[2]).gamma_j_m2, s.bands[2].pair.surface_energy_j_m2);
  EXPECT_DOUBLE_EQ(sim.pair(m.soil, m.stone).gamma_j_m2, s.soil_pair.surface_energy_j_m2);
  const double r = 0.002;
  for (double depth : {0.005, 0.02, 0.04, 0.045, 0.06})
    sim.add_sphere({0, 0, kSurface_m - depth}, r, m.soil);
  sim.add_sphere({0.02, 0, kSurface_m - 0.06}, 0.0075, m.stone);  // a stone keeps its material
  // A two-sphere clump whose upper sphere lies in band 0 and whose centre lies in band 1: the
  // clump goes whole by its centre.
  ClumpTemplate pair_tpl{"pair", {Vector3(0, 0, -0.003), Vector3(0, 0, 0.003)}, {r, r}};
  sim.add_clump(sim.add_clump_template(pair_tpl), {0.04, 0, kSurface_m - 0.031},
                Eigen::Quaterniond::Identity(), m.soil);
  std::vector<std::size_t> per_band;
  EXPECT_EQ(assign_soil_materials(sim, s, m, kSurface_m, &per_band), 6u);
  const auto& mat = sim.spheres().material;
  EXPECT_EQ(mat[0], m.soil);
  EXPECT_EQ(mat[1], m.bands[0]);
  EXPECT_EQ(mat[2], m.bands[1]);
  EXPECT_EQ(mat[3], m.bands[1]);
  EXPECT_EQ(mat[4], m.bands[2]);
  EXPECT_EQ(mat[5], m.stone);
  EXPECT_EQ(mat[6], m.bands[1]);
  EXPECT_EQ(mat[7], m.bands[1]);
  EXPECT_EQ(per_band, (std::vector<std::size_t>{1, 4, 1}));
}

TEST(Soil, LiftsSplitTheBedAndFillFromTheirBase) {
  const SoilSpec whole =
      read_soil(Config::from_string("", "test", {"soil.bed_depth_m=0.06", "soil.level=false"}));
  const SoilSpec s = read_soil(Config::from_string(
      "", "test",
      {"soil.bed_depth_m=0.06", "soil.level=false", "soil.lifts.thickness_m=[0.04, 0.02]",
       "soil.lifts.pressure_pa=[20000.0, 0.0]"}));
  ASSERT_EQ(s.lifts.thickness_m.size(), 2u);
  EXPECT_EQ(s.lift(0).bed_depth_m, 0.04);
  EXPECT_TRUE(s.lift(1).lifts.empty());
  constexpr double kRadius_m = 0.05;
  const BedCounts a = bed_counts(s.lift(0), kRadius_m), b = bed_counts(s.lift(1), kRadius_m);
  const BedCounts sum = bed_counts(s, kRadius_m), one = bed_counts(whole, kRadius_m);
  EXPECT_EQ(sum.soil_bodies, a.soil_bodies + b.soil_bodies);
  EXPECT_NEAR(static_cast<double>(a.soil_bodies), 2.0 * static_cast<double>(b.soil_bodies),
              0.01 * a.soil_bodies);
  EXPECT_NEAR(static_cast<double>(sum.soil_bodies), static_cast<double>(one.soil_bodies),
              2.0);  // rounding per lift
  EXPECT_DOUBLE_EQ(sum.column_height_m, a.column_height_m + b.column_height_m);
  // Equal lifts by count; a levelled bed's excess goes to the top lift only.
  const SoilSpec eq = read_soil(Config::from_string(
      "", "test",
      {"soil.bed_depth_m=0.06", "soil.lifts.count=3", "soil.lifts.pressure_pa=[3.0, 2.0, 1.0]"}));
  ASSERT_EQ(eq.lifts.thickness_m.size(), 3u);
  EXPECT_DOUBLE_EQ(eq.lifts.thickness_m[1], 0.02);
  EXPECT_FALSE(eq.lift(0).level);
  EXPECT_TRUE(eq.lift(2).level);
  // A lift filled from a base: every sphere above it, none overlapping.
  Simulation sim{SimulationSettings{}};
  const int wall = sim.add_material(Material{"steel", 7.94e10, 0.3, 7850});
  const SoilMaterials m = add_soil_materials(sim, s, wall, PairProperties{});
  constexpr double kBase_m = 0.05;
  const BedCounts got = fill_cylinder(sim, s.lift(1), m, kRadius_m, 3, kBase_m);
  EXPECT_EQ(got.soil_bodies, b.soil_bodies);
  double lowest = 1e9;
  for (std::size_t i = 0; i < sim.spheres().size(); ++i)
    lowest = std::min(lowest, sim.spheres().x[i].z() - sim.spheres().radius[i]);
  EXPECT_GE(lowest, kBase_m);
  const std::size_t templates = sim.templates().size();
  fill_cylinder(sim, s.lift(1), m, kRadius_m, 4, kBase_m + got.column_height_m);
  EXPECT_EQ(sim.templates().size(), templates);  // a second lift reuses the clump templates
  const FillCheck c = check_fill(sim.spheres(), kRadius_m);
  EXPECT_LT(c.max_overlap_m, 0.0);
}

TEST(Soil, LiftAndBandInputErrorsNameTheKey) {
  auto msg = [](std::vector<std::string> sets) {
    sets.push_back("soil.bed_depth_m=0.06");
    try {
      read_soil(Config::from_string("", "test", sets));
    } catch (const InputError& e) {
      return std::string(e.what());
    }
    return std::string("no error");
  };
  auto names = [&](std::vector<std::string> sets, const std::string& key) {
    const std::string m = msg(std::move(sets));
    return m.find(key) != std::string::npos && m.find("expected") != std::string::npos;
  };
  const std::string t2 = "soil.lifts.thickness_m=[0.03, 0.03]";
  EXPECT_EQ(msg({t2, "soil.lifts.pressure_pa=[1.0, 2.0]"}), "no error");
  EXPECT_TRUE(
      names({t2, "soil.lifts.pressure_pa=[1.0]"}, "soil.lifts.pressure_pa"));      // lengths differ
  EXPECT_TRUE(names({"soil.lifts.pressure_pa=[1.0]"}, "soil.lifts.pressure_pa"));  // no lifts
  EXPECT_TRUE(
      names({t2, "soil.lifts.pressure_pa=[-1.0, 2.0]"}, "soil.lifts.pressure_pa"));  // negative
  EXPECT_TRUE(names({"soil.lifts.thickness_m=[0.07, -0.01]", "soil.lifts.pressure_pa=[1.0, 2.0]"},
                    "soil.lifts.thickness_m"));  // ≤ 0
  EXPECT_TRUE(names({"soil.lifts.thickness_m=[0.03, 0.0]", "soil.lifts.pressure_pa=[1.0, 2.0]"},
                    "soil.lifts.thickness_m"));
  EXPECT_TRUE(names({"soil.lifts.thickness_m=[0.03, 0.04]", "soil.lifts.pressure_pa=[1.0, 2.0]"},
                    "soil.lifts.thickness_m"));  // not the bed
  EXPECT_TRUE(names({"soil.lifts.thickness_m=[0.05, 0.01]", "soil.lifts.pressure_pa=[1.0, 2.0]"},
                    "soil.lifts.thickness_m"));  // thinner than 2 d
  EXPECT_TRUE(names({"soil.lifts.count=4", "soil.lifts.pressure_pa=[1.0, 2.0, 3.0, 4.0]"},
                    "soil.lifts.count"));
  EXPECT_TRUE(
      names({"soil.lifts.count=2", t2, "soil.lifts.pressure_pa=[1.0, 2.0]"}, "soil.lifts.count"));
  EXPECT_TRUE(
      names({"soil.lifts.count=2", "soil.lifts.pressure_pa=[1.0]"}, "soil.lifts.pressure_pa"));
  EXPECT_TRUE(names({t2, "soil.lifts.pressure_pa=[1.0, 2.0]", "soil.lifts.piston_speed_m_s=0"},
                    "soil.lifts.piston_speed_m_s"));
  EXPECT_TRUE(names({"soil.lifts.hold_s=-1"}, "soil.lifts.hold_s"));
  const std::string b2 = "soil.bands.top_depth_m=[0.01, 0.02]";
  EXPECT_EQ(msg({b2, "soil.bands.stiffness_ratio=[1.0, 2.0]",
                 "soil.bands.surface_energy_ratio=[1.0, 1.0]"}),
            "no error");
  EXPECT_TRUE(
      names({b2, "soil.bands.stiffness_ratio=[1.0]", "soil.bands.surface_energy_ratio=[1.0, 1.0]"},
            "soil.bands.stiffness_ratio"));
  EXPECT_TRUE(
      names({b2, "soil.bands.stiffness_ratio=[1.0, 2.0]", "soil.bands.surface_energy_ratio=[1.0]"},
            "soil.bands.surface_energy_ratio"));
  EXPECT_TRUE(names({"soil.bands.top_depth_m=[0.02, 0.02]", "soil.bands.stiffness_ratio=[1.0, 2.0]",
                     "soil.bands.surface_energy_ratio=[1.0, 1.0]"},
                    "soil.bands.top_depth_m"));  // not increasing
  EXPECT_TRUE(names({"soil.bands.top_depth_m=[0.0]", "soil.bands.stiffness_ratio=[1.0]",
                     "soil.bands.surface_energy_ratio=[1.0]"},
                    "soil.bands.top_depth_m"));
  EXPECT_TRUE(names(
      {b2, "soil.bands.stiffness_ratio=[1.0, 0.0]", "soil.bands.surface_energy_ratio=[1.0, 1.0]"},
      "soil.bands.stiffness_ratio"));
  EXPECT_TRUE(names({b2, "soil.bands.stiffness_ratio=[1.0, 2.0]",
                     "soil.bands.surface_energy_ratio=[1.0, 1.0]", "soil.layer.top_depth_m=0.03"},
                    "soil.bands.top_depth_m"));  // both forms
}

TEST(Soil, DefaultClumpMixFillsTheDefaultBinWithoutOverlap) {
  // The default [soil] (1-4-sphere clumps, insertion_packing 0.25) in the default Ø200 mm bin:
  // random sequential addition jammed here; the insertion lattice places every body, none
  // overlapping another or the bin, below the column height the domain was sized for.
  const Config cfg = Config::from_string("", "test", {});
  const SoilSpec s = read_soil(cfg);
  const double radius = 0.5 * cfg.number("drill.bin_diameter_m");
  Simulation sim{SimulationSettings{}};
  const int wall = sim.add_material(Material{"steel", 7.94e10, 0.3, 7850});
  const SoilMaterials m = add_soil_materials(sim, s, wall, PairProperties{});
  const BedCounts want = bed_counts(s, radius);
  const BedCounts got = fill_cylinder(sim, s, m, radius, 7);
  EXPECT_EQ(got.soil_bodies, want.soil_bodies);
  EXPECT_GT(sim.clumps().size(),
            static_cast<std::size_t>(want.soil_bodies) / 2);  // 3 of 4 kinds are clumps
  const FillCheck c = check_fill(sim.spheres(), radius);
  EXPECT_LT(c.max_overlap_m, 0.0);
  EXPECT_TRUE(c.inside);
  EXPECT_LE(c.top_m, want.column_height_m + 1e-12);
  // Solid fraction of the column: the lattice is as dense as the largest clump allows.
  double solid = 0;
  for (std::size_t b = 0; b < sim.clumps().size(); ++b)
    solid += sim.clumps().mass[b] / s.soil.density_kg_m3;
  for (std::size_t i = 0; i < sim.spheres().size(); ++i)
    if (sim.spheres().clump[i] < 0)
      solid += 4.0 / 3.0 * std::numbers::pi * std::pow(sim.spheres().radius[i], 3);
  EXPECT_GT(solid / (std::numbers::pi * radius * radius * c.top_m), 0.2);
}

TEST(Soil, StonesAndClumpsShareTheColumnWithoutOverlap) {
  Config cfg = Config::from_string("", "test", {"soil.stones.volume_fraction=0.15"});
  const SoilSpec s = read_soil(cfg);
  const double radius = 0.05;
  Simulation sim{SimulationSettings{}};
  const int wall = sim.add_material(Material{"steel", 7.94e10, 0.3, 7850});
  const SoilMaterials m = add_soil_materials(sim, s, wall, PairProperties{});
  const BedCounts want = bed_counts(s, radius);
  ASSERT_GT(want.stones, 10);
  const BedCounts got = fill_cylinder(sim, s, m, radius, 3);
  EXPECT_EQ(got.stones, want.stones);
  EXPECT_EQ(got.soil_bodies, want.soil_bodies);
  const FillCheck c = check_fill(sim.spheres(), radius);
  EXPECT_LT(c.max_overlap_m, 0.0);
  EXPECT_TRUE(c.inside);
}

TEST(DrillScenario, DefaultClumpBedIsMadeAndLevelled) {
  // A small version of the default bed (default soil: clump mix of 4 mm spheres) through
  // prepare_bed: made, settled briefly, levelled, and read back.
  const auto cache = temp_dir("clump_bed");
  const Config cfg = Config::from_string(
      "", "test",
      {"scenario.kind=\"drill\"", "auger.outer_diameter_m=0.03", "auger.shaft_diameter_m=0.01",
       "auger.pitch_m=0.02", "auger.turns=1.5", "auger.tip_length_m=0.01",
       "drill.bin_diameter_m=0.07", "soil.bed_depth_m=0.04", "drill.depth_m=0.02",
       "drill.settle_s=0.3", "drill.bed_cache_dir=\"" + cache.string() + "\""});
  double made = 0;
  bool cached = true;
  const auto path = prepare_bed(read_drill(cfg), 1, 1, true, made, cached);
  EXPECT_FALSE(cached);
  EXPECT_GT(made, 0.0);
  ASSERT_TRUE(std::filesystem::exists(path));
  const io::CsvTable t = io::read_csv(path);
  const auto z = t.numbers("com_z"), clump = t.numbers("clump");
  ASSERT_GT(z.size(), 200u);
  std::size_t in_clumps = 0;
  for (std::size_t k = 0; k < z.size(); ++k) {
    EXPECT_LE(z[k], 0.04 + 1e-12);  // levelled: no body centre above bed_depth_m
    in_clumps += clump[k] >= 0 ? 1 : 0;
  }
  EXPECT_GT(in_clumps, z.size() / 2);
}

TEST(DrillScenario, LiftsReachTheBedPreparation) {
  // The small bed in two lifts, once without and once with a piston on each: the bed cache key
  // holds [soil.lifts] (two beds, two files), and the pressed bed's surface is lower.
  const auto cache = temp_dir("lifts");
  const std::vector<std::string> lifts{"soil.lifts.thickness_m=[0.015, 0.015]", "soil.level=false",
                                       "drill.settle_s=0.12", "soil.lifts.hold_s=0.02",
                                       "soil.lifts.relax_s=0.02"};
  auto bed = [&](std::vector<std::string> extra, double& surface_m) {
    extra.insert(extra.end(), lifts.begin(), lifts.end());
    double made = 0;
    bool cached = true;
    const auto path = prepare_bed(read_drill(small_drill(cache, extra)), 1, 1, true, made, cached);
    EXPECT_FALSE(cached);
    const io::CsvTable t = io::read_csv(path);
    const auto x = t.numbers("x"), y = t.numbers("y"), z = t.numbers("z"), r = t.numbers("radius");
    SphereArrays s;
    s.resize(z.size());
    for (std::size_t i = 0; i < z.size(); ++i) {
      s.x[i] = Vector3(x[i], y[i], z[i]);
      s.radius[i] = r[i];
    }
    surface_m = measure_surface_z(s, 0.8 * 0.03, 0.006);
    return path;
  };
  double loose = 0, pressed = 0;
  const auto a = bed({"soil.lifts.pressure_pa=[0.0, 0.0]"}, loose);
  const auto b = bed({"soil.lifts.pressure_pa=[5000.0, 5000.0]"}, pressed);
  EXPECT_NE(a, b);
  EXPECT_GT(loose, 0.02);
  EXPECT_LT(pressed, loose - 0.003)
      << pressed << " vs " << loose << " m";  // half a particle diameter
}

TEST(MeshWallBroadPhase, ListsEveryTriangleWithinTheMargin) {
  // The broad phase lists a triangle in a cell only when it comes near the cell (not its whole
  // bounding box): it must still hold every triangle within `margin` of any centre, here for
  // the default auger and a bin wall of long strips, at random points around them (brute force).
  const Config cfg = Config::from_string("", "test", {});
  std::vector<meshes::TriMesh> meshes{meshes::load_auger_parts(cfg).mesh,
                                      meshes::make_cylinder_bin(0.1, 0.0, 0.2, 40, true, 0.05)};
  std::mt19937_64 rng(11);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  for (auto& m : meshes) {
    MeshWall w;
    w.mesh = m;
    const double margin = 0.0085;
    w.prepare(margin, 0.008);
    Vector3 lo = Vector3::Constant(1e300), hi = Vector3::Constant(-1e300);
    for (const auto& v : m.vertices) lo = lo.cwiseMin(v), hi = hi.cwiseMax(v);
    const Vector3 mid = 0.5 * (lo + hi), half = 0.5 * (hi - lo) + Vector3::Constant(margin);
    int near = 0;
    for (int k = 0; k < 6000; ++k) {
      const Vector3 x = mid + Vector3(u(rng) * half.x(), u(rng) * half.y(), u(rng) * half.z());
      auto [b, e] = w.candidates(x);
      const std::set<int> listed(b, e);
      for (std::size_t t = 0; t < m.triangles.size(); ++t) {
        const auto& tr = m.triangles[t];
        const Vector3 q =
            closest_point_on_triangle(x, m.vertices[tr[0]], m.vertices[tr[1]], m.vertices[tr[2]])
                .point;
        if ((q - x).norm() < margin) {
          ++near;
          ASSERT_TRUE(listed.count(static_cast<int>(t)))
              << m.name << " triangle " << t << " at " << x.transpose();
        }
      }
    }
    EXPECT_GT(near, 300) << m.name;
  }
}

TEST(DrillScenario, DwellAndWithdrawPhasesAndParaViewLoads) {
  // The small case, then 0.03 s turning at depth and a withdraw at 0.3 m/s: the series runs
  // through approach, cutting, dwell and withdraw in that order, no sample spans two phases, the
  // tip holds its depth in the dwell and ends at its start height; the summary has per-phase
  // means. The ParaView series of the auger and the bin carry per-triangle pressure and wear.
  const auto cache = temp_dir("cache");  // the bed of SmallCaseSignsUnitsAndZeroBeforeContact
  const auto out = temp_dir("dwell");
  const Config cfg =
      small_drill(cache, {"drill.dwell_s=0.03", "drill.withdraw_m_s=0.3", "output.paraview=true",
                          "output.snapshot_interval_s=0.02"});
  ScenarioOptions opt;
  opt.threads = 1;
  opt.quiet = true;
  opt.out_dir = out;
  const DrillResult r = simulate_drill(read_drill(cfg), opt);
  ASSERT_FALSE(r.samples.empty());
  int last = -1;
  double dwell_depth_lo = 1, dwell_depth_hi = -1;
  std::map<int, int> count;
  for (const auto& s : r.samples) {
    const int p = static_cast<int>(s.phase);
    EXPECT_GE(p, last) << "t = " << s.t_s;
    last = p;
    ++count[p];
    if (s.phase == DrillPhase::kDwell) {
      dwell_depth_lo = std::min(dwell_depth_lo, s.depth_m);
      dwell_depth_hi = std::max(dwell_depth_hi, s.depth_m);
      EXPECT_NEAR(s.power_w, s.torque_nm * 200.0 * 2 * std::numbers::pi / 60.0,
                  1e-12);  // no feed: P = M ω
    }
    if (s.phase == DrillPhase::kApproach) {
      EXPECT_LT(s.depth_m, 0.0);
    }
    if (s.phase == DrillPhase::kCutting) {
      EXPECT_GE(s.depth_m, 0.0);
    }
  }
  for (int p = 0; p < kDrillPhases; ++p)
    EXPECT_GE(count[p], 1) << drill_phase_name(static_cast<DrillPhase>(p));
  EXPECT_EQ(dwell_depth_lo, dwell_depth_hi);  // no feed in the dwell
  EXPECT_NEAR(dwell_depth_lo, 0.018,
              0.5 * r.time_step_s * 0.1 + 1e-12);  // stopped at the step nearest the depth
  EXPECT_NEAR(r.samples.back().depth_m, -0.012,
              0.3 * 1.5e-4 + 1e-9);  // start height, within one step of withdraw
  // Phase steps add up; the dwell lasts dwell_s.
  std::int64_t steps = 0;
  for (const auto& p : r.phases) steps += p.steps;
  EXPECT_EQ(steps, r.steps);
  EXPECT_NEAR(static_cast<double>(r.phases[2].steps) * r.time_step_s, 0.03, r.time_step_s);
  const nlohmann::json sum = drill_summary(read_drill(cfg), r);
  for (const char* p : {"approach", "cutting", "dwell", "withdraw"}) {
    ASSERT_TRUE(sum["phases"].contains(p)) << p;
    EXPECT_TRUE(sum["phases"][p].contains("mean_torque_nm"));
  }
  EXPECT_GT(sum["phases"]["dwell"]["mean_torque_nm"].get<double>(), 0.0);  // turning in the soil
  // The CSV series has the phase column.
  const io::CsvTable csv = io::read_csv(out / "drill_series.csv");
  ASSERT_TRUE(csv.has_column("phase"));
  // ParaView: every mesh snapshot has pressure and wear per triangle (cell data).
  for (const char* mesh : {"auger"}) {  // the bin is analytic (dem/walls.hpp CylinderWall): no mesh
    double max_pressure = 0;
    int files = 0;
    for (const auto& e : std::filesystem::directory_iterator(out / "meshes")) {
      if (e.path().filename().string().rfind(std::string(mesh) + "_", 0) != 0) continue;
      const io::SurfaceMesh m = io::read_vtp_mesh(e.path());
      const std::size_t nt = m.triangles.size() / 3;
      bool has_p = false, has_w = false;
      for (const auto& f : m.cell_fields) {
        if (f.name == "pressure_pa") {
          has_p = true;
          ASSERT_EQ(f.values.size(), nt);
          for (double v : f.values) {
            EXPECT_GE(v, 0.0);
            max_pressure = std::max(max_pressure, v);
          }
        }
        if (f.name == "wear_depth_m") has_w = f.values.size() == nt;
      }
      EXPECT_TRUE(has_p && has_w) << e.path();
      ++files;
    }
    EXPECT_GE(files, 5) << mesh;
    EXPECT_GT(max_pressure, 0.0) << mesh;
  }
  EXPECT_TRUE(std::filesystem::exists(out / "auger.pvd"));
  EXPECT_FALSE(std::filesystem::exists(out / "bin.pvd"));
}

TEST(DrillScenario, StartsClearOfASphereStandingAboveTheSurface) {
  // A loose, strongly cohesive bed keeps single spheres standing above its mean surface. One
  // layer of 3 mm spheres with one more sphere resting on it at the axis: the measured surface is
  // the layer's top (6 mm), so a tip put start_clearance_m = 1 mm above it would start 2 mm inside
  // that sphere. With stiff particles (G = 342 MPa, the cone-calibrated soil) one step of that
  // overlap throws the sphere at > 50 m/s (the instability guard). The auger must start above it.
  const auto dir = temp_dir("standing");
  std::string csv = "x,y,z,radius\n";
  const double r = 0.003;
  for (double x = -0.024; x <= 0.0241; x += 2 * r)
    for (double y = -0.024; y <= 0.0241; y += 2 * r)
      if (std::hypot(x, y) < 0.026) csv += fmt::format("{:.6f},{:.6f},{:.6f},{:.6f}\n", x, y, r, r);
  csv += fmt::format("{:.6f},{:.6f},{:.6f},{:.6f}\n", 0.0, 0.0, 3 * r,
                     r);  // on top of the (0,0) sphere
  const auto bed = dir / "bed.csv";
  {
    std::ofstream f(bed);
    f << csv;
  }
  const Config cfg =
      small_drill(dir, {"drill.bed_csv=\"" + bed.string() + "\"", "drill.start_clearance_m=0.001",
                        "drill.depth_m=0.002", "materials.soil.shear_modulus_pa=3.42e8",
                        "pairs.soil_soil.surface_energy_j_m2=0.0", "drill.speed_rpm=100"});
  ScenarioOptions opt;
  opt.threads = 1;
  opt.quiet = true;
  const DrillResult res = simulate_drill(read_drill(cfg), opt);
  EXPECT_NEAR(res.surface_z_m, 2 * r, 1e-3);
  ASSERT_FALSE(res.samples.empty());
  // The tip starts above the standing sphere's top (4 r = 12 mm, 6 mm above the surface), not
  // 1 mm above the surface: the first sample (1 mm of feed later) is still more than 4 mm above
  // the surface, and carries no load.
  EXPECT_LT(res.samples.front().depth_m, -0.004);
  EXPECT_EQ(res.samples.front().torque_nm, 0.0);
}

TEST(Soil, RayleighStepOfAnEepaSoilIsThatOfItsUnloadingStiffness) {
  // Cone and drill take Δt = dem.time_step_fraction × soil_rayleigh_step_s: for an EEPA soil the
  // unloading stiffness k2 = k1 / (1 − λp) sets the step (T_R × sqrt(1 − λp) with E_load = E*),
  // for the JKR soil the materials' T_R; stones (100× stiffer) set it when present.
  const SoilSpec jkr = read_soil(Config::from_string("", "test", {"soil.radius_m=0.003"}));
  const double t_r = rayleigh_step_s(0.003, jkr.soil.density_kg_m3, jkr.soil.shear_modulus_pa,
                                     jkr.soil.poisson_ratio);
  EXPECT_DOUBLE_EQ(soil_rayleigh_step_s(jkr), t_r);
  const SoilSpec eepa = read_soil(Config::from_string(
      "", "test",
      {"soil.radius_m=0.003", "pairs.soil_soil.model=\"eepa\"",
       "pairs.soil_soil.surface_energy_j_m2=0.0", "pairs.soil_soil.eepa.plasticity_ratio=0.5"}));
  EXPECT_NEAR(soil_rayleigh_step_s(eepa), t_r * std::sqrt(0.5), 1e-12 * t_r);
  const SoilSpec stones = read_soil(
      Config::from_string("", "test", {"soil.radius_m=0.003", "soil.stones.volume_fraction=0.1"}));
  EXPECT_LT(soil_rayleigh_step_s(stones), 0.5 * t_r);
}

TEST(DrillScenario, ABedCacheFileWithBadRowsIsRefusedNamingTheRow) {
  // The exact-reload format of the bed cache (write_soil_bed) is read by drill.bed_csv too: its
  // rows pass the same checks as any bed file, plus a finite clump frame and a 0/1 material.
  const auto dir = temp_dir("badcache");
  double made = 0;
  bool cached = false;
  const auto bed = prepare_bed(read_drill(small_drill(dir)), 1, 1, true, made, cached);
  std::ifstream in(bed);
  std::string header, first, rest, line;
  std::getline(in, header);
  std::getline(in, first);
  while (std::getline(in, line)) rest += line + "\n";
  ASSERT_NE(header.find("qw"), std::string::npos);
  auto fields = [](const std::string& row) {
    std::vector<std::string> f;
    std::stringstream ss(row);
    for (std::string x; std::getline(ss, x, ',');) f.push_back(x);
    return f;
  };
  auto join = [](const std::vector<std::string>& f) {
    std::string s;
    for (std::size_t i = 0; i < f.size(); ++i) s += (i ? "," : "") + f[i];
    return s;
  };
  const std::vector<std::string> good = fields(first);
  ASSERT_EQ(good.size(), 14u);
  const std::vector<std::pair<std::size_t, std::string>> mutations = {
      {3, "nan"}, {3, "-0.003"}, {0, "inf"}, {10, "0"}, {5, "7"}};
  for (const auto& [column, value] : mutations) {
    std::vector<std::string> f = good;
    f[column] = value;
    if (column == 10) f[11] = f[12] = f[13] = "0";  // a zero quaternion
    const auto bad = dir / "bad.csv";
    {
      std::ofstream out(bad);
      out << header << "\n" << join(f) << "\n" << rest;
    }
    ScenarioOptions opt;
    opt.threads = 1;
    opt.quiet = true;
    try {
      simulate_drill(read_drill(small_drill(dir, {"drill.bed_csv=\"" + bad.string() + "\""})), opt);
      ADD_FAILURE() << "accepted column " << column << " = " << value;
    } catch (const InputError& e) {
      // The CSV reader names the line of a non-number ("bad.csv:2:"), the bed checks its row.
      const std::string m = e.what();
      EXPECT_TRUE(m.find("row 1") != std::string::npos || m.find("bad.csv:2:") != std::string::npos)
          << m;
      EXPECT_NE(std::string(e.what()).find("bad.csv"), std::string::npos) << e.what();
    }
  }
}
