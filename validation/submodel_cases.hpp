#pragma once
// Small cases that isolate one piece of the drilling contact model each, set up identically in
// our DEM (here) and in LIGGGHTS 3.8 (validation/liggghts/case_*.liggghts); validation/README.md
// lists them and dem/VALIDATION.md "Sub-model cross-checks" holds the measured agreement.
//
// Every case uses the identical drilling case's materials and soil–steel contact (e 0.2, μ 0.5,
// μr 0.05; soil–soil e 0.65, μ 0.36, μr 0.2), 4 mm soil spheres and Δt = 1e-4 s, and returns its
// time series as rows of numbers with named columns (the driver prints them as CSV, the slow test
// reads the numbers). Header-only so that the driver (validation/crosscheck_dem.cpp) and the slow
// test (tests/dem/slow_crosscheck.cpp) share one definition without a library of their own.
#include <array>
#include <cmath>
#include <cstdint>
#include <fstream>
#include <random>
#include <stdexcept>
#include <string>
#include <vector>

#include "dem/mesh_contact.hpp"
#include "dem/simulation.hpp"
#include "meshes/trimesh.hpp"

namespace auger::validation {

using dem::Vector3;

constexpr double kSoilRadius_m = 0.004;
constexpr double kStep_s = 1.0e-4;
constexpr double kGravity_m_s2 = 9.81;

/// A time series: column names and one row of values per sample.
struct Series {
  std::vector<std::string> columns;
  std::vector<std::vector<double>> rows;
  std::size_t column(const std::string& name) const {
    for (std::size_t k = 0; k < columns.size(); ++k)
      if (columns[k] == name) return k;
    throw std::out_of_range("no column " + name);
  }
};

/// The rolling law of both pairs; `none` sets μr = 0.
enum class Rolling { none, cdt, sds };
inline dem::RollingModel model_of(Rolling r) {
  return r == Rolling::sds ? dem::RollingModel::sds : dem::RollingModel::cdt;
}

/// Soil (material 0) and steel (material 1) of the identical drilling case (E = 2.7 MPa and
/// 206 GPa as LIGGGHTS's youngsModulus), with its two pairs.
inline void add_case_materials(dem::Simulation& sim, Rolling rolling) {
  sim.add_material({"soil", 1.0e6, 0.35, 1570});
  sim.add_material({"steel", 7.923e10, 0.30, 7850});
  const double on = rolling == Rolling::none ? 0.0 : 1.0;
  dem::PairProperties ss{0.65, 0.36, 0.2 * on, 0.0};
  dem::PairProperties sw{0.2, 0.5, 0.05 * on, 0.0};
  ss.rolling_model = sw.rolling_model = model_of(rolling);
  sim.set_pair(0, 0, ss);
  sim.set_pair(0, 1, sw);
  sim.set_pair(1, 1, sw);
}

inline dem::SimulationSettings case_settings(bool gravity) {
  dem::SimulationSettings s;
  s.time_step_s = kStep_s;
  s.gravity_m_s2 = gravity ? Vector3(0, 0, -kGravity_m_s2) : Vector3::Zero();
  return s;
}

/// Hertz overlap of a soil sphere of radius R resting on steel under its weight, m.
inline double resting_overlap_m(const dem::Simulation& sim, double radius_m) {
  const double mass = 1570 * 4.0 / 3.0 * M_PI * radius_m * radius_m * radius_m;
  return std::pow(
      mass * kGravity_m_s2 / (4.0 / 3.0 * sim.pair(0, 1).e_star_pa * std::sqrt(radius_m)),
      2.0 / 3.0);
}

/// Adds sphere 0 and keeps it at `x`, at rest (LIGGGHTS `fix freeze`). It starts 50 mm above `x`,
/// out of reach of the case's walls, and after every step its position, velocity, spin, force and
/// torque are reset, so from the second step on its contacts are evaluated at exactly `x` with
/// zero velocity, with a contact history that never saw it move (placed at `x` directly, the
/// engine's first step would drift it by the start forces and leave a tangential spring loaded).
inline void add_frozen_sphere(dem::Simulation& sim, const Vector3& x) {
  sim.add_sphere(x + Vector3(0, 0, 0.05), kSoilRadius_m, 0);
  sim.add_hook([x](dem::Simulation& s) {
    auto& sp = s.spheres();
    sp.x[0] = x;
    sp.v[0] = sp.omega[0] = sp.f[0] = sp.torque[0] = Vector3::Zero();
  });
}

// ------------------------------------------------------------------ meshes (also written as STL)
/// A flat square [-h, h]² at z = 0, normal +z, cut into four triangles meeting at the centre:
/// a path along y = 0 crosses the centre vertex, a path along y = c (0 < c < h) two edges.
inline meshes::TriMesh fan_square(double half_m) {
  meshes::TriMesh m;
  m.name = "fan_square";
  m.vertices = {Vector3(-half_m, -half_m, 0), Vector3(half_m, -half_m, 0),
                Vector3(half_m, half_m, 0), Vector3(-half_m, half_m, 0), Vector3(0, 0, 0)};
  m.triangles = {{0, 1, 4}, {1, 2, 4}, {2, 3, 4}, {3, 0, 4}};
  return m;
}

/// A concave right-angle corner like the flight–shaft junction: a floor z = 0 for x in
/// [x_floor_from, 0.03] (normal +z) and a wall x = 0 for z in [0, 0.03] (normal +x), both over
/// y in [-0.02, 0.02]. x_floor_from < 0 lets the floor run on behind the wall, as the auger STL's
/// flight starts 0.5 mm inside its shaft.
inline meshes::TriMesh corner(double x_floor_from_m) {
  meshes::TriMesh floor =
      meshes::make_rectangle(Vector3(x_floor_from_m, -0.02, 0),
                             Vector3(0.03 - x_floor_from_m, 0, 0), Vector3(0, 0.04, 0), 0.04);
  const meshes::TriMesh wall =
      meshes::make_rectangle(Vector3(0, -0.02, 0), Vector3(0, 0.04, 0), Vector3(0, 0, 0.03), 0.04);
  floor.append(wall);
  floor.weld();
  floor.name = "corner";
  return floor;
}

/// A square plate [-h, h]² at z = 0 in triangles of at most `edge_m` (the turntable and the rolling
/// plane).
inline meshes::TriMesh plate(double half_m, double edge_m) {
  meshes::TriMesh m = meshes::make_rectangle(
      Vector3(-half_m, -half_m, 0), Vector3(2 * half_m, 0, 0), Vector3(0, 2 * half_m, 0), edge_m);
  m.name = "plate";
  return m;
}

/// ASCII STL (LIGGGHTS 3.8 reads ASCII only), m.
inline void write_ascii_stl(const std::string& path, const meshes::TriMesh& m) {
  std::ofstream f(path);
  if (!f) throw std::runtime_error("cannot write " + path);
  f.precision(12);
  f << "solid " << m.name << "\n";
  for (std::size_t t = 0; t < m.size(); ++t) {
    const Vector3 n = m.normal(t);
    f << " facet normal " << n.x() << " " << n.y() << " " << n.z() << "\n  outer loop\n";
    for (int k = 0; k < 3; ++k) {
      const Vector3& v = m.vertices[m.triangles[t][k]];
      f << "   vertex " << v.x() << " " << v.y() << " " << v.z() << "\n";
    }
    f << "  endloop\n endfacet\n";
  }
  f << "endsolid " << m.name << "\n";
}

// ------------------------------------------------------------------ (a) the turntable
/// A 4 mm soil sphere put at rest (resting overlap) at (21.3, 1.7) mm, off the axis of a steel
/// plate that turns at `omega_rad_s` about +z from t = 0. It slides (|F_t| = μ m g) until its
/// contact point moves with the plate, then rolls. Columns: t, the sphere's x y z, v, ω, and the
/// force and torque of the sphere on the plate (about the axis point, the origin). Every `every`
/// steps.
inline Series turntable(Rolling rolling, double omega_rad_s = 10.0, double t_end_s = 0.5,
                        int every = 10) {
  dem::Simulation sim(case_settings(true));
  add_case_materials(sim, rolling);
  const double r = kSoilRadius_m;
  // off the plate's grid lines: LIGGGHTS counts a sphere centred exactly over a shared edge twice
  sim.add_sphere(Vector3(0.0213, 0.0017, r - resting_overlap_m(sim, r)), r, 0);
  dem::MeshWall w;
  w.name = "plate";
  w.material = 1;
  w.mesh = plate(0.05, 0.01);
  w.motion.axis = Vector3::UnitZ();
  w.motion.angular_speed_rad_s = omega_rad_s;
  sim.add_mesh(w);
  Series s{{"t_s", "x_m", "y_m", "z_m", "vx_m_s", "vy_m_s", "vz_m_s", "wx_rad_s", "wy_rad_s",
            "wz_rad_s", "fx_n", "fy_n", "fz_n", "mz_nm"},
           {}};
  const auto n = static_cast<std::int64_t>(std::llround(t_end_s / kStep_s));
  for (std::int64_t k = 1; k <= n; ++k) {
    sim.step();
    if (k % every) continue;
    const auto& sp = sim.spheres();
    const auto& m = sim.meshes()[0];
    s.rows.push_back({sim.time_s(), sp.x[0].x(), sp.x[0].y(), sp.x[0].z(), sp.v[0].x(), sp.v[0].y(),
                      sp.v[0].z(), sp.omega[0].x(), sp.omega[0].y(), sp.omega[0].z(), m.force_n.x(),
                      m.force_n.y(), m.force_n.z(), m.torque_nm.z()});
  }
  return s;
}

// ------------------------------------------------------------------ (b) edge and vertex crossing
/// A 4 mm soil sphere frozen at (0, y, R − δ), δ = 20 µm (F_n ≈ 23 mN), no gravity, while the fan
/// square (fan_square, half side 20 mm) slides under it along −x at `speed`: relative to the plate
/// the sphere moves from x = `start_x` over `travel`. Sliding (0.05 m/s from −12 to +12 mm): it
/// crosses the centre vertex (y = 0) or two edges (y = 6 mm, at x = ∓6 mm) at |F_t| = μ F_n.
/// Sticking (1 mm/s over 12 µm, starting 6.05 µm before the vertex or edge): the tangential spring
/// is still loading when the contact moves to the next triangle, so a history restarted there
/// would show as a drop of F_t. Columns: t, the sphere's x in the plate's frame, the force of the
/// sphere on the plate. Every step.
inline Series crossing(double y_m, double start_x_m, double travel_m, double speed_m_s,
                       double overlap_m = 2.0e-5) {
  dem::Simulation sim(case_settings(false));
  add_case_materials(sim, Rolling::cdt);
  const double r = kSoilRadius_m;
  const Vector3 x(0, y_m, r - overlap_m);
  add_frozen_sphere(sim, x);
  dem::MeshWall w;
  w.name = "fan";
  w.material = 1;
  w.mesh = fan_square(0.02);
  w.mesh.transform(Eigen::Matrix3d::Identity(),
                   Vector3(-start_x_m, 0, 0));  // the sphere starts at plate x = start_x
  w.motion.velocity_m_s = Vector3(-speed_m_s, 0, 0);
  sim.add_mesh(w);
  Series s{{"t_s", "x_rel_m", "fx_n", "fy_n", "fz_n"}, {}};
  const auto n = static_cast<std::int64_t>(std::llround(travel_m / speed_m_s / kStep_s));
  for (std::int64_t k = 1; k <= n; ++k) {
    sim.step();
    const auto& m = sim.meshes()[0];
    s.rows.push_back({sim.time_s(), start_x_m + speed_m_s * sim.time_s(), m.force_n.x(),
                      m.force_n.y(), m.force_n.z()});
  }
  return s;
}

/// The four crossings of the cross-check: y, start, travel, speed (see crossing()).
struct CrossingPath {
  const char* name;
  double y_m, start_x_m, travel_m, speed_m_s;
};
inline const std::array<CrossingPath, 4>& crossing_paths() {
  static const std::array<CrossingPath, 4> p{
      {{"vertex", 0.0, -0.012, 0.024, 0.05},
       {"edge", 0.006, -0.012, 0.024, 0.05},
       {"vertex_stick", 0.0, -6.05e-6, 1.2e-5, 1.0e-3},
       {"edge_stick", 0.006, -0.006 - 6.05e-6, 1.2e-5, 1.0e-3}}};
  return p;
}

// ------------------------------------------------------------------ (c) the concave corner
/// A 4 mm soil sphere frozen at (R + 1 mm, 0, R − δ), δ = 20 µm into the corner's floor, no
/// gravity; the corner (`corner(x_floor_from)`) moves along +x at 1 mm/s, so its wall comes to
/// the sphere and presses into it up to 40 µm while the floor slides under it. Columns: t, the
/// gap R − (distance from the sphere centre to the wall) as the wall overlap (< 0: apart), the
/// force of the sphere on the corner. Every 10 steps.
inline Series corner_press(double x_floor_from_m, double overlap_m = 2.0e-5,
                           double speed_m_s = 1.0e-3) {
  dem::Simulation sim(case_settings(false));
  add_case_materials(sim, Rolling::cdt);
  const double r = kSoilRadius_m;
  const double x0 = r + 1.0e-3;
  const Vector3 x(x0, 0, r - overlap_m);
  add_frozen_sphere(sim, x);
  dem::MeshWall w;
  w.name = "corner";
  w.material = 1;
  w.mesh = corner(x_floor_from_m);
  w.motion.velocity_m_s = Vector3(speed_m_s, 0, 0);
  sim.add_mesh(w);
  Series s{{"t_s", "wall_overlap_m", "fx_n", "fy_n", "fz_n"}, {}};
  const double travel_m = 1.0e-3 + 2 * overlap_m;
  const auto n = static_cast<std::int64_t>(std::llround(travel_m / speed_m_s / kStep_s));
  for (std::int64_t k = 1; k <= n; ++k) {
    sim.step();
    if (k % 10) continue;
    const auto& m = sim.meshes()[0];
    s.rows.push_back({sim.time_s(), r - (x0 - speed_m_s * sim.time_s()), m.force_n.x(),
                      m.force_n.y(), m.force_n.z()});
  }
  return s;
}

// ------------------------------------------------------------------ (c2) the auger's own junction
/// Distance from `c` to the nearest of the mesh's triangles that `keep` selects, and the unit
/// normal from that closest point to `c`.
template <class Keep>
std::pair<double, Vector3> nearest_triangle(const meshes::TriMesh& m, const Vector3& c, Keep keep) {
  double best = 1e30;
  Vector3 normal = Vector3::UnitZ();
  for (std::size_t t = 0; t < m.size(); ++t) {
    if (!keep(t)) continue;
    const auto& tr = m.triangles[t];
    const Vector3 q =
        dem::closest_point_on_triangle(c, m.vertices[tr[0]], m.vertices[tr[1]], m.vertices[tr[2]])
            .point;
    const double d = (c - q).norm();
    if (d < best) best = d, normal = (c - q) / d;
  }
  return {best, normal};
}

/// A sphere centre in the auger STL's flight–shaft junction (data/liggghts-drill/auger.stl: shaft
/// Ø25 mm, flight pitch 60 mm, its top face z = 0.06 θ/(2π) + 3 mm), at azimuth `phi` on the
/// second turn, overlapping both the shaft and the flight's top face by `overlap_m` (iterated from
/// the triangles' closest points). Also returns both contact normals (from the surface to the
/// centre): the expected load is F_n(δ) along each.
struct JunctionPoint {
  Vector3 centre, shaft_normal, flight_normal;
  double shaft_gap_m,
      flight_gap_m;  // R − distance after the iteration (= overlap_m when converged)
};
inline JunctionPoint junction_point(const meshes::TriMesh& auger, double phi,
                                    double overlap_m = 2.0e-5) {
  const double r_sphere = kSoilRadius_m, target = r_sphere - overlap_m;
  auto is_shaft = [&](std::size_t t) {
    const Vector3 c = auger.centroid(t);
    return std::abs(auger.normal(t).z()) < 0.2 && std::hypot(c.x(), c.y()) < 0.0130;
  };
  auto is_top = [&](std::size_t t) { return auger.normal(t).z() > 0.2; };
  const Vector3 dir(std::cos(phi), std::sin(phi), 0);
  double r = 0.0125 + target, z = 0.06 * (phi / (2 * M_PI) + 1.0) + 0.003 + target / 0.6;
  JunctionPoint j{};
  for (int it = 0; it < 200; ++it) {
    j.centre = r * dir + Vector3(0, 0, z);
    const auto [ds, ns] = nearest_triangle(auger, j.centre, is_shaft);
    const auto [dt, nt] = nearest_triangle(auger, j.centre, is_top);
    j.shaft_normal = ns, j.flight_normal = nt;
    j.shaft_gap_m = r_sphere - ds, j.flight_gap_m = r_sphere - dt;
    r += target - ds;
    z += (target - dt) / std::max(0.3, nt.z());
  }
  return j;
}

/// The azimuths of the junction cross-check (rad), away from the shaft's 10° facet edges.
inline const std::array<double, 8>& junction_angles() {
  static const std::array<double, 8> a{0.3, 1.1, 1.9, 2.7, 3.5, 4.3, 5.1, 5.9};
  return a;
}

/// A frozen sphere at a junction point of the static auger, no gravity: the force of the sphere on
/// the auger after `steps` steps (≥ 2: the sphere reaches `centre` after the first).
inline Vector3 junction_force(const meshes::TriMesh& auger, const Vector3& centre, int steps = 3) {
  dem::Simulation sim(case_settings(false));
  add_case_materials(sim, Rolling::cdt);
  add_frozen_sphere(sim, centre);
  dem::MeshWall w;
  w.name = "auger";
  w.material = 1;
  w.mesh = auger;
  sim.add_mesh(w);
  sim.run(steps);
  return sim.meshes()[0].force_n;
}

// ------------------------------------------------------------------ (d) rolling on a wall
/// A 4 mm soil sphere launched along +x at v0 = 0.14 m/s without spin on a static steel plate
/// (resting overlap, gravity): it slides (μ = 0.5) until it rolls at 5/7 v0 = 0.1 m/s after
/// 2 v0/(7 μ g) = 8.2 ms, then rolling friction stops it 1.4 (5/7 v0)/(μr g) = 0.285 s later for
/// a torque μr m g R (0.294 s in all). Columns: t, x, vx, ωy. Every 10 steps.
inline Series rolling_on_wall(Rolling rolling, double v0_m_s = 0.14, double t_end_s = 0.5) {
  dem::Simulation sim(case_settings(true));
  add_case_materials(sim, rolling);
  const double r = kSoilRadius_m;
  // off the plate's grid lines: LIGGGHTS counts a sphere centred exactly over a shared edge twice
  sim.add_sphere(Vector3(-0.0213, 0.0017, r - resting_overlap_m(sim, r)), r, 0,
                 Vector3(v0_m_s, 0, 0));
  dem::MeshWall w;
  w.name = "plate";
  w.material = 1;
  w.mesh = plate(0.05, 0.01);
  sim.add_mesh(w);
  Series s{{"t_s", "x_m", "vx_m_s", "wy_rad_s"}, {}};
  const auto n = static_cast<std::int64_t>(std::llround(t_end_s / kStep_s));
  for (std::int64_t k = 1; k <= n; ++k) {
    sim.step();
    if (k % 10) continue;
    const auto& sp = sim.spheres();
    s.rows.push_back({sim.time_s(), sp.x[0].x(), sp.v[0].x(), sp.omega[0].y()});
  }
  return s;
}

// ------------------------------------------------------------------ (e) column collapse
/// Initial positions of the collapsing column: a square column of n × n × layers spheres of 4 mm
/// on a lattice of 8.1 mm, each moved by a uniform jitter of ±0.2 mm (std::mt19937_64 with `seed`,
/// so both codes start from the same list), the lowest layer 0.1 mm above the floor z = 0.
inline std::vector<Vector3> column_positions(int n, int layers, std::uint64_t seed) {
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> jitter(-2.0e-4, 2.0e-4);
  const double a = 8.1e-3;
  std::vector<Vector3> x;
  for (int l = 0; l < layers; ++l)
    for (int j = 0; j < n; ++j)
      for (int i = 0; i < n; ++i)
        x.emplace_back((i - 0.5 * (n - 1)) * a + jitter(rng), (j - 0.5 * (n - 1)) * a + jitter(rng),
                       kSoilRadius_m + 1.0e-4 + l * a + 0.25 * std::abs(jitter(rng)));
  return x;
}

/// Puts the column of `column_positions` (soil, material 0) on a floor of material 1 (a plane at
/// z = 0, no side walls), runs `steps` and returns the final sphere positions (x, y, z).
inline Series release_column(dem::Simulation& sim, int n, int layers, std::uint64_t seed,
                             std::int64_t steps) {
  for (const Vector3& x : column_positions(n, layers, seed)) sim.add_sphere(x, kSoilRadius_m, 0);
  dem::PlaneWall floor;
  floor.name = "floor";
  floor.material = 1;
  sim.add_plane(floor);
  sim.run(steps);
  Series s{{"x_m", "y_m", "z_m"}, {}};
  const auto& sp = sim.spheres();
  for (std::size_t i = 0; i < sp.size(); ++i)
    s.rows.push_back({sp.x[i].x(), sp.x[i].y(), sp.x[i].z()});
  return s;
}

/// The column released at rest on a steel floor, with gravity, for `t_end_s`. Returns the final
/// sphere positions (x, y, z).
inline Series column_collapse(Rolling rolling, int n = 7, int layers = 8, std::uint64_t seed = 1,
                              double t_end_s = 1.0) {
  dem::Simulation sim(case_settings(true));
  add_case_materials(sim, rolling);
  return release_column(sim, n, layers, seed, std::llround(t_end_s / kStep_s));
}

// ------------------------------------------------------------------ (f) cohesive column (LAMMPS)
/// The start list of (e) (`column_positions`) with JKR cohesion γ between the soil spheres and
/// the jkr-column/ parameters: soil–soil e 0.65, μ 0.36, no rolling friction (LAMMPS's `rolling
/// sds` has a constant stiffness, ours follows the contact: they cannot be made identical, so
/// both codes run without it), a steel floor z = 0 without cohesion (e 0.2, μ 0.5), gravity.
/// `lammps_break`: the contact ends where LAMMPS ends it (pull-off force) instead of EDEM's
/// point (dem/CONTACT_LAWS.md "JKR"). Returns the final sphere positions (x, y, z).
inline Series cohesive_column(double gamma_j_m2, bool lammps_break, std::uint64_t seed,
                              double t_end_s, double dt_s, int n = 7, int layers = 8) {
  dem::SimulationSettings st;
  st.time_step_s = dt_s;
  st.gravity_m_s2 = Vector3(0, 0, -kGravity_m_s2);
  dem::Simulation sim(st);
  sim.add_material({"soil", 1.0e6, 0.35, 1570});
  sim.add_material({"steel", 7.923e10, 0.30, 7850});
  dem::PairProperties ss{0.65, 0.36, 0.0, gamma_j_m2};
  ss.jkr_break = lammps_break ? dem::JkrBreak::lammps : dem::JkrBreak::edem;
  const dem::PairProperties sw{0.2, 0.5, 0.0, 0.0};
  sim.set_pair(0, 0, ss);
  sim.set_pair(0, 1, sw);
  sim.set_pair(1, 1, sw);
  return release_column(sim, n, layers, seed, std::llround(t_end_s / dt_s));
}

}  // namespace auger::validation
