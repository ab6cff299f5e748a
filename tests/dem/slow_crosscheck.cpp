// Sub-model cross-checks against LIGGGHTS 3.8 (validation/README.md, dem/VALIDATION.md
// "Sub-model cross-checks"): our cases of validation/submodel_cases.hpp are run here and compared
// with the LIGGGHTS numbers stored in validation/peer/submodels.json (written by
// `validation/run_submodels.sh` + `compare_submodels.py --json` with LIGGGHTS 3.8.0, Debian
// package, 1 process; the peer itself is never run by a test), and the cohesive column with the
// LAMMPS numbers of validation/peer/jkr_column_lammps.csv. About 30 s.
#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <fstream>
#include <map>
#include <nlohmann/json.hpp>
#include <string>

#include "io/csv.hpp"
#include "meshes/trimesh.hpp"
#include "validation/submodel_cases.hpp"

namespace auger::validation {
namespace {

const nlohmann::json& peer() {
  static const nlohmann::json j = [] {
    std::ifstream f(std::string(AUGER_SOURCE_DIR) + "/validation/peer/submodels.json");
    return nlohmann::json::parse(f);
  }();
  return j;
}

double hertz_wall_n(double overlap_m) {
  const double e_star = 1.0 / ((1 - 0.35 * 0.35) / 2.7e6 + (1 - 0.3 * 0.3) / 2.06e11);
  return 4.0 / 3.0 * e_star * std::sqrt(kSoilRadius_m) * std::pow(overlap_m, 1.5);
}

const std::vector<double>& last(const Series& s) { return s.rows.back(); }

// (a) A sphere put on a turning plate slides, spins up and rolls; with cdt (LIGGGHTS's law) it
// spirals out to 42 mm in 0.5 s, without rolling friction it orbits at its start radius.
TEST(CrosscheckSlow, TheTurntableOrbitMatchesLiggghts) {
  for (const auto& [law, key] :
       {std::pair{Rolling::cdt, "cdt"}, std::pair{Rolling::none, "none"}}) {
    const Series s = turntable(law);
    const auto& e = last(s);
    const double r_mm = 1e3 * std::hypot(e[s.column("x_m")], e[s.column("y_m")]);
    const double angle = std::atan2(e[s.column("y_m")], e[s.column("x_m")]);
    const auto& lig = peer()["turntable"][key]["liggghts"];
    EXPECT_NEAR(r_mm / lig["r_end_mm"].get<double>(), 1.0, 2e-3) << key;
    EXPECT_NEAR(angle, lig["angle_end_rad"].get<double>(), 2e-3) << key;
  }
}

// (b) A frozen sphere with a sliding plate under it: one contact everywhere (LIGGGHTS doubles the
// step whose centre lies exactly on the edge or vertex), |F_t| = μ F_n, and a loading tangential
// spring keeps its increment through the step that moves the contact to the next triangle.
TEST(CrosscheckSlow, CrossingAnEdgeOrVertexKeepsOneContactAndItsSpring) {
  const double fn = hertz_wall_n(2e-5);
  for (const CrossingPath& p : crossing_paths()) {
    const Series s = crossing(p.y_m, p.start_x_m, p.travel_m, p.speed_m_s);
    const auto ix = s.column("fx_n"), iz = s.column("fz_n"), ixr = s.column("x_rel_m");
    const bool sliding = p.speed_m_s > 0.01;
    for (std::size_t k = 1; k < s.rows.size(); ++k) {  // row 0: the frozen sphere is not there yet
      ASSERT_NEAR(-s.rows[k][iz] / fn, 1.0, 1e-6) << p.name << " step " << k;
      ASSERT_LE(s.rows[k][ix], 0.5 * fn * (1 + 1e-9)) << p.name << " step " << k;
      if (sliding && k > 1) {
        ASSERT_NEAR(s.rows[k][ix] / (0.5 * fn), 1.0, 1e-6) << p.name << " step " << k;
      }
    }
    if (!sliding) {
      const double x_cross = p.y_m > 0 ? -p.y_m : 0.0;
      std::size_t k = 1;
      while (s.rows[k][ixr] <= x_cross) ++k;
      const double before = s.rows[k - 1][ix] - s.rows[k - 2][ix],
                   at = s.rows[k][ix] - s.rows[k - 1][ix];
      EXPECT_NEAR(at / before, 1.0, 1e-3) << p.name;
      const double lig =
          peer()["crossing"][p.name]["liggghts"]["ft_step_at_crossing_over_step_before"]
              .get<double>();
      EXPECT_NEAR(lig, 1.0, 1e-3) << p.name << " (stored LIGGGHTS number)";
    }
  }
}

// (c) The concave corner: the floor's force stays one Hertz contact while the wall presses in; at
// 40 µm into the wall the force equals LIGGGHTS's (wall Hertz + floor friction + wall damping).
TEST(CrosscheckSlow, TheConcaveCornerCarriesTwoContactsAsLiggghts) {
  for (const auto& [from, key] : {std::pair{0.0, "flush"}, std::pair{-5.0e-4, "inset"}}) {
    const Series s = corner_press(from);
    for (const auto& r : s.rows)
      ASSERT_NEAR(-r[s.column("fz_n")] / hertz_wall_n(2e-5), 1.0, 1e-6) << key;
    const double lig = peer()["corner"][key]["end_fx_liggghts_n"].get<double>();
    EXPECT_NEAR(last(s)[s.column("fx_n")] / lig, 1.0, 1e-3) << key;
  }
}

// (c2) The auger STL's own flight–shaft junction: a sphere overlapping shaft and flight by 20 µm
// feels exactly the two Hertz forces along the two normals (LIGGGHTS: the same at 6 of 8 points,
// 1.18 and 1.33 times it at the other two, where it adds a neighbouring shaft facet).
TEST(CrosscheckSlow, TheAugerJunctionGivesExactlyTwoContacts) {
  const auto auger = meshes::read_stl(std::string(AUGER_DATA_DIR) + "/liggghts-drill/auger.stl");
  const double fn = hertz_wall_n(2e-5);
  for (double phi : junction_angles()) {
    const JunctionPoint j = junction_point(auger, phi);
    ASSERT_NEAR(j.shaft_gap_m, 2e-5, 1e-9);
    ASSERT_NEAR(j.flight_gap_m, 2e-5, 1e-9);
    const Vector3 ideal = -fn * (j.shaft_normal + j.flight_normal);
    EXPECT_NEAR((junction_force(auger, j.centre) - ideal).norm() / ideal.norm(), 0.0, 1e-6) << phi;
  }
}

// (d) Rolling on a static mesh under cdt: the deceleration is (5/7) μr g and the stop time that of
// LIGGGHTS; sds resists steady rolling with the same moment, and after the stop its rolling spring
// rocks the sphere as LIGGGHTS's epsd3 with the mapped stiffness and damping does.
TEST(CrosscheckSlow, RollingOnAWallStopsAsLiggghts) {
  const auto& lig = peer()["rolling"]["cdt"]["liggghts"];
  for (Rolling law : {Rolling::cdt, Rolling::sds}) {
    const Series s = rolling_on_wall(law);
    const auto it = s.column("t_s"), iv = s.column("vx_m_s");
    double v05 = 0, v20 = 0, t_stop = 0;
    for (const auto& r : s.rows) {
      if (std::abs(r[it] - 0.05) < 1e-9) v05 = r[iv];
      if (std::abs(r[it] - 0.20) < 1e-9) v20 = r[iv];
      if (t_stop == 0 && r[iv] < 1e-3) t_stop = r[it];
    }
    EXPECT_NEAR((v05 - v20) / 0.15 / (5.0 / 7.0 * 0.05 * kGravity_m_s2), 1.0, 2e-3)
        << static_cast<int>(law);
    EXPECT_NEAR(t_stop / lig["stop_s"].get<double>(), 1.0, 0.01) << static_cast<int>(law);
    if (law == Rolling::sds) {
      const double epsd3 = peer()["rolling"]["sds"]["liggghts"]["omega_at_0.5_s"].get<double>();
      EXPECT_NEAR(last(s)[s.column("wy_rad_s")] / epsd3, 1.0, 0.05);
    }
  }
}

// (e) A column of 392 spheres collapsing on a floor: the median runout over 4 start seeds is that
// of LIGGGHTS within the seed scatter (±2 mm of ~60 mm with cdt, ±7 of ~160 without rolling
// friction).
TEST(CrosscheckSlow, TheCollapsingColumnRunsOutAsInLiggghts) {
  for (const auto& [law, key] :
       {std::pair{Rolling::cdt, "cdt"}, std::pair{Rolling::none, "none"}}) {
    double sum = 0;
    for (std::uint64_t seed = 1; seed <= 4; ++seed) {
      const Series s = column_collapse(law, 7, 8, seed);
      std::vector<double> r;
      for (const auto& p : s.rows) r.push_back(std::hypot(p[0], p[1]));
      std::sort(r.begin(), r.end());
      sum += 1e3 * r[r.size() / 2];
    }
    double lig = 0;
    for (double v : peer()["column"][key]["liggghts"]["median_r_mm"]) lig += v;
    EXPECT_NEAR(sum / lig, 1.0, 0.10) << key;
  }
}

// (f) The cohesive column against LAMMPS (validation/jkr-column/): with LAMMPS's JKR break rule the
// column's settled centre of mass over 4 start seeds is LAMMPS's within 10 % (measured −1.6 / 0.0 /
// +1.1 % at γ = 0.5 / 2 / 5.85 J/m²; seed scatter 2–10 %), across the transition from a collapse
// (γ 0.5: a fifth of the spheres off the floor) to a standing column (γ 5.85: all but the bottom
// layer). LAMMPS's numbers: validation/peer/jkr_column_lammps.csv (run.sh's rows).
TEST(CrosscheckSlow, TheCohesiveColumnSettlesAsInLammps) {
  // LAMMPS's rows: a comment line (the peer and its version), the header, one row per run.
  const io::CsvTable t =
      io::read_csv(std::string(AUGER_SOURCE_DIR) + "/validation/peer/jkr_column_lammps.csv");
  const auto g = t.numbers("gamma_j_m2"), zc = t.numbers("z_cm_m"),
             el = t.numbers("elevated_fraction");
  std::map<double, std::vector<std::array<double, 2>>> peer_runs;  // γ → (z_cm, elevated) per seed
  for (std::size_t k = 0; k < g.size(); ++k) peer_runs[g[k]].push_back({zc[k], el[k]});
  for (double gamma : {0.5, 2.0, 5.85}) {
    const auto& runs = peer_runs[gamma];
    ASSERT_GE(runs.size(), 4u) << gamma;
    double lz = 0, le = 0;
    for (const auto& r : runs) lz += r[0] / runs.size(), le += r[1] / runs.size();
    double z = 0, e = 0;
    for (std::uint64_t seed = 1; seed <= 4; ++seed) {
      const Series s = cohesive_column(gamma, true, seed, 1.0, 5.0e-5);
      double zs = 0, es = 0;
      for (const auto& p : s.rows) zs += p[2], es += p[2] > 1.5 * kSoilRadius_m ? 1.0 : 0.0;
      z += zs / s.rows.size() / 4, e += es / s.rows.size() / 4;
    }
    EXPECT_NEAR(z / lz, 1.0, 0.10) << "γ = " << gamma;
    EXPECT_NEAR(e, le, 0.05) << "γ = " << gamma;
  }
}

}  // namespace
}  // namespace auger::validation
