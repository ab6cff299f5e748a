#include "dem/scenario_drill.hpp"

#include <fmt/format.h>
#include <omp.h>
#include <spdlog/sinks/stdout_color_sinks.h>
#include <spdlog/spdlog.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <limits>
#include <map>
#include <numbers>
#include <sstream>

#include "core/drill_loads_file.hpp"
#include "core/error.hpp"
#include "core/files.hpp"
#include "core/keyed_files.hpp"
#include "core/progress.hpp"
#include "dem/bonded_bed.hpp"
#include "dem/clump.hpp"
#include "dem/compaction.hpp"
#include "dem/output.hpp"
#include "dem/run_scope.hpp"
#include "dem/time_step.hpp"
#include "io/csv.hpp"
#include "io/hdf5.hpp"
#include "io/plot.hpp"
#include "meshes/auger.hpp"
#include "meshes/trimesh.hpp"

namespace auger::dem {
namespace {

/// The drill's log on stderr (stdout is reserved for --json). A logger of its own, because the
/// default logger this library sees need not be the one the executable redirected.
spdlog::logger& drill_log() {
  static const std::shared_ptr<spdlog::logger> log = stderr_logger("drill");
  return *log;
}

/// Everything that shapes a settled bed: [soil] (with its [soil.lifts] and bands), [materials],
/// [pairs], [dem], the bin, the settle time, the time step, the seed and the fill method (the
/// auger, speed and feed do not). The lifts' piston is of the wall material and pair (in the key).
constexpr const char* kBedFillMethod =
    "fcc-lattice-1";  // change with fill_cylinder: beds of an old fill are not reused
// The bin the bed settles in: beds settled in the old triangulated bin (a 79-gon, its flats up to
// 79 µm inside the circle) are not reused in the analytic one.
constexpr const char* kBedBinWalls = "zcylinder-1";
std::string bed_key_text(const DrillSettings& d, std::uint64_t seed, double dt) {
  std::ostringstream o;
  o << d.bed_sections_toml;
  o << fmt::format(
      "bin {:.17g} {:.17g} settle {:.17g} dt {:.17g} wall {} {} seed {} fill {} walls {}\n",
      d.bin_diameter_m, d.bin_height_m, d.settle_s, dt, d.wall_material, d.wall_pair_name, seed,
      kBedFillMethod, kBedBinWalls);
  return o.str();
}

std::unique_ptr<Simulation> new_simulation(const DrillSettings& d, double dt, double top_m,
                                           int& wall_material, SoilMaterials& mats) {
  SimulationSettings settings = d.run.dem.engine(dt);
  set_bin_guard_box(settings, d.bin_radius_m, top_m);
  auto sim = std::make_unique<Simulation>(settings);
  wall_material = sim->add_material(d.wall);
  mats = add_soil_materials(*sim, d.soil, wall_material, d.wall_pair);
  return sim;
}

void add_bin(Simulation& sim, const DrillSettings& d, double height_m, int wall_material) {
  add_cylinder_bin(sim, d.bin_radius_m, height_m, wall_material);
}

}  // namespace

const char* drill_phase_name(DrillPhase p) {
  switch (p) {
    case DrillPhase::kApproach:
      return "approach";
    case DrillPhase::kCutting:
      return "cutting";
    case DrillPhase::kDwell:
      return "dwell";
    case DrillPhase::kWithdraw:
      return "withdraw";
  }
  return "?";
}

ChosenStep drill_time_step(const DrillSettings& d) {
  // Fastest contact: the flight's rim at the auger's speed, or a particle of the bed dropping
  // from the top of the insertion column (falls are slower than 2.5 m/s for 0.3 m).
  const double tip_speed = rpm_to_rad_s(d.speed_rpm) * d.auger.outer_radius_m();
  constexpr double kMinImpactSpeed_m_s = 0.5;
  const double v = std::max(tip_speed, kMinImpactSpeed_m_s);
  StepRule rule =
      step_rule(d.run.dem.step, soil_rayleigh_step_s(d.soil), d.time_step_s, "drill.time_step_s");
  rule.contacts = soil_step_contacts(d.soil, d.wall, d.wall_pair, v, v);
  ChosenStep step = choose_time_step(rule);
  for (const std::string& w : step.warnings) drill_log().warn("drill: {}", w);
  return step;
}

std::filesystem::path prepare_bed(const DrillSettings& d, std::uint64_t seed, int threads,
                                  bool quiet, double& made_wall_s, bool& from_cache) {
  made_wall_s = 0;
  from_cache = false;
  if (!d.bed_csv.empty()) return d.bed_csv;
  const double dt = drill_time_step(d).dt_s;
  const std::string key = bed_key_text(d, seed, dt);  // stable across runs and machines
  std::filesystem::path path;
  if (!d.cache_dir.empty()) {
    const KeyedFiles beds(d.cache_dir, "bed_", ".csv");
    if (const auto cached = beds.find(key)) {
      from_cache = true;
      if (!quiet) drill_log().info("drill: settled bed from the cache: {}", cached->string());
      return *cached;
    }
    ensure_directory(d.cache_dir);
    path = beds.path(key);
  } else {
    path = std::filesystem::temp_directory_path() /
           fmt::format("auger_bed_{}_{}.csv", key_hash_hex(key), ::getpid());
  }
  const ThreadCountScope scope(threads);
  const auto t0 = Clock::now();
  const BedCounts want = bed_counts(d.soil, d.bin_radius_m);
  const double top = std::max(d.bin_height_m, want.column_height_m + 4 * d.soil.radius_m);
  int wall = 0;
  SoilMaterials mats;
  auto sim = new_simulation(d, dt, top, wall, mats);
  const BedBuild bed =
      build_bed(*sim, d.soil, mats, BedBin{d.bin_radius_m, wall, top + 0.5 * kBinGuardMargin_m},
                seed, d.settle_s, quiet, "drill bed", [&] { add_bin(*sim, d, top, wall); });
  if (!quiet)
    for (std::size_t k = 0; k < bed.lifts.size(); ++k)
      drill_log().info(
          "drill: lift {} ({} bodies, {} Pa): surface {:.4g} m settled, {:.4g} m after the piston",
          k + 1, bed.lifts[k].bodies, bed.lifts[k].pressure_pa, bed.lifts[k].surface_settled_m,
          bed.lifts[k].surface_m);
  const double ke = sim->energy().kinetic_j();
  write_soil_bed(*sim, mats,
                 d.soil.level ? d.soil.bed_depth_m : std::numeric_limits<double>::infinity(), path);
  made_wall_s = seconds_since(t0);
  if (!quiet)
    drill_log().info(
        "drill: bed of {} spheres settled in {:.1f} s (kinetic energy {:.3g} J at {} s) -> {}",
        sim->spheres().size(), made_wall_s, ke, d.settle_s, path.string());
  return path;
}

DrillResult simulate_drill(const DrillSettings& d, const ScenarioOptions& opt) {
  DrillResult res;
  res.bed_csv =
      prepare_bed(d, opt.seed, opt.threads, opt.quiet, res.bed_wall_s, res.bed_from_cache);
  const ThreadCountScope scope(opt.threads);
  const ChosenStep step = drill_time_step(d);
  double dt = step.dt_s;
  res.time_step_s = dt;
  const meshes::AugerMesh parts = meshes::load_auger_parts(d.auger);
  const double auger_length = [&] {
    double zmax = 0;
    for (const auto& v : parts.mesh.vertices) zmax = std::max(zmax, v.z());
    return zmax;
  }();
  const double top = std::max(d.bin_height_m, d.soil.bed_depth_m + d.clearance_m + auger_length);
  int wall = 0;
  SoilMaterials mats;
  auto sim_ptr = new_simulation(d, dt, top, wall, mats);
  Simulation& sim = *sim_ptr;
  res.particles = load_soil_bed(sim, d.soil, mats, res.bed_csv);
  res.spheres = sim.spheres().size();
  if (res.spheres == 0)
    throw InputError(fmt::format("{}: the bed has no particles", res.bed_csv.string()));
  for (std::size_t i = 0; i < res.spheres; ++i)
    res.stones += sim.spheres().material[i] == mats.stone ? 1 : 0;
  res.surface_z_m = measure_surface_z(sim.spheres(), kBinInnerFraction * d.bin_radius_m,
                                      2 * std::max(d.soil.max_soil_radius_m(), d.soil.radius_m));
  res.layer_spheres = assign_soil_materials(sim, d.soil, mats, res.surface_z_m);
  add_bin(sim, d, top, wall);
  const std::string& step_key = step.constraint;
  // The intact state: bonds formed in the prepared bed (after its lifts), before the auger enters.
  BondedBed bonded;
  if (d.bonds.applies("drill")) {
    bonded = bond_bed(sim, d.bonds, res.surface_z_m, step_key, opt.quiet, drill_log());
    dt = sim.time_step_s();
    res.time_step_s = dt;
  }

  // The auger: the tip (z = 0 of the mesh frame) start_clearance_m above the surface, higher
  // when a sphere under the auger stands above that (a loose, strongly cohesive bed keeps a rough
  // surface: an auger placed into a sphere starts with a huge overlap and the run blows up at
  // its first step). Depth and phases stay measured from the surface.
  double top_under_auger = res.surface_z_m;
  {
    double r_tool = 0;
    for (const auto& v : parts.mesh.vertices) r_tool = std::max(r_tool, std::hypot(v.x(), v.y()));
    double r_max = 0;
    for (std::size_t i = 0; i < res.spheres; ++i) r_max = std::max(r_max, sim.spheres().radius[i]);
    const double reach = r_tool + 2 * r_max;
    for (std::size_t i = 0; i < res.spheres; ++i) {
      const Vector3& x = sim.spheres().x[i];
      if (x.x() * x.x() + x.y() * x.y() < reach * reach)
        top_under_auger = std::max(top_under_auger, x.z() + sim.spheres().radius[i]);
    }
    top_under_auger += 0.2 * r_max;
  }
  const double clearance = std::max(d.clearance_m, top_under_auger - res.surface_z_m);
  if (clearance > d.clearance_m && !opt.quiet)
    drill_log().info(
        "drill: start {:.4g} m above the surface (a sphere under the auger stands {:.4g} m above "
        "it)",
        clearance, top_under_auger - res.surface_z_m);
  const double z0 = res.surface_z_m + clearance;
  MeshWall auger;
  auger.name = "auger";
  auger.mesh = parts.mesh;
  for (auto& v : auger.mesh.vertices) v.z() += z0;
  auger.material = wall;
  const double omega = rpm_to_rad_s(d.speed_rpm);
  auger.motion.velocity_m_s = Vector3(0, 0, -d.feed_m_s);
  auger.motion.axis_point_m = Vector3(0, 0, z0);
  auger.motion.axis = Vector3::UnitZ();
  auger.motion.angular_speed_rad_s = -omega;  // clockwise seen from above (meshes/README.md)
  const int auger_index = sim.add_mesh(std::move(auger));
  const Vector3 omega_hat = -Vector3::UnitZ(), feed_hat = -Vector3::UnitZ();

  const MeshWall& aw = sim.meshes()[static_cast<std::size_t>(auger_index)];
  const std::size_t n_tri = aw.mesh.triangles.size();
  std::vector<Vector3> centroid_ref(n_tri);  // mesh reference frame (z0 shifted)
  std::vector<double> area(n_tri);
  for (std::size_t t = 0; t < n_tri; ++t) {
    const auto& tr = aw.mesh.triangles[t];
    centroid_ref[t] =
        (aw.mesh.vertices[tr[0]] + aw.mesh.vertices[tr[1]] + aw.mesh.vertices[tr[2]]) / 3.0;
    area[t] = aw.triangle_area_m2(static_cast<int>(t));
  }

  std::unique_ptr<RunOutput> out;
  if (!opt.out_dir.empty()) out = std::make_unique<RunOutput>(d.run, opt.out_dir, opt.seed, sim);

  // Motion in pieces: feed down to depth, dwell (turning, no feed), withdraw up to the start
  // height. Each piece starts at a step boundary and continues the previous displacement.
  const double t_feed = (clearance + d.depth_m) / d.feed_m_s;
  const double t_dwell = t_feed + d.dwell_s;
  const double t_end =
      d.withdraw_m_s > 0 ? t_dwell + (clearance + d.depth_m) / d.withdraw_m_s : t_dwell;
  const auto steps = static_cast<std::int64_t>(std::ceil(t_end / dt));
  // Interval accumulators (sums over the steps of one sample interval; an interval never spans
  // two phases).
  AugerLoads sum_blade;
  double sum_torque = 0, sum_auger_fy = 0;
  int n_in = 0;
  std::vector<Vector3> f_ref_sum(d.load_series ? n_tri : 0, Vector3::Zero());
  std::vector<std::vector<double>> force_series;  // per sample: 3 × triangles, reference frame
  double next_sample = d.sample_s;
  DrillPhase motion_phase =
      DrillPhase::kCutting;  // of the motion: feeding (approach or cutting), dwell, withdraw
  DrillPhase cur = DrillPhase::kApproach;
  double last_t = 0, last_depth = 0, last_v = d.feed_m_s;
  auto flush = [&]() {
    DrillSample s;
    const double inv = 1.0 / n_in;
    s.t_s = last_t;
    s.depth_m = last_depth;
    s.phase = cur;
    s.torque_nm = sum_torque * inv;
    s.blade = {sum_blade.torque_nm * inv, sum_blade.fx_n * inv, sum_blade.fy_n * inv,
               sum_blade.fz_n * inv};
    s.auger_fy_n = sum_auger_fy * inv;
    s.power_w = s.torque_nm * omega + s.blade.fy_n * last_v;
    s.power_paper_kw = paper_power_kw(s.torque_nm, d.speed_rpm);
    res.samples.push_back(s);
    if (d.load_series) {
      std::vector<double> row(3 * n_tri);
      for (std::size_t tri = 0; tri < n_tri; ++tri)
        for (int a = 0; a < 3; ++a) row[3 * tri + a] = f_ref_sum[tri][a] * inv;
      force_series.push_back(std::move(row));
      std::fill(f_ref_sum.begin(), f_ref_sum.end(), Vector3::Zero());
    }
    sum_blade = AugerLoads{};
    sum_torque = sum_auger_fy = 0;
    n_in = 0;
  };
  Progress progress(
      fmt::format("drill {} rpm {} m/s ({} spheres)", d.speed_rpm, d.feed_m_s, res.spheres),
      static_cast<double>(steps), opt.quiet);
  const auto t0 = Clock::now();
  auto t_phase = t0;
  for (std::int64_t k = 0; k < steps; ++k) {
    {  // the next piece of the motion, at the step boundary nearest its start
      const double tk = sim.time_s();
      RigidMotion& mo = sim.meshes()[static_cast<std::size_t>(auger_index)].motion;
      auto switch_to = [&](DrillPhase p, double velocity_z) {
        mo.displacement_offset_m = mo.displacement(tk);
        mo.translation_start_s = tk;
        mo.velocity_m_s = Vector3(0, 0, velocity_z);
        motion_phase = p;
      };
      if (motion_phase == DrillPhase::kCutting && tk >= t_feed - 0.5 * dt) {
        if (d.dwell_s > 0)
          switch_to(DrillPhase::kDwell, 0.0);
        else if (d.withdraw_m_s > 0)
          switch_to(DrillPhase::kWithdraw, d.withdraw_m_s);
      }
      if (motion_phase == DrillPhase::kDwell && tk >= t_dwell - 0.5 * dt && d.withdraw_m_s > 0)
        switch_to(DrillPhase::kWithdraw, d.withdraw_m_s);
    }
    sim.step();
    const double t = sim.time_s();
    const MeshWall& mw = sim.meshes()[static_cast<std::size_t>(auger_index)];
    const double depth = res.surface_z_m - (z0 + mw.motion.displacement(t).z());
    const DrillPhase phase = motion_phase != DrillPhase::kCutting ? motion_phase
                             : depth < 0                          ? DrillPhase::kApproach
                                                                  : DrillPhase::kCutting;
    if (phase != cur) {
      if (n_in > 0) flush();
      const auto now = Clock::now();
      res.phases[static_cast<std::size_t>(cur)].wall_s +=
          std::chrono::duration<double>(now - t_phase).count();
      t_phase = now;
      cur = phase;
    }
    ++res.phases[static_cast<std::size_t>(cur)].steps;
    const Eigen::Matrix3d rot = mw.motion.rotation(t);
    const Vector3 p = mw.motion.axis_point(t);
    AugerLoadAccumulator blade(p, omega_hat, feed_hat);
    for (std::size_t tri = 0; tri < n_tri; ++tri) {
      const Vector3& f = mw.load_n[tri];
      if (f.x() == 0 && f.y() == 0 && f.z() == 0) continue;
      if (parts.part[tri] == meshes::kFlight)
        blade.add(rot * (centroid_ref[tri] - mw.motion.axis_point_m) + p, f);
      if (d.load_series) f_ref_sum[tri] += rot.transpose() * f;
    }
    // mw.torque_nm is Σ (x_c − p) × F_on_auger; the drive torque is its negative about ω̂.
    const double m_step = -mw.torque_nm.dot(omega_hat);
    res.max_step_torque_nm = std::max(res.max_step_torque_nm, m_step);
    sum_torque += m_step;
    sum_auger_fy -= mw.force_n.dot(feed_hat);
    sum_blade.torque_nm += blade.loads().torque_nm;
    sum_blade.fx_n += blade.loads().fx_n;
    sum_blade.fy_n += blade.loads().fy_n;
    sum_blade.fz_n += blade.loads().fz_n;
    ++n_in;
    last_t = t;
    last_depth = depth;
    last_v = -mw.motion.translational_velocity(t).z();  // feed speed, > 0 down
    if (t + 1e-12 >= next_sample || k + 1 == steps) flush();
    while (next_sample <= t + 1e-12) next_sample += d.sample_s;
    if (out) out->after_step(sim);
    if (k % kProgressEverySteps == 0) progress.update(static_cast<double>(k + 1), "drilling");
  }
  res.phases[static_cast<std::size_t>(cur)].wall_s += seconds_since(t_phase);
  progress.finish();
  res.bonds = bonds_summary(sim, d.bonds, bonded, step_key);
  res.wall_s = seconds_since(t0);
  res.steps = steps;
  res.particle_steps_per_s =
      static_cast<double>(res.spheres) * static_cast<double>(steps) / res.wall_s;
  res.first_contact_depth_m = std::numeric_limits<double>::quiet_NaN();
  for (const auto& s : res.samples)
    if (s.torque_nm != 0 || s.auger_fy_n != 0) {
      res.first_contact_depth_m = s.depth_m;
      break;
    }

  if (!opt.out_dir.empty()) {
    // Time series as CSV.
    std::string csv =
        "t_s,depth_m,torque_nm,blade_torque_nm,fx_n,fy_n,fz_n,total_n,auger_fy_n,power_w,power_"
        "paper_kw,phase\n";
    for (const auto& s : res.samples)
      csv += fmt::format(
          "{:.6g},{:.6g},{:.6g},{:.6g},{:.6g},{:.6g},{:.6g},{:.6g},{:.6g},{:.6g},{:.6g},{}\n",
          s.t_s, s.depth_m, s.torque_nm, s.blade.torque_nm, s.blade.fx_n, s.blade.fy_n,
          s.blade.fz_n, s.blade.total_n(), s.auger_fy_n, s.power_w, s.power_paper_kw,
          drill_phase_name(s.phase));
    write_file_atomic(opt.out_dir / "drill_series.csv", csv);
    // Per-triangle loads for the coupling step (reference frame = the auger mesh frame, tip at z =
    // 0).
    {
      namespace dl = drill_loads;
      io::H5Results h5(opt.out_dir / dl::kFileName, d.run.config_toml, opt.seed);
      h5.define_series(dl::kSeriesGroup,
                       {"t_s", "depth_m", "torque_nm", "blade_torque_nm", "fx_n", "fy_n", "fz_n",
                        "total_n", "auger_fy_n", "power_w", "power_paper_kw"});
      for (const auto& s : res.samples)
        h5.append_row(dl::kSeriesGroup,
                      {s.t_s, s.depth_m, s.torque_nm, s.blade.torque_nm, s.blade.fx_n, s.blade.fy_n,
                       s.blade.fz_n, s.blade.total_n(), s.auger_fy_n, s.power_w, s.power_paper_kw});
      std::vector<double> c, corners, part, time;
      for (std::size_t tri = 0; tri < n_tri; ++tri) {
        for (int a = 0; a < 3; ++a) c.push_back(centroid_ref[tri][a] - (a == 2 ? z0 : 0.0));
        for (const int v :
             parts.mesh.triangles[tri])  // the mesh as built, so a reader maps exactly
          corners.insert(corners.end(), parts.mesh.vertices[static_cast<std::size_t>(v)].data(),
                         parts.mesh.vertices[static_cast<std::size_t>(v)].data() + 3);
        part.push_back(parts.part[tri]);
      }
      std::vector<double> phase_code;
      for (const auto& s : res.samples) {
        time.push_back(s.t_s);
        phase_code.push_back(static_cast<double>(s.phase));
      }
      h5.write_array(dl::kSeriesPhase,
                     phase_code);  // per series row: 0 approach, 1 cutting, 2 dwell, 3 withdraw
      const MeshWall& mw = sim.meshes()[static_cast<std::size_t>(auger_index)];
      h5.write_array(dl::kCentroid, c, 3);
      h5.write_array(dl::kVertices, corners, 9);
      h5.write_array(dl::kArea, area);
      h5.write_array(dl::kPart, part);
      h5.write_array(dl::kWearVolume, mw.wear_volume_m3);
      h5.write_array(dl::kNormalImpulse, mw.normal_impulse_ns);
      h5.write_array(dl::kSlidingDistance, mw.sliding_distance_m);
      std::vector<double> wear_depth(n_tri);
      for (std::size_t tri = 0; tri < n_tri; ++tri)
        wear_depth[tri] = mw.wear_volume_m3[tri] / area[tri];
      h5.write_array(dl::kWearDepth, wear_depth);
      if (d.load_series && !force_series.empty()) {
        std::vector<double> all, mean(3 * n_tri, 0.0), envelope(3 * n_tri, 0.0);
        std::size_t peak = 0;
        for (std::size_t k = 0; k < res.samples.size(); ++k)
          if (res.samples[k].torque_nm > res.samples[peak].torque_nm) peak = k;
        for (const auto& row : force_series) {
          all.insert(all.end(), row.begin(), row.end());
          for (std::size_t tri = 0; tri < n_tri; ++tri) {
            const Vector3 f(row[3 * tri], row[3 * tri + 1], row[3 * tri + 2]);
            for (int a = 0; a < 3; ++a)
              mean[3 * tri + a] += row[3 * tri + a] / static_cast<double>(force_series.size());
            const Vector3 e(envelope[3 * tri], envelope[3 * tri + 1], envelope[3 * tri + 2]);
            if (f.norm() > e.norm())
              for (int a = 0; a < 3; ++a) envelope[3 * tri + a] = f[a];
          }
        }
        h5.write_array(dl::kTime, time);
        h5.write_array(dl::kForce, all, 3);  // samples × triangles rows of (x, y, z), ON the auger
        h5.write_array(dl::kPeakTorqueForce, force_series[peak], 3);
        h5.write_array(dl::kMeanForce, mean, 3);
        h5.write_array(dl::kEnvelopeForce, envelope, 3);
        std::vector<double> pressure(n_tri);  // time-mean normal pressure |F·n| / A
        for (std::size_t tri = 0; tri < n_tri; ++tri) {
          const Vector3 f(mean[3 * tri], mean[3 * tri + 1], mean[3 * tri + 2]);
          pressure[tri] = std::abs(f.dot(aw.mesh.normal(tri))) / area[tri];
        }
        h5.write_array(dl::kMeanPressure, pressure);
        h5.set_attribute(dl::kPeakTorqueSample, static_cast<double>(peak));
        h5.set_attribute(dl::kPeakTorqueTime, res.samples[peak].t_s);
      }
      h5.close();
    }
    // Plots: torque and the three resistances against time and depth.
    io::Plot pt{"Drive torque", "time (s)", "M (N m)", {}},
        pd{"Drive torque against depth", "tip depth (m)", "M (N m)", {}};
    io::Plot ft{"Blade resistances", "time (s)", "force (N)", {}},
        fd{"Blade resistances against depth", "tip depth (m)", "force (N)", {}};
    io::PlotSeries m_t{"M", {}, {}}, m_d{"M", {}, {}};
    io::PlotSeries fx_t{"Fx horizontal", {}, {}}, fy_t{"Fy vertical", {}, {}},
        fz_t{"Fz lateral", {}, {}}, tot_t{"total", {}, {}};
    for (const auto& s : res.samples) {
      m_t.x.push_back(s.t_s);
      m_t.y.push_back(s.torque_nm);
      m_d.x.push_back(s.depth_m);
      m_d.y.push_back(s.torque_nm);
      for (auto* ser : {&fx_t, &fy_t, &fz_t, &tot_t}) ser->x.push_back(s.t_s);
      fx_t.y.push_back(s.blade.fx_n);
      fy_t.y.push_back(s.blade.fy_n);
      fz_t.y.push_back(s.blade.fz_n);
      tot_t.y.push_back(s.blade.total_n());
    }
    pt.series = {m_t};
    pd.series = {m_d};
    ft.series = {fx_t, fy_t, fz_t, tot_t};
    fd.series = ft.series;
    for (auto& ser : fd.series) {
      ser.x.clear();
      for (const auto& s : res.samples) ser.x.push_back(s.depth_m);
    }
    io::write_svg_plot(opt.out_dir / "torque_vs_time.svg", pt);
    io::write_svg_plot(opt.out_dir / "torque_vs_depth.svg", pd);
    io::write_svg_plot(opt.out_dir / "forces_vs_time.svg", ft);
    io::write_svg_plot(opt.out_dir / "forces_vs_depth.svg", fd);
    out->finish(sim);
  }
  return res;
}

nlohmann::json drill_summary(const DrillSettings& d, const DrillResult& r) {
  double max_m = 0, max_tot = 0, max_fx = 0, max_fy = 0, max_fz = 0, max_p = 0;
  double sum_m = 0, sum_tot = 0, sum_p = 0, sum_fx = 0, sum_fy = 0, sum_fz = 0;
  int n = 0;
  // Per phase: means over its samples, its duration, steps and wall time.
  nlohmann::json phases = nlohmann::json::object();
  for (int ph = 0; ph < kDrillPhases; ++ph) {
    double m = 0, tot = 0, fx = 0, fy = 0, fz = 0, pw = 0, depth = 0;
    int k = 0;
    for (const auto& s : r.samples)
      if (static_cast<int>(s.phase) == ph) {
        m += s.torque_nm, tot += s.blade.total_n(), fx += s.blade.fx_n, fy += s.blade.fy_n,
            fz += s.blade.fz_n;
        pw += s.power_w, depth += s.depth_m;
        ++k;
      }
    const PhaseTiming& pt = r.phases[static_cast<std::size_t>(ph)];
    if (k == 0 && pt.steps == 0) continue;
    const double inv = k ? 1.0 / k : 0.0;
    phases[drill_phase_name(static_cast<DrillPhase>(ph))] = {
        {"samples", k},
        {"steps", pt.steps},
        {"duration_s", static_cast<double>(pt.steps) * r.time_step_s},
        {"wall_s", pt.wall_s},
        {"mean_torque_nm", m * inv},
        {"mean_total_force_n", tot * inv},
        {"mean_fx_n", fx * inv},
        {"mean_fy_n", fy * inv},
        {"mean_fz_n", fz * inv},
        {"mean_power_w", pw * inv},
        {"mean_depth_m", depth * inv}};
  }
  for (const auto& s : r.samples) {
    max_m = std::max(max_m, s.torque_nm);
    max_tot = std::max(max_tot, s.blade.total_n());
    max_fx = std::max(max_fx, s.blade.fx_n);
    max_fy = std::max(max_fy, s.blade.fy_n);
    max_fz = std::max(max_fz, s.blade.fz_n);
    max_p = std::max(max_p, s.power_w);
    if (s.depth_m > 0 && s.phase == DrillPhase::kCutting) {  // tip in the soil, feeding
      sum_m += s.torque_nm;
      sum_tot += s.blade.total_n();
      sum_p += s.power_w;
      sum_fx += s.blade.fx_n;
      sum_fy += s.blade.fy_n;
      sum_fz += s.blade.fz_n;
      ++n;
    }
  }
  const double inv = n ? 1.0 / n : 0.0;
  const double speed = d.speed_rpm;
  nlohmann::json out = {{"scenario", "drill"},
                        {"particles", r.particles},
                        {"spheres", r.spheres},
                        {"stones", r.stones},
                        {"layer_spheres", r.layer_spheres},
                        {"steps", r.steps},
                        {"wall_s", r.wall_s + r.bed_wall_s},
                        {"drill_wall_s", r.wall_s},
                        {"bed_wall_s", r.bed_wall_s},
                        {"bed_from_cache", r.bed_from_cache},
                        {"bed_csv", r.bed_csv.string()},
                        {"particle_steps_per_s", r.particle_steps_per_s},
                        {"time_step_s", r.time_step_s},
                        {"surface_z_m", r.surface_z_m},
                        {"speed_rpm", speed},
                        {"feed_m_s", d.feed_m_s},
                        {"depth_m", d.depth_m},
                        {"samples", r.samples.size()},
                        {"max_torque_nm", max_m},
                        {"max_step_torque_nm", r.max_step_torque_nm},
                        {"mean_torque_nm", sum_m * inv},
                        {"max_total_force_n", max_tot},
                        {"mean_total_force_n", sum_tot * inv},
                        {"max_fx_n", max_fx},
                        {"max_fy_n", max_fy},
                        {"max_fz_n", max_fz},
                        {"mean_fx_n", sum_fx * inv},
                        {"mean_fy_n", sum_fy * inv},
                        {"mean_fz_n", sum_fz * inv},
                        {"power_w", sum_p * inv},
                        {"max_power_w", max_p},
                        {"power_paper_kw", paper_power_kw(max_m, speed)},
                        {"dwell_s", d.dwell_s},
                        {"withdraw_m_s", d.withdraw_m_s},
                        {"phases", phases},
                        {"first_contact_depth_m", std::isnan(r.first_contact_depth_m)
                                                      ? nlohmann::json(nullptr)
                                                      : nlohmann::json(r.first_contact_depth_m)}};
  for (const auto& [k, v] : r.bonds.items()) out[k] = v;
  return out;
}

nlohmann::json run_drill(const DrillSettings& d, const ScenarioOptions& opt) {
  const DrillResult r = simulate_drill(d, opt);
  return drill_summary(d, r);
}

}  // namespace auger::dem
