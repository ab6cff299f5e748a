// Soil-bin drilling: a small end-to-end case (signs, units, zero load before contact), the bed
// cache, the sign of the drive torque on a turning mesh, and the [soil] building blocks.
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <numbers>

#include "core/config.hpp"
#include "core/error.hpp"
#include "dem/auger_loads.hpp"
#include "dem/scenario_drill.hpp"
#include "dem/simulation.hpp"
#include "dem/soil.hpp"
#include "meshes/trimesh.hpp"

using namespace auger;
using namespace auger::dem;

namespace {

std::filesystem::path temp_dir(const std::string& name) {
  const auto d = std::filesystem::temp_directory_path() / ("auger_test_drill_" + name);
  std::filesystem::remove_all(d);
  std::filesystem::create_directories(d);
  return d;
}

/// A Ø30 mm auger in a Ø60 mm bin of ~450 spheres of 3 mm; 18 mm drilled at 0.1 m/s (the flight,
/// above the 10 mm tip, engages for the last 8 mm).
Config small_drill(const std::filesystem::path& cache, std::vector<std::string> extra = {}) {
  std::vector<std::string> sets{"scenario.kind=\"drill\"",     "auger.outer_diameter_m=0.03",
                                "auger.shaft_diameter_m=0.01", "auger.pitch_m=0.02",
                                "auger.turns=1.5",             "auger.tip_length_m=0.01",
                                "auger.max_edge_m=0.004",      "auger.blade_thickness_m=0.002",
                                "auger.shaft_extension_m=0.02", "drill.bin_diameter_m=0.06",
                                "drill.bin_height_m=0.06",     "soil.radius_m=0.003",
                                "soil.clump_weights=[1.0, 0.0, 0.0, 0.0]", "soil.bed_depth_m=0.03",
                                "drill.depth_m=0.018",         "drill.feed_m_s=0.1",
                                "drill.start_clearance_m=0.012", "drill.settle_s=0.25",
                                "drill.sample_interval_s=0.01", "output.paraview=false",
                                "drill.bed_cache_dir=\"" + cache.string() + "\""};
  sets.insert(sets.end(), extra.begin(), extra.end());
  return Config::from_string("", "test", sets);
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
  const DrillResult r = simulate_drill(cfg, opt);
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
  EXPECT_NEAR(top, 0.018, 0.0015);  // the run ends at the target depth (one sample interval of feed)
  // Signs (PHYSICS.md): the soil resists the rotation (M > 0, Fx > 0) and pushes the auger back up.
  const nlohmann::json sum = drill_summary(cfg, r);
  EXPECT_GT(sum["mean_torque_nm"].get<double>(), 0.0);
  EXPECT_GT(sum["max_torque_nm"].get<double>(), 0.0);
  EXPECT_GT(sum["max_fx_n"].get<double>(), 0.0);
  double axial = 0;
  for (const auto& s : r.samples) axial += s.auger_fy_n;
  EXPECT_GT(axial, 0.0);
  // Units: P = M ω + Fy v in W; the paper's kW = M n / 9550 with the peak M.
  const double omega = 200.0 * 2 * std::numbers::pi / 60.0;
  for (const auto& s : r.samples) EXPECT_NEAR(s.power_w, s.torque_nm * omega + s.blade.fy_n * 0.1, 1e-12);
  EXPECT_NEAR(sum["power_paper_kw"].get<double>(), sum["max_torque_nm"].get<double>() * 200.0 / 9550.0, 1e-15);
  EXPECT_TRUE(std::filesystem::exists(out / "drill_series.csv"));
  EXPECT_TRUE(std::filesystem::exists(out / "drill_loads.h5"));
  EXPECT_TRUE(std::filesystem::exists(out / "torque_vs_time.svg"));
  EXPECT_FALSE(r.bed_from_cache);

  // The bed is cached: a second run at another speed reuses it; another radius does not.
  double made = 0;
  bool cached = false;
  const auto again = prepare_bed(small_drill(cache, {"drill.speed_rpm=300"}), 1, 1, true, made, cached);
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
  disc.mesh = meshes::make_rectangle(Vector3(-0.05, -0.05, 0), Vector3(0.1, 0, 0), Vector3(0, 0.1, 0), 0.01);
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
      const Vector3 c = (m.mesh.vertices[tr[0]] + m.mesh.vertices[tr[1]] + m.mesh.vertices[tr[2]]) / 3.0;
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
  EXPECT_NEAR(mean_log, 0.0, 0.01);              // 4 standard errors: 4 · 0.3 / sqrt(20000) = 0.0085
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
  EXPECT_NE(msg({"soil.stones.volume_fraction=0.1", "soil.stones.diameter_m=0.006"}).find("soil.stones.diameter_m"),
            std::string::npos);
  EXPECT_NE(msg({"soil.clump_weights=[1.0, 1.0]"}).find("soil.clump_weights"), std::string::npos);
  EXPECT_NE(msg({"soil.psd.log_sd=-0.1"}).find("soil.psd.log_sd"), std::string::npos);
}
