#include "dem/scenario_repose.hpp"

#include <fmt/format.h>
#include <omp.h>
#include <spdlog/spdlog.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <numbers>

#include "core/error.hpp"
#include "core/progress.hpp"
#include "dem/clump.hpp"
#include "dem/output.hpp"
#include "dem/run_scope.hpp"
#include "dem/time_step.hpp"
#include "meshes/trimesh.hpp"

namespace auger::dem {
namespace {

PlaneWall plane(const char* name, const Vector3& point, const Vector3& normal, int material) {
  PlaneWall w;
  w.name = name;
  w.point_m = point;
  w.normal = normal;
  w.material = material;
  return w;
}

/// Time at which the plate starts to rise: every body generated, then the settling time.
double lift_start_s(const ReposeSettings& s) {
  return static_cast<double>(s.bodies) / s.rate_per_s + s.settle_s;
}

}  // namespace

ReposeRun simulate_repose(const ReposeSettings& s, std::uint64_t seed, int threads, bool quiet,
                          const std::filesystem::path& out_dir) {
  const ThreadCountScope thread_scope(threads);
  // EEPA: the Rayleigh step of the unloading stiffness (pair_rayleigh_step_s; Hertz, JKR: T_R).
  const PairConstants pc = make_pair_constants(s.soil, s.soil, s.soil_pair);
  SimulationSettings settings = s.run.dem.engine(0.0);  // Δt set below
  StepRule rule = step_rule(
      s.run.dem.step,
      pair_rayleigh_step_s(pc, rayleigh_step_s(s.radius_m, s.soil.density_kg_m3,
                                               s.soil.shear_modulus_pa, s.soil.poisson_ratio)));
  {
    // The fastest impact: a body generated at the top of the factory region falling to the floor.
    const double v = std::max(0.1, std::sqrt(2.0 * settings.gravity_m_s2.norm() * s.fill_height_m));
    const double m = sphere_mass_kg(s.radius_m, s.soil.density_kg_m3);
    rule.contacts.push_back({pc, 0.5 * m, 0.5 * s.radius_m, v});
    rule.contacts.push_back({make_pair_constants(s.soil, s.steel, s.wall_pair), m, s.radius_m, v});
  }
  const ChosenStep step = choose_time_step(rule);
  if (!quiet)
    for (const std::string& w : step.warnings) spdlog::warn("repose: {}", w);
  const double dt = step.dt_s;
  settings.time_step_s = dt;
  // Guard box: the run-out stays on the floor; anything far beyond it is an instability.
  const double reach = s.box_m + s.runout_m + 1.0;
  settings.domain_lo_m = Vector3(-0.1 * s.box_m, -0.1 * s.box_m, -0.1 * s.box_m);
  settings.domain_hi_m = Vector3(reach, 1.1 * s.box_m, s.fill_height_m + s.lift_height_m + 1.0);
  Simulation sim(settings);
  const int m_soil = sim.add_material(s.soil);
  const int m_steel = sim.add_material(s.steel);
  sim.set_pair(m_soil, m_soil, s.soil_pair);
  sim.set_pair(m_soil, m_steel, s.wall_pair);
  const double L = s.box_m;
  sim.add_plane(plane("floor", Vector3::Zero(), Vector3::UnitZ(), m_steel));
  sim.add_plane(plane("back", Vector3::Zero(), Vector3::UnitX(), m_steel));
  sim.add_plane(plane("side_lo", Vector3::Zero(), Vector3::UnitY(), m_steel));
  sim.add_plane(plane("side_hi", Vector3(0, L, 0), -Vector3::UnitY(), m_steel));
  // The plate: the +x side of the cube, normal −x (into the box), lifted along +z.
  MeshWall plate;
  plate.name = "plate";
  constexpr double kPlateMaxEdgeFraction =
      0.25;  // triangles of a quarter side: short candidate lists
  plate.mesh = meshes::make_rectangle(Vector3(L, 0, 0), Vector3(0, 0, s.plate_height_m),
                                      Vector3(0, L, 0), kPlateMaxEdgeFraction * L);
  plate.material = m_steel;
  plate.motion.velocity_m_s = Vector3(0, 0, s.lift_speed_m_s);
  plate.motion.translation_start_s = lift_start_s(s);
  sim.add_mesh(std::move(plate));
  // The engine sizes a mesh's broad-phase margin from the spheres present when it is added (none
  // yet: the factory brings them); grow it to this scenario's sphere radius plus the JKR range.
  {
    const PairConstants pc = make_pair_constants(s.soil, s.steel, s.wall_pair);
    const double wall_range =
        pc.jkr ? 0.05 * s.radius_m : 0.0;  // soil–steel is Hertz–Mindlin by default
    sim.meshes().back().prepare(2.0 * s.radius_m + wall_range + settings.skin_m, 2.0 * s.radius_m);
  }
  FactorySettings f;
  f.region = FactorySettings::Region::box;
  f.box_lo_m = Vector3(0, 0, 0);
  f.box_hi_m = Vector3(L, L, s.fill_height_m);
  f.rate_per_s = s.rate_per_s;
  f.count = s.bodies;
  f.radius_min_m = f.radius_max_m = s.radius_m;
  const auto tpls = seed_paper_templates(s.radius_m);
  for (std::size_t k = 0; k < tpls.size(); ++k) {
    if (!(s.clump_weights[k] > 0)) continue;
    f.templates.push_back(sim.add_clump_template(tpls[k]));
    f.template_weights.push_back(s.clump_weights[k]);
  }
  f.material = m_soil;
  sim.set_factory(f, seed);
  const std::shared_ptr<HealingWatch> healing = heal_poured_soil(sim, s.bonds);

  std::unique_ptr<RunOutput> out;
  if (!out_dir.empty()) out = std::make_unique<RunOutput>(s.run, out_dir, seed, sim);
  const double t_lift = lift_start_s(s);
  const double t_end = t_lift + s.lift_height_m / s.lift_speed_m_s + s.after_lift_s;
  const auto steps = static_cast<std::int64_t>(std::ceil(t_end / dt));
  ReposeRun res;
  res.seed = seed;
  res.time_step_s = dt;
  res.step_constraint = step.constraint;
  Progress progress(fmt::format("repose seed {}", seed), static_cast<double>(steps), quiet);
  const auto t0 = Clock::now();
  double sphere_steps = 0;
  for (std::int64_t k = 0; k < steps; ++k) {
    sim.step();
    sphere_steps += static_cast<double>(sim.spheres().size());
    if (out) out->after_step(sim);
    if (res.fill_height_m == 0 && sim.time_s() >= t_lift) {
      for (std::size_t i = 0; i < sim.spheres().size(); ++i)
        res.fill_height_m =
            std::max(res.fill_height_m, sim.spheres().x[i].z() + sim.spheres().radius[i]);
    }
    if (k % 200 == 0)
      progress.update(static_cast<double>(k + 1), sim.time_s() < t_lift ? "filling" : "lifting");
  }
  progress.finish();
  res.wall_s = std::chrono::duration<double>(Clock::now() - t0).count();
  res.steps = steps;
  res.particle_steps_per_s = sphere_steps / res.wall_s;
  res.spheres = sim.spheres().size();
  res.bodies = sim.bodies();
  res.bodies_requested = static_cast<std::size_t>(s.bodies);
  res.overfilled = res.fill_height_m > s.plate_height_m;
  if (!quiet && res.bodies < res.bodies_requested)
    spdlog::warn(
        "repose seed {}: only {} of repose.bodies = {} bodies found room in the factory region (up "
        "to "
        "repose.fill_height_m = {} m)",
        seed, res.bodies, res.bodies_requested, s.fill_height_m);
  if (!quiet && res.overfilled)
    spdlog::warn(
        "repose seed {}: the soil stands {:.0f} mm high, above the {:.0f} mm plate (the paper "
        "filled the "
        "cube to its top): fewer repose.bodies fill it",
        seed, 1e3 * res.fill_height_m, 1e3 * s.plate_height_m);

  // Bodies beyond the box: free spheres by centre, clumps by centre of mass.
  std::size_t outside = 0;
  for (std::size_t i = 0; i < sim.spheres().size(); ++i)
    if (sim.spheres().clump[i] < 0 && sim.spheres().x[i].x() > L) ++outside;
  for (std::size_t c = 0; c < sim.clumps().size(); ++c)
    if (sim.clumps().x[c].x() > L) ++outside;
  res.outflow_fraction =
      res.bodies ? static_cast<double>(outside) / static_cast<double>(res.bodies) : 0.0;

  ReposeOptions m;
  m.flow_axis = 0;
  m.s_min_m = 0;
  m.s_max_m = L + s.runout_m;
  m.lateral_min_m = s.lateral_margin_m;
  m.lateral_max_m = L - s.lateral_margin_m;
  m.column_width_m = s.column_width_m;
  m.floor_z_m = 0;
  res.angle = measure_repose_angle(sim.spheres().x, sim.spheres().radius, m);
  res.standing_face = res.angle.standing_face || res.outflow_fraction < s.standing_outflow_fraction;
  res.healing = healing != nullptr;
  res.bonds_healed = sim.bonds_healed();
  res.heal_candidates = sim.heal_candidates().size();
  if (out) out->finish(sim);
  return res;
}

nlohmann::json run_repose(const ReposeSettings& settings, const ScenarioOptions& opt) {
  const int n_seeds = settings.seeds;
  std::vector<double> angles;
  nlohmann::json per_seed = nlohmann::json::array();
  std::int64_t steps = 0;
  double wall = 0, sphere_steps = 0;
  std::size_t spheres = 0, bodies = 0;
  bool any_standing = false;
  double dt = 0;
  std::string constraint;
  for (int k = 0; k < n_seeds; ++k) {
    const std::uint64_t seed = opt.seed + static_cast<std::uint64_t>(k);
    const auto dir =
        opt.out_dir.empty() ? std::filesystem::path{} : opt.out_dir / fmt::format("seed_{}", seed);
    const ReposeRun r = simulate_repose(settings, seed, opt.threads, opt.quiet, dir);
    angles.push_back(r.angle.angle_deg);
    any_standing = any_standing || r.standing_face;
    steps += r.steps;
    wall += r.wall_s;
    sphere_steps += r.particle_steps_per_s * r.wall_s;
    spheres = std::max(spheres, r.spheres);
    bodies = std::max(bodies, r.bodies);
    dt = r.time_step_s;
    constraint = r.step_constraint;
    nlohmann::json profile = nlohmann::json::array();
    for (auto [sx, z] : r.angle.profile) profile.push_back({sx, z});
    per_seed.push_back({{"seed", seed},
                        {"repose_angle_deg", r.angle.angle_deg},
                        {"fit_r2", r.angle.r2},
                        {"columns_used", r.angle.columns_used},
                        {"crest_z_m", r.angle.crest_z_m},
                        {"toe_z_m", r.angle.toe_z_m},
                        {"standing_face", r.standing_face},
                        {"outflow_fraction", r.outflow_fraction},
                        {"fill_height_m", r.fill_height_m},
                        {"overfilled", r.overfilled},
                        {"bodies", r.bodies},
                        {"bodies_requested", r.bodies_requested},
                        {"wall_s", r.wall_s},
                        {"particle_steps_per_s", r.particle_steps_per_s},
                        {"fit_intercept_m", r.angle.intercept_m},
                        {"fit_band_z_m", {r.angle.band_lo_z_m, r.angle.band_hi_z_m}},
                        {"surface_profile_m", profile}});
    if (r.healing) {
      per_seed.back()["bonds_healed"] = r.bonds_healed;
      per_seed.back()["heal_candidates_at_end"] = r.heal_candidates;
    }
    if (!opt.out_dir.empty())
      write_repose_profile_svg(opt.out_dir / fmt::format("profile_seed_{}.svg", seed), r.angle,
                               fmt::format("repose seed {}", seed));
    if (!opt.quiet)
      spdlog::info("repose seed {}: {:.2f}° (R² {:.3f}, {:.0f} % flowed out{}), {:.1f} s", seed,
                   r.angle.angle_deg, r.angle.r2, 100 * r.outflow_fraction,
                   r.standing_face ? ", STANDING FACE" : "", r.wall_s);
  }
  const auto [mean, sd] = mean_and_spread(angles);
  return {{"scenario", "repose"},
          {"particles", bodies},
          {"spheres", spheres},
          {"steps", steps},
          {"wall_s", wall},
          {"wall_s_per_run", wall / n_seeds},
          {"particle_steps_per_s", sphere_steps / wall},
          {"time_step_s", dt},
          {"time_step_constraint", constraint},
          {"repose_angle_deg", mean},
          {"repose_angle_sd_deg", sd},
          {"repose_angles_deg", angles},
          {"seeds", n_seeds},
          {"standing_face", any_standing},
          {"per_seed", per_seed}};
}

}  // namespace auger::dem
