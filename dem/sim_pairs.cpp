// Sphere-sphere contact of the DEM engine (dem/simulation.hpp): neighbour list upkeep (rebuild
// on a skin/2 move, re-sort by cell) and the pair loop, the hot kernel: a half list with Newton's
// third law over contiguous per-thread sphere ranges, per-thread spill buffers reduced in thread
// order (bitwise reproducible), fused with walls, gravity, the second half kick and the guard
// check when there are no clumps.
#include <omp.h>

#include <algorithm>
#include <cmath>

#include "dem/contact.hpp"
#include "dem/pair_lanes.hpp"
#include "dem/sim_kernels.hpp"
#include "dem/simulation.hpp"

namespace auger::dem {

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
    member_arm_valid_ = false;
    bond_index_valid_ = false;  // the bonds keep their ids; their slots moved
    last_sort_step_ = step_;
  }
  grid_.build(s_.x, cell);
  list_.build(s_, grid_, extra);
  if (!old.offsets.empty()) list_.carry_history(old, new_index);
  x_ref_ = s_.x;
  near_valid_ = false;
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
  if (static_cast<int>(pair_batches_.size()) != nthreads) pair_batches_.assign(nthreads, {});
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
  const bool lanes = settings_.contact_lanes;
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
  // 1/I of sphere i's body; a clump's as the mean of its principal moments (a scalar
  // approximation, used only by the cdt_limited and sds rolling laws; compute_forces made them).
  const double* clump_inv_i = clump_inv_inertia_.data();
  auto body_inv_inertia = [&](int k) {
    return clump[k] < 0 ? inv_inertia[k] : clump_inv_i[clump[k]];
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
    // The partner's share of a contact: straight into the global arrays when j is this
    // thread's, else into the spill window.
    auto add_to_partner = [&](int j, const Vector3& f, const Vector3& tj) {
      if (j < hi) {
        gf[j] -= f;
        gt[j] += tj;
      } else {
        const std::size_t q = static_cast<std::size_t>(j - hi);
        if (q >= SF.size()) {
          const std::size_t grown = std::max(q + 1, 2 * SF.size());
          SF.resize(grown, Vector3::Zero());
          ST.resize(grown, Vector3::Zero());
        }
        SF[q] -= f;
        ST[q] += tj;
        max_spill = std::max(max_spill, j + 1);
      }
    };
    // A contact by the scalar law (a pair type the lanes do not evaluate, or of another type
    // than the batch's): adds to fi, ti and the partner.
    auto scalar_contact = [&](int i, int k, int j, Vector3& fi, Vector3& ti) {
      const Vector3 xi = x[i];
      const double ri = rad[i];
      const Vector3 d = xi - x[j];
      const double r2 = d.squaredNorm();
      const double rsum = ri + rad[j];
      ContactHistory& h = hist[k];
      const double dist = std::sqrt(r2);
      ContactGeometry g;
      g.n = d * (1.0 / dist);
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
      if (!r.active) return;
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
      add_to_partner(j, r.force_on_i, tj);
    };
    // Rows are taken in batches: the touching pairs of the batch's rows are listed (and those
    // of the batch's pair type gathered into lanes), the lanes evaluated at once, then every
    // contact added in row and list order, so the sums are the scalar loop's, bit for bit.
    PairBatch& B = pair_batches_[t];
    ContactLanes& L = B.lanes;
    constexpr int kCap = ContactLanes::kCapacity;
    constexpr int kBatchFlush = 48;  // contacts per batch (the lanes' working set stays in L1)
    constexpr int kBatchRows = 128;  // rows per batch at most
    // The end of each row's entries, on this thread's stack (a shared vector's size written
    // per row would bounce a cache line between the threads).
    int row_end[kBatchRows];
    double* const lp = L[0];
    // Evaluate the lanes of the batch of rows [row0, row_stop) and add every contact of it, in
    // row and list order (the scalar loop's sums, bit for bit). Everything it needs is passed
    // by value or held in locals: the stores of the history's bool would otherwise make the
    // compiler reload every captured variable after each of them.
    auto flush = [&](int row0, int row_stop, int nl, const PairConstants* batch_pc) {
      if (nl > 0) evaluate_contact_lanes(L, nl, *batch_pc, dt);
      const bool rolling = batch_pc != nullptr && batch_pc->mu_r > 0;
      const int* const bk = B.k.data();
      const int* const bj = B.j.data();
      const int* const bl = B.lane.data();
      const double* const q = lp;
      // Locals, not the captured variables: the history's bool and the touch flags are char
      // stores, which may alias anything reached through a reference, so every captured pointer
      // would be loaded again (through two pointers) after each of them.
      Vector3* const f_all = gf;
      Vector3* const t_all = gt;
      ContactHistory* const hs = hist;
      std::uint8_t* const tc = touch;
      const int own_end = hi;
#define AUGER_LANE_AT(field, l) q[(field)*kCap + (l)]
      int e = 0;
      for (int i = row0; i < row_stop; ++i) {
        Vector3 fi = Vector3::Zero(), ti = Vector3::Zero();
        const int end = row_end[i - row0];
        for (; e < end; ++e) {
          const int k = bk[e], j = bj[e], l = bl[e];
          if (l < 0) {
            scalar_contact(i, k, j, fi, ti);
            continue;
          }
          ContactHistory& h = hs[k];
          h.xi = Vector3(AUGER_LANE_AT(kHxx, l), AUGER_LANE_AT(kHxy, l), AUGER_LANE_AT(kHxz, l));
          h.roll_rad =
              Vector3(AUGER_LANE_AT(kHrx, l), AUGER_LANE_AT(kHry, l), AUGER_LANE_AT(kHrz, l));
          h.contact_radius_m = AUGER_LANE_AT(kHa, l);
          const bool touching = AUGER_LANE_AT(kHt, l) != 0.0;
          h.touching = touching;
          tc[k] = touching;
          if (AUGER_LANE_AT(kAct, l) == 0.0) continue;
          const Vector3 f(AUGER_LANE_AT(kFx, l), AUGER_LANE_AT(kFy, l), AUGER_LANE_AT(kFz, l));
          fi += f;
          ti += Vector3(AUGER_LANE_AT(kTax, l), AUGER_LANE_AT(kTay, l), AUGER_LANE_AT(kTaz, l));
          if (rolling)
            ti += Vector3(AUGER_LANE_AT(kTbx, l), AUGER_LANE_AT(kTby, l), AUGER_LANE_AT(kTbz, l));
          const Vector3 tj(AUGER_LANE_AT(kTjx, l), AUGER_LANE_AT(kTjy, l), AUGER_LANE_AT(kTjz, l));
          if (j < own_end) {
            f_all[j] -= f;
            t_all[j] += tj;
          } else {
            add_to_partner(j, f, tj);  // the spill window
          }
        }
        f_all[i] += fi;
        t_all[i] += ti;
      }
#undef AUGER_LANE_AT
    };
    int row0 = lo, count = 0, nl = 0;
    const PairConstants* batch_pc = nullptr;
    for (int i = lo; i < hi; ++i) {
      const int len = off[i + 1] - off[i];
      if (count > 0 && count + len > kCap) {
        flush(row0, i, nl, batch_pc);
        row0 = i;
        count = nl = 0;
        batch_pc = nullptr;
      }
      if (static_cast<int>(B.k.size()) < count + len) {
        const std::size_t grown = std::max<std::size_t>(count + len, 2 * kCap);
        B.k.resize(grown);
        B.j.resize(grown);
        B.lane.resize(grown);
      }
      int* const bk = B.k.data();
      int* const bj = B.j.data();
      int* const bl = B.lane.data();
      double* const q = lp;
#define AUGER_LANE_PUT(field, value) q[(field)*kCap + l] = (value)
      const Vector3 xi = x[i], vi = v[i], wi = w[i];
      const double ri = rad[i], mi = mass[i];
      const int mi_type = mat[i] * nm;
      const bool clump_i = clump[i] >= 0;
      const double inv_inertia_i = body_inv_inertia(i);  // the rolling laws' 1/I of i's body
      for (int k = off[i]; k < off[i + 1]; ++k) {
        const int j = partner[k];
        const Vector3 d = xi - x[j];
        const double r2 = d.squaredNorm();
        const double rsum = ri + rad[j];
        if (!touch[k] && r2 >= rsum * rsum) continue;  // apart and never touched: no force
        bk[count] = k;
        bj[count] = j;
        const PairConstants& pc = pcs[mi_type + mat[j]];
        // Not in the lanes: another pair type than the batch's, a law they do not have, or the
        // lanes full (a row longer than a batch).
        if (!lanes || !lanes_evaluate(pc) || (batch_pc != nullptr && batch_pc != &pc) ||
            nl == kCap) {
          bl[count++] = -1;
          continue;
        }
        batch_pc = &pc;
        const int l = nl++;
        bl[count++] = l;
        AUGER_LANE_PUT(kDx, d.x());
        AUGER_LANE_PUT(kDy, d.y());
        AUGER_LANE_PUT(kDz, d.z());
        AUGER_LANE_PUT(kR2, r2);
        AUGER_LANE_PUT(kRi, ri);
        AUGER_LANE_PUT(kRj, rad[j]);
        AUGER_LANE_PUT(kMi, mi);
        AUGER_LANE_PUT(kMj, mass[j]);
        AUGER_LANE_PUT(kVix, vi.x());
        AUGER_LANE_PUT(kViy, vi.y());
        AUGER_LANE_PUT(kViz, vi.z());
        const Vector3 vj = v[j], wj = w[j];
        AUGER_LANE_PUT(kVjx, vj.x());
        AUGER_LANE_PUT(kVjy, vj.y());
        AUGER_LANE_PUT(kVjz, vj.z());
        AUGER_LANE_PUT(kWix, wi.x());
        AUGER_LANE_PUT(kWiy, wi.y());
        AUGER_LANE_PUT(kWiz, wi.z());
        AUGER_LANE_PUT(kWjx, wj.x());
        AUGER_LANE_PUT(kWjy, wj.y());
        AUGER_LANE_PUT(kWjz, wj.z());
        const ContactHistory& h = hist[k];
        AUGER_LANE_PUT(kHxx, h.xi.x());
        AUGER_LANE_PUT(kHxy, h.xi.y());
        AUGER_LANE_PUT(kHxz, h.xi.z());
        AUGER_LANE_PUT(kHrx, h.roll_rad.x());
        AUGER_LANE_PUT(kHry, h.roll_rad.y());
        AUGER_LANE_PUT(kHrz, h.roll_rad.z());
        AUGER_LANE_PUT(kHa, h.contact_radius_m);
        AUGER_LANE_PUT(kHt, h.touching ? 1.0 : 0.0);
        if (pc.mu_r > 0) {
          const bool clump_j = clump[j] >= 0;
          AUGER_LANE_PUT(kInvIi, inv_inertia_i);
          AUGER_LANE_PUT(kInvIj, body_inv_inertia(j));
          AUGER_LANE_PUT(kCli, clump_i ? 1.0 : 0.0);
          AUGER_LANE_PUT(kClj, clump_j ? 1.0 : 0.0);
          // The centres only for a clump member's lever (else the lanes select the sphere's own
          // lever, and these fields keep an earlier entry's finite values).
          if (clump_i || clump_j) {
            AUGER_LANE_PUT(kXix, xi.x());
            AUGER_LANE_PUT(kXiy, xi.y());
            AUGER_LANE_PUT(kXiz, xi.z());
            const Vector3 ci = clump_i ? com[clump[i]] : Vector3::Zero();
            const Vector3 cj = clump_j ? com[clump[j]] : Vector3::Zero();
            AUGER_LANE_PUT(kCix, ci.x());
            AUGER_LANE_PUT(kCiy, ci.y());
            AUGER_LANE_PUT(kCiz, ci.z());
            AUGER_LANE_PUT(kCjx, cj.x());
            AUGER_LANE_PUT(kCjy, cj.y());
            AUGER_LANE_PUT(kCjz, cj.z());
          }
        }
      }
#undef AUGER_LANE_PUT
      row_end[i - row0] = count;
      if (count >= kBatchFlush || i + 1 - row0 == kBatchRows) {
        flush(row0, i + 1, nl, batch_pc);
        row0 = i + 1;
        count = nl = 0;
        batch_pc = nullptr;
      }
    }
    flush(row0, hi, nl, batch_pc);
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
      // Everything the loop reads is a local copy: the shared variables of the parallel region
      // are reached through pointers, and every double stored here could alias them.
      Vector3* const vv = s_.v.data();
      Vector3* const ww = s_.omega.data();
      Vector3* const ff = gf;
      const Vector3* const tt = gt;
      const Vector3* const xx = x;
      const double* const inv_i = s_.inv_inertia.data();
      const double* const m = mass;
      const Vector3 g = gravity, box_lo = lo_box, box_hi = hi_box;
      const double h = half_dt, v2max = vmax2;
      bool ok = true;
      for (int i = lo; i < hi; ++i) {
        const Vector3 f = ff[i] + m[i] * g;
        ff[i] = f;
        const Vector3 vi = vv[i] + (h / m[i]) * f;
        const Vector3 wi = ww[i] + (h * inv_i[i]) * tt[i];
        vv[i] = vi;
        ww[i] = wi;
        ok &= sphere_state_ok(xx[i], vi.squaredNorm(), wi, box_lo, box_hi, v2max);
      }
      if (!ok) bad = 1;
    }
  }
  if (fused) wall_finish(ws);
  return bad != 0;
}

}  // namespace auger::dem
