#include "dem/scenario_cone.hpp"

#include <fmt/format.h>
#include <omp.h>
#include <spdlog/sinks/stdout_color_sinks.h>
#include <spdlog/spdlog.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <limits>
#include <numbers>

#include "core/error.hpp"
#include "core/files.hpp"
#include "core/progress.hpp"
#include "dem/bonded_bed.hpp"
#include "dem/compaction.hpp"
#include "dem/output.hpp"
#include "dem/run_scope.hpp"
#include "dem/soil.hpp"
#include "dem/time_step.hpp"
#include "io/csv.hpp"
#include "io/plot.hpp"
#include "meshes/cone.hpp"
#include "meshes/trimesh.hpp"

namespace auger::dem {
namespace {

spdlog::logger& cone_log() {  // stderr: stdout is reserved for --json
  static const std::shared_ptr<spdlog::logger> log = stderr_logger("cone");
  return *log;
}

constexpr double kPaPerKpa = 1e3;
void add_bin(Simulation& sim, const ConeSettings& c, double height_m, int wall_material) {
  add_cylinder_bin(sim, c.bin_radius_m, height_m, wall_material);
}

/// Solid fraction of the bed: sphere volume with centres inside r < inner_radius and
/// z ∈ [0.2, 0.8] × surface_z over that cylinder's volume (the floor, wall and surface layers
/// left out; a sphere counts whole by its centre).
double solid_fraction(const SphereArrays& s, double inner_radius_m, double surface_z_m) {
  const double z0 = 0.2 * surface_z_m, z1 = 0.8 * surface_z_m;
  double v = 0;
  for (std::size_t i = 0; i < s.size(); ++i) {
    const Vector3& x = s.x[i];
    if (x.z() < z0 || x.z() > z1 || x.x() * x.x() + x.y() * x.y() > inner_radius_m * inner_radius_m)
      continue;
    v += 4.0 / 3.0 * std::numbers::pi * std::pow(s.radius[i], 3);
  }
  return v / (std::numbers::pi * inner_radius_m * inner_radius_m * (z1 - z0));
}

std::vector<std::pair<double, std::vector<double>>> read_reference(const std::string& path) {
  // Table 1 layout: depth_cm, then one column per repeat.
  const io::CsvTable t = io::read_csv(path);
  std::vector<std::pair<double, std::vector<double>>> rows;
  const auto depth = t.numbers("depth_cm");
  std::vector<std::vector<double>> cols;
  for (const auto& name : t.columns)
    if (name != "depth_cm") cols.push_back(t.numbers(name));
  if (cols.empty())
    throw InputError(fmt::format("{}: expected repeat columns beside depth_cm", path));
  for (std::size_t k = 0; k < depth.size(); ++k) {
    std::vector<double> v;
    for (const auto& c : cols) v.push_back(c[k]);
    rows.emplace_back(depth[k] / 100.0, std::move(v));
  }
  return rows;
}

void write_outputs(const ConeSettings& c, const ConeResult& res, const std::filesystem::path& dir) {
  std::string csv = "base_depth_m,tip_depth_m,cone_force_n,shaft_force_n,cone_index_kpa\n";
  for (const auto& s : res.samples)
    csv += fmt::format("{:.6g},{:.6g},{:.6g},{:.6g},{:.6g}\n", s.base_depth_m, s.tip_depth_m,
                       s.cone_force_n, s.shaft_force_n, s.cone_index_kpa);
  write_file_atomic(dir / "cone_profile.csv", csv);
  io::Plot p{"Cone index against depth", "depth of the cone base (m)", "cone index (kPa)", {}};
  io::PlotSeries dem{"DEM", {}, {}};
  for (const auto& s : res.samples) {
    dem.x.push_back(s.base_depth_m);
    dem.y.push_back(s.cone_index_kpa);
  }
  p.series.push_back(dem);
  if (!c.reference_csv.empty()) {
    // Field reference (Table 1): mean of the repeats and mean ± half the range (the spread).
    io::PlotSeries mean{"field mean", {}, {}, true}, lo{"field min", {}, {}, true},
        hi{"field max", {}, {}, true};
    for (const auto& [d, v] : read_reference(c.reference_csv)) {
      double sum = 0;
      for (double x : v) sum += x;
      for (auto* s : {&mean, &lo, &hi}) s->x.push_back(d);
      mean.y.push_back(sum / static_cast<double>(v.size()));
      lo.y.push_back(*std::min_element(v.begin(), v.end()));
      hi.y.push_back(*std::max_element(v.begin(), v.end()));
    }
    p.series.push_back(mean);
    p.series.push_back(lo);
    p.series.push_back(hi);
  }
  io::write_svg_plot(dir / "cone_index.svg", p);
}

}  // namespace

ChosenStep cone_time_step(const ConeSettings& c) {
  // Settling impacts are faster than the push (a fall through the column): 0.5 m/s bounds them.
  constexpr double kMinImpactSpeed_m_s = 0.5;
  const double v = std::max(c.speed_m_s, kMinImpactSpeed_m_s);
  StepRule rule =
      step_rule(c.run.dem.step, soil_rayleigh_step_s(c.soil), c.time_step_s, "cone.time_step_s");
  rule.contacts = soil_step_contacts(c.soil, c.wall, c.wall_pair, v, v);
  ChosenStep step = choose_time_step(rule);
  for (const std::string& w : step.warnings) cone_log().warn("cone: {}", w);
  return step;
}

ConeResult simulate_cone(const ConeSettings& c, const ScenarioOptions& opt) {
  const ThreadCountScope scope(opt.threads);
  ConeResult res;
  const ChosenStep step = cone_time_step(c);
  const double dt = step.dt_s;
  res.time_step_s = dt;
  res.step_constraint = step.constraint;
  const meshes::ConeMesh tool = meshes::make_cone_penetrometer(c.geometry);
  res.base_area_m2 = c.geometry.base_area_m2();
  const double h = c.geometry.height_m();
  const BedCounts want = bed_counts(c.soil, c.bin_radius_m);
  const double tool_top = c.soil.bed_depth_m + c.clearance_m + h + c.geometry.shaft_length_m;
  const double top =
      std::max({c.bin_height_m, want.column_height_m + 4 * c.soil.radius_m, tool_top});

  SimulationSettings settings = c.run.dem.engine(dt);
  set_bin_guard_box(settings, c.bin_radius_m, top);
  Simulation sim(settings);
  const int wall = sim.add_material(c.wall);
  const SoilMaterials mats = add_soil_materials(sim, c.soil, wall, c.wall_pair);
  const BedBin bin{c.bin_radius_m, wall, top + 0.5 * kBinGuardMargin_m};
  const auto t0 = Clock::now();
  BedBuild bed;
  if (c.bed_csv.empty()) {
    bed = build_bed(sim, c.soil, mats, bin, opt.seed, c.settle_s, opt.quiet, "cone bed",
                    [&] { add_bin(sim, c, top, wall); });
    res.particles = static_cast<std::size_t>(bed.counts.soil_bodies + bed.counts.stones);
    res.lifts = bed.lifts;
  } else {
    // A prepared bed (the bed.csv of an earlier cone run): no fill, settling or compaction, so
    // runs that differ in a numerical parameter only (Δt) push into the same bed.
    add_bin(sim, c, top, wall);
    res.particles = load_soil_bed(sim, c.soil, mats, c.bed_csv);
    if (res.particles == 0)
      throw InputError(fmt::format("{}: the bed has no particles", c.bed_csv));
    res.bed_csv = c.bed_csv;
    if (!opt.quiet)
      cone_log().info("cone: bed from {} ({} bodies); fill, settling and compaction skipped",
                      c.bed_csv, res.particles);
  }
  res.spheres = sim.spheres().size();

  // The bed settled (its own weight compacts it; no levelling: the surface is measured instead).
  const double d_max = 2 * std::max(c.soil.max_soil_radius_m(), c.soil.radius_m);
  res.surface_z_m = bed_surface_z(sim, c.soil, c.bin_radius_m);
  res.solid_fraction_settled =
      solid_fraction(sim.spheres(), kBinInnerFraction * c.bin_radius_m, res.surface_z_m);
  std::int64_t compaction_steps = 0;
  res.surface_z_settled_m = res.surface_z_m;
  if (c.compaction_pa > 0 && c.bed_csv.empty()) {
    const PistonSpec piston{c.compaction_pa, c.compaction_speed_m_s, c.compaction_hold_s,
                            c.compaction_relax_s, "cone.compaction_pressure_pa"};
    int plane = bed.piston_plane;
    const CompactionResult cr =
        compact_bed(sim, piston, bin, res.surface_z_m, d_max, opt.quiet, plane);
    res.compaction_peak_pa = cr.peak_pressure_pa;
    res.compaction_hold_pa = cr.hold_pressure_pa;
    res.piston_travel_m = cr.travel_m;
    compaction_steps = cr.steps;
    res.surface_z_m = bed_surface_z(sim, c.soil, c.bin_radius_m);
  }
  res.solid_fraction =
      solid_fraction(sim.spheres(), kBinInnerFraction * c.bin_radius_m, res.surface_z_m);
  res.settle_wall_s = seconds_since(t0);
  // The prepared bed, to push into again (cone.bed_csv) at another step or with other tool
  // settings; written before the layers are assigned (the file keeps soil and stone only).
  if (!opt.out_dir.empty()) {
    ensure_directory(opt.out_dir);
    write_soil_bed(sim, mats, std::numeric_limits<double>::infinity(), opt.out_dir / "bed.csv");
  }
  res.layer_spheres = assign_soil_materials(sim, c.soil, mats, res.surface_z_m);
  if (!(res.surface_z_m > c.depth_m + h))
    throw RunError(
        fmt::format("cone: the settled surface at z = {:.4g} m is too low for cone.depth_m = {} m "
                    "and a {:.4g} m "
                    "cone (raise soil.bed_depth_m)",
                    res.surface_z_m, c.depth_m, h));
  // The intact state: bonds formed in the prepared (settled, compacted) bed, before the push.
  if (c.bonds.applies("cone")) {
    res.bonded = bond_bed(sim, c.bonds, res.surface_z_m, step.constraint, opt.quiet, cone_log());
    res.time_step_s = sim.time_step_s();
  }

  // The tool: tip start_clearance_m above the surface, pushed along −z; higher when a sphere
  // under the cone stands above that (a loose cohesive surface is rough: a cone placed into a
  // sphere starts with a huge overlap and the run blows up).
  double top_under_cone = res.surface_z_m;
  const double reach = 0.5 * c.geometry.base_diameter_m + d_max;
  for (std::size_t i = 0; i < sim.spheres().size(); ++i) {
    const Vector3& x = sim.spheres().x[i];
    if (x.x() * x.x() + x.y() * x.y() < reach * reach)
      top_under_cone = std::max(top_under_cone, x.z() + sim.spheres().radius[i]);
  }
  const double clearance = std::max(c.clearance_m, top_under_cone - res.surface_z_m + 0.1 * d_max);
  if (clearance > c.clearance_m)
    cone_log().info(
        "cone: start {:.4g} m above the surface (a sphere under the cone stands {:.4g} m above it)",
        clearance, top_under_cone - res.surface_z_m);
  const double z0 = res.surface_z_m + clearance;
  MeshWall cone;
  cone.name = "cone";
  cone.mesh = tool.mesh;
  for (auto& v : cone.mesh.vertices) v.z() += z0;
  cone.material = wall;
  cone.motion.velocity_m_s = Vector3(0, 0, -c.speed_m_s);
  cone.motion.translation_start_s = sim.time_s();
  const int cone_index = sim.add_mesh(std::move(cone));
  const std::size_t n_tri = tool.part.size();

  std::unique_ptr<RunOutput> out;
  if (!opt.out_dir.empty()) out = std::make_unique<RunOutput>(c.run, opt.out_dir, opt.seed, sim);

  const double t_start = sim.time_s();
  const double travel =
      clearance + h + c.depth_m;  // tip from its start until the base is at depth_m
  const auto steps = static_cast<std::int64_t>(std::ceil(travel / c.speed_m_s / sim.time_step_s()));
  double sum_cone = 0, sum_shaft = 0;
  int n_in = 0;
  // Depth intervals of the base: the first interval ends at the first multiple of sample_depth_m
  // above the starting base depth.
  const double base_depth0 = -(clearance + h);
  double interval_lo = base_depth0;
  double next_edge = (std::floor(base_depth0 / c.sample_depth_m) + 1) * c.sample_depth_m;
  res.first_contact_base_depth_m = std::numeric_limits<double>::quiet_NaN();
  Progress progress(fmt::format("cone {} m/s ({} spheres)", c.speed_m_s, res.spheres),
                    static_cast<double>(steps), opt.quiet);
  const auto t1 = Clock::now();
  for (std::int64_t k = 0; k < steps; ++k) {
    sim.step();
    const MeshWall& mw = sim.meshes()[static_cast<std::size_t>(cone_index)];
    double f_cone = 0, f_shaft = 0;
    for (std::size_t t = 0; t < n_tri; ++t) {
      const double fz = mw.load_n[t].z();  // force ON the tool; +z opposes the push
      (tool.part[t] == meshes::kConePart ? f_cone : f_shaft) += fz;
    }
    const double base_depth = base_depth0 + c.speed_m_s * (sim.time_s() - t_start);
    if (std::isnan(res.first_contact_base_depth_m) && (f_cone != 0 || f_shaft != 0))
      res.first_contact_base_depth_m = base_depth;
    sum_cone += f_cone;
    sum_shaft += f_shaft;
    ++n_in;
    if (base_depth + 1e-12 >= next_edge || k + 1 == steps) {
      ConeSample s;
      s.base_depth_m = 0.5 * (interval_lo + base_depth);
      s.tip_depth_m = s.base_depth_m + h;
      s.cone_force_n = sum_cone / n_in;
      s.shaft_force_n = sum_shaft / n_in;
      s.cone_index_kpa = s.cone_force_n / res.base_area_m2 / kPaPerKpa;
      res.samples.push_back(s);
      res.max_cone_index_kpa = std::max(res.max_cone_index_kpa, s.cone_index_kpa);
      sum_cone = sum_shaft = 0;
      n_in = 0;
      interval_lo = base_depth;
      next_edge += c.sample_depth_m;
    }
    if (out) out->after_step(sim);
    if (k % kProgressEverySteps == 0) progress.update(static_cast<double>(k + 1), "pushing");
  }
  progress.finish();
  res.push_wall_s = seconds_since(t1);
  res.steps = bed.steps + compaction_steps + steps;
  res.particle_steps_per_s =
      static_cast<double>(res.spheres) * static_cast<double>(steps) / res.push_wall_s;
  res.bonds = bonds_summary(sim, c.bonds, res.bonded, res.step_constraint);
  if (!opt.out_dir.empty()) {
    write_outputs(c, res, opt.out_dir);
    out->finish(sim);
  }
  return res;
}

nlohmann::json lifts_summary(const std::vector<LiftResult>& lifts) {
  nlohmann::json a = nlohmann::json::array();
  for (const LiftResult& l : lifts)
    a.push_back({{"thickness_m", l.thickness_m},
                 {"pressure_pa", l.pressure_pa},
                 {"bodies", l.bodies},
                 {"surface_settled_m", l.surface_settled_m},
                 {"surface_m", l.surface_m},
                 {"piston_peak_pa", l.piston.peak_pressure_pa},
                 {"piston_hold_pa", l.piston.hold_pressure_pa},
                 {"piston_travel_m", l.piston.travel_m}});
  return a;
}

nlohmann::json cone_summary(const ConeSettings& c, const ConeResult& r) {
  nlohmann::json profile = nlohmann::json::array();
  for (const auto& s : r.samples)
    profile.push_back({{"depth_m", s.base_depth_m},
                       {"tip_depth_m", s.tip_depth_m},
                       {"cone_index_kpa", s.cone_index_kpa},
                       {"shaft_force_n", s.shaft_force_n}});
  nlohmann::json out = {
      {"scenario", "cone"},
      {"particles", r.particles},
      {"spheres", r.spheres},
      {"layer_spheres", r.layer_spheres},
      {"steps", r.steps},
      {"wall_s", r.settle_wall_s + r.push_wall_s},
      {"settle_wall_s", r.settle_wall_s},
      {"push_wall_s", r.push_wall_s},
      {"particle_steps_per_s", r.particle_steps_per_s},
      {"time_step_s", r.time_step_s},
      {"bed_csv", r.bed_csv.empty() ? nlohmann::json(nullptr) : nlohmann::json(r.bed_csv)},
      {"surface_z_m", r.surface_z_m},
      {"surface_z_settled_m", r.surface_z_settled_m},
      {"solid_fraction_settled", r.solid_fraction_settled},
      {"solid_fraction", r.solid_fraction},
      {"compaction_pressure_pa", c.compaction_pa},
      {"compaction_peak_pa", r.compaction_peak_pa},
      {"compaction_hold_pa", r.compaction_hold_pa},
      {"piston_travel_m", r.piston_travel_m},
      {"lifts", lifts_summary(r.lifts)},
      {"base_area_m2", r.base_area_m2},
      {"speed_m_s", c.speed_m_s},
      {"max_cone_index_kpa", r.max_cone_index_kpa},
      {"first_contact_depth_m", std::isnan(r.first_contact_base_depth_m)
                                    ? nlohmann::json(nullptr)
                                    : nlohmann::json(r.first_contact_base_depth_m)},
      {"cone_index_profile", profile}};
  for (const auto& [k, v] : r.bonds.items()) out[k] = v;
  return out;
}

nlohmann::json run_cone(const ConeSettings& c, const ScenarioOptions& opt) {
  return cone_summary(c, simulate_cone(c, opt));
}

}  // namespace auger::dem
