#include "dem/verification.hpp"

#include <omp.h>

#include <algorithm>
#include <cmath>

#include "core/config.hpp"
#include "dem/clump.hpp"
#include "dem/scenarios.hpp"
#include "dem/simulation.hpp"
#include "dem/verification_laws.hpp"
#include "meshes/trimesh.hpp"

namespace auger::dem {
namespace {

// Seed paper Table 2 materials and Table 10 pairs (without cohesion for the Hertz closed forms).
const Material kSoil{"soil", 1.0e6, 0.35, 1570};
const Material kSteel{"steel", 7.94e10, 0.30, 7850};
constexpr double kSoilRadius_m = 0.002;
constexpr double kImpactTolerance = 0.01;        // PHYSICS.md: within 1 %
constexpr double kConservationTolerance = 1e-6;  // PHYSICS.md: 1e-6 over 1e5 steps

void impact_cases(VerifyCases& out) {
  for (bool wall : {true, false}) {
    const std::string what = wall ? "sphere_wall" : "sphere_sphere";
    ImpactSpec spec;
    spec.sphere = kSoil;
    spec.wall = kSteel;
    spec.on_wall = wall;
    spec.radius_m = kSoilRadius_m;
    spec.speed_m_s = 0.5;
    spec.pair = PairProperties{1.0, 0.0, 0.0, 0.0};
    const ImpactResult elastic = simulate_impact(spec);
    out.push_back({"engine_hertz_contact_time_" + what, elastic.hertz_contact_time_s,
                   elastic.contact_time_s, kImpactTolerance, "s"});
    spec.pair.restitution = wall ? 0.2 : 0.65;  // Table 10 soil–steel and soil–soil
    const ImpactResult damped = simulate_impact(spec);
    out.push_back({"engine_restitution_" + what, spec.pair.restitution, damped.restitution,
                   kImpactTolerance, ""});
  }
}

void clump_cases(VerifyCases& out) {
  SimulationSettings s;
  s.gravity_m_s2 = Vector3::Zero();
  s.time_step_s = 1e-5;
  Simulation sim(s);
  const int m = sim.add_material(kSoil);
  const int t = sim.add_clump_template(seed_paper_templates(kSoilRadius_m)[3]);
  sim.add_clump(t, Vector3::Zero(),
                Eigen::Quaterniond(Eigen::AngleAxisd(0.3, Vector3(1, 2, 3).normalized())), m,
                Vector3(0.01, 0, 0), Vector3(20, -35, 50));
  const double e0 = sim.energy().kinetic_j();
  const Vector3 l0 = sim.clumps().angular_momentum[0];
  constexpr int kSteps = 100000;
  sim.run(kSteps);
  out.push_back({"engine_clump_angular_momentum_rel_drift_1e5_steps", 0.0,
                 (sim.clumps().angular_momentum[0] - l0).norm() / l0.norm(), kConservationTolerance,
                 ""});
  out.push_back({"engine_clump_kinetic_energy_rel_drift_1e5_steps", 0.0,
                 sim.energy().kinetic_j() / e0 - 1.0, kConservationTolerance, ""});
}

/// A sphere sliding without friction over a flat mesh of many small triangles moves exactly as
/// on one plane (shared edges and vertices counted once).
void flat_mesh_case(VerifyCases& out) {
  auto run = [](bool mesh) {
    SimulationSettings s;
    s.time_step_s = 2e-5;
    Simulation sim(s);
    const int m = sim.add_material(kSoil);
    const int w = sim.add_material(kSteel);
    sim.set_pair(m, w, PairProperties{0.5, 0.0, 0.0, 0.0});
    const double r = kSoilRadius_m;
    // Start at the static overlap, m g = (4/3) E* sqrt(R) δ^(3/2).
    const PairConstants pc = make_pair_constants(kSoil, kSteel, PairProperties{0.5, 0.0, 0.0, 0.0});
    const double delta =
        hertz_static_overlap_m(pc, engine_sphere_mass_kg(r, kSoil.density_kg_m3) * 9.81, r);
    if (mesh) {
      MeshWall mw;
      mw.name = "floor";
      mw.material = w;
      mw.mesh = meshes::make_rectangle(Vector3(-0.01, -0.01, 0), Vector3(0.04, 0, 0),
                                       Vector3(0, 0.02, 0), 0.0015);
      sim.add_sphere(Vector3(0, 0.0013, r - delta), r, m, Vector3(0.2, 0.07, 0));
      sim.add_mesh(mw);
    } else {
      PlaneWall p;
      p.material = w;
      sim.add_plane(p);
      sim.add_sphere(Vector3(0, 0.0013, r - delta), r, m, Vector3(0.2, 0.07, 0));
    }
    std::vector<double> z;
    for (int k = 0; k < 5000; ++k) {  // 0.1 s: 20 mm, over about 25 triangle edges
      sim.step();
      z.push_back(sim.spheres().x[0].z());
    }
    return std::pair{z, delta};
  };
  const auto [zp, delta] = run(false);
  const auto zm = run(true).first;
  double worst = 0;
  for (std::size_t k = 0; k < zp.size(); ++k) worst = std::max(worst, std::abs(zm[k] - zp[k]));
  out.push_back({"engine_flat_mesh_height_deviation_over_overlap", 0.0, worst / delta, 1e-6, ""});
}

void neighbor_case(VerifyCases& out) {
  const Config cfg = Config::from_string(
      "", "verify", {"bed.box_m=[0.03, 0.03, 0.2]", "bed.fill_hi_m=[0.0275, 0.0275, 0.03]"});
  auto sim = make_bed(cfg, 1);
  sim->run(2500);
  const double extra =
      sim->settings().skin_m + interaction_range_m(sim->pair(0, 0), 0.5 * kSoilRadius_m);
  const auto brute = brute_force_pairs(sim->spheres(), extra);
  const auto got = cell_list_pairs(sim->spheres(), extra);
  std::vector<std::pair<int, int>> diff;
  std::set_symmetric_difference(got.begin(), got.end(), brute.begin(), brute.end(),
                                std::back_inserter(diff));
  out.push_back({"engine_neighbor_list_pairs_differing_from_brute_force", 0.0,
                 static_cast<double>(diff.size()), 0.0, "pairs"});
}

}  // namespace

VerifyCases verification_cases(int threads) {
  const int before = omp_get_max_threads();
  omp_set_num_threads(std::max(1, threads));
  VerifyCases out;
  impact_cases(out);
  clump_cases(out);
  flat_mesh_case(out);
  neighbor_case(out);
  for (auto& c : contact_law_verification()) out.push_back(c);
  omp_set_num_threads(before);
  return out;
}

}  // namespace auger::dem
