#include "dem/compaction.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <numbers>

#include "core/error.hpp"
#include "core/progress.hpp"
#include "dem/simulation.hpp"

namespace auger::dem {
namespace {

constexpr int kProgressEverySteps = 200;
constexpr double kPaPerKpa = 1e3;
constexpr double kSurfaceInnerFraction =
    0.8;  // the surface is measured inside 0.8 R (away from the wall)
constexpr double kPistonStartGapDiameters =
    0.1;                                    // the piston starts this far above the highest sphere
constexpr double kLiftGapDiameters = 0.01;  // a lift's column starts this far above the lifts below
constexpr std::uint64_t kLiftSeedStride = 1000003;  // seed of lift k: seed + k × this (a prime)

double highest_top_z(const SphereArrays& s) {
  double z = 0;
  for (std::size_t i = 0; i < s.size(); ++i) z = std::max(z, s.x[i].z() + s.radius[i]);
  return z;
}

double largest_diameter_m(const SoilSpec& s) {
  return 2 * std::max(s.max_soil_radius_m(), s.radius_m);
}

std::int64_t settle(Simulation& sim, double settle_s, bool quiet, const std::string& what) {
  const auto steps = static_cast<std::int64_t>(std::ceil(settle_s / sim.time_step_s()));
  Progress progress(what, static_cast<double>(steps), quiet);
  for (std::int64_t k = 0; k < steps; ++k) {
    sim.step();
    if (k % kProgressEverySteps == 0) progress.update(static_cast<double>(k + 1), "settling");
  }
  progress.finish();
  return steps;
}

}  // namespace

CompactionResult compact_bed(Simulation& sim, const PistonSpec& p, const BedBin& bin,
                             double surface_z_m, double d_max_m, bool quiet, int& plane) {
  CompactionResult res;
  const double area = std::numbers::pi * bin.radius_m * bin.radius_m;
  const double f_max = p.pressure_pa * area;
  // Start just above the highest sphere (the measured surface is a mean of column tops).
  const double z_start =
      std::max(surface_z_m, highest_top_z(sim.spheres())) + kPistonStartGapDiameters * d_max_m;
  if (plane < 0) {
    PlaneWall piston;
    piston.name = "piston";
    piston.point_m = Vector3(0, 0, z_start);
    piston.normal = -Vector3::UnitZ();
    piston.material = bin.wall_material;
    plane = sim.add_plane(piston);
  } else {
    PlaneWall& w = sim.planes()[static_cast<std::size_t>(plane)];
    w.point_m = Vector3(0, 0, z_start);
    w.motion = RigidMotion{};
  }
  const auto index = static_cast<std::size_t>(plane);
  const double v = p.speed_m_s;
  auto set_speed = [&](double vz) {  // new constant speed from now on, continuing the position
    PlaneWall& w = sim.planes()[index];
    w.point_m += w.motion.displacement(sim.time_s());
    w.motion.translation_start_s = sim.time_s();
    w.motion.velocity_m_s = Vector3(0, 0, vz);
  };
  auto piston_z = [&] {
    const PlaneWall& w = sim.planes()[index];
    return (w.point_m + w.motion.displacement(sim.time_s())).z();
  };
  // A bed that yields until the piston stands at the height its spheres would fill as a solid
  // (solid fraction 1, beyond any packing) never reaches p: particles are leaking or the run is
  // unstable. (A thin fresh lift of cohesive soil stands nearly as loose as it was inserted and
  // may well halve under the piston.)
  double solid_m3 = 0;
  for (std::size_t i = 0; i < sim.spheres().size(); ++i)
    solid_m3 += sphere_volume_m3(sim.spheres().radius[i]);
  const double max_travel = z_start - solid_m3 / area;
  Progress progress(fmt::format("piston {:.4g} kPa", p.pressure_pa / kPaPerKpa), 1.0, quiet);
  auto step = [&] {
    sim.step();
    ++res.steps;
    if (res.steps % kProgressEverySteps == 0) progress.update(0.0, "compacting");
  };
  // Load.
  set_speed(-v);
  while (sim.planes()[index].force_n.z() < f_max) {  // the soil pushes the piston up (+z)
    step();
    res.travel_m = z_start - piston_z();
    if (res.travel_m > max_travel)
      throw RunError(
          fmt::format("{} = {} Pa: the compaction piston travelled {:.4g} m without "
                      "reaching it (the bed carries {:.4g} Pa; the piston stands where its spheres "
                      "would be a solid)",
                      p.key, p.pressure_pa, res.travel_m, sim.planes()[index].force_n.z() / area));
  }
  // Hold.
  set_speed(0.0);
  const auto hold_steps = static_cast<std::int64_t>(std::ceil(p.hold_s / sim.time_step_s()));
  double hold_sum = 0;
  for (std::int64_t k = 0; k < hold_steps; ++k) {
    step();
    hold_sum += sim.planes()[index].force_n.z();
    res.peak_pressure_pa = std::max(res.peak_pressure_pa, sim.planes()[index].force_n.z() / area);
  }
  res.hold_pressure_pa =
      hold_steps > 0 ? hold_sum / static_cast<double>(hold_steps) / area : f_max / area;
  res.peak_pressure_pa = std::max(res.peak_pressure_pa, f_max / area);
  // Unload until the piston is free, then park it.
  set_speed(v);
  while (sim.planes()[index].force_n.z() > 0 && piston_z() < z_start) step();
  PlaneWall& w = sim.planes()[index];
  w.point_m = Vector3(0, 0, bin.park_z_m);
  w.motion = RigidMotion{};
  // Relax.
  const auto relax_steps = static_cast<std::int64_t>(std::ceil(p.relax_s / sim.time_step_s()));
  for (std::int64_t k = 0; k < relax_steps; ++k) step();
  progress.finish();
  return res;
}

double bed_surface_z(const Simulation& sim, const SoilSpec& s, double bin_radius_m) {
  return measure_surface_z(sim.spheres(), kSurfaceInnerFraction * bin_radius_m,
                           largest_diameter_m(s));
}

BedBuild build_bed(Simulation& sim, const SoilSpec& s, const SoilMaterials& m, const BedBin& bin,
                   std::uint64_t seed, double settle_s, bool quiet, const std::string& label,
                   const std::function<void()>& add_walls) {
  BedBuild b;
  if (s.lifts.empty()) {
    b.counts = fill_cylinder(sim, s, m, bin.radius_m, seed);
    add_walls();
    b.steps = settle(sim, settle_s, quiet,
                     fmt::format("{} ({} bodies, {} spheres)", label,
                                 b.counts.soil_bodies + b.counts.stones, sim.spheres().size()));
    return b;
  }
  const double d_max = largest_diameter_m(s);
  double base = 0;
  const std::size_t n = s.lifts.thickness_m.size();
  for (std::size_t k = 0; k < n; ++k) {
    const BedCounts c =
        fill_cylinder(sim, s.lift(k), m, bin.radius_m, seed + k * kLiftSeedStride, base);
    // The domain and the parked piston were sized by the sum of the lifts' columns; a lower lift
    // that stood higher than its column (it cannot settle looser than inserted) would break that.
    if (base + c.column_height_m > bin.park_z_m - d_max)
      throw RunError(fmt::format(
          "soil.lifts: lift {} would be inserted up to z = {:.4g} m, above the room made for "
          "the lifts ({:.4g} m)",
          k + 1, base + c.column_height_m, bin.park_z_m - d_max));
    if (k == 0) {
      b.counts.column_height_m = c.column_height_m;
      add_walls();
    }
    b.counts.soil_bodies += c.soil_bodies;
    b.counts.stones += c.stones;
    LiftResult lift;
    lift.thickness_m = s.lifts.thickness_m[k];
    lift.pressure_pa = s.lifts.pressure_pa[k];
    lift.bodies = c.soil_bodies + c.stones;
    b.steps += settle(sim, settle_s, quiet,
                      fmt::format("{} lift {}/{} ({} bodies, {} spheres in all)", label, k + 1, n,
                                  lift.bodies, sim.spheres().size()));
    lift.surface_settled_m = lift.surface_m = bed_surface_z(sim, s, bin.radius_m);
    if (lift.pressure_pa > 0) {
      const PistonSpec p{lift.pressure_pa, s.lifts.piston_speed_m_s, s.lifts.hold_s,
                         s.lifts.relax_s, fmt::format("soil.lifts.pressure_pa[{}]", k)};
      lift.piston = compact_bed(sim, p, bin, lift.surface_settled_m, d_max, quiet, b.piston_plane);
      b.steps += lift.piston.steps;
      lift.surface_m = bed_surface_z(sim, s, bin.radius_m);
    }
    b.lifts.push_back(lift);
    base = highest_top_z(sim.spheres()) + kLiftGapDiameters * d_max;
  }
  return b;
}

}  // namespace auger::dem
