#include "dem/simulation.hpp"

#include <fmt/format.h>
#include <omp.h>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <fstream>
#include <limits>
#include <numbers>
#include <sstream>

#include "core/error.hpp"
#include "core/files.hpp"
#include "core/hash.hpp"
#include "dem/clump.hpp"
#if __has_include("dem/mesh_contact.hpp")
#include "dem/mesh_contact.hpp"
#define AUGER_DEM_MESH_CONTACT 1
#endif

namespace auger::dem {

namespace {
/// Below this many spheres the loops run on one thread: a parallel region costs more than the
/// work (and much more on an oversubscribed machine).
constexpr int kMinParallelSpheres = 2048;
}  // namespace

// ------------------------------------------------------------------ SphereArrays / ClumpArrays
void SphereArrays::resize(std::size_t n) {
  x.resize(n, Vector3::Zero());
  v.resize(n, Vector3::Zero());
  omega.resize(n, Vector3::Zero());
  f.resize(n, Vector3::Zero());
  torque.resize(n, Vector3::Zero());
  radius.resize(n, 0.0);
  mass.resize(n, 0.0);
  inv_inertia.resize(n, 0.0);
  material.resize(n, 0);
  clump.resize(n, -1);
  body_offset.resize(n, Vector3::Zero());
  id.resize(n, 0);
}

namespace {
template <class T>
void permute_vector(std::vector<T>& a, const std::vector<int>& order) {
  std::vector<T> out(a.size());
  for (std::size_t k = 0; k < order.size(); ++k) out[k] = std::move(a[order[k]]);
  a.swap(out);
}
}  // namespace

void SphereArrays::permute(const std::vector<int>& order) {
  permute_vector(x, order);
  permute_vector(v, order);
  permute_vector(omega, order);
  permute_vector(f, order);
  permute_vector(torque, order);
  permute_vector(radius, order);
  permute_vector(mass, order);
  permute_vector(inv_inertia, order);
  permute_vector(material, order);
  permute_vector(clump, order);
  permute_vector(body_offset, order);
  permute_vector(id, order);
}

Vector3 ClumpArrays::omega(std::size_t c) const {
  const Vector3 l_body = q[c].conjugate() * angular_momentum[c];
  return q[c] * Vector3(l_body.cwiseQuotient(inertia[c]));
}

// ------------------------------------------------------------------ set-up
Simulation::Simulation(SimulationSettings settings) : settings_(std::move(settings)) {
  if (!(settings_.time_step_s > 0)) throw InputError("dem: time step must be > 0");
  if (!(settings_.skin_m > 0)) throw InputError("dem: neighbour skin must be > 0");
}

int Simulation::add_material(const Material& m) {
  const int old_n = n_materials();
  materials_.push_back(m);
  const int n = old_n + 1;
  std::vector<PairProperties> props(n * n);
  for (int a = 0; a < old_n; ++a)
    for (int b = 0; b < old_n; ++b) props[a * n + b] = pair_props_[a * old_n + b];
  pair_props_ = std::move(props);
  pairs_.assign(n * n, PairConstants{});
  for (int a = 0; a < n; ++a)
    for (int b = 0; b < n; ++b)
      pairs_[a * n + b] = make_pair_constants(materials_[a], materials_[b], pair_props_[a * n + b]);
  update_pair_range();
  return old_n;
}

void Simulation::set_pair(int a, int b, const PairProperties& p) {
  const int n = n_materials();
  if (a < 0 || b < 0 || a >= n || b >= n) throw InputError("dem: set_pair: unknown material index");
  pair_props_[a * n + b] = pair_props_[b * n + a] = p;
  pairs_[a * n + b] = make_pair_constants(materials_[a], materials_[b], p);
  pairs_[b * n + a] = make_pair_constants(materials_[b], materials_[a], p);
  update_pair_range();
}

void Simulation::update_pair_range() {
  max_range_m_ = 0;
  max_wall_range_m_ = 0;
  for (const auto& pc : pairs_) {
    // The JKR range grows with R*: the largest sphere pair has R* = r_max / 2, a wall R* = r_max.
    max_range_m_ = std::max(max_range_m_, interaction_range_m(pc, 0.5 * max_radius_m_));
    max_wall_range_m_ = std::max(max_wall_range_m_, interaction_range_m(pc, max_radius_m_));
  }
  list_valid_ = false;
}

int Simulation::add_clump_template(const ClumpTemplate& t) {
  templates_.push_back(t);
  template_props_.push_back(clump_mass_properties(t));
  return static_cast<int>(templates_.size()) - 1;
}

int Simulation::add_sphere(const Vector3& x, double radius_m, int material, const Vector3& v,
                           const Vector3& omega) {
  if (material < 0 || material >= n_materials())
    throw InputError("dem: add_sphere: unknown material");
  if (!(radius_m > 0))
    throw InputError(fmt::format("dem: sphere radius {} m: expected > 0", radius_m));
  const std::size_t i = s_.size();
  s_.resize(i + 1);
  const double m = materials_[material].density_kg_m3 * 4.0 / 3.0 * std::numbers::pi * radius_m *
                   radius_m * radius_m;
  s_.x[i] = x;
  s_.v[i] = v;
  s_.omega[i] = omega;
  s_.radius[i] = radius_m;
  s_.mass[i] = m;
  s_.inv_inertia[i] = 1.0 / (0.4 * m * radius_m * radius_m);
  s_.material[i] = material;
  s_.clump[i] = -1;
  s_.id[i] = static_cast<std::int64_t>(i);
  s_.f[i] = m * settings_.gravity_m_s2;
  mesh_history_.resize(s_.size());
  if (radius_m > max_radius_m_) {
    max_radius_m_ = radius_m;
    update_pair_range();
  }
  list_valid_ = false;
  bond_index_valid_ = false;
  return static_cast<int>(i);
}

int Simulation::add_clump(int t, const Vector3& x, const Eigen::Quaterniond& q, int material,
                          const Vector3& v, const Vector3& omega) {
  if (t < 0 || t >= static_cast<int>(templates_.size()))
    throw InputError("dem: add_clump: unknown template");
  const ClumpMassProperties& p = template_props_[t];
  const double rho = materials_.at(material).density_kg_m3;
  const int c = static_cast<int>(c_.size());
  const double mass = rho * p.volume_m3;
  const Vector3 inertia = rho * p.principal_inertia;
  c_.x.push_back(x);
  c_.v.push_back(v);
  c_.q.push_back(q.normalized());
  // L = R I Rᵀ ω
  c_.angular_momentum.push_back(q * Vector3(inertia.cwiseProduct(q.conjugate() * omega)));
  c_.inertia.push_back(inertia);
  c_.mass.push_back(mass);
  c_.template_id.push_back(t);
  c_.f.push_back(mass * settings_.gravity_m_s2);
  c_.torque.push_back(Vector3::Zero());
  const auto& tpl = templates_[t];
  for (std::size_t k = 0; k < tpl.centres.size(); ++k) {
    const std::size_t i = s_.size();
    s_.resize(i + 1);
    s_.radius[i] = tpl.radii[k];
    s_.mass[i] = mass;  // PHYSICS.md: m* of a clump sphere uses the clump's mass
    s_.inv_inertia[i] = 0;
    s_.material[i] = material;
    s_.clump[i] = c;
    s_.body_offset[i] = p.body_offsets[k];
    s_.id[i] = static_cast<std::int64_t>(i);
    max_radius_m_ = std::max(max_radius_m_, tpl.radii[k]);
  }
  update_pair_range();
  mesh_history_.resize(s_.size());
  // The members are the spheres just appended: x = X + R b, v = V + ω × (R b), ω shared.
  const Vector3 w = c_.omega(c);
  for (std::size_t i = s_.size() - tpl.centres.size(); i < s_.size(); ++i) {
    const Vector3 arm = c_.q[c] * s_.body_offset[i];
    s_.x[i] = c_.x[c] + arm;
    s_.v[i] = c_.v[c] + w.cross(arm);
    s_.omega[i] = w;
  }
  clump_index_valid_ = false;
  list_valid_ = false;
  bond_index_valid_ = false;
  return c;
}

int Simulation::add_plane(const PlaneWall& w) {
  const std::size_t np = planes_.size();
  // The cylinders' wall numbers follow the planes': move them up by one (the new plane np has
  // no contacts yet, so every sphere's entries stay sorted by wall).
  for (auto& e : wall_contacts_)
    if (e.wall >= static_cast<int>(np)) ++e.wall;
  PlaneWall p = w;
  p.normal.normalize();
  planes_.push_back(p);
  return static_cast<int>(np);
}

int Simulation::add_cylinder(const CylinderWall& w) {
  if (!(w.radius_m > 0) || !(w.z_hi_m > w.z_lo_m))
    throw InputError(fmt::format(
        "dem: cylinder wall '{}': radius {} m and z range [{}, {}] m: expected a radius > 0 "
        "and z_hi > z_lo",
        w.name, w.radius_m, w.z_lo_m, w.z_hi_m));
  const std::size_t nc = cylinders_.size();
  cylinders_.push_back(w);
  return static_cast<int>(nc);
}

int Simulation::add_mesh(MeshWall w) {
  w.motion.axis.normalize();
  // Broad-phase margin: the largest sphere radius plus its wall interaction range plus the
  // distance a sphere may travel relative to the mesh before it is looked up again (zero: the
  // lookup is per step), with room for spheres inserted later (twice the current largest).
  const double r = std::max(max_radius_m_, 1e-3);
  w.prepare(2.0 * r + max_wall_range_m_, 2.0 * r);
  meshes_.push_back(std::move(w));
  return static_cast<int>(meshes_.size()) - 1;
}

void add_cylinder_bin(Simulation& sim, double radius_m, double height_m, int material) {
  PlaneWall floor;
  floor.name = "bin_floor";
  floor.material = material;
  sim.add_plane(floor);
  CylinderWall wall;
  wall.name = "bin_wall";
  wall.radius_m = radius_m;
  wall.z_lo_m = 0;
  wall.z_hi_m = height_m;
  wall.material = material;
  sim.add_cylinder(wall);
}

void Simulation::set_factory(const FactorySettings& f, std::uint64_t seed) {
  if (f.templates.size() != f.template_weights.size())
    throw InputError("dem: factory: one weight per clump template expected");
  if (!(f.radius_min_m > 0) || f.radius_max_m < f.radius_min_m)
    throw InputError("dem: factory: radius range must satisfy 0 < min <= max");
  factory_ = f;
  has_factory_ = true;
  rng_.seed(seed);
  inserted_ = 0;
  max_radius_m_ = std::max(max_radius_m_, f.radius_max_m);
  update_pair_range();
}

std::size_t Simulation::bodies() const {
  std::size_t n = c_.size();
  for (std::size_t i = 0; i < s_.size(); ++i) n += s_.clump[i] < 0;
  return n;
}

double Simulation::min_radius_m() const {
  double r = has_factory_ ? factory_.radius_min_m : 1e300;
  for (double x : s_.radius) r = std::min(r, x);
  return r;
}

// ------------------------------------------------------------------ clumps
void Simulation::ensure_clump_index() {
  // Clump c's members are clump_members_[clump_member_start_[c] .. [c + 1]), in ascending sphere
  // slot: the order the serial gather over all spheres summed them in, so the parallel gather
  // per clump adds the same numbers in the same order (bit for bit).
  if (clump_index_valid_) return;
  const std::size_t nc = c_.size(), n = s_.size();
  clump_member_start_.assign(nc + 1, 0);
  for (std::size_t i = 0; i < n; ++i)
    if (s_.clump[i] >= 0) ++clump_member_start_[static_cast<std::size_t>(s_.clump[i]) + 1];
  for (std::size_t c = 0; c < nc; ++c) clump_member_start_[c + 1] += clump_member_start_[c];
  clump_members_.resize(static_cast<std::size_t>(clump_member_start_[nc]));
  std::vector<int> fill(clump_member_start_.begin(), clump_member_start_.end() - 1);
  for (std::size_t i = 0; i < n; ++i)
    if (s_.clump[i] >= 0)
      clump_members_[static_cast<std::size_t>(fill[static_cast<std::size_t>(s_.clump[i])]++)] =
          static_cast<int>(i);
  clump_index_valid_ = true;
}

template <class F>
void Simulation::for_each_clump(F&& f) {
  // Clumps in parallel: no two clumps share a member sphere, so the members' writes never race.
  ensure_clump_index();
  const int nc = static_cast<int>(c_.size());
  const int* start = clump_member_start_.data();
  const int* members = clump_members_.data();
#pragma omp parallel for schedule(static) if (s_.size() >= \
                                              static_cast <std::size_t>(kMinParallelSpheres))
  for (int c = 0; c < nc; ++c) f(c, members + start[c], members + start[c + 1]);
}

// ------------------------------------------------------------------ neighbour list
double Simulation::neighbor_extra_m() const { return max_range_m_ + settings_.skin_m; }

void Simulation::rebuild(bool resort) {
  NeighborList old = std::move(list_);
  const int n = static_cast<int>(s_.size());
  std::vector<int> new_index(n);
  for (int i = 0; i < n; ++i) new_index[i] = i;
  const double extra = neighbor_extra_m();
  const double cell = 2.0 * max_radius_m_ + extra;
  if (resort && n > 0) {
    // Spheres re-sorted by cell for memory locality (LAMMPS atom_modify sort).
    grid_.build(s_.x, cell);
    const std::vector<int> order = grid_.sorted;
    s_.permute(order);
    for (int k = 0; k < n; ++k) new_index[order[k]] = k;
    for (auto& e : wall_contacts_) e.sphere = new_index[e.sphere];
    std::sort(wall_contacts_.begin(), wall_contacts_.end(),
              [](const WallContact& a, const WallContact& b) {
                return a.sphere != b.sphere ? a.sphere < b.sphere : a.wall < b.wall;
              });
    permute_vector(mesh_history_, order);
    clump_index_valid_ = false;
    bond_index_valid_ = false;  // the bonds keep their ids; their slots moved
    last_sort_step_ = step_;
  }
  grid_.build(s_.x, cell);
  list_.build(s_, grid_, extra);
  if (!old.offsets.empty()) list_.carry_history(old, new_index);
  x_ref_ = s_.x;
  list_valid_ = true;
  ++rebuilds_;
}

void Simulation::ensure_neighbors() {
  const bool sort_due = step_ - last_sort_step_ >= settings_.sort_interval_steps;
  if (!list_valid_ || x_ref_.size() != s_.size()) {
    rebuild(sort_due);
    return;
  }
  // Rebuild when any sphere moved more than half the skin since the last build: then no pair
  // can have come from beyond the cutoff into contact.
  const double limit2 = 0.25 * settings_.skin_m * settings_.skin_m;
  const int n = static_cast<int>(s_.size());
  int moved = 0;
#pragma omp parallel for schedule(static) reduction(max : moved) if (n >= kMinParallelSpheres)
  for (int i = 0; i < n; ++i)
    if ((s_.x[i] - x_ref_[i]).squaredNorm() > limit2) moved = 1;
  if (moved) rebuild(sort_due);
}

// ------------------------------------------------------------------ forces
namespace {
struct PairKernel {
  template <class Model>
  static ContactResult run(const PairConstants& pc, const ContactGeometry& g, ContactHistory& h,
                           double dt) {
    return evaluate(Model{}, pc, g, h, dt);
  }
};

inline ContactResult evaluate_pair(const PairConstants& pc, const ContactGeometry& g,
                                   ContactHistory& h, double dt) {
  // Static dispatch on the pair's model: predictable branches, no virtual call.
  if (pc.eepa) [[unlikely]]
    return PairKernel::run<HertzMindlinEEPA>(pc, g, h, dt);
  return pc.jkr ? PairKernel::run<HertzMindlinJKR>(pc, g, h, dt)
                : PairKernel::run<HertzMindlin>(pc, g, h, dt);
}
}  // namespace

struct Simulation::WallStep {
  struct MeshFrame {
    Eigen::Matrix3d r;
    Vector3 p_ref, p_world;
  };
  int nthreads = 1;
  std::vector<Vector3> plane_reaction, plane_point;
  std::vector<Vector3> cylinder_force, cylinder_torque;  // per thread × cylinder
  std::vector<MeshFrame> frames;
};

bool Simulation::pair_forces(bool fused) {
  // Half list with Newton's third law, no atomics: thread t owns the contiguous sphere range
  // [lo_t, hi_t) (split by pair count) and writes forces of both partners straight into the
  // global arrays when the partner is its own; a partner beyond hi_t (rows near the end of the
  // range: spheres are sorted by cell, so partners are close in index) goes to the thread's
  // spill buffer, added after a barrier in thread order. The sum order for every sphere is fixed
  // for a given thread count, so runs are bitwise reproducible.
  const int n = static_cast<int>(s_.size());
  const int nthreads = n >= kMinParallelSpheres ? omp_get_max_threads() : 1;
  if (static_cast<int>(thread_f_.size()) != nthreads) {
    thread_f_.assign(nthreads, {});
    thread_t_.assign(nthreads, {});
  }
  std::vector<int> bounds(nthreads + 1, n);
  bounds[0] = 0;
  const int* off = list_.offsets.data();
  for (int t = 1; t < nthreads; ++t) {
    // Split the rows so that every thread gets about the same number of pairs plus spheres.
    const double target = static_cast<double>(t) / nthreads * (static_cast<double>(off[n]) + n);
    int lo = 0, hi = n;
    while (lo < hi) {
      const int mid = (lo + hi) / 2;
      if (static_cast<double>(off[mid]) + mid < target)
        lo = mid + 1;
      else
        hi = mid;
    }
    bounds[t] = std::max(lo, bounds[t - 1]);
  }
  std::vector<int> spill_end(nthreads, 0);
  const double dt = settings_.time_step_s;
  const bool bonded = !bonds_.empty();
  if (bonded) {
    ensure_bond_index();
    update_bonds(first_evaluation_ ? 0.0 : dt);
  }
  const int nm = n_materials();
  const Vector3* x = s_.x.data();
  const Vector3* v = s_.v.data();
  const Vector3* w = s_.omega.data();
  const double* rad = s_.radius.data();
  const double* mass = s_.mass.data();
  const int* mat = s_.material.data();
  const int* clump = s_.clump.data();
  const int* partner = list_.partner.data();
  ContactHistory* hist = list_.history.data();
  std::uint8_t* touch = list_.touching.data();
  const PairConstants* pcs = pairs_.data();
  const Vector3* com = c_.x.data();
  const double* inv_inertia = s_.inv_inertia.data();
  const Vector3* clump_inertia = c_.inertia.data();
  // 1/I of sphere i's body; a clump's as the mean of its principal moments (a scalar
  // approximation, used only by the cdt_limited and sds rolling laws).
  auto body_inv_inertia = [&](int k) {
    return clump[k] < 0 ? inv_inertia[k] : 3.0 / clump_inertia[clump[k]].sum();
  };
  Vector3* gf = s_.f.data();
  Vector3* gt = s_.torque.data();
  WallStep ws;
  if (fused) wall_prepare(ws, nthreads);
  const Vector3 gravity = settings_.gravity_m_s2;
  const double half_dt = 0.5 * dt;
  const Vector3 lo_box = settings_.domain_lo_m, hi_box = settings_.domain_hi_m;
  const double vmax2 = settings_.max_speed_m_s * settings_.max_speed_m_s;
  int bad = 0;
#pragma omp parallel num_threads(nthreads) reduction(max : bad)
  {
    const int t = omp_get_thread_num();
    const int lo = bounds[t], hi = bounds[t + 1];
    // The spill buffers hold the window of partners j >= hi, at j - hi (all zero between steps);
    // they grow to the farthest partner seen (a few cell layers of spheres, not n).
    auto& SF = thread_f_[t];
    auto& ST = thread_t_[t];
    for (int i = lo; i < hi; ++i) {
      gf[i].setZero();
      gt[i].setZero();
    }
    int max_spill = hi;
    for (int i = lo; i < hi; ++i) {
      const Vector3 xi = x[i];
      const double ri = rad[i];
      Vector3 fi = Vector3::Zero(), ti = Vector3::Zero();
      for (int k = off[i]; k < off[i + 1]; ++k) {
        const int j = partner[k];
        const Vector3 d = xi - x[j];
        const double r2 = d.squaredNorm();
        const double rsum = ri + rad[j];
        if (!touch[k] && r2 >= rsum * rsum) continue;  // apart and never touched: no force
        ContactHistory& h = hist[k];
        const double dist = std::sqrt(r2);
        ContactGeometry g;
        g.n = d / dist;
        g.overlap_m = rsum - dist;
        g.r_star_m = ri * rad[j] / rsum;
        g.m_star_kg = mass[i] * mass[j] / (mass[i] + mass[j]);
        // Contact point in the middle of the overlap; levers from each centre.
        const double li = ri - 0.5 * g.overlap_m, lj = rad[j] - 0.5 * g.overlap_m;
        const Vector3 ai = -li * g.n, aj = lj * g.n;
        g.v_rel = (v[i] + w[i].cross(ai)) - (v[j] + w[j].cross(aj));
        const PairConstants& pc = pcs[mat[i] * nm + mat[j]];
        const ContactResult r = evaluate_pair(pc, g, h, dt);
        touch[k] = h.touching;
        if (!r.active) continue;
        fi += r.force_on_i;
        ti += ai.cross(r.force_on_i);
        Vector3 tj = aj.cross(-r.force_on_i);
        if (pc.mu_r > 0) {
          // Rolling torque (pairs.<name>.rolling_model); levers to each body's centre of mass.
          const Vector3 c = xi + ai;
          RollingContact rc;
          rc.n = g.n;
          rc.omega_i = w[i];
          rc.omega_j = w[j];
          rc.lever_i_m = clump[i] < 0 ? li : (c - com[clump[i]]).norm();
          rc.lever_j_m = clump[j] < 0 ? lj : (c - com[clump[j]]).norm();
          rc.r_star_m = g.r_star_m;
          rc.overlap_m = g.overlap_m;
          rc.mass_i_kg = mass[i];
          rc.mass_j_kg = mass[j];
          rc.inv_inertia_i = body_inv_inertia(i);
          rc.inv_inertia_j = body_inv_inertia(j);
          rc.wall = false;
          const RollingTorques rt = rolling_torques(pc, rc, r, h, dt);
          ti += rt.on_i;
          tj += rt.on_j;
        }
        if (j < hi) {
          gf[j] -= r.force_on_i;
          gt[j] += tj;
        } else {
          const std::size_t q = static_cast<std::size_t>(j - hi);
          if (q >= SF.size()) {
            const std::size_t grown = std::max(q + 1, 2 * SF.size());
            SF.resize(grown, Vector3::Zero());
            ST.resize(grown, Vector3::Zero());
          }
          SF[q] -= r.force_on_i;
          ST[q] += tj;
          max_spill = std::max(max_spill, j + 1);
        }
      }
      gf[i] += fi;
      gt[i] += ti;
    }
    spill_end[t] = max_spill;
#pragma omp barrier
    // Add the spills that land in this thread's range, in thread order, then clear them.
    for (int u = 0; u < t; ++u) {
      auto& UF = thread_f_[u];
      auto& UT = thread_t_[u];
      const int e = std::min(hi, spill_end[u]), base = bounds[u + 1];
      for (int i = std::max(lo, base); i < e; ++i) {
        gf[i] += UF[i - base];
        gt[i] += UT[i - base];
        UF[i - base].setZero();
        UT[i - base].setZero();
      }
    }
    // The bond loads of this thread's spheres, in parallel with their contact laws.
    if (bonded) add_bond_loads(lo, hi);
    if (fused) {
      // This thread's spheres now have their complete pair forces: walls, gravity, the second
      // half kick and the guard check, with no further synchronisation.
      wall_range(ws, lo, hi, t);
      Vector3* vv = s_.v.data();
      Vector3* ww = s_.omega.data();
      const double* inv_i = s_.inv_inertia.data();
      for (int i = lo; i < hi; ++i) {
        gf[i] += mass[i] * gravity;
        vv[i] += (half_dt / mass[i]) * gf[i];
        ww[i] += (half_dt * inv_i[i]) * gt[i];
        const double v2 = vv[i].squaredNorm();
        const bool ok = std::isfinite(v2) && v2 <= vmax2 && ww[i].allFinite() && x[i].allFinite() &&
                        (x[i].array() >= lo_box.array()).all() &&
                        (x[i].array() <= hi_box.array()).all();
        if (!ok) bad = 1;
      }
    }
  }
  if (fused) wall_finish(ws);
  return bad != 0;
}

bool Simulation::first_half_fused() {
  const double dt = settings_.time_step_s, h = 0.5 * dt;
  const int n = static_cast<int>(s_.size());
  const double limit2 = 0.25 * settings_.skin_m * settings_.skin_m;
  const bool have_ref = list_valid_ && x_ref_.size() == s_.size();
  int moved = have_ref ? 0 : 1;
#pragma omp parallel for schedule(static) reduction(max : moved) if (n >= kMinParallelSpheres)
  for (int i = 0; i < n; ++i) {
    s_.v[i] += (h / s_.mass[i]) * s_.f[i];
    s_.omega[i] += (h * s_.inv_inertia[i]) * s_.torque[i];
    s_.x[i] += dt * s_.v[i];
    if (have_ref && (s_.x[i] - x_ref_[i]).squaredNorm() > limit2) moved = 1;
  }
  return moved != 0;
}

void Simulation::wall_prepare(WallStep& w, int nthreads) {
  const double t = time_s_;
  // Every buffer emptied here: a thread that does not run (fewer threads than asked for) leaves
  // nothing stale behind.
  if (static_cast<int>(wall_contacts_out_.size()) < nthreads) wall_contacts_out_.resize(nthreads);
  for (auto& b : wall_contacts_out_) b.clear();
  const std::size_t np = planes_.size(), nmesh = meshes_.size();
  w.nthreads = nthreads;
  w.plane_reaction.assign(nthreads * np, Vector3::Zero());
  w.cylinder_force.assign(nthreads * cylinders_.size(), Vector3::Zero());
  w.cylinder_torque.assign(nthreads * cylinders_.size(), Vector3::Zero());
  w.plane_point.resize(np);
  for (std::size_t p = 0; p < np; ++p)
    w.plane_point[p] = planes_[p].point_m + planes_[p].motion.displacement(t);
  w.frames.resize(nmesh);
  for (std::size_t m = 0; m < nmesh; ++m) {
    const auto& mo = meshes_[m].motion;
    w.frames[m] = {mo.rotation(t), mo.axis_point_m, mo.axis_point(t)};
  }
}

void Simulation::wall_forces() {
  const int n = static_cast<int>(s_.size());
  if (planes_.empty() && cylinders_.empty() && meshes_.empty()) return;
  const int nthreads = n >= kMinParallelSpheres ? omp_get_max_threads() : 1;
  WallStep ws;
  wall_prepare(ws, nthreads);
#pragma omp parallel num_threads(nthreads)
  {
    const int th = omp_get_thread_num(), nt = omp_get_num_threads();
    wall_range(ws, static_cast<int>(static_cast<long>(n) * th / nt),
               static_cast<int>(static_cast<long>(n) * (th + 1) / nt), th);
  }
  wall_finish(ws);
}

void Simulation::wall_range(WallStep& ws, int lo, int hi, int th) {
  const std::size_t np = planes_.size(), ncyl = cylinders_.size(), nmesh = meshes_.size();
  if (np == 0 && ncyl == 0 && nmesh == 0) return;
  const double t = time_s_;
  const double dt = settings_.time_step_s;
  auto& plane_reaction = ws.plane_reaction;
  const auto& plane_point = ws.plane_point;
  const auto& frames = ws.frames;
  using MeshFrame = WallStep::MeshFrame;
  // This step's plane and cylinder contacts of spheres [lo, hi) go to the thread's buffer; the
  // last step's are read from wall_contacts_ (sorted by sphere, then wall), from lo on.
  const WallContact* old = wall_contacts_.data();
  const WallContact* old_end = old + wall_contacts_.size();
  old =
      std::lower_bound(old, old_end, lo, [](const WallContact& e, int i) { return e.sphere < i; });
  std::vector<WallContact>& out = wall_contacts_out_[th];
  {
#ifdef AUGER_DEM_MESH_CONTACT
    std::vector<MeshContactPoint> points;
#endif
    std::vector<MeshContact> fresh;
    for (int i = lo; i < hi; ++i) {
      const Vector3 xi = s_.x[i];
      const double ri = s_.radius[i];
      const int mi = s_.material[i];
      const double lever_com = s_.clump[i] < 0 ? -1.0 : 0.0;  // <0: free sphere
      auto contact = [&](const Vector3& normal, double overlap, const Vector3& wall_velocity_at_c,
                         const Vector3& wall_omega, int wall_material, ContactHistory& h,
                         Vector3& force_out, double& fn_out, double& vt_out,
                         Vector3& point_out) -> bool {
        ContactGeometry g;
        g.n = normal;
        g.overlap_m = overlap;
        g.r_star_m = ri;
        g.m_star_kg = s_.mass[i];
        const double li = ri - 0.5 * overlap;
        const Vector3 ai = -li * normal;
        g.v_rel = s_.v[i] + s_.omega[i].cross(ai) - wall_velocity_at_c;
        const PairConstants& pc = pair(mi, wall_material);
        const ContactResult r = evaluate_pair(pc, g, h, dt);
        if (!r.active) return false;
        s_.f[i] += r.force_on_i;
        s_.torque[i] += ai.cross(r.force_on_i);
        if (pc.mu_r > 0) {
          RollingContact rc;
          rc.n = normal;
          rc.omega_i = s_.omega[i];
          rc.omega_j = wall_omega;
          rc.lever_i_m = lever_com < 0 ? li : (xi + ai - c_.x[s_.clump[i]]).norm();
          rc.lever_j_m = 0;
          rc.r_star_m = g.r_star_m;
          rc.overlap_m = overlap;
          rc.mass_i_kg = s_.mass[i];
          rc.mass_j_kg = 0;
          rc.inv_inertia_i =
              lever_com < 0 ? s_.inv_inertia[i] : 3.0 / c_.inertia[s_.clump[i]].sum();
          rc.inv_inertia_j = 0;
          rc.wall = true;
          s_.torque[i] += rolling_torques(pc, rc, r, h, dt).on_i;
        }
        force_out = r.force_on_i;
        fn_out = r.normal_force_n;
        const Vector3 vt = g.v_rel - g.v_rel.dot(normal) * normal;
        vt_out = vt.norm();
        point_out = xi + ai;
        return true;
      };
      // The sphere's entry for wall `wid` (none: a fresh history) is the next one of `old`: its
      // entries are in wall order, as the walls are visited. A contact that ends
      // leaves a fresh history behind (every law clears it), so only touching ones are kept.
      while (old != old_end && old->sphere < i) ++old;
      auto entry_of = [&](int wid) -> const WallContact* {
        return old != old_end && old->sphere == i && old->wall == wid ? old++ : nullptr;
      };
      for (std::size_t p = 0; p < np; ++p) {
        const PlaneWall& wall = planes_[p];
        const WallContact* had = entry_of(static_cast<int>(p));
        const double overlap = ri - (xi - plane_point[p]).dot(wall.normal);
        if (overlap < 0 && !(had && had->history.touching)) {
          if (had) out.push_back(*had);
          continue;
        }
        ContactHistory h = had ? had->history : ContactHistory{};
        Vector3 fo, pt;
        double fn, vt;
        const Vector3 vw = wall.motion.translational_velocity(t);
        if (contact(wall.normal, overlap, vw, Vector3::Zero(), wall.material, h, fo, fn, vt, pt))
          plane_reaction[th * np + p] -= fo;
        if (h.touching) out.push_back({i, static_cast<int>(p), h});
      }
      for (std::size_t c = 0; c < ncyl; ++c) {
        // The radial distance of the centre from the axis: the wall is the nearest point of the
        // surface, on the centre's side (dem/walls.hpp).
        const CylinderWall& wall = cylinders_[c];
        const int wid = static_cast<int>(np + c);
        const WallContact* had = entry_of(wid);
        if (!(xi.z() >= wall.z_lo_m && xi.z() <= wall.z_hi_m)) continue;  // above the rim: no wall
        const double dx = xi.x() - wall.axis_x_m, dy = xi.y() - wall.axis_y_m;
        const double rho = std::sqrt(dx * dx + dy * dy);
        const double gap = wall.radius_m - rho;  // > 0 inside
        const double overlap = ri - std::abs(gap);
        if (overlap < 0 && !(had && had->history.touching)) {
          if (had) out.push_back(*had);
          continue;
        }
        ContactHistory h = had ? had->history : ContactHistory{};
        // On the axis: no normal (and no wall within reach of a sphere that fits).
        if (!(rho > 0)) continue;
        const double sign = gap >= 0 ? -1.0 : 1.0;  // normal from the wall to the centre
        const Vector3 normal(sign * dx / rho, sign * dy / rho, 0.0);
        Vector3 fo, pt;
        double fn, vt;
        if (contact(normal, overlap, Vector3::Zero(), Vector3::Zero(), wall.material, h, fo, fn, vt,
                    pt)) {
          ws.cylinder_force[th * ncyl + c] -= fo;
          const Vector3 arm(pt.x() - wall.axis_x_m, pt.y() - wall.axis_y_m, pt.z());
          ws.cylinder_torque[th * ncyl + c] += arm.cross(-fo);
        }
        if (h.touching) out.push_back({i, wid, h});
      }
      while (old != old_end && old->sphere == i) ++old;  // (none: every wall was visited)
      if (nmesh == 0) continue;
      auto& mine = mesh_history_[i];
      fresh.clear();
      for (std::size_t m = 0; m < nmesh; ++m) {
        const MeshWall& mw = meshes_[m];
        const MeshFrame& fr = frames[m];
        const Vector3 x_ref = fr.r.transpose() * (xi - fr.p_world) + fr.p_ref;
        auto [b, e] = mw.candidates(x_ref);
        if (b == e) continue;
#ifdef AUGER_DEM_MESH_CONTACT
        resolve_mesh_contacts(x_ref, ri, max_wall_range_m_, b, e, mw.mesh, points);
        for (const auto& cp : points) {
          // Carry history: same triangle, else the nearest previous contact on this mesh (a
          // sphere rolling over a shared edge keeps its tangential spring).
          MeshContact mc{static_cast<int>(m), cp.triangle,     cp.point, ContactHistory{},
                         Vector3::Zero(),     Vector3::Zero(), 0.0,      0.0};
          int best = -1;
          double best_d2 = ri * ri;
          for (std::size_t q = 0; q < mine.size(); ++q) {
            if (mine[q].mesh != static_cast<int>(m)) continue;
            if (mine[q].triangle == cp.triangle) {
              best = static_cast<int>(q);
              break;
            }
            const double d2 = (mine[q].point_ref - cp.point).squaredNorm();
            if (d2 < best_d2) best_d2 = d2, best = static_cast<int>(q);
          }
          if (best >= 0) mc.history = mine[best].history;
          if (!mc.history.touching && cp.overlap_m < 0) continue;
          const Vector3 normal = fr.r * cp.normal;
          const Vector3 c_world = xi - (ri - 0.5 * cp.overlap_m) * normal;
          const Vector3 vw = mw.motion.velocity_at(c_world, t);
          if (contact(normal, cp.overlap_m, vw, mw.motion.angular_velocity(t), mw.material,
                      mc.history, mc.force_on_sphere, mc.normal_force_n, mc.sliding_speed_m_s,
                      mc.point_world))
            fresh.push_back(mc);
        }
#else
        (void)b;
        throw RunError("dem: mesh walls need dem/mesh_contact.hpp (sphere-triangle contact)");
#endif
      }
      mine.swap(fresh);  // fresh keeps the old list's storage for the next sphere
    }
  }
}

void Simulation::wall_finish(WallStep& ws) {
  const int n = static_cast<int>(s_.size());
  const std::size_t np = planes_.size(), nmesh = meshes_.size();
  const double dt = settings_.time_step_s;
  const auto& frames = ws.frames;
  for (std::size_t p = 0; p < np; ++p) {
    Vector3 f = Vector3::Zero();
    for (int u = 0; u < ws.nthreads; ++u) f += ws.plane_reaction[u * np + p];
    planes_[p].force_n = f;
  }
  const std::size_t ncyl = cylinders_.size();
  for (std::size_t c = 0; c < ncyl; ++c) {
    Vector3 f = Vector3::Zero(), m = Vector3::Zero();
    for (int u = 0; u < ws.nthreads; ++u) {
      f += ws.cylinder_force[u * ncyl + c];
      m += ws.cylinder_torque[u * ncyl + c];
    }
    cylinders_[c].force_n = f;
    cylinders_[c].torque_nm = m;
  }
  if (np + ncyl > 0) {
    // The threads' ranges are ascending and each visited its spheres in order: the buffers in
    // thread order are sorted by sphere, then wall.
    wall_contacts_.clear();
    for (std::size_t u = 0; u < wall_contacts_out_.size(); ++u)
      wall_contacts_.insert(wall_contacts_.end(), wall_contacts_out_[u].begin(),
                            wall_contacts_out_[u].end());
  }
  if (nmesh == 0) return;
  // Serial pass in sphere order: reactions, per-triangle loads and Archard wear.
  for (auto& mw : meshes_) {
    mw.force_n.setZero();
    mw.torque_nm.setZero();
    std::fill(mw.load_n.begin(), mw.load_n.end(), Vector3::Zero());
  }
  for (int i = 0; i < n; ++i) {
    for (const MeshContact& mc : mesh_history_[i]) {
      MeshWall& mw = meshes_[mc.mesh];
      const Vector3 reaction = -mc.force_on_sphere;
      mw.force_n += reaction;
      mw.torque_nm += (mc.point_world - frames[mc.mesh].p_world).cross(reaction);
      const double fn = std::max(0.0, mc.normal_force_n);
      const Vector3 n_world = (s_.x[i] - mc.point_world).normalized();
      const double ft = (reaction - reaction.dot(n_world) * n_world).norm();
      mw.load_n[mc.triangle] += reaction;
      mw.normal_impulse_ns[mc.triangle] += fn * dt;
      mw.tangential_impulse_ns[mc.triangle] += ft * dt;
      mw.sliding_distance_m[mc.triangle] += mc.sliding_speed_m_s * dt;
      // Archard: dQ = W F_n |v_t| Δt (PHYSICS.md).
      mw.wear_volume_m3[mc.triangle] +=
          settings_.wear_coefficient_1_pa * fn * mc.sliding_speed_m_s * dt;
    }
  }
}

void Simulation::compute_forces() {
  pair_forces(false);
  wall_forces();
  const int n = static_cast<int>(s_.size());
  const Vector3 g = settings_.gravity_m_s2;
#pragma omp parallel for schedule(static) if (n >= kMinParallelSpheres)
  for (int i = 0; i < n; ++i)
    if (s_.clump[i] < 0) s_.f[i] += s_.mass[i] * g;
  if (c_.size() == 0) return;
  // Gather member forces; torques about the clump COM (sphere-centre torque plus lever arm).
  for_each_clump([&](int c, const int* member, const int* end) {
    Vector3 f = c_.mass[c] * g, t = Vector3::Zero();
    for (; member != end; ++member) {
      const int i = *member;
      f += s_.f[i];
      t += s_.torque[i] + (s_.x[i] - c_.x[c]).cross(s_.f[i]);
    }
    c_.f[c] = f;
    c_.torque[c] = t;
  });
}

// ------------------------------------------------------------------ parallel bonds
void Simulation::set_bond_parameters(const BondParameters& p) {
  auto bad = [](double v) { return !(v > 0) || !std::isfinite(v); };
  if (bad(p.normal_stiffness_pa_m) || bad(p.shear_stiffness_pa_m) || bad(p.radius_multiplier) ||
      bad(p.tensile_strength_pa) || bad(p.shear_strength_pa) || !(p.damping_ratio >= 0) ||
      !std::isfinite(p.damping_ratio))
    throw InputError(
        fmt::format("dem: bond parameters k̄n {} Pa/m, k̄s {} Pa/m, λ̄ {}, σ̄c {} Pa, τ̄c {} Pa, ζ {}: "
                    "expected positive stiffnesses, multiplier and strengths and ζ ≥ 0",
                    p.normal_stiffness_pa_m, p.shear_stiffness_pa_m, p.radius_multiplier,
                    p.tensile_strength_pa, p.shear_strength_pa, p.damping_ratio));
  bond_params_ = p;
  bond_params_set_ = true;
}

void Simulation::set_time_step(double dt_s) {
  if (!(dt_s > 0) || !std::isfinite(dt_s))
    throw InputError(fmt::format("dem: time step {} s: expected > 0", dt_s));
  settings_.time_step_s = dt_s;
}

namespace {
/// Slot of every sphere id (ids are the insertion indices 0..n-1, permuted by the re-sorts).
std::vector<int> slots_of_ids(const SphereArrays& s) {
  std::vector<int> slot(s.size(), -1);
  for (std::size_t k = 0; k < s.size(); ++k)
    slot[static_cast<std::size_t>(s.id[k])] = static_cast<int>(k);
  return slot;
}
}  // namespace

std::size_t Simulation::form_bonds(double max_gap_ratio,
                                   const std::function<bool(int, int)>& accept) {
  if (!bond_params_set_)
    throw InputError("dem: form_bonds needs the bond parameters (set_bond_parameters)");
  if (!std::isfinite(max_gap_ratio))
    throw InputError(
        fmt::format("dem: bond formation gap ratio {}: expected a finite number", max_gap_ratio));
  const int n = static_cast<int>(s_.size());
  if (n < 2) return 0;
  double r_max = 0;
  for (double r : s_.radius) r_max = std::max(r_max, r);
  // Every pair with a gap up to max_gap_ratio · min(R) lies within r_i + r_j + extra.
  const double extra = std::max(0.0, max_gap_ratio) * r_max * (1 + 1e-9) + 1e-12;
  CellGrid grid;
  grid.build(s_.x, 2 * r_max + extra);
  NeighborList near;
  near.build(s_, grid, extra);
  std::vector<std::pair<std::int64_t, std::int64_t>> have;
  have.reserve(bonds_.size());
  for (const Bond& b : bonds_)
    have.emplace_back(b.id_i, b.id_j);  // bonds_ is sorted by (id_i, id_j)
  std::vector<Bond> fresh;
  for (int a = 0; a < n; ++a) {
    for (int k = near.offsets[a]; k < near.offsets[a + 1]; ++k) {
      int i = a, j = near.partner[k];
      if (s_.id[i] > s_.id[j]) std::swap(i, j);  // the bond's side i is the lower id
      const Vector3 d = s_.x[i] - s_.x[j];
      const double dist = d.norm();
      const double gap = dist - s_.radius[i] - s_.radius[j];
      if (!bond_forms(gap, s_.radius[i], s_.radius[j], max_gap_ratio)) continue;
      if (accept && !accept(i, j)) continue;
      const std::pair<std::int64_t, std::int64_t> key{s_.id[i], s_.id[j]};
      if (std::binary_search(have.begin(), have.end(), key))
        continue;  // broken bonds never re-form
      Bond b;
      b.id_i = key.first;
      b.id_j = key.second;
      const double li = s_.radius[i] + 0.5 * gap;  // to the middle of the gap (or overlap)
      b.formed_z_m = (s_.x[i] - li * d / dist).z();
      fresh.push_back(b);
    }
  }
  const std::size_t added = fresh.size();
  bonds_.insert(bonds_.end(), fresh.begin(), fresh.end());
  std::sort(bonds_.begin(), bonds_.end(), [](const Bond& p, const Bond& q) {
    return p.id_i != q.id_i ? p.id_i < q.id_i : p.id_j < q.id_j;
  });
  bond_index_valid_ = false;
  return added;
}

void Simulation::ensure_bond_index() {
  if (bond_index_valid_) return;
  const std::vector<int> slot = slots_of_ids(s_);
  const std::size_t nb = bonds_.size(), n = s_.size();
  bond_slots_.resize(nb);
  bond_of_slot_start_.assign(n + 1, 0);
  for (std::size_t b = 0; b < nb; ++b) {
    bond_slots_[b] = {slot[static_cast<std::size_t>(bonds_[b].id_i)],
                      slot[static_cast<std::size_t>(bonds_[b].id_j)]};
    if (!bonds_[b].state.intact) continue;
    ++bond_of_slot_start_[static_cast<std::size_t>(bond_slots_[b].i) + 1];
    ++bond_of_slot_start_[static_cast<std::size_t>(bond_slots_[b].j) + 1];
  }
  for (std::size_t k = 0; k < n; ++k) bond_of_slot_start_[k + 1] += bond_of_slot_start_[k];
  bond_of_slot_.resize(static_cast<std::size_t>(bond_of_slot_start_[n]));
  std::vector<int> fill(bond_of_slot_start_.begin(), bond_of_slot_start_.end() - 1);
  for (std::size_t b = 0; b < nb; ++b) {  // in bond order: each sphere adds its loads in that order
    if (!bonds_[b].state.intact) continue;
    bond_of_slot_[static_cast<std::size_t>(fill[static_cast<std::size_t>(bond_slots_[b].i)]++)] =
        static_cast<int>(2 * b);
    bond_of_slot_[static_cast<std::size_t>(fill[static_cast<std::size_t>(bond_slots_[b].j)]++)] =
        static_cast<int>(2 * b + 1);
  }
  bond_index_valid_ = true;
}

void Simulation::update_bonds(double dt) {
  const int nb = static_cast<int>(bonds_.size());
  bond_load_.resize(bonds_.size());
  const BondParameters& p = bond_params_;
  const std::int64_t this_step = step_ + 1;  // the step whose forces these are
#pragma omp parallel for schedule(static) if (nb >= kMinParallelSpheres)
  for (int b = 0; b < nb; ++b) {
    Bond& bond = bonds_[static_cast<std::size_t>(b)];
    BondLoadOut& out = bond_load_[static_cast<std::size_t>(b)];
    out = {Vector3::Zero(), Vector3::Zero(), Vector3::Zero()};
    if (!bond.state.intact) continue;
    const int i = bond_slots_[static_cast<std::size_t>(b)].i,
              j = bond_slots_[static_cast<std::size_t>(b)].j;
    const Vector3 d = s_.x[i] - s_.x[j];
    const double dist = d.norm();
    const double overlap = s_.radius[i] + s_.radius[j] - dist;
    BondKinematics k;
    k.n = d / dist;
    // The bond point as the contact point of the pair law: the middle of the overlap (or gap).
    k.lever_i_m = s_.radius[i] - 0.5 * overlap;
    k.lever_j_m = s_.radius[j] - 0.5 * overlap;
    k.v_rel = (s_.v[i] + s_.omega[i].cross(-k.lever_i_m * k.n)) -
              (s_.v[j] + s_.omega[j].cross(k.lever_j_m * k.n));
    k.omega_i = s_.omega[i];
    k.omega_j = s_.omega[j];
    k.mass_star_kg = s_.mass[i] * s_.mass[j] / (s_.mass[i] + s_.mass[j]);
    const BondSection x = BondSection::of(p, s_.radius[i], s_.radius[j]);
    const BondLoad l = update_bond(bond.state, p, x, k, dt);
    bond.stress_ratio = std::max(l.tensile_stress_pa / p.tensile_strength_pa,
                                 l.shear_stress_pa / p.shear_strength_pa);
    if (l.broke) {
      bond.broken_step = this_step;
      continue;
    }
    out = {l.force_on_i, l.torque_on_i, l.torque_on_j};
  }
}

void Simulation::add_bond_loads(int lo, int hi) {
  const int* start = bond_of_slot_start_.data();
  const int* entry = bond_of_slot_.data();
  for (int i = lo; i < hi; ++i) {
    for (int e = start[i]; e < start[i + 1]; ++e) {
      const BondLoadOut& l = bond_load_[static_cast<std::size_t>(entry[e] >> 1)];
      if (entry[e] & 1) {
        s_.f[i] -= l.force_on_i;
        s_.torque[i] += l.torque_on_j;
      } else {
        s_.f[i] += l.force_on_i;
        s_.torque[i] += l.torque_on_i;
      }
    }
  }
}

std::size_t Simulation::intact_bonds() const {
  std::size_t n = 0;
  for (const Bond& b : bonds_) n += b.state.intact ? 1 : 0;
  return n;
}

std::vector<int> Simulation::intact_bond_counts() const {
  std::vector<int> count(s_.size(), 0);
  if (bonds_.empty()) return count;
  const std::vector<int> slot = slots_of_ids(s_);
  for (const Bond& b : bonds_)
    if (b.state.intact) {
      ++count[static_cast<std::size_t>(slot[static_cast<std::size_t>(b.id_i)])];
      ++count[static_cast<std::size_t>(slot[static_cast<std::size_t>(b.id_j)])];
    }
  return count;
}

std::vector<double> Simulation::bond_stress_ratios() const {
  std::vector<double> ratio(s_.size(), 0.0);
  if (bonds_.empty()) return ratio;
  const std::vector<int> slot = slots_of_ids(s_);
  for (const Bond& b : bonds_)
    if (b.state.intact)
      for (const std::int64_t id : {b.id_i, b.id_j}) {
        double& r = ratio[static_cast<std::size_t>(slot[static_cast<std::size_t>(id)])];
        r = std::max(r, b.stress_ratio);
      }
  return ratio;
}

double Simulation::bond_energy_j() const {
  if (bonds_.empty()) return 0;
  const std::vector<int> slot = slots_of_ids(s_);
  double e = 0;
  for (const Bond& b : bonds_)
    if (b.state.intact) {
      const BondSection x = BondSection::of(
          bond_params_, s_.radius[static_cast<std::size_t>(slot[static_cast<std::size_t>(b.id_i)])],
          s_.radius[static_cast<std::size_t>(slot[static_cast<std::size_t>(b.id_j)])]);
      e += bond_strain_energy_j(b.state, bond_params_, x);
    }
  return e;
}

BondStepLimit Simulation::bond_time_step_limit_s(double steps_per_period) const {
  // Linearised about the current configuration, a bond couples the translations u and rotations θ
  // of its two bodies through the relative displacement of the bond point,
  //   Δ = (u_i + θ_i × r_i) − (u_j + θ_j × r_j)   (r: body centre → bond point),
  // with K_c = k̄n A nnᵀ + k̄s A (1 − nnᵀ) on Δ and K_r = k̄s J nnᵀ + k̄n I (1 − nnᵀ) on θ_i − θ_j.
  // Block Gershgorin on M^-1/2 K M^-1/2 (3×3 blocks, spectral norms): the largest eigenvalue is at
  // most the largest row sum over the bodies' translation and rotation rows, where each bond adds
  // ‖K_ii‖/m_i + ‖K_ij‖/√(m_i m_j) terms. ‖K_c‖ = max(k̄n, k̄s) A; ‖K_c [r×]‖ = k̄s A |r| for a free
  // sphere (r ∥ n), at most max(k̄n, k̄s) A |r| for a clump member; ‖K_r‖ = max(k̄s J, k̄n I). A clump
  // body uses its mass, its smallest principal moment and its members' levers to its centre of
  // mass.
  BondStepLimit out;
  out.dt_s = std::numeric_limits<double>::infinity();
  if (bonds_.empty()) return out;
  const std::vector<int> slot = slots_of_ids(s_);
  const std::size_t n = s_.size();
  std::vector<double> row_t(n + c_.size(), 0.0), row_r(n + c_.size(), 0.0);
  std::vector<int> count(n + c_.size(), 0);
  std::vector<std::int64_t> id_of_body(n + c_.size(), -1);
  const BondParameters& p = bond_params_;
  for (const Bond& b : bonds_) {
    if (!b.state.intact) continue;
    const int s[2] = {slot[static_cast<std::size_t>(b.id_i)],
                      slot[static_cast<std::size_t>(b.id_j)]};
    const Vector3 d = s_.x[s[0]] - s_.x[s[1]];
    const double dist = d.norm();
    const double overlap = s_.radius[s[0]] + s_.radius[s[1]] - dist;
    const Vector3 point = s_.x[s[0]] - (s_.radius[s[0]] - 0.5 * overlap) * d / dist;
    const BondSection x = BondSection::of(p, s_.radius[s[0]], s_.radius[s[1]]);
    const double ka = std::max(p.normal_stiffness_pa_m, p.shear_stiffness_pa_m) * x.area_m2;
    const double ks = p.shear_stiffness_pa_m * x.area_m2;
    const double kr =
        std::max(p.shear_stiffness_pa_m * x.polar_m4, p.normal_stiffness_pa_m * x.inertia_m4);
    double m[2], inertia[2], lever[2], c[2];
    std::size_t body[2];
    for (int k = 0; k < 2; ++k) {
      const int q = s[k];
      const int cl = s_.clump[q];
      if (cl < 0) {
        m[k] = s_.mass[q];
        inertia[k] = 1.0 / s_.inv_inertia[q];
        lever[k] = (point - s_.x[q]).norm();
        c[k] = ks;
        body[k] = static_cast<std::size_t>(q);
      } else {
        const std::size_t cc = static_cast<std::size_t>(cl);
        m[k] = c_.mass[cc];
        inertia[k] = c_.inertia[cc].minCoeff();
        lever[k] = (point - c_.x[cc]).norm();
        c[k] = ka;
        body[k] = n + cc;
      }
    }
    for (int k = 0; k < 2; ++k) {
      const int o = 1 - k;
      const double sm = std::sqrt(m[k] * m[o]), si = std::sqrt(inertia[k] * inertia[o]);
      row_t[body[k]] += ka / m[k] + ka / sm + c[k] * lever[k] / std::sqrt(m[k] * inertia[k]) +
                        c[o] * lever[o] / std::sqrt(m[k] * inertia[o]);
      row_r[body[k]] += (c[k] * lever[k] * lever[k] + kr) / inertia[k] +
                        (std::min(c[k], c[o]) * lever[k] * lever[o] + kr) / si +
                        c[k] * lever[k] / std::sqrt(inertia[k] * m[k]) +
                        c[k] * lever[k] / std::sqrt(inertia[k] * m[o]);
      ++count[body[k]];
      id_of_body[body[k]] = k == 0 ? b.id_i : b.id_j;
    }
  }
  double lambda = 0;
  for (std::size_t q = 0; q < row_t.size(); ++q) {
    const double r = std::max(row_t[q], row_r[q]);
    if (r > lambda) {
      lambda = r;
      out.sphere_id = id_of_body[q];
      out.bonds_of_body = count[q];
    }
  }
  if (!(lambda > 0)) return out;
  out.omega_bound_rad_s = std::sqrt(lambda);
  out.dt_s = 2.0 * std::numbers::pi / (out.omega_bound_rad_s * steps_per_period);
  return out;
}

// ------------------------------------------------------------------ integration
void Simulation::first_half() {
  // Velocity Verlet: half kick with the last forces, then drift.
  const double dt = settings_.time_step_s, h = 0.5 * dt;
  const int n = static_cast<int>(s_.size());
#pragma omp parallel for schedule(static) if (n >= kMinParallelSpheres)
  for (int i = 0; i < n; ++i) {
    if (s_.clump[i] >= 0) continue;
    s_.v[i] += (h / s_.mass[i]) * s_.f[i];
    s_.omega[i] += (h * s_.inv_inertia[i]) * s_.torque[i];
    s_.x[i] += dt * s_.v[i];
  }
  if (c_.size() == 0) return;
  // Each clump, then its members, with ω computed once per clump.
  for_each_clump([&](int c, const int* member, const int* end) {
    c_.v[c] += (h / c_.mass[c]) * c_.f[c];
    c_.angular_momentum[c] += h * c_.torque[c];
    c_.x[c] += dt * c_.v[c];
    rotate_free(c_.q[c], c_.angular_momentum[c], c_.inertia[c], dt);
    const Vector3 w = c_.omega(c);
    for (; member != end; ++member) {
      const int i = *member;
      const Vector3 arm = c_.q[c] * s_.body_offset[i];
      s_.x[i] = c_.x[c] + arm;
      s_.v[i] = c_.v[c] + w.cross(arm);
      s_.omega[i] = w;
    }
  });
}

void Simulation::second_half() {
  const double h = 0.5 * settings_.time_step_s;
  const int n = static_cast<int>(s_.size());
#pragma omp parallel for schedule(static) if (n >= kMinParallelSpheres)
  for (int i = 0; i < n; ++i) {
    if (s_.clump[i] >= 0) continue;
    s_.v[i] += (h / s_.mass[i]) * s_.f[i];
    s_.omega[i] += (h * s_.inv_inertia[i]) * s_.torque[i];
  }
  if (c_.size() == 0) return;
  for_each_clump([&](int c, const int* member, const int* end) {
    c_.v[c] += (h / c_.mass[c]) * c_.f[c];
    c_.angular_momentum[c] += h * c_.torque[c];
    const Vector3 w = c_.omega(c);
    for (; member != end; ++member) {
      const int i = *member;
      const Vector3 arm = c_.q[c] * s_.body_offset[i];
      s_.v[i] = c_.v[c] + w.cross(arm);
      s_.omega[i] = w;
    }
  });
}

void Simulation::guard() const {
  const int n = static_cast<int>(s_.size());
  const Vector3 lo = settings_.domain_lo_m, hi = settings_.domain_hi_m;
  const double vmax2 = settings_.max_speed_m_s * settings_.max_speed_m_s;
  int bad = n;
#pragma omp parallel for schedule(static) reduction(min : bad) if (n >= kMinParallelSpheres)
  for (int i = 0; i < n; ++i) {
    const Vector3& x = s_.x[i];
    const double v2 = s_.v[i].squaredNorm();
    const bool ok = x.allFinite() && std::isfinite(v2) && s_.omega[i].allFinite() &&
                    (x.array() >= lo.array()).all() && (x.array() <= hi.array()).all() &&
                    v2 <= vmax2;
    if (!ok && i < bad) bad = i;
  }
  if (bad == n) return;
  const int i = bad;
  const Vector3& x = s_.x[i];
  const std::string where =
      fmt::format("step {} (t = {:.6g} s), sphere {} at ({:.6g}, {:.6g}, {:.6g}) m", step_, time_s_,
                  s_.id[i], x.x(), x.y(), x.z());
  if (!x.allFinite() || !s_.v[i].allFinite() || !s_.omega[i].allFinite())
    throw RunError(where + ": position or velocity is not finite (NaN/inf); reduce the time step");
  if (!((x.array() >= lo.array()).all() && (x.array() <= hi.array()).all()))
    throw RunError(
        where +
        fmt::format(": left the domain [({:.6g}, {:.6g}, {:.6g}), ({:.6g}, {:.6g}, {:.6g})] m",
                    lo.x(), lo.y(), lo.z(), hi.x(), hi.y(), hi.z()));
  const double speed = s_.v[i].norm();
  throw RunError(
      where + fmt::format(": speed {:.6g} m/s exceeds dem.max_speed_m_s = {:.6g} (kinetic energy "
                          "blow-up {:.3g} J; reduce the time step)",
                          speed, settings_.max_speed_m_s, 0.5 * s_.mass[i] * speed * speed));
}

// ------------------------------------------------------------------ factory
void Simulation::insert_from_factory() {
  if (!has_factory_ || inserted_ >= factory_.count || time_s_ < factory_.start_s) return;
  const auto due = std::min<std::int64_t>(
      factory_.count,
      static_cast<std::int64_t>(std::floor(factory_.rate_per_s * (time_s_ - factory_.start_s))) +
          1);
  std::uniform_real_distribution<double> u01(0.0, 1.0);
  while (inserted_ < due) {
    const double r =
        factory_.radius_min_m + (factory_.radius_max_m - factory_.radius_min_m) * u01(rng_);
    int tpl = -1;
    if (!factory_.templates.empty()) {
      std::discrete_distribution<int> pick(factory_.template_weights.begin(),
                                           factory_.template_weights.end());
      tpl = factory_.templates[pick(rng_)];
    }
    // The body's spheres relative to its centre (a clump template is scaled so that its first
    // sphere has radius r).
    std::vector<Vector3> offs{Vector3::Zero()};
    std::vector<double> radii{r};
    Eigen::Quaterniond q = Eigen::Quaterniond::Identity();
    double scale = 1;
    ClumpTemplate scaled;
    if (tpl >= 0) {
      const auto& base = templates_[tpl];
      scale = r / base.radii[0];
      // Uniform random rotation (Shoemake 1992).
      const double u1 = u01(rng_), u2 = u01(rng_), u3 = u01(rng_);
      q = Eigen::Quaterniond(std::sqrt(u1) * std::cos(2 * std::numbers::pi * u3),
                             std::sqrt(1 - u1) * std::sin(2 * std::numbers::pi * u2),
                             std::sqrt(1 - u1) * std::cos(2 * std::numbers::pi * u2),
                             std::sqrt(u1) * std::sin(2 * std::numbers::pi * u3));
      const auto& props = template_props_[tpl];
      offs.clear();
      radii.clear();
      for (std::size_t k = 0; k < base.centres.size(); ++k) {
        offs.push_back(q * (scale * props.body_offsets[k]));
        radii.push_back(scale * base.radii[k]);
      }
    }
    bool placed = false;
    for (int attempt = 0; attempt < factory_.max_attempts_per_body && !placed; ++attempt) {
      Vector3 p;
      double bound = 0;
      for (std::size_t k = 0; k < offs.size(); ++k)
        bound = std::max(bound, offs[k].norm() + radii[k]);
      if (factory_.region == FactorySettings::Region::box) {
        const Vector3 lo = factory_.box_lo_m + Vector3::Constant(bound);
        const Vector3 hi = factory_.box_hi_m - Vector3::Constant(bound);
        if ((hi.array() < lo.array()).any())
          throw InputError("dem: factory box smaller than a particle");
        p = lo + (hi - lo).cwiseProduct(Vector3(u01(rng_), u01(rng_), u01(rng_)));
      } else {
        const double rr = factory_.cylinder_radius_m - bound;
        const double h = factory_.cylinder_height_m - 2 * bound;
        if (rr <= 0 || h <= 0) throw InputError("dem: factory cylinder smaller than a particle");
        const double rho = rr * std::sqrt(u01(rng_)), phi = 2 * std::numbers::pi * u01(rng_);
        p = factory_.cylinder_centre_m +
            Vector3(rho * std::cos(phi), rho * std::sin(phi), bound + h * u01(rng_));
      }
      bool free = true;
      for (std::size_t i = 0; i < s_.size() && free; ++i) {
        const double reach = bound + s_.radius[i];
        if ((s_.x[i] - p).squaredNorm() >= reach * reach) continue;  // quick reject
        for (std::size_t k = 0; k < offs.size() && free; ++k) {
          const double rs = radii[k] + s_.radius[i];
          if ((s_.x[i] - (p + offs[k])).squaredNorm() < rs * rs) free = false;
        }
      }
      for (std::size_t w = 0; w < planes_.size() && free; ++w)
        for (std::size_t k = 0; k < offs.size() && free; ++k)
          if ((p + offs[k] - planes_[w].point_m - planes_[w].motion.displacement(time_s_))
                  .dot(planes_[w].normal) < radii[k])
            free = false;
      if (!free) continue;
      if (tpl < 0) {
        add_sphere(p, r, factory_.material, factory_.velocity_m_s);
      } else {
        scaled = templates_[tpl];
        for (auto& c : scaled.centres) c *= scale;
        for (auto& rad : scaled.radii) rad *= scale;
        // Scaled copies of a template share one cached entry per distinct scale.
        int id = -1;
        for (std::size_t k = 0; k < templates_.size(); ++k)
          if (templates_[k].name == scaled.name + fmt::format("@{:.9g}", scale))
            id = static_cast<int>(k);
        if (id < 0) {
          scaled.name += fmt::format("@{:.9g}", scale);
          id = add_clump_template(scaled);
        }
        add_clump(id, p, q, factory_.material, factory_.velocity_m_s);
      }
      placed = true;
    }
    ++inserted_;  // a body that found no free place is skipped (counted, so the rate holds)
  }
}

// ------------------------------------------------------------------ stepping
void Simulation::step() {
  if (step_ == 0 && !list_valid_) {
    ensure_neighbors();
    first_evaluation_ =
        true;  // forces of the initial state: bonds give their loads, do not advance
    compute_forces();
    first_evaluation_ = false;
  }
  insert_from_factory();
  if (c_.size() == 0) {
    // Free spheres only: two parallel regions per step (drift + check, forces + kick).
    if (first_half_fused()) rebuild(step_ - last_sort_step_ >= settings_.sort_interval_steps);
    time_s_ += settings_.time_step_s;
    const bool bad = pair_forces(true);
    ++step_;
    if (bad) guard();  // names the first bad sphere
  } else {
    first_half();
    ensure_neighbors();
    time_s_ += settings_.time_step_s;
    compute_forces();
    second_half();
    ++step_;
    guard();
  }
  for (auto& h : hooks_) h(*this);
}

void Simulation::run(std::int64_t steps) {
  for (std::int64_t k = 0; k < steps; ++k) step();
}

// ------------------------------------------------------------------ diagnostics
SystemEnergy Simulation::energy() const {
  SystemEnergy e;
  for (std::size_t i = 0; i < s_.size(); ++i) {
    if (s_.clump[i] >= 0) continue;
    const double m = s_.mass[i];
    e.translational_j += 0.5 * m * s_.v[i].squaredNorm();
    e.rotational_j += 0.5 * s_.omega[i].squaredNorm() / s_.inv_inertia[i];
    e.potential_j -= m * settings_.gravity_m_s2.dot(s_.x[i]);
    e.momentum += m * s_.v[i];
    e.angular_momentum += m * s_.x[i].cross(s_.v[i]) + s_.omega[i] / s_.inv_inertia[i];
  }
  for (std::size_t c = 0; c < c_.size(); ++c) {
    const double m = c_.mass[c];
    e.translational_j += 0.5 * m * c_.v[c].squaredNorm();
    e.rotational_j += 0.5 * c_.angular_momentum[c].dot(c_.omega(c));
    e.potential_j -= m * settings_.gravity_m_s2.dot(c_.x[c]);
    e.momentum += m * c_.v[c];
    e.angular_momentum += m * c_.x[c].cross(c_.v[c]) + c_.angular_momentum[c];
  }
  return e;
}

std::vector<int> Simulation::contact_counts() const {
  std::vector<int> count(s_.size(), 0);
  for (std::size_t i = 0; i + 1 < list_.offsets.size(); ++i)
    for (int k = list_.offsets[i]; k < list_.offsets[i + 1]; ++k)
      if (list_.touching[k]) ++count[i], ++count[list_.partner[k]];
  for (const WallContact& e : wall_contacts_) count[e.sphere] += e.history.touching;
  for (std::size_t i = 0; i < s_.size() && i < mesh_history_.size(); ++i)
    count[i] += static_cast<int>(mesh_history_[i].size());
  return count;
}

double Simulation::mean_contacts() const {
  const auto c = contact_counts();
  if (c.empty()) return 0;
  double s = 0;
  for (int k : c) s += k;
  return s / static_cast<double>(c.size());
}

double Simulation::bytes_per_sphere() const {
  const double n = std::max<double>(1.0, static_cast<double>(s_.size()));
  // Wall contacts: the entries held (the step's and the per-thread buffers) and the mesh lists'
  // headers and contents.
  double walls = static_cast<double>(wall_contacts_.capacity());
  for (const auto& b : wall_contacts_out_) walls += static_cast<double>(b.capacity());
  walls *= sizeof(WallContact);
  for (const auto& l : mesh_history_)
    walls += static_cast<double>(l.capacity() * sizeof(MeshContact));
  double spill = 0;  // the pair loop's per-thread spill windows
  for (std::size_t t = 0; t < thread_f_.size(); ++t)
    spill +=
        static_cast<double>((thread_f_[t].capacity() + thread_t_[t].capacity()) * sizeof(Vector3));
  return SphereArrays::bytes_per_sphere() + list_.bytes_per_sphere() + sizeof(Vector3) /* x_ref */ +
         sizeof(std::vector<MeshContact>) + (walls + spill) / n;
}

std::vector<ContactHistory> Simulation::dense_wall_history(bool cylinders) const {
  const std::size_t np = planes_.size(), nw = cylinders ? cylinders_.size() : np;
  std::vector<ContactHistory> h(s_.size() * nw);
  for (const WallContact& e : wall_contacts_) {
    const bool is_cylinder = e.wall >= static_cast<int>(np);
    if (is_cylinder != cylinders) continue;
    h[static_cast<std::size_t>(e.sphere) * nw + static_cast<std::size_t>(e.wall) -
      (cylinders ? np : 0)] = e.history;
  }
  return h;
}

void Simulation::set_wall_history(const std::vector<ContactHistory>& planes,
                                  const std::vector<ContactHistory>& cylinders) {
  // Every entry that differs from a fresh history, in sphere, then wall order.
  const std::size_t np = planes_.size(), nc = cylinders_.size(), n = s_.size();
  const ContactHistory fresh{};
  auto differs = [&](const ContactHistory& h) { return std::memcmp(&h, &fresh, sizeof h) != 0; };
  wall_contacts_.clear();
  for (std::size_t i = 0; i < n; ++i) {
    for (std::size_t p = 0; p < np; ++p)
      if (differs(planes[i * np + p]))
        wall_contacts_.push_back({static_cast<int>(i), static_cast<int>(p), planes[i * np + p]});
    for (std::size_t c = 0; c < nc; ++c)
      if (differs(cylinders[i * nc + c]))
        wall_contacts_.push_back(
            {static_cast<int>(i), static_cast<int>(np + c), cylinders[i * nc + c]});
  }
}

// ------------------------------------------------------------------ checkpoint
namespace {
// 03: checksum, ContactHistory::roll_rad; 04: cylinder walls (their history and reactions);
// 05: parallel bonds (ids, state, formation height, last stress ratio, step broken)
constexpr char kCheckpointMagic[8] = {'A', 'U', 'G', 'D', 'E', 'M', '0', '5'};

// Every byte after the magic goes into an FNV-1a hash, stored as the file's last 8 bytes: a
// changed, truncated or foreign file is refused instead of restoring a corrupt state.
struct Writer {
  std::ostream& os;
  std::uint64_t hash = kFnv1a64Basis;
  void raw(const char* p, std::size_t n) {
    hash = fnv1a64_update(hash, p, n);
    os.write(p, static_cast<std::streamsize>(n));
  }
  template <class T>
  void pod(const T& v) {
    raw(reinterpret_cast<const char*>(&v), sizeof(T));
  }
  template <class T>
  void vec(const std::vector<T>& v) {
    pod<std::uint64_t>(v.size());
    if (!v.empty()) raw(reinterpret_cast<const char*>(v.data()), v.size() * sizeof(T));
  }
  void str(const std::string& s) {
    pod<std::uint64_t>(s.size());
    raw(s.data(), s.size());
  }
  void finish() { os.write(reinterpret_cast<const char*>(&hash), sizeof hash); }
};

struct Reader {
  std::istream& is;
  std::string file;
  std::uint64_t remaining = 0;  // bytes left before the stored hash
  std::uint64_t hash = kFnv1a64Basis;
  void raw(char* p, std::uint64_t n) {
    if (n > remaining)
      throw InputError(file + ": checkpoint is truncated or corrupt (a size beyond the file)");
    is.read(p, static_cast<std::streamsize>(n));
    if (!is) throw InputError(file + ": checkpoint is truncated or unreadable");
    remaining -= n;
    hash = fnv1a64_update(hash, p, n);
  }
  template <class T>
  void pod(T& v) {
    raw(reinterpret_cast<char*>(&v), sizeof(T));
  }
  template <class T>
  void vec(std::vector<T>& v) {
    std::uint64_t n = 0;
    pod(n);
    if (n > remaining / sizeof(T)) throw InputError(file + ": checkpoint is corrupt (array size)");
    v.resize(n);
    if (n) raw(reinterpret_cast<char*>(v.data()), n * sizeof(T));
  }
  void str(std::string& s) {
    std::uint64_t n = 0;
    pod(n);
    if (n > remaining) throw InputError(file + ": checkpoint is corrupt (string size)");
    s.resize(n);
    raw(s.data(), n);
  }
  /// The stored hash must match what was read, and nothing may follow it.
  void finish() {
    std::uint64_t stored = 0;
    is.read(reinterpret_cast<char*>(&stored), sizeof stored);
    if (!is || remaining != 0 || stored != hash || is.peek() != std::char_traits<char>::eof())
      throw InputError(file + ": checkpoint is corrupt (its checksum does not match its contents)");
  }
};

template <class S, class Io>
void serialize_spheres(Io& io, S& s) {
  io.vec(s.x);
  io.vec(s.v);
  io.vec(s.omega);
  io.vec(s.f);
  io.vec(s.torque);
  io.vec(s.radius);
  io.vec(s.mass);
  io.vec(s.inv_inertia);
  io.vec(s.material);
  io.vec(s.clump);
  io.vec(s.body_offset);
  io.vec(s.id);
}

/// The bonds column by column (BondState has padding after `intact`: writing the struct would put
/// uninitialised bytes into the file).
struct BondColumns {
  std::vector<std::int64_t> ids, broken;  // ids: id_i, id_j of each bond
  std::vector<Vector3> shear, bend, normal;
  std::vector<double> fn, mt, z, ratio;
  std::vector<std::uint8_t> intact;

  template <class Io>
  void serialize(Io& io) {
    io.vec(ids);
    io.vec(shear);
    io.vec(bend);
    io.vec(normal);
    io.vec(fn);
    io.vec(mt);
    io.vec(intact);
    io.vec(z);
    io.vec(ratio);
    io.vec(broken);
  }
  static BondColumns of(const std::vector<Bond>& bonds) {
    BondColumns c;
    for (const Bond& b : bonds) {
      c.ids.push_back(b.id_i);
      c.ids.push_back(b.id_j);
      c.shear.push_back(b.state.shear_force);
      c.bend.push_back(b.state.bend_moment);
      c.normal.push_back(b.state.normal);
      c.fn.push_back(b.state.normal_force_n);
      c.mt.push_back(b.state.twist_moment_nm);
      c.intact.push_back(b.state.intact ? 1 : 0);
      c.z.push_back(b.formed_z_m);
      c.ratio.push_back(b.stress_ratio);
      c.broken.push_back(b.broken_step);
    }
    return c;
  }
  std::vector<Bond> bonds(const std::string& file) const {
    const std::size_t n = shear.size();
    if (ids.size() != 2 * n || bend.size() != n || normal.size() != n || fn.size() != n ||
        mt.size() != n || intact.size() != n || z.size() != n || ratio.size() != n ||
        broken.size() != n)
      throw InputError(file + ": checkpoint is corrupt (bond arrays of different lengths)");
    std::vector<Bond> out(n);
    for (std::size_t k = 0; k < n; ++k) {
      Bond& b = out[k];
      b.id_i = ids[2 * k];
      b.id_j = ids[2 * k + 1];
      b.state.shear_force = shear[k];
      b.state.bend_moment = bend[k];
      b.state.normal = normal[k];
      b.state.normal_force_n = fn[k];
      b.state.twist_moment_nm = mt[k];
      b.state.intact = intact[k] != 0;
      b.formed_z_m = z[k];
      b.stress_ratio = ratio[k];
      b.broken_step = broken[k];
    }
    return out;
  }
};
}  // namespace

void Simulation::save_checkpoint(const std::filesystem::path& path) const {
  write_atomically(path, [&](const std::filesystem::path& tmp) {
    std::ofstream os(tmp, std::ios::binary);
    if (!os) throw RunError("cannot write checkpoint " + tmp.string());
    Writer w{os};
    os.write(kCheckpointMagic, sizeof kCheckpointMagic);
    w.pod(time_s_);
    w.pod(step_);
    w.pod(static_cast<std::uint64_t>(planes_.size()));
    w.pod(static_cast<std::uint64_t>(meshes_.size()));
    w.pod(static_cast<std::uint64_t>(cylinders_.size()));
    serialize_spheres(w, s_);
    w.vec(c_.x);
    w.vec(c_.v);
    w.vec(c_.q);
    w.vec(c_.angular_momentum);
    w.vec(c_.inertia);
    w.vec(c_.mass);
    w.vec(c_.template_id);
    w.vec(c_.f);
    w.vec(c_.torque);
    // Templates added at run time (scaled factory clumps) are part of the state.
    w.pod(static_cast<std::uint64_t>(templates_.size()));
    for (const auto& t : templates_) {
      w.str(t.name);
      w.vec(t.centres);
      w.vec(t.radii);
    }
    w.vec(list_.offsets);
    w.vec(list_.partner);
    w.vec(list_.history);
    w.vec(x_ref_);
    w.pod(static_cast<std::uint8_t>(list_valid_));
    w.pod(last_sort_step_);
    w.pod(rebuilds_);
    w.pod(max_radius_m_);
    // Plane and cylinder history in the dense layout of the format (a fresh history for every
    // (sphere, wall) without an entry).
    w.vec(dense_wall_history(false));
    w.vec(dense_wall_history(true));
    w.pod(static_cast<std::uint64_t>(mesh_history_.size()));
    for (const auto& l : mesh_history_) w.vec(l);
    for (const auto& m : meshes_) {
      w.vec(m.normal_impulse_ns);
      w.vec(m.tangential_impulse_ns);
      w.vec(m.sliding_distance_m);
      w.vec(m.wear_volume_m3);
      w.vec(m.load_n);
      w.pod(m.force_n);
      w.pod(m.torque_nm);
    }
    for (const auto& p : planes_) w.pod(p.force_n);
    for (const auto& c : cylinders_) {
      w.pod(c.force_n);
      w.pod(c.torque_nm);
    }
    std::ostringstream rng;
    rng << rng_;
    w.str(rng.str());
    w.pod(inserted_);
    BondColumns::of(bonds_).serialize(w);
    w.finish();
    os.flush();
    if (!os) throw RunError("writing checkpoint " + tmp.string() + " failed");
  });
}

void Simulation::load_checkpoint(const std::filesystem::path& path) {
  std::ifstream is(path, std::ios::binary);
  if (!is) throw InputError(path.string() + ": cannot open checkpoint");
  std::error_code size_ec;
  const auto file_bytes = std::filesystem::file_size(path, size_ec);
  char magic[8];
  is.read(magic, sizeof magic);
  if (!is || size_ec || std::memcmp(magic, kCheckpointMagic, 6) != 0 ||
      file_bytes < sizeof magic + 8)
    throw InputError(path.string() + ": not an auger DEM checkpoint");
  if (std::memcmp(magic, kCheckpointMagic, sizeof magic) != 0)
    throw InputError(fmt::format(
        "{}: checkpoint format {}: expected {} (written by another auger version; rerun "
        "from the start)",
        path.string(), std::string(magic + 6, 2), std::string(kCheckpointMagic + 6, 2)));
  Reader r{is, path.string(), file_bytes - sizeof magic - 8};
  r.pod(time_s_);
  r.pod(step_);
  std::uint64_t np = 0, nm = 0, nc = 0;
  r.pod(np);
  r.pod(nm);
  r.pod(nc);
  if (np != planes_.size() || nm != meshes_.size() || nc != cylinders_.size())
    throw InputError(fmt::format(
        "{}: checkpoint has {} planes, {} cylinders and {} meshes, the set-up {}, {} and {}",
        path.string(), np, nc, nm, planes_.size(), cylinders_.size(), meshes_.size()));
  serialize_spheres(r, s_);
  r.vec(c_.x);
  r.vec(c_.v);
  r.vec(c_.q);
  r.vec(c_.angular_momentum);
  r.vec(c_.inertia);
  r.vec(c_.mass);
  r.vec(c_.template_id);
  r.vec(c_.f);
  r.vec(c_.torque);
  std::uint64_t nt = 0;
  r.pod(nt);
  templates_.clear();
  template_props_.clear();
  for (std::uint64_t k = 0; k < nt; ++k) {
    ClumpTemplate t;
    r.str(t.name);
    r.vec(t.centres);
    r.vec(t.radii);
    add_clump_template(t);
  }
  r.vec(list_.offsets);
  r.vec(list_.partner);
  r.vec(list_.history);
  if (list_.history.size() != list_.partner.size())
    throw InputError(path.string() +
                     ": checkpoint is corrupt (neighbour history of the wrong size)");
  list_.sync_touching();
  r.vec(x_ref_);
  std::uint8_t valid = 0;
  r.pod(valid);
  r.pod(last_sort_step_);
  r.pod(rebuilds_);
  r.pod(max_radius_m_);
  std::vector<ContactHistory> plane_history, cylinder_history;
  r.vec(plane_history);
  r.vec(cylinder_history);
  if (plane_history.size() != s_.size() * planes_.size() ||
      cylinder_history.size() != s_.size() * cylinders_.size())
    throw InputError(path.string() + ": checkpoint is corrupt (wall history of the wrong size)");
  set_wall_history(plane_history, cylinder_history);
  std::uint64_t nmh = 0;
  r.pod(nmh);
  if (nmh > r.remaining / sizeof(std::uint64_t))
    throw InputError(path.string() + ": checkpoint is corrupt");
  mesh_history_.assign(nmh, {});
  for (auto& l : mesh_history_) r.vec(l);
  for (auto& m : meshes_) {
    r.vec(m.normal_impulse_ns);
    r.vec(m.tangential_impulse_ns);
    r.vec(m.sliding_distance_m);
    r.vec(m.wear_volume_m3);
    r.vec(m.load_n);
    r.pod(m.force_n);
    r.pod(m.torque_nm);
  }
  for (auto& p : planes_) r.pod(p.force_n);
  for (auto& c : cylinders_) {
    r.pod(c.force_n);
    r.pod(c.torque_nm);
  }
  std::string rng;
  r.str(rng);
  std::istringstream rs(rng);
  rs >> rng_;
  r.pod(inserted_);
  BondColumns columns;
  columns.serialize(r);
  r.finish();
  std::vector<Bond> bonds = columns.bonds(path.string());
  for (const Bond& b : bonds)
    if (b.id_i < 0 || b.id_j <= b.id_i || b.id_j >= static_cast<std::int64_t>(s_.size()))
      throw InputError(fmt::format(
          "{}: checkpoint is corrupt (a bond between sphere ids {} and {} of {} spheres)",
          path.string(), b.id_i, b.id_j, s_.size()));
  if (!bonds.empty()) {  // the bonds find their spheres by id: the ids must be 0..n-1, each once
    std::vector<char> seen(s_.size(), 0);
    for (const std::int64_t id : s_.id) {
      if (id < 0 || id >= static_cast<std::int64_t>(s_.size()) ||
          seen[static_cast<std::size_t>(id)])
        throw InputError(fmt::format("{}: checkpoint is corrupt (sphere id {} of {} spheres)",
                                     path.string(), id, s_.size()));
      seen[static_cast<std::size_t>(id)] = 1;
    }
  }
  bonds_ = std::move(bonds);
  bond_index_valid_ = false;
  update_pair_range();  // recomputes the ranges for the restored largest radius
  list_valid_ = valid != 0;
  clump_index_valid_ = false;
}

void Simulation::write_bed_csv(const std::filesystem::path& path) const {
  std::string text = "x,y,z,radius,clump\n";
  for (std::size_t i = 0; i < s_.size(); ++i)
    text += fmt::format("{:.17g},{:.17g},{:.17g},{:.17g},{}\n", s_.x[i].x(), s_.x[i].y(),
                        s_.x[i].z(), s_.radius[i], s_.clump[i]);
  write_file_atomic(path, text);
}

}  // namespace auger::dem
