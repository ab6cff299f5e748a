// Contacts in SIMD lanes (dem/pair_lanes.hpp) against the scalar law of dem/contact.hpp, bit for
// bit: single contacts of every state (fresh, touching in compression and tension, breaking,
// approaching, sliding, rolling plastic, clump levers) for JKR and Hertz pairs with and without
// sds rolling, in batches of every length up to the capacity (remainder lanes); then whole
// simulations (a cohesive settling box of spheres, one of clumps) with dem.contact_lanes on and
// off, one and two threads.
#include <gtest/gtest.h>
#include <omp.h>

#include <cmath>
#include <cstring>
#include <memory>
#include <random>

#include "dem/clump.hpp"
#include "dem/contact.hpp"
#include "dem/pair_lanes.hpp"
#include "dem/simulation.hpp"
#include "tests/dem/support_cases.hpp"

using namespace auger::dem;

namespace {

bool same_bits(double a, double b) { return std::memcmp(&a, &b, sizeof a) == 0; }
bool same_bits(const Vec3& a, const Vec3& b) {
  return same_bits(a.x(), b.x()) && same_bits(a.y(), b.y()) && same_bits(a.z(), b.z());
}

/// One random contact: what the pair loop gathers, and its history.
struct Case {
  Vec3 xi, xj, vi, vj, wi, wj, com_i, com_j;
  double ri, rj, mi, mj, inv_ii, inv_ij;
  bool clump_i, clump_j;
  ContactHistory h;
};

Case random_case(std::mt19937_64& rng, const PairConstants& pc, bool one_size) {
  std::uniform_real_distribution<double> u(-1.0, 1.0), p(0.0, 1.0);
  Case c;
  c.ri = one_size ? 0.002 : 0.002 * (0.7 + 0.6 * p(rng));
  c.rj = one_size ? 0.002 : 0.002 * (0.7 + 0.6 * p(rng));
  const Vec3 dir = Vec3(u(rng), u(rng), u(rng)).normalized();
  // Overlaps from well inside the adhesive range (tension, breaking) to deep compression.
  const double rs = c.ri * c.rj / (c.ri + c.rj);
  const double dc = pc.jkr ? -interaction_range_m(pc, rs) : 0.0;
  const double overlap = p(rng) < 0.3 ? dc * 1.3 * p(rng) : 0.02 * c.ri * p(rng);
  c.xi = Vec3(u(rng), u(rng), u(rng)) * 0.01;
  c.xj = c.xi - dir * (c.ri + c.rj - overlap);
  c.vi = Vec3(u(rng), u(rng), u(rng)) * 0.3;
  c.vj = Vec3(u(rng), u(rng), u(rng)) * 0.3;
  c.wi = Vec3(u(rng), u(rng), u(rng)) * 50.0;
  c.wj = Vec3(u(rng), u(rng), u(rng)) * 50.0;
  c.mi = 1570 * 4.0 / 3.0 * 3.14159 * c.ri * c.ri * c.ri;
  c.mj = 1570 * 4.0 / 3.0 * 3.14159 * c.rj * c.rj * c.rj;
  c.clump_i = !one_size && p(rng) < 0.3;  // one size: one body mass, no clumps
  c.clump_j = !one_size && p(rng) < 0.3;
  c.mi *= c.clump_i ? 3.0 : 1.0;
  c.mj *= c.clump_j ? 3.0 : 1.0;
  c.com_i = c.xi + Vec3(u(rng), u(rng), u(rng)) * c.ri;
  c.com_j = c.xj + Vec3(u(rng), u(rng), u(rng)) * c.rj;
  c.inv_ii = 1.0 / (0.4 * c.mi * c.ri * c.ri);
  c.inv_ij = 1.0 / (0.4 * c.mj * c.rj * c.rj);
  // History: fresh, or touching with springs from small to beyond the caps, a JKR radius from
  // the last step (or none).
  const double state = p(rng);
  c.h.touching = state > 0.2;
  if (c.h.touching) {
    c.h.xi = Vec3(u(rng), u(rng), u(rng)) * (state > 0.6 ? 1e-4 : 1e-6);
    c.h.roll_rad = Vec3(u(rng), u(rng), u(rng)) * (state > 0.8 ? 0.5 : 1e-3);
    if (pc.jkr && p(rng) < 0.9)
      c.h.contact_radius_m =
          jkr_contact_radius_from_c(std::max(overlap, dc * 0.9), pc.jkr_c, rs, 0.0) *
          (0.95 + 0.1 * p(rng));
  }
  return c;
}

/// The scalar law as the pair loop applies it: force, a_i × F, rolling torque on i, torque on j.
struct Scalar {
  bool active = false;
  Vec3 f, ta, tb = Vec3::Zero(), tj;
  ContactHistory h;
};

Scalar scalar_law(const PairConstants& pc, Case c, double dt) {
  Scalar out;
  const Vec3 d = c.xi - c.xj;
  const double dist = std::sqrt(d.squaredNorm());
  const double rsum = c.ri + c.rj;
  ContactGeometry g;
  g.n = d * (1.0 / dist);
  g.overlap_m = rsum - dist;
  g.r_star_m = c.ri * c.rj / rsum;
  g.m_star_kg = c.mi * c.mj / (c.mi + c.mj);
  const double li = c.ri - 0.5 * g.overlap_m, lj = c.rj - 0.5 * g.overlap_m;
  const Vec3 ai = -li * g.n, aj = lj * g.n;
  g.v_rel = (c.vi + c.wi.cross(ai)) - (c.vj + c.wj.cross(aj));
  const ContactResult r = evaluate_pair(pc, g, c.h, dt);
  out.active = r.active;
  if (r.active) {
    out.f = r.force_on_i;
    out.ta = ai.cross(r.force_on_i);
    out.tj = aj.cross(-r.force_on_i);
    if (pc.mu_r > 0) {
      const Vec3 cp = c.xi + ai;
      RollingContact rc;
      rc.n = g.n;
      rc.omega_i = c.wi;
      rc.omega_j = c.wj;
      rc.lever_i_m = c.clump_i ? (cp - c.com_i).norm() : li;
      rc.lever_j_m = c.clump_j ? (cp - c.com_j).norm() : lj;
      rc.r_star_m = g.r_star_m;
      rc.overlap_m = g.overlap_m;
      rc.mass_i_kg = c.mi;
      rc.mass_j_kg = c.mj;
      rc.inv_inertia_i = c.inv_ii;
      rc.inv_inertia_j = c.inv_ij;
      rc.wall = false;
      const RollingTorques rt = rolling_torques(pc, rc, r, c.h, dt);
      out.tb = rt.on_i;
      out.tj += rt.on_j;
    }
  }
  out.h = c.h;
  return out;
}

void put_case(ContactLanes& b, int l, const Case& c) {
  const Vec3 d = c.xi - c.xj;
  const double v[] = {d.x(), d.y(), d.z(), d.squaredNorm(), c.ri, c.rj, c.mi, c.mj};
  for (int f = kDx; f <= kMj; ++f) b[f][l] = v[f - kDx];
  for (int a = 0; a < 3; ++a) {
    b[kVix + a][l] = c.vi[a];
    b[kVjx + a][l] = c.vj[a];
    b[kWix + a][l] = c.wi[a];
    b[kWjx + a][l] = c.wj[a];
    b[kXix + a][l] = c.xi[a];
    b[kCix + a][l] = c.com_i[a];
    b[kCjx + a][l] = c.com_j[a];
    b[kHxx + a][l] = c.h.xi[a];
    b[kHrx + a][l] = c.h.roll_rad[a];
  }
  b[kCli][l] = c.clump_i ? 1.0 : 0.0;
  b[kClj][l] = c.clump_j ? 1.0 : 0.0;
  b[kInvIi][l] = c.inv_ii;
  b[kInvIj][l] = c.inv_ij;
  b[kHa][l] = c.h.contact_radius_m;
  b[kHt][l] = c.h.touching ? 1.0 : 0.0;
}

PairConstants constants(double gamma, double mu_r, bool spring_cap, JkrBreak brk) {
  PairProperties p;
  p.restitution = 0.4;
  p.static_friction = 0.5;
  p.rolling_friction = mu_r;
  p.surface_energy_j_m2 = gamma;
  p.rolling_model = RollingModel::sds;
  p.jkr_break = brk;
  p.tangential_cap_spring = spring_cap;
  const Material soil{"soil", 1e6, 0.35, 1570};
  return make_pair_constants(soil, soil, p);
}

/// Every lane of `n` random contacts equals the scalar law bit for bit; returns how many were
/// active (so a test can see that both branches were exercised).
int compare_batch(const PairConstants& pc, int n, std::uint64_t seed, bool one_size) {
  std::mt19937_64 rng(seed);
  constexpr double dt = 2e-6;
  ContactLanes b;
  std::vector<Case> cases;
  for (int l = 0; l < n; ++l) {
    cases.push_back(random_case(rng, pc, one_size));
    put_case(b, l, cases.back());
  }
  evaluate_contact_lanes(b, n, pc, dt);
  int active = 0;
  for (int l = 0; l < n; ++l) {
    const Scalar s = scalar_law(pc, cases[l], dt);
    SCOPED_TRACE(::testing::Message() << "lane " << l << " of " << n << ", seed " << seed);
    EXPECT_EQ(b[kAct][l] != 0.0, s.active);
    EXPECT_EQ(b[kHt][l] != 0.0, s.h.touching);
    EXPECT_TRUE(same_bits(b[kHa][l], s.h.contact_radius_m));
    EXPECT_TRUE(same_bits(Vec3(b[kHxx][l], b[kHxy][l], b[kHxz][l]), s.h.xi));
    EXPECT_TRUE(same_bits(Vec3(b[kHrx][l], b[kHry][l], b[kHrz][l]), s.h.roll_rad));
    if (!s.active) continue;
    ++active;
    EXPECT_TRUE(same_bits(Vec3(b[kFx][l], b[kFy][l], b[kFz][l]), s.f));
    EXPECT_TRUE(same_bits(Vec3(b[kTax][l], b[kTay][l], b[kTaz][l]), s.ta));
    if (pc.mu_r > 0) {
      EXPECT_TRUE(same_bits(Vec3(b[kTbx][l], b[kTby][l], b[kTbz][l]), s.tb));
    }
    EXPECT_TRUE(same_bits(Vec3(b[kTjx][l], b[kTjy][l], b[kTjz][l]), s.tj));
  }
  return active;
}

}  // namespace

TEST(PairLanes, EveryLaneEqualsTheScalarLawBitForBit) {
  struct Law {
    double gamma, mu_r;
    bool spring_cap;
    JkrBreak brk;
  };
  const Law laws[] = {{5.85, 0.2, false, JkrBreak::edem},
                      {5.85, 0.0, false, JkrBreak::lammps},
                      {0.0, 0.2, false, JkrBreak::edem},
                      {0.0, 0.0, true, JkrBreak::edem},
                      {0.5, 0.05, true, JkrBreak::edem}};
  int active = 0, total = 0;
  for (const Law& law : laws) {
    const PairConstants pc = constants(law.gamma, law.mu_r, law.spring_cap, law.brk);
    ASSERT_TRUE(lanes_evaluate(pc));
    // Mixed sizes and clump levers, and one size (R* and m* shared by the batch).
    for (const bool one_size : {false, true})
      for (int n = 1; n <= ContactLanes::kCapacity; n += 7) {
        active += compare_batch(pc, n, 1000 + n, one_size);
        total += n;
      }
  }
  EXPECT_GT(active, total / 3);
  EXPECT_LT(active, total);
}

TEST(PairLanes, LawsTheLanesDoNotHaveAreLeftToTheScalarPath) {
  PairConstants pc = constants(5.85, 0.2, false, JkrBreak::edem);
  pc.rolling = RollingModel::cdt;
  EXPECT_FALSE(lanes_evaluate(pc));
  pc.mu_r = 0;  // no rolling torque: the rolling law does not matter
  EXPECT_TRUE(lanes_evaluate(pc));
  pc.eepa = true;
  EXPECT_FALSE(lanes_evaluate(pc));
}

namespace {

/// A box of cohesive spheres (or two-sphere clumps) dropped onto a floor: 2,600 bodies (above the
/// engine's parallel threshold), JKR + sds, some 300 steps of contacts forming, sliding and
/// breaking.
std::unique_ptr<Simulation> settling_box(bool lanes, int threads, bool clumps) {
  const int saved = omp_get_max_threads();
  omp_set_num_threads(threads);
  SimulationSettings s;
  s.time_step_s = 2e-5;
  s.skin_m = 0.0004;
  s.contact_lanes = lanes;
  auto sim = std::make_unique<Simulation>(s);
  const int m = sim->add_material(Material{"soil", 1e6, 0.35, 1570});
  PairProperties p;
  p.restitution = 0.5;
  p.static_friction = 0.4;
  p.rolling_friction = 0.2;
  p.surface_energy_j_m2 = 2.0;
  sim->set_pair(m, m, p);
  PlaneWall floor;
  floor.point_m = Vector3::Zero();
  floor.normal = Vector3::UnitZ();
  floor.material = m;
  sim->add_plane(floor);
  std::mt19937_64 rng(11);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  const double r = 0.002;
  const int tpl = clumps ? sim->add_clump_template(ClumpTemplate{
                               "pair", {Vector3(-0.6 * r, 0, 0), Vector3(0.6 * r, 0, 0)}, {r, r}})
                         : -1;
  const double pitch = clumps ? 3.4 * r : 2.05 * r;
  const int nx = clumps ? 10 : 13, nz = clumps ? 26 : 16;
  for (int z = 0; z < nz; ++z)
    for (int y = 0; y < nx; ++y)
      for (int x = 0; x < nx; ++x) {
        const Vector3 c = Vector3(x * pitch, y * pitch, r + z * 2.05 * r) +
                          Vector3(u(rng), u(rng), u(rng)) * (0.02 * r);
        const Vector3 v = Vector3(u(rng), u(rng), u(rng)) * 0.05 - Vector3(0, 0, 0.3);
        if (clumps)
          sim->add_clump(tpl, c, Eigen::Quaterniond(Eigen::AngleAxisd(u(rng), Vector3::UnitZ())), m,
                         v);
        else
          sim->add_sphere(c, r, m, v, Vector3(u(rng), u(rng), u(rng)) * 20.0);
      }
  sim->run(300);
  omp_set_num_threads(saved);
  return sim;
}

}  // namespace

TEST(PairLanes, SimulationsWithAndWithoutLanesAreTheSameBitForBit) {
  for (const bool clumps : {false, true}) {
    SCOPED_TRACE(clumps ? "clumps" : "spheres");
    for (const int threads : {1, 2}) {
      auto with = settling_box(true, threads, clumps);
      auto without = settling_box(false, threads, clumps);
      EXPECT_GT(with->spheres().size(), 2048u);
      EXPECT_TRUE(auger::dem::test_support::same_state(*with, *without)) << threads << " threads";
    }
  }
}

TEST(PairLanes, ClumpRotationInLanesEqualsRotateFreeBitForBit) {
  // Random orientations, momenta from slow to beyond the polynomial range (libm lanes), inertias
  // of elongated and flat clumps, one with a zero moment; batches of every length to 19 (two
  // full lane groups and a remainder).
  std::mt19937_64 rng(3);
  std::uniform_real_distribution<double> u(-1.0, 1.0), p(0.0, 1.0);
  int checked = 0;
  for (int n = 1; n <= 19; ++n) {
    std::vector<Eigen::Quaterniond> q(n), ref(n);
    std::vector<Vector3> l(n), inertia(n);
    for (int c = 0; c < n; ++c) {
      q[c] = Eigen::Quaterniond(u(rng), u(rng), u(rng), u(rng)).normalized();
      inertia[c] = Vector3(0.2 + p(rng), 0.2 + p(rng), 0.2 + p(rng)) * 1e-9;
      if (c == 4) inertia[c].y() = 0.0;
      const double speed = c % 5 == 0 ? 2e3 : (c % 3 == 0 ? 40.0 : 2.0);  // rad/s
      l[c] = Vector3(u(rng), u(rng), u(rng)).cwiseProduct(inertia[c]) * speed;
      ref[c] = q[c];
    }
    const double dt = 1e-4;
    rotate_free_lanes(q.data(), l.data(), inertia.data(), n, dt);
    for (int c = 0; c < n; ++c) {
      rotate_free(ref[c], l[c], inertia[c], dt);
      SCOPED_TRACE(::testing::Message() << "clump " << c << " of " << n);
      EXPECT_TRUE(same_bits(q[c].w(), ref[c].w()));
      EXPECT_TRUE(same_bits(q[c].vec(), ref[c].vec()));
      ++checked;
    }
  }
  EXPECT_EQ(checked, 190);
}

TEST(PairLanes, ClumpOmegaInLanesEqualsClumpArraysOmegaBitForBit) {
  // Random orientations, momenta and inertias (one with a zero moment: an infinite or NaN
  // component either way), batches of every length to 19.
  std::mt19937_64 rng(5);
  std::uniform_real_distribution<double> u(-1.0, 1.0), p(0.0, 1.0);
  int checked = 0;
  for (int n = 1; n <= 19; ++n) {
    ClumpArrays c;
    for (int k = 0; k < n; ++k) {
      c.q.push_back(Eigen::Quaterniond(u(rng), u(rng), u(rng), u(rng)).normalized());
      Vector3 inertia = Vector3(0.2 + p(rng), 0.2 + p(rng), 0.2 + p(rng)) * 1e-9;
      if (k == 4) inertia.z() = 0.0;
      c.inertia.push_back(inertia);
      c.angular_momentum.push_back(Vector3(u(rng), u(rng), u(rng)).cwiseProduct(inertia) * 50.0);
    }
    std::vector<Vector3> w(n);
    omega_lanes(c.q.data(), c.angular_momentum.data(), c.inertia.data(), n, w.data());
    for (int k = 0; k < n; ++k) {
      SCOPED_TRACE(::testing::Message() << "clump " << k << " of " << n);
      EXPECT_TRUE(same_bits(w[k], c.omega(k)));
      ++checked;
    }
  }
  EXPECT_EQ(checked, 190);
}
