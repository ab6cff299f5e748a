// Wall contact of the DEM engine (dem/simulation.hpp): adding planes, cylinders and triangle
// meshes; per step their contacts with the spheres (history per touching pair), the walls'
// reactions and, for meshes, the per-triangle loads and Archard wear; the dense wall history of
// the checkpoint.
#include <fmt/format.h>
#include <omp.h>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <limits>

#include "core/error.hpp"
#include "dem/contact.hpp"
#include "dem/mesh_contact.hpp"
#include "dem/sim_kernels.hpp"
#include "dem/simulation.hpp"

namespace auger::dem {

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
    const MeshWall& mw = meshes_[m];
    const auto& mo = mw.motion;
    WallStep::MeshFrame& fr = w.frames[m];
    fr.r = mo.rotation(t);
    fr.p_ref = mo.axis_point_m;
    fr.p_world = mo.axis_point(t);
    fr.lo = Vector3::Constant(std::numeric_limits<double>::infinity());
    fr.hi = -fr.lo;
    if (mw.gx > 0) {
      const Vector3 size(mw.gx * mw.grid_cell_m, mw.gy * mw.grid_cell_m, mw.gz * mw.grid_cell_m);
      for (int corner = 0; corner < 8; ++corner) {
        const Vector3 c =
            mw.grid_origin + Vector3((corner & 1) ? size.x() : 0.0, (corner & 2) ? size.y() : 0.0,
                                     (corner & 4) ? size.z() : 0.0);
        const Vector3 x = fr.r * (c - fr.p_ref) + fr.p_world;
        fr.lo = fr.lo.cwiseMin(x);
        fr.hi = fr.hi.cwiseMax(x);
      }
      const Vector3 slack = Vector3::Constant(1e-9 + 1e-12 * size.maxCoeff());
      fr.lo -= slack;
      fr.hi += slack;
    }
  }
  w.plane_moving.resize(np);
  w.any_plane_moving = false;
  for (std::size_t p = 0; p < np; ++p) {
    w.plane_moving[p] = planes_[p].motion.moving() ? 1 : 0;
    if (w.plane_moving[p]) w.any_plane_moving = true;
  }
  w.near = update_near_walls() ? near_walls_.data() : nullptr;
}

namespace {
/// Wall w's bit of Simulation::near_walls_ (bit 31 stands for every wall from 31 on).
constexpr std::uint32_t near_wall_bit(int w) { return 1u << std::min(w, 31); }
}  // namespace

bool Simulation::update_near_walls() {
  const int n = static_cast<int>(s_.size());
  if (!list_valid_ || static_cast<int>(x_ref_.size()) != n) return false;
  // What the flags depend on besides x_ref_: every static plane's point and normal, every
  // cylinder, the skin and the wall range. A moving plane is never skipped, so only its being
  // moving counts.
  std::vector<double> key;
  key.reserve(2 + 7 * planes_.size() + 5 * cylinders_.size());
  key.push_back(settings_.skin_m);
  key.push_back(max_wall_range_m_);
  for (const auto& p : planes_) {
    const bool moving = p.motion.moving();
    const Vector3 point = p.point_m + p.motion.displacement(time_s_);
    key.push_back(moving ? 1.0 : 0.0);
    for (int k = 0; k < 3; ++k) key.push_back(moving ? 0.0 : point[k]);
    for (int k = 0; k < 3; ++k) key.push_back(moving ? 0.0 : p.normal[k]);
  }
  for (const auto& c : cylinders_) {
    for (double v : {c.axis_x_m, c.axis_y_m, c.radius_m, c.z_lo_m, c.z_hi_m}) key.push_back(v);
  }
  if (near_valid_ && key == near_walls_key_ && static_cast<int>(near_walls_.size()) == n)
    return true;
  near_walls_key_ = std::move(key);
  near_walls_.assign(n, 0);
  // Reach: half the skin (the most a sphere moves before the next rebuild), the wall range
  // (JKR walls hold beyond touching) and a nanometre for round-off.
  const double reach = 0.5 * settings_.skin_m + max_wall_range_m_ + 1e-9;
  const double t = time_s_;
#pragma omp parallel for schedule(static) if (n >= kMinParallelSpheres)
  for (int i = 0; i < n; ++i) {
    const Vector3 x = x_ref_[i];
    const double lim = s_.radius[i] + reach;
    std::uint32_t near = 0;
    int w = 0;
    for (const auto& p : planes_) {
      // A moving plane is always checked; its bit is left clear.
      if (!p.motion.moving() && (x - (p.point_m + p.motion.displacement(t))).dot(p.normal) <= lim)
        near |= near_wall_bit(w);
      ++w;
    }
    for (const auto& c : cylinders_) {
      const double dx = x.x() - c.axis_x_m, dy = x.y() - c.axis_y_m;
      if (std::abs(c.radius_m - std::sqrt(dx * dx + dy * dy)) <= lim) near |= near_wall_bit(w);
      ++w;
    }
    near_walls_[i] = near;
  }
  near_valid_ = true;
  return true;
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
    std::vector<MeshContactPoint> points;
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
          rc.inv_inertia_i = lever_com < 0 ? s_.inv_inertia[i] : clump_inv_inertia_[s_.clump[i]];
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
      // A sphere that holds no entry is checked against the moving planes and the static walls
      // within its reach (update_near_walls); the others would give nothing. One that holds an
      // entry is checked against every wall.
      const std::uint32_t near =
          ws.near == nullptr || (old != old_end && old->sphere == i) ? ~0u : ws.near[i];
      for (std::size_t p = 0; p < (near == 0 && !ws.any_plane_moving ? 0 : np); ++p) {
        if (!(near & near_wall_bit(static_cast<int>(p))) && !ws.plane_moving[p]) continue;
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
      for (std::size_t c = 0; c < (near == 0 ? 0 : ncyl); ++c) {
        // The radial distance of the centre from the axis: the wall is the nearest point of the
        // surface, on the centre's side (dem/walls.hpp).
        const CylinderWall& wall = cylinders_[c];
        const int wid = static_cast<int>(np + c);
        if (!(near & near_wall_bit(wid))) continue;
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
        if (!((xi.array() >= fr.lo.array()).all() && (xi.array() <= fr.hi.array()).all())) continue;
        const Vector3 x_ref = fr.r.transpose() * (xi - fr.p_world) + fr.p_ref;
        auto [b, e] = mw.candidates(x_ref);
        if (b == e) continue;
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

}  // namespace auger::dem
