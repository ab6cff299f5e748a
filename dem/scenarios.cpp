#include "dem/scenarios.hpp"

#include <fmt/format.h>
#include <spdlog/spdlog.h>

#include <array>
#include <chrono>
#include <cmath>
#include <map>
#include <numbers>
#include <random>

#include "core/config.hpp"
#include "core/error.hpp"
#include "core/files.hpp"
#include "core/progress.hpp"
#include "dem/clump.hpp"
#include "dem/output.hpp"
#include "dem/scenario_cone.hpp"
#include "dem/scenario_drill.hpp"
#include "dem/scenario_repose.hpp"
#include "dem/soil.hpp"
#include "dem/time_step.hpp"
#include "io/csv.hpp"

namespace auger::dem {
namespace {

using Clock = std::chrono::steady_clock;
double seconds_since(Clock::time_point t0) {
  return std::chrono::duration<double>(Clock::now() - t0).count();
}

/// Fastest impact expected in a bed poured from height h: free fall, v = sqrt(2 g h).
double free_fall_speed_m_s(double g, double h) { return std::sqrt(2.0 * g * std::max(h, 0.0)); }

}  // namespace

const std::vector<std::string_view>& scenario_kinds() {
  static const std::vector<std::string_view> kinds{"bed", "impact", "repose", "drill", "cone"};
  return kinds;
}

/// A bed file's spheres must lie inside the simulation domain and must not overlap by more than
/// half the smaller radius unless they belong to one clump (a settled bed overlaps by well under
/// 1 %; a deeper overlap, such as a repeated row, would blow the run up at its first step).
void check_bed_rows(const Simulation& sim, const std::filesystem::path& path,
                    const std::vector<double>& x, const std::vector<double>& y,
                    const std::vector<double>& z, const std::vector<double>& r,
                    const std::vector<double>& clump) {
  const Vector3 lo = sim.settings().domain_lo_m, hi = sim.settings().domain_hi_m;
  double r_max = 0.0;
  for (std::size_t k = 0; k < x.size(); ++k) {
    const Vector3 p(x[k], y[k], z[k]);
    if (!(r[k] > 0) || !std::isfinite(r[k]))
      throw InputError(
          fmt::format("{}: row {}: radius = {}: expected > 0", path.string(), k + 1, r[k]));
    if (!p.allFinite())
      throw InputError(fmt::format("{}: row {}: position ({}, {}, {}): expected finite numbers",
                                   path.string(), k + 1, p.x(), p.y(), p.z()));
    if ((p.array() - r[k] < lo.array()).any() || (p.array() + r[k] > hi.array()).any())
      throw InputError(fmt::format(
          "{}: row {}: sphere at ({}, {}, {}) m, radius {} m: expected inside the domain "
          "[({}, {}, {}), ({}, {}, {})] m",
          path.string(), k + 1, p.x(), p.y(), p.z(), r[k], lo.x(), lo.y(), lo.z(), hi.x(), hi.y(),
          hi.z()));
    r_max = std::max(r_max, r[k]);
  }
  // Neighbours by a hash grid of cells 2 r_max wide (each pair is within one cell of another).
  const double cell = 2 * r_max;
  std::map<std::array<long long, 3>, std::vector<std::size_t>> grid;
  auto key = [&](std::size_t k) {
    return std::array<long long, 3>{static_cast<long long>(std::floor((x[k] - lo.x()) / cell)),
                                    static_cast<long long>(std::floor((y[k] - lo.y()) / cell)),
                                    static_cast<long long>(std::floor((z[k] - lo.z()) / cell))};
  };
  for (std::size_t k = 0; k < x.size(); ++k) grid[key(k)].push_back(k);
  for (std::size_t k = 0; k < x.size(); ++k) {
    const auto c = key(k);
    for (long long dx = -1; dx <= 1; ++dx)
      for (long long dy = -1; dy <= 1; ++dy)
        for (long long dz = -1; dz <= 1; ++dz) {
          const auto it = grid.find({c[0] + dx, c[1] + dy, c[2] + dz});
          if (it == grid.end()) continue;
          for (std::size_t j : it->second) {
            if (j <= k || (clump[k] >= 0 && std::llround(clump[k]) == std::llround(clump[j])))
              continue;
            const double d = Vector3(x[k] - x[j], y[k] - y[j], z[k] - z[j]).norm();
            if (d < r[k] + r[j] - 0.5 * std::min(r[k], r[j]))
              throw InputError(fmt::format(
                  "{}: rows {} and {}: spheres {} m apart with radii {} and {} m: expected "
                  "an overlap below half the smaller radius",
                  path.string(), k + 1, j + 1, d, r[k], r[j]));
          }
        }
  }
}

std::size_t load_bed_csv(Simulation& sim, const std::filesystem::path& path, int material) {
  const io::CsvTable t = io::read_csv(path);
  const auto x = t.numbers("x"), y = t.numbers("y"), z = t.numbers("z"), r = t.numbers("radius");
  std::vector<double> clump(x.size(), -1.0);
  if (t.has_column("clump")) clump = t.numbers("clump");
  check_bed_rows(sim, path, x, y, z, r, clump);
  std::size_t bodies = 0;
  std::map<long long, std::vector<std::size_t>> groups;
  for (std::size_t k = 0; k < x.size(); ++k) {
    const auto c = static_cast<long long>(std::llround(clump[k]));
    if (c < 0) {
      sim.add_sphere({x[k], y[k], z[k]}, r[k], material);
      ++bodies;
    } else {
      groups[c].push_back(k);
    }
  }
  for (const auto& [id, rows] : groups) {
    // A clump from its spheres' positions: the template is the spheres about their mean, the
    // rigid body starts with identity orientation in that frame (mass properties put the COM
    // and principal axes where they belong).
    ClumpTemplate tpl;
    tpl.name = fmt::format("{}#{}", path.filename().string(), id);
    Vector3 mean = Vector3::Zero();
    for (auto k : rows) mean += Vector3(x[k], y[k], z[k]);
    mean /= static_cast<double>(rows.size());
    for (auto k : rows) {
      tpl.centres.push_back(Vector3(x[k], y[k], z[k]) - mean);
      tpl.radii.push_back(r[k]);
    }
    const int ti = sim.add_clump_template(tpl);
    // The body frame is principal; its orientation maps principal axes back onto the template.
    const ClumpMassProperties p = clump_mass_properties(tpl);
    const Eigen::Quaterniond q(p.axes);
    sim.add_clump(ti, mean + p.com, q, material);
    ++bodies;
  }
  return bodies;
}

void write_soil_bed(const Simulation& sim, const SoilMaterials& m, double level_z,
                    const std::filesystem::path& path) {
  const SphereArrays& s = sim.spheres();
  const ClumpArrays& c = sim.clumps();
  std::string text = "x,y,z,radius,clump,material,kind,com_x,com_y,com_z,qw,qx,qy,qz\n";
  for (std::size_t i = 0; i < s.size(); ++i) {
    const int ci = s.clump[i];
    const Vector3 com = ci < 0 ? s.x[i] : c.x[static_cast<std::size_t>(ci)];
    if (com.z() > level_z) continue;  // levelling
    const Eigen::Quaterniond q =
        ci < 0 ? Eigen::Quaterniond::Identity() : c.q[static_cast<std::size_t>(ci)];
    const std::size_t kind =
        ci < 0
            ? 1
            : sim.templates()[static_cast<std::size_t>(c.template_id[static_cast<std::size_t>(ci)])]
                  .radii.size();
    text += fmt::format(
        "{:.17g},{:.17g},{:.17g},{:.17g},{},{},{},{:.17g},{:.17g},{:.17g},{:.17g},{:.17g},{:.17g},{"
        ":.17g}\n",
        s.x[i].x(), s.x[i].y(), s.x[i].z(), s.radius[i], ci, s.material[i] == m.stone ? 1 : 0, kind,
        com.x(), com.y(), com.z(), q.w(), q.x(), q.y(), q.z());
  }
  write_file_atomic(path, text);
}

std::size_t load_soil_bed(Simulation& sim, const SoilSpec& spec, const SoilMaterials& m,
                          const std::filesystem::path& path) {
  const io::CsvTable t = io::read_csv(path);
  if (!t.has_column("qw")) return load_bed_csv(sim, path, m.soil);
  const auto x = t.numbers("x"), y = t.numbers("y"), z = t.numbers("z"), r = t.numbers("radius");
  const auto clump = t.numbers("clump"), mat = t.numbers("material"), kind = t.numbers("kind");
  const auto cx = t.numbers("com_x"), cy = t.numbers("com_y"), cz = t.numbers("com_z");
  const auto qw = t.numbers("qw"), qx = t.numbers("qx"), qy = t.numbers("qy"), qz = t.numbers("qz");
  check_bed_rows(sim, path, x, y, z, r, clump);
  for (std::size_t k = 0; k < x.size(); ++k) {
    const Eigen::Vector4d q(qw[k], qx[k], qy[k], qz[k]);
    if (!q.allFinite() || !(q.norm() > 1e-6) || !Vector3(cx[k], cy[k], cz[k]).allFinite())
      throw InputError(fmt::format(
          "{}: row {}: clump frame (com {}, {}, {}; q {}, {}, {}, {}): expected a finite "
          "centre and a non-zero quaternion",
          path.string(), k + 1, cx[k], cy[k], cz[k], qw[k], qx[k], qy[k], qz[k]));
    if (mat[k] != 0 && mat[k] != 1)
      throw InputError(fmt::format("{}: row {}: material = {}: expected 0 (soil) or 1 (stone)",
                                   path.string(), k + 1, mat[k]));
  }
  const auto templates = seed_paper_templates(spec.radius_m);
  std::map<int, int> tpl_of_kind;
  std::map<long long, bool> done;
  std::size_t bodies = 0;
  for (std::size_t k = 0; k < x.size(); ++k) {
    const auto ci = static_cast<long long>(std::llround(clump[k]));
    if (ci < 0) {
      sim.add_sphere({x[k], y[k], z[k]}, r[k], mat[k] > 0.5 ? m.stone : m.soil);
      ++bodies;
      continue;
    }
    if (done[ci]) continue;
    done[ci] = true;
    const int n = static_cast<int>(std::llround(kind[k]));
    if (n < 2 || n > static_cast<int>(templates.size()))
      throw InputError(fmt::format("{}: row {}: kind = {}: expected 2-4 spheres in a clump",
                                   path.string(), k + 1, n));
    if (!tpl_of_kind.count(n))
      tpl_of_kind[n] = sim.add_clump_template(templates[static_cast<std::size_t>(n - 1)]);
    const Eigen::Quaterniond q(qw[k], qx[k], qy[k], qz[k]);
    sim.add_clump(tpl_of_kind[n], {cx[k], cy[k], cz[k]}, q.normalized(), m.soil);
    ++bodies;
  }
  return bodies;
}

std::unique_ptr<Simulation> make_bed(const BedSettings& b, std::uint64_t seed) {
  const Vector3& box = b.box_m;
  const double r = b.radius_m;
  const Material& soil = b.soil;
  // EEPA: the Rayleigh step of the unloading stiffness (pair_rayleigh_step_s; Hertz, JKR: T_R).
  const PairConstants pc = make_pair_constants(soil, soil, b.soil_pair);
  StepRule rule = step_rule(
      b.run.dem.step,
      pair_rayleigh_step_s(
          pc, rayleigh_step_s(r, soil.density_kg_m3, soil.shear_modulus_pa, soil.poisson_ratio)),
      b.time_step_s, "bed.time_step_s");
  // Pairs of the bed: a sphere of the fill falling from the top of the fill region is the
  // fastest impact there.
  const Vector3& fill_lo = b.fill_lo_m;
  const Vector3& fill_hi = b.fill_hi_m;
  {
    const double v = std::max(0.1, free_fall_speed_m_s(b.run.dem.gravity_m_s2.norm(), fill_hi.z()));
    rule.contacts.push_back({pc, 0.5 * sphere_mass_kg(r, soil.density_kg_m3), 0.5 * r, v});
  }
  const ChosenStep step = choose_time_step(rule);
  for (const std::string& w : step.warnings) spdlog::warn("{}", w);
  const double dt = step.dt_s;
  SimulationSettings settings = b.run.dem.engine(dt);
  settings.domain_lo_m = Vector3::Constant(-0.5 * r) - 0.5 * box;
  settings.domain_hi_m = box + 0.5 * box + Vector3(0, 0, box.z());
  auto sim = std::make_unique<Simulation>(settings);
  const int m_soil = sim->add_material(soil);
  const int m_wall = sim->add_material(b.wall);
  sim->set_pair(m_soil, m_soil, b.soil_pair);
  sim->set_pair(m_soil, m_wall, b.wall_pair);
  // Five planar walls, no lid (LAMMPS xplane 0 0.1, yplane 0 0.1, zplane 0 NULL).
  const std::pair<const char*, Vector3> normals[] = {{"x_lo", Vector3::UnitX()},
                                                     {"x_hi", -Vector3::UnitX()},
                                                     {"y_lo", Vector3::UnitY()},
                                                     {"y_hi", -Vector3::UnitY()},
                                                     {"floor", Vector3::UnitZ()}};
  for (const auto& [name, n] : normals) {
    PlaneWall w;
    w.name = name;
    w.normal = n;
    w.point_m = Vector3::Zero();
    for (int a = 0; a < 3; ++a)
      if (n[a] < 0) w.point_m[a] = box[a];
    w.material = m_wall;
    sim->add_plane(w);
  }
  if (!b.from_csv.empty()) {
    load_bed_csv(*sim, b.from_csv, m_soil);
    return sim;
  }
  const double a = b.lattice_spacing_m;
  const double offset = b.max_offset_m;
  // Lattice points are the integer multiples of the spacing inside the fill region (LAMMPS
  // `lattice sc` + `create_atoms region`), a small tolerance for round-off at the bounds.
  constexpr double kLatticeTolerance = 1e-9;
  auto range = [&](double lo, double hi) {
    return std::pair<long, long>{static_cast<long>(std::ceil(lo / a - kLatticeTolerance)),
                                 static_cast<long>(std::floor(hi / a + kLatticeTolerance))};
  };
  const auto [ix0, ix1] = range(fill_lo.x(), fill_hi.x());
  const auto [iy0, iy1] = range(fill_lo.y(), fill_hi.y());
  const auto [iz0, iz1] = range(fill_lo.z(), fill_hi.z());
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> u(-offset, offset);
  for (long iz = iz0; iz <= iz1; ++iz)
    for (long iy = iy0; iy <= iy1; ++iy)
      for (long ix = ix0; ix <= ix1; ++ix) {
        const double dx = u(rng), dy = u(rng), dz = u(rng);
        sim->add_sphere(Vector3(ix * a + dx, iy * a + dy, iz * a + dz), r, m_soil);
      }
  return sim;
}

std::unique_ptr<Simulation> make_bed(const Config& cfg, std::uint64_t seed) {
  return make_bed(read_bed(cfg), seed);
}

BedResult run_bed(const BedSettings& b, const ScenarioOptions& opt, std::int64_t settle,
                  std::int64_t timed) {
  if (settle < 0) settle = b.settle_steps;
  if (timed < 0) timed = b.timed_steps;
  auto sim = make_bed(b, opt.seed);
  std::unique_ptr<RunOutput> out;
  if (!opt.out_dir.empty()) out = std::make_unique<RunOutput>(b.run, opt.out_dir, opt.seed, *sim);
  BedResult res;
  res.particles = sim->spheres().size();
  res.settle_steps = settle;
  res.timed_steps = timed;
  Progress progress(fmt::format("bed ({} spheres)", res.particles),
                    static_cast<double>(settle + timed), opt.quiet);
  const auto t0 = Clock::now();
  for (std::int64_t k = 0; k < settle; ++k) {
    sim->step();
    if (out) out->after_step(*sim);
    progress.update(static_cast<double>(k + 1), "settling");
  }
  res.settle_wall_s = seconds_since(t0);
  const auto t1 = Clock::now();
  for (std::int64_t k = 0; k < timed; ++k) {
    sim->step();
    if (out) out->after_step(*sim);
    progress.update(static_cast<double>(settle + k + 1), "timed phase");
  }
  res.timed_wall_s = seconds_since(t1);
  progress.finish();
  res.particle_steps_per_s =
      static_cast<double>(res.particles) * static_cast<double>(timed) / res.timed_wall_s;
  res.bytes_per_particle = sim->bytes_per_sphere();
  res.mean_contacts = sim->mean_contacts();
  res.kinetic_energy_j = sim->energy().kinetic_j();
  res.rebuilds = sim->rebuilds();
  for (std::size_t i = 0; i < sim->spheres().size(); ++i)
    res.bed_height_m =
        std::max(res.bed_height_m, sim->spheres().x[i].z() + sim->spheres().radius[i]);
  if (out) {
    if (b.save_csv) sim->write_bed_csv(opt.out_dir / "bed.csv");
    out->finish(*sim);
  }
  return res;
}

ImpactSpec read_impact(const Config& cfg) {
  ImpactSpec s;
  s.sphere = read_material(cfg, cfg.string("impact.material"));
  s.wall = read_material(cfg, cfg.string("impact.wall_material"));
  s.pair = read_pair(cfg, cfg.string("impact.pair"));
  s.on_wall = cfg.choice("impact.target", {"wall", "sphere"}) == "wall";
  s.radius_m = cfg.positive("impact.radius_m");
  s.speed_m_s = cfg.positive("impact.speed_m_s");
  s.time_step_fraction = cfg.number("impact.time_step_fraction", 1e-5, kMaxRayleighFraction);
  return s;
}

ImpactResult simulate_impact(const ImpactSpec& spec) {
  const double r = spec.radius_m;
  const double t_r = rayleigh_step_s(r, spec.sphere.density_kg_m3, spec.sphere.shear_modulus_pa,
                                     spec.sphere.poisson_ratio);
  ImpactResult res;
  res.dt_s = spec.time_step_fraction * t_r;
  SimulationSettings settings;
  settings.time_step_s = res.dt_s;
  settings.gravity_m_s2 = Vector3::Zero();  // the closed forms are for a free impact
  settings.skin_m = 0.1 * r;
  settings.max_speed_m_s = 10.0 * spec.speed_m_s + 1.0;
  Simulation sim(settings);
  const int ms = sim.add_material(spec.sphere);
  const int mw = spec.on_wall ? sim.add_material(spec.wall) : ms;
  sim.set_pair(ms, mw, spec.pair);
  const double v = spec.speed_m_s;
  const double gap = 2.0 * v * res.dt_s;  // touch after about two steps
  const double m = spec.sphere.density_kg_m3 * 4.0 / 3.0 * std::numbers::pi * r * r * r;
  const PairConstants pc =
      make_pair_constants(spec.sphere, spec.on_wall ? spec.wall : spec.sphere, spec.pair);
  if (spec.on_wall) {
    PlaneWall w;
    w.name = "target";
    w.material = mw;
    sim.add_plane(w);
    sim.add_sphere(Vector3(0, 0, r + gap), r, ms, Vector3(0, 0, -v));
    res.hertz_contact_time_s = hertz_contact_time_s(m, r, pc.e_star_pa, v);
  } else {
    sim.add_sphere(Vector3(-r - 0.5 * gap, 0, 0), r, ms, Vector3(0.5 * v, 0, 0));
    sim.add_sphere(Vector3(r + 0.5 * gap, 0, 0), r, ms, Vector3(-0.5 * v, 0, 0));
    res.hertz_contact_time_s = hertz_contact_time_s(0.5 * m, 0.5 * r, pc.e_star_pa, v);
  }
  auto overlap = [&]() {
    const auto& s = sim.spheres();
    return spec.on_wall ? r - s.x[0].z() : 2.0 * r - (s.x[1] - s.x[0]).norm();
  };
  auto normal_speed = [&]() {  // separation speed along the line of centres (> 0 separating)
    const auto& s = sim.spheres();
    return spec.on_wall ? s.v[0].z() : (s.v[1] - s.v[0]).dot((s.x[1] - s.x[0]).normalized());
  };
  double prev = overlap();
  double t_start = -1, t_end = -1;
  const auto max_steps =
      static_cast<std::int64_t>(20.0 * res.hertz_contact_time_s / res.dt_s) + 100;
  while (sim.step_count() < max_steps) {
    const double t_prev = sim.time_s();
    sim.step();
    const double ov = overlap();
    if (t_start < 0 && prev < 0 && ov >= 0) t_start = t_prev + res.dt_s * (-prev) / (ov - prev);
    if (t_start >= 0) {
      const auto& s = sim.spheres();
      // The normal force on the (first) sphere; no gravity, so it is all contact force.
      const Vector3 n = spec.on_wall ? Vector3::UnitZ() : Vector3((s.x[0] - s.x[1]).normalized());
      res.max_force_n = std::max(res.max_force_n, std::abs(s.f[0].dot(n)));
    }
    if (t_start >= 0 && t_end < 0 && prev >= 0 && ov < 0)
      t_end = t_prev + res.dt_s * prev / (prev - ov);
    // Finished when apart and no contact force acts any more (JKR necks release later).
    if (t_end >= 0 && sim.spheres().f[0].squaredNorm() == 0.0) break;
    prev = ov;
  }
  if (t_start < 0 || t_end < 0 || sim.spheres().f[0].squaredNorm() != 0.0)
    throw RunError(fmt::format(
        "impact: the contact did not end within {} steps (sticking contact?)", max_steps));
  res.contact_time_s = t_end - t_start;
  res.restitution = normal_speed() / v;
  res.steps = sim.step_count();
  return res;
}

nlohmann::json run_scenario(const Config& cfg, const ScenarioOptions& opt) {
  const std::string kind = cfg.choice("scenario.kind", scenario_kinds());
  const auto t0 = Clock::now();
  // The command boundary: each scenario's settings are read here, once (dem/settings.hpp).
  if (kind == "repose") return run_repose(read_repose(cfg), opt);  // dem/scenario_repose.hpp
  if (kind == "drill") return run_drill(read_drill(cfg), opt);     // dem/scenario_drill.hpp
  if (kind == "cone") return run_cone(read_cone(cfg), opt);        // dem/scenario_cone.hpp
  if (kind == "bed") {
    const BedSettings settings = read_bed(cfg);
    const BedResult b = run_bed(settings, opt);
    return {{"scenario", kind},
            {"particles", b.particles},
            {"steps", b.settle_steps + b.timed_steps},
            {"settle_steps", b.settle_steps},
            {"timed_steps", b.timed_steps},
            {"wall_s", seconds_since(t0)},
            {"timed_wall_s", b.timed_wall_s},
            {"particle_steps_per_s", b.particle_steps_per_s},
            {"bytes_per_particle", b.bytes_per_particle},
            {"mean_contacts", b.mean_contacts},
            {"kinetic_energy_j", b.kinetic_energy_j},
            {"bed_height_m", b.bed_height_m},
            {"neighbor_rebuilds", b.rebuilds},
            {"time_step_s", settings.time_step_s}};
  }
  const ImpactSpec spec = read_impact(cfg);
  const ImpactResult r = simulate_impact(spec);
  const double wall = seconds_since(t0);
  const auto particles = spec.on_wall ? 1 : 2;
  return {{"scenario", kind},
          {"particles", particles},
          {"steps", r.steps},
          {"wall_s", wall},
          {"particle_steps_per_s", particles * static_cast<double>(r.steps) / wall},
          {"contact_time_s", r.contact_time_s},
          {"hertz_contact_time_s", r.hertz_contact_time_s},
          {"restitution", r.restitution},
          {"pair_restitution", spec.pair.restitution},
          {"max_force_n", r.max_force_n},
          {"time_step_s", r.dt_s}};
}

}  // namespace auger::dem
