// Parallel bonds inside the engine (dem/simulation.hpp, dem/BONDS.md): a bonded pair pulled apart
// against the closed form of dem/bond.hpp and its breaking point, energy conservation of a free
// bonded chain, the bond step limit against the pair's shortest period, bonds through forced
// re-sorts, a bonded restart bit for bit, the [bonds] config errors, the bonded drill's summary,
// and that an engine with no bonds is unchanged.
#include <gtest/gtest.h>
#include <omp.h>
#include <spdlog/spdlog.h>
#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <limits>
#include <numbers>
#include <random>

#include "core/config.hpp"
#include "core/error.hpp"
#include "dem/bonded_bed.hpp"
#include "dem/clump.hpp"
#include "dem/scenario_drill.hpp"
#include "dem/scenarios.hpp"
#include "dem/simulation.hpp"
#include "tests/dem/support_bonds.hpp"
#include "tests/dem/support_cases.hpp"

using namespace auger;
using namespace auger::dem;

namespace {

constexpr double kR = test_support::kBondTestRadius;
constexpr double kPi = std::numbers::pi;

/// Bonds for the peer bed (Δt = 6e-5 s, G = 1 MPa soil): about as stiff as its contacts.
BondParameters soft_params(double tensile_pa) {
  BondParameters p;
  p.normal_stiffness_pa_m = 1.0e8;
  p.shear_stiffness_pa_m = 4.0e7;
  p.radius_multiplier = 0.5;
  p.tensile_strength_pa = tensile_pa;
  p.shear_strength_pa = 1.5 * tensile_pa;
  p.damping_ratio = 0.1;
  return p;
}

/// A Hertz soil without cohesion: spheres apart by a gap feel no contact force.
int add_soil(Simulation& sim, double density = 2500) {
  const int m = sim.add_material(Material{"soil", 1e8, 0.3, density});
  sim.set_pair(m, m, PairProperties{0.5, 0.5, 0.0, 0.0});
  return m;
}

std::filesystem::path temp_path(const std::string& name) {
  auto dir = std::filesystem::temp_directory_path() /
             ("auger_test_bond_engine_" + std::to_string(::getpid()));
  std::filesystem::create_directories(dir);
  return dir / name;
}

/// Sphere state by id (slots differ after re-sorts), bit for bit.
bool same_state_by_id(const Simulation& a, const Simulation& b) {
  const auto &s = a.spheres(), &t = b.spheres();
  if (s.size() != t.size()) return false;
  std::vector<int> slot(t.size());
  for (std::size_t k = 0; k < t.size(); ++k)
    slot[static_cast<std::size_t>(t.id[k])] = static_cast<int>(k);
  for (std::size_t k = 0; k < s.size(); ++k) {
    const auto q = static_cast<std::size_t>(slot[static_cast<std::size_t>(s.id[k])]);
    if (s.x[k] != t.x[q] || s.v[k] != t.v[q] || s.omega[k] != t.omega[q]) return false;
  }
  return true;
}

bool same_bonds(const Simulation& a, const Simulation& b) {
  if (a.bonds().size() != b.bonds().size()) return false;
  for (std::size_t k = 0; k < a.bonds().size(); ++k) {
    const Bond &p = a.bonds()[k], &q = b.bonds()[k];
    if (p.id_i != q.id_i || p.id_j != q.id_j || p.state.intact != q.state.intact ||
        p.state.normal_force_n != q.state.normal_force_n ||
        p.state.shear_force != q.state.shear_force || p.state.bend_moment != q.state.bend_moment ||
        p.state.twist_moment_nm != q.state.twist_moment_nm || p.broken_step != q.broken_step ||
        p.stress_ratio != q.stress_ratio || p.strength_scale != q.strength_scale ||
        p.heals != q.heals || p.breaks != q.breaks || p.bed != q.bed)
      return false;
  }
  if (a.bonds_healed() != b.bonds_healed() ||
      a.heal_candidates().size() != b.heal_candidates().size())
    return false;
  for (std::size_t k = 0; k < a.heal_candidates().size(); ++k) {
    const HealCandidate &p = a.heal_candidates()[k], &q = b.heal_candidates()[k];
    if (p.id_i != q.id_i || p.id_j != q.id_j || p.since_s != q.since_s) return false;
  }
  return true;
}

/// Healing for the peer bed: contacts pressed at 50 Pa for 20 steps heal at 60 % strength.
BondHealing bed_healing(double dt) {
  BondHealing h;
  h.pressure_pa = 50;
  h.time_s = 20 * dt;
  h.strength_ratio = 0.6;
  h.check_interval_s = 5 * dt;
  return h;
}

}  // namespace

TEST(BondEngine, PairPulledApartFollowsTheClosedFormAndBreaksAtTheTensileStrength) {
  // Two heavy spheres 1 % of R apart (no contact force), pulled apart along x at 1 mm/s each:
  // ΔUn = v_rel Δt per step, so F̄n = −k̄n A u with u the opening since formation, the sphere
  // forces are ±F̄n n, and the bond breaks in the first step with k̄n u ≥ σ̄c.
  const double dt = 1e-6;
  Simulation sim(test_support::no_gravity(dt));
  const int m = add_soil(sim, 1e11);  // so heavy that the bond hardly slows them
  const double gap = 0.01 * kR;
  sim.add_sphere(Vector3(0, 0, 0), kR, m, Vector3(-1e-3, 0, 0));
  sim.add_sphere(Vector3(2 * kR + gap, 0, 0), kR, m, Vector3(1e-3, 0, 0));
  const BondParameters p = test_support::stiff_bond_params();
  sim.set_bond_parameters(p);
  EXPECT_EQ(sim.form_bonds(0.05), 1u);
  EXPECT_EQ(sim.form_bonds(0.05), 0u);  // a pair is bonded once
  const double area = kPi * std::pow(0.5 * kR, 2);
  const double d0 = 2 * kR + gap;
  const double u_break = p.tensile_strength_pa / p.normal_stiffness_pa_m;  // 20 µm
  int broke_at = 0;
  double u_prev = 0;
  for (int k = 1; k <= 20000 && broke_at == 0; ++k) {
    sim.step();
    const auto& s = sim.spheres();
    const double u = (s.x[1] - s.x[0]).norm() - d0;
    const Bond& b = sim.bonds()[0];
    if (!b.state.intact) {
      broke_at = k;
      EXPECT_GE(p.normal_stiffness_pa_m * u, p.tensile_strength_pa * (1 - 1e-9));
      EXPECT_LT(p.normal_stiffness_pa_m * u_prev, p.tensile_strength_pa * (1 + 1e-9));
      EXPECT_EQ(b.broken_step, sim.step_count());
      EXPECT_GE(b.stress_ratio, 1.0);
      EXPECT_EQ(s.f[0].norm(), 0.0);  // its load is not applied in the step it breaks
      break;
    }
    // Sphere 0 (id 0, the bond's side i, at −x) is pulled towards +x: F̄n < 0 (tension).
    const double expect_fn = -p.normal_stiffness_pa_m * area * u;
    EXPECT_NEAR(b.state.normal_force_n, expect_fn, 1e-9 * std::abs(expect_fn) + 1e-15);
    const Vector3 n = (s.x[0] - s.x[1]).normalized();
    EXPECT_NEAR(s.f[0].dot(n), expect_fn, 1e-9 * std::abs(expect_fn) + 1e-15);
    EXPECT_EQ(s.f[0], -s.f[1]);
    EXPECT_NEAR(b.stress_ratio, -expect_fn / area / p.tensile_strength_pa, 1e-9);
    u_prev = u;
  }
  ASSERT_GT(broke_at, 0);
  EXPECT_NEAR(u_prev, u_break, 2 * 2e-3 * dt);  // within one step's opening
  EXPECT_EQ(sim.intact_bonds(), 0u);
  // Broken for good: the pair (apart) feels no force any more, and the bond never re-forms.
  sim.run(10);
  EXPECT_EQ(sim.spheres().f[0].norm(), 0.0);
  EXPECT_EQ(sim.form_bonds(1.0), 0u);
  EXPECT_EQ(sim.bonds().size(), 1u);
}

TEST(BondEngine, ShearedPairCarriesTheClosedFormShearForceAndTorque) {
  // The upper sphere slides along x over the lower one (gap 1 % of R): F̄s = −k̄s A u on the upper
  // sphere (side i: id 0), torque −l_i n × F̄s on it, and the pair's moments balance.
  const double dt = 1e-6;
  Simulation sim(test_support::no_gravity(dt));
  const int m = add_soil(sim, 1e9);
  const double gap = 0.01 * kR;
  sim.add_sphere(Vector3(0, 0, 2 * kR + gap), kR, m, Vector3(5e-4, 0, 0));
  sim.add_sphere(Vector3(0, 0, 0), kR, m, Vector3(-5e-4, 0, 0));
  BondParameters p = test_support::stiff_bond_params();
  p.shear_strength_pa = 1e12;
  p.tensile_strength_pa = 1e12;
  sim.set_bond_parameters(p);
  ASSERT_EQ(sim.form_bonds(0.05), 1u);
  const double area = kPi * std::pow(0.5 * kR, 2);
  sim.run(200);
  const auto& s = sim.spheres();
  const Bond& b = sim.bonds()[0];
  const double u = (s.x[0] - s.x[1]).x();  // relative slide of the upper centre (rotation ~ 0)
  EXPECT_NEAR(b.state.shear_force.x(), -p.shear_stiffness_pa_m * area * u,
              2e-3 * p.shear_stiffness_pa_m * area * u);
  // Moments about the origin balance (forces are equal and opposite; torques about each centre).
  const Vector3 total = s.x[0].cross(s.f[0]) + s.torque[0] + s.x[1].cross(s.f[1]) + s.torque[1];
  EXPECT_LT(total.norm(), 1e-12 * (s.f[0].norm() * kR));
  EXPECT_LT((s.f[0] + s.f[1]).norm(), 1e-15);
}

TEST(BondEngine, FreeBondedChainConservesEnergyAndMomentumAtTheChosenStep) {
  // Five spheres in a line, 1 % of R apart, bonded, random small velocities and spins, no
  // gravity, no damping: kinetic + bond strain energy is conserved by velocity Verlet (to the
  // second-order error of the step), momentum exactly; the step is the engine's bond limit and
  // its half.
  auto run = [](double step_fraction, double& drift, double& momentum_change) {
    Simulation sim(test_support::no_gravity(1e-7));
    const int m = add_soil(sim);
    std::mt19937_64 rng(3);
    std::normal_distribution<double> g(0.0, 1e-3);
    for (int k = 0; k < 5; ++k)
      sim.add_sphere(Vector3(k * (2 * kR + 0.01 * kR), 0, 0), kR, m,
                     Vector3(g(rng), g(rng), g(rng)), Vector3(g(rng), g(rng), g(rng)) / kR);
    sim.set_bond_parameters(test_support::stiff_bond_params());
    EXPECT_EQ(sim.form_bonds(0.05), 4u);
    const BondStepLimit lim = sim.bond_time_step_limit_s();
    sim.set_time_step(step_fraction * lim.dt_s);
    const double e0 = sim.energy().kinetic_j() + sim.bond_energy_j();
    const Vector3 p0 = sim.energy().momentum;
    drift = 0;
    const auto steps =
        static_cast<int>(200 * kStepsPerBondPeriod / step_fraction);  // ~200 bounded periods
    for (int k = 0; k < steps; ++k) {
      sim.step();
      drift = std::max(drift, std::abs(sim.energy().kinetic_j() + sim.bond_energy_j() - e0) / e0);
    }
    EXPECT_EQ(sim.intact_bonds(), 4u);
    momentum_change = (sim.energy().momentum - p0).norm() / p0.norm();
  };
  double drift1 = 0, drift2 = 0, dp1 = 0, dp2 = 0;
  run(1.0, drift1, dp1);
  run(0.5, drift2, dp2);
  EXPECT_LT(drift1, 0.02) << "energy error at the bond step limit";
  EXPECT_LT(drift2, drift1 / 3) << "second order: half the step, a quarter of the error";
  EXPECT_LT(dp1, 1e-10);
  EXPECT_LT(dp2, 1e-10);
}

TEST(BondEngine, StepLimitBoundsTheFastestModeOfAPairAndGrowsWithCoordination) {
  Simulation pair(test_support::no_gravity(1e-7));
  const int m = add_soil(pair);
  pair.add_sphere(Vector3(0, 0, 0), kR, m);
  pair.add_sphere(Vector3(2 * kR, 0, 0), kR, m);
  EXPECT_TRUE(std::isinf(pair.bond_time_step_limit_s().dt_s));  // no bonds: no limit
  EXPECT_EQ(pair.bond_max_eigenvalue_estimate(), 0.0);
  const BondParameters p = test_support::stiff_bond_params();
  pair.set_bond_parameters(p);
  ASSERT_EQ(pair.form_bonds(0.0), 1u);
  const auto& s = pair.spheres();
  const double mass = s.mass[0], inertia = 1 / s.inv_inertia[0];
  const double t_pair =
      bond_shortest_period_s(p, BondSection::of(p, kR, kR), mass, mass, inertia, inertia, kR, kR);
  const BondStepLimit one = pair.bond_time_step_limit_s();
  EXPECT_GE(one.omega_bound_rad_s, 2 * kPi / t_pair);        // a bound on the fastest mode
  EXPECT_LT(one.omega_bound_rad_s, 1.2 * 2 * kPi / t_pair);  // and not far above it (measured 1.13)
  EXPECT_EQ(one.bonds_of_body, 1);
  EXPECT_NEAR(one.dt_s, 2 * kPi / one.omega_bound_rad_s / kStepsPerBondPeriod, 1e-18);
  // The Lanczos estimate of the same pair is the closed-form fastest mode, below the bound.
  EXPECT_NEAR(std::sqrt(pair.bond_max_eigenvalue_estimate()), 2 * kPi / t_pair,
              1e-6 * 2 * kPi / t_pair);
  // A sphere with six bonded neighbours: the stiffnesses add, the limit shortens.
  Simulation star(test_support::no_gravity(1e-7));
  const int ms = add_soil(star);
  star.add_sphere(Vector3::Zero(), kR, ms);
  for (int a = 0; a < 3; ++a)
    for (double sign : {-1.0, 1.0}) star.add_sphere(sign * 2 * kR * Vector3::Unit(a), kR, ms);
  star.set_bond_parameters(p);
  ASSERT_EQ(star.form_bonds(0.0), 6u);
  const BondStepLimit six = star.bond_time_step_limit_s();
  EXPECT_EQ(six.bonds_of_body, 6);
  EXPECT_EQ(six.sphere_id, 0);
  EXPECT_LT(six.dt_s, 0.5 * one.dt_s);
}

namespace {

/// A cluster of the seed paper's clumps (templates `first_template`, first_template + 1, ... up
/// to the 4-sphere one, in turn) on an nx × ny × nz grid 3 R apart, turned at random, with small
/// random velocities and spins, of a soil 1e7 times softer than the bonds (contacts negligible).
void add_clump_cluster(Simulation& sim, int nx, int ny, int nz, int first_template,
                       std::uint64_t seed) {
  const int soft = sim.add_material(Material{"soft", 1e3, 0.3, 2500});
  sim.set_pair(soft, soft, PairProperties{0.5, 0.5, 0.0, 0.0});
  std::vector<int> tpl;
  for (const ClumpTemplate& t : seed_paper_templates(kR)) tpl.push_back(sim.add_clump_template(t));
  const int kinds = static_cast<int>(tpl.size()) - first_template;
  std::mt19937_64 rng(seed);
  std::normal_distribution<double> g(0.0, 1.0);
  int k = 0;
  for (int a = 0; a < nx; ++a)
    for (int b = 0; b < ny; ++b)
      for (int c = 0; c < nz; ++c, ++k) {
        const Eigen::Quaterniond q =
            Eigen::Quaterniond(g(rng), g(rng), g(rng), g(rng)).normalized();
        const Vector3 v = 1e-3 * Vector3(g(rng), g(rng), g(rng));
        const Vector3 w = 1e-3 / kR * Vector3(g(rng), g(rng), g(rng));
        sim.add_clump(tpl[static_cast<std::size_t>(first_template + k % kinds)],
                      3.0 * kR * Vector3(a, b, c), q, soft, v, w);
      }
}

/// Steps `sim` once, then `steps` more: the largest kinetic + bond energy over the start's, or
/// infinity when the engine's blow-up guard (speed above the limit) stops it.
double max_energy_ratio(Simulation& sim, int steps) {
  sim.step();
  const double e0 = sim.energy().kinetic_j() + sim.bond_energy_j();
  double e_max = e0;
  try {
    for (int n = 0; n < steps; ++n) {
      sim.step();
      e_max = std::max(e_max, sim.energy().kinetic_j() + sim.bond_energy_j());
    }
  } catch (const std::exception&) {
    return std::numeric_limits<double>::infinity();
  }
  return e_max / e0;
}

}  // namespace

TEST(BondEngine, LanczosEstimateIsTheFastestModeOfAClumpCluster) {
  // A cluster of the seed paper's 2-, 3- and 4-sphere clumps, turned at random and bonded to
  // their neighbours (contacts negligible: a soil 1e7 times softer than the bonds). Velocity
  // Verlet is stable for ω Δt < 2 on the fastest mode: the engine's own dynamics at 0.97 and
  // 1.03 times 2/ω_est tell whether ω_est is that mode.
  auto cluster_energy_growth = [&](double fraction, double& omega_est, double& omega_bound) {
    Simulation sim(test_support::no_gravity(1e-7));
    add_clump_cluster(sim, 2, 2, 2, 1, 11);  // 2-, 3- and 4-sphere clumps
    BondParameters bp = test_support::stiff_bond_params();
    bp.tensile_strength_pa = bp.shear_strength_pa = 1e15;  // never breaks
    sim.set_bond_parameters(bp);
    EXPECT_GT(sim.form_bonds(0.6), 8u);
    omega_est = std::sqrt(sim.bond_max_eigenvalue_estimate());
    omega_bound = sim.bond_time_step_limit_s().omega_bound_rad_s;
    sim.set_time_step(fraction * 2.0 / omega_est);
    return max_energy_ratio(sim, 400);
  };
  double omega_est = 0, omega_bound = 0;
  const double stable = cluster_energy_growth(0.97, omega_est, omega_bound);
  const double unstable = cluster_energy_growth(1.03, omega_est, omega_bound);
  EXPECT_LT(stable, 3.0) << "ω_est " << omega_est;
  EXPECT_GT(unstable, 100.0) << "ω_est " << omega_est;
  EXPECT_LT(omega_est, omega_bound);
  RecordProperty("gershgorin_over_lanczos", std::to_string(omega_bound / omega_est));
}

TEST(BondEngine, DampedBondStepStaysStableWhereTheUndampedStepDoesNot) {
  // The same kind of clump cluster with bond dashpots at ζ = 1: bond_bed's Lanczos step shrinks by
  // sqrt(1 + ζb²) − ζb for the bound ζb on the fastest mode's damping ratio, and runs stably
  // (energy only falls); the undamped Lanczos step (10 steps on ω, no damping factor) blows up.
  auto run = [](bool damped_factor, double& dt, double& zeta_bound) {
    Simulation sim(test_support::no_gravity(1.0));  // longer than any bond step
    add_clump_cluster(sim, 3, 3, 2, 0, 5);          // 1- to 4-sphere clumps
    BondConfig cfg;
    cfg.enabled = true;
    cfg.params = test_support::stiff_bond_params();
    cfg.params.tensile_strength_pa = cfg.params.shear_strength_pa = 1e15;
    cfg.params.damping_ratio = 1.0;
    cfg.formation_gap_ratio = 0.6;
    const BondedBed bed = bond_bed(sim, cfg, 0.0, "test", true, *spdlog::default_logger());
    EXPECT_EQ(bed.constraint, "bonds");
    zeta_bound = bed.damping_ratio_bound;
    dt = damped_factor ? sim.time_step_s() : 2 * kPi / (10 * bed.omega_lanczos_rad_s);
    sim.set_time_step(dt);
    return max_energy_ratio(sim, 3000);
  };
  double dt_damped = 0, dt_plain = 0, zb = 0;
  const double damped = run(true, dt_damped, zb);
  const double plain = run(false, dt_plain, zb);
  EXPECT_GT(zb, 1.0);  // the fastest mode's damping is at least the bonds' own ratio
  EXPECT_NEAR(dt_damped, dt_plain * (std::sqrt(1 + zb * zb) - zb), 1e-12 * dt_plain);
  EXPECT_LT(damped, 1.05) << "Δt " << dt_damped;
  EXPECT_GT(plain, 100.0) << "Δt " << dt_plain;
}

TEST(BondEngine, BondsFollowForcedResortsWithIdenticalResults) {
  // A bonded cube of 27 spheres (gaps: no contact forces, so every sphere's force is its bonds'
  // sum in bond order whatever its slot) spins at 500 rad/s about z (about a radian in the run,
  // so the cell order changes), drifts and vibrates; the spin's centripetal load breaks some
  // bonds. One run re-sorts the spheres at every neighbour rebuild, the other only at the first.
  // Bit-identical by id, and the re-sorts did permute.
  auto make = [](int sort_interval) {
    SimulationSettings set = test_support::no_gravity(2e-7);
    set.skin_m = 1e-6;  // rebuilds every few steps
    set.sort_interval_steps = sort_interval;
    auto sim = std::make_unique<Simulation>(set);
    const int m = add_soil(*sim);
    std::mt19937_64 rng(11);
    std::normal_distribution<double> g(0.0, 2e-3);
    std::vector<Vector3> sites;
    for (int z = 0; z < 3; ++z)
      for (int y = 0; y < 3; ++y)
        for (int x = 0; x < 3; ++x) sites.push_back(Vector3(x, y, z) * (2 * kR + 0.02 * kR));
    std::shuffle(sites.begin(), sites.end(), rng);  // inserted out of cell order
    const Vector3 centre = Vector3::Constant(2 * kR + 0.02 * kR), spin(0, 0, 500.0);
    for (const auto& x : sites)
      sim->add_sphere(
          x, kR, m,
          Vector3(0.05, 0.02, 0) + spin.cross(x - centre) + Vector3(g(rng), g(rng), g(rng)),
          spin + Vector3(g(rng), 0, 0) / kR);
    BondParameters p = test_support::stiff_bond_params();
    p.tensile_strength_pa = 3e4;  // some break on the way
    sim->set_bond_parameters(p);
    EXPECT_EQ(sim->form_bonds(0.05), 54u);
    return sim;
  };
  auto sorted = make(1);
  auto unsorted = make(1000000000);
  sorted->run(10000);
  unsorted->run(10000);
  EXPECT_GT(sorted->rebuilds(), 20);
  bool permuted = false;
  for (std::size_t k = 0; k < sorted->spheres().size(); ++k)
    permuted |= sorted->spheres().id[k] != unsorted->spheres().id[k];
  EXPECT_TRUE(permuted);
  EXPECT_TRUE(same_state_by_id(*sorted, *unsorted));
  EXPECT_TRUE(same_bonds(*sorted, *unsorted));
  EXPECT_GT(sorted->bonds().size() - sorted->intact_bonds(), 0u) << "some bonds should have broken";
  EXPECT_GT(sorted->intact_bonds(), 0u);
}

TEST(BondEngine, BondLoadsDoNotDependOnTheThreadCount) {
  // 2197 spheres (above the engine's parallel threshold of 2048) in a bonded lattice with gaps:
  // no contact forces, so every sphere's force is its bond sum, which is the same for any thread
  // count (updates per bond, sums per sphere in bond order). One thread and two, twice.
  auto run = [](int threads) {
    const int saved = omp_get_max_threads();
    omp_set_num_threads(threads);
    auto sim = std::make_unique<Simulation>(test_support::no_gravity(1e-6));
    const int m = add_soil(*sim);
    std::mt19937_64 rng(5);
    std::normal_distribution<double> g(0.0, 0.2);
    for (int z = 0; z < 13; ++z)
      for (int y = 0; y < 13; ++y)
        for (int x = 0; x < 13; ++x)
          sim->add_sphere(Vector3(x, y, z) * (2 * kR + 0.02 * kR), kR, m,
                          Vector3(g(rng), g(rng), g(rng)));
    BondParameters p = test_support::stiff_bond_params();
    p.tensile_strength_pa = 2e5;
    sim->set_bond_parameters(p);
    EXPECT_EQ(sim->form_bonds(0.05), 3u * 13u * 13u * 12u);
    EXPECT_LT(sim->time_step_s(), sim->bond_time_step_limit_s().dt_s);
    sim->run(60);  // about half a bond period
    omp_set_num_threads(saved);
    return sim;
  };
  auto one = run(1), two = run(2), again = run(2);
  EXPECT_TRUE(auger::dem::test_support::same_state(*one, *two));
  EXPECT_TRUE(auger::dem::test_support::same_state(*two, *again));
  EXPECT_TRUE(same_bonds(*one, *two));
  EXPECT_GT(one->bonds().size() - one->intact_bonds(), 0u) << "some bonds should have broken";
}

TEST(BondEngine, BondedRestartMatchesTheUninterruptedRunBitForBit) {
  // A settled peer bed (contacts, gravity, walls), bonded, pushed by its own weight and a kick;
  // checkpoint in the middle, restart into a fresh engine with the same set-up.
  const Config cfg =
      Config::from_string("", "test",
                          {"bed.box_m=[0.03, 0.03, 0.2]", "bed.fill_hi_m=[0.0275, 0.0275, 0.03]",
                           "dem.sort_interval_steps=100"});
  constexpr double kTensile = 2e3;
  double dt = 0;
  auto make = [&] {
    auto sim = make_bed(cfg, 5);
    sim->run(1500);
    sim->set_bond_parameters(soft_params(kTensile));
    EXPECT_GT(sim->form_bonds(0.3), 100u);
    dt = std::min(sim->time_step_s(), sim->bond_time_step_limit_s().dt_s);
    sim->set_time_step(dt);
    sim->set_bond_healing(bed_healing(dt));
    for (std::size_t k = 0; k < sim->spheres().size(); k += 7)
      sim->spheres().v[k] += Vector3(0.05, 0, 0.1);
    return sim;
  };
  auto whole = make();
  auto first = make();
  whole->run(700);
  first->run(300);
  const auto path = temp_path("bonded_restart.bin");
  first->save_checkpoint(path);
  auto resumed = make_bed(cfg, 99);  // a different bed: everything must come from the checkpoint
  resumed->set_bond_parameters(soft_params(kTensile));  // the set-up, as materials and walls
  resumed->set_time_step(dt);
  resumed->set_bond_healing(bed_healing(dt));
  resumed->load_checkpoint(path);
  EXPECT_TRUE(same_bonds(*first, *resumed));
  resumed->run(400);
  EXPECT_TRUE(auger::dem::test_support::same_state(*whole, *resumed));
  EXPECT_TRUE(same_bonds(*whole, *resumed));
  EXPECT_GT(whole->bonds().size() - whole->intact_bonds(), 0u)
      << "the kick should break some bonds";
  EXPECT_GT(whole->bonds_healed(), 0) << "pressed pairs should heal";
  // Equal states write equal files (no uninitialised bytes).
  const auto again = temp_path("bonded_restart_again.bin");
  resumed->save_checkpoint(again);
  const auto path_whole = temp_path("bonded_whole.bin");
  whole->save_checkpoint(path_whole);
  std::ifstream fa(again, std::ios::binary), fb(path_whole, std::ios::binary);
  const std::string a((std::istreambuf_iterator<char>(fa)), {}),
      b((std::istreambuf_iterator<char>(fb)), {});
  EXPECT_EQ(a, b);
  // The format is 07: a file claiming 04 is refused with a clear message.
  std::string old = a;
  old[7] = '4';
  const auto old_path = temp_path("bonded_old.bin");
  std::ofstream(old_path, std::ios::binary) << old;
  try {
    resumed->load_checkpoint(old_path);
    ADD_FAILURE() << "a format-04 checkpoint was accepted";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("version 04 ('AUGDEM04'): expected version 07"),
              std::string::npos)
        << e.what();
  }
}

TEST(BondEngine, NoBondsLeavesTheEngineUnchanged) {
  // Bond parameters set and a formation that finds no pair (an overlap of half the radius is
  // asked for): the run is bit-identical to one that never heard of bonds. Then one bond of a
  // pair of the bed changes it (so the comparison can fail).
  const Config cfg = Config::from_string(
      "", "test", {"bed.box_m=[0.03, 0.03, 0.2]", "bed.fill_hi_m=[0.0275, 0.0275, 0.03]"});
  auto plain = make_bed(cfg, 4);
  auto empty = make_bed(cfg, 4);
  auto bonded = make_bed(cfg, 4);
  plain->run(800);
  empty->run(800);
  bonded->run(800);
  empty->set_bond_parameters(soft_params(1e5));
  EXPECT_EQ(empty->form_bonds(-0.5), 0u);
  bonded->set_bond_parameters(soft_params(1e5));
  EXPECT_GT(bonded->form_bonds(0.2), 0u);
  plain->run(400);
  empty->run(400);
  bonded->run(400);
  EXPECT_TRUE(auger::dem::test_support::same_state(*plain, *empty));
  EXPECT_FALSE(auger::dem::test_support::same_state(*plain, *bonded));
}

TEST(BondEngine, BondConfigErrorsNameTheKey) {
  auto message = [](const std::string& set) {
    try {
      const Config cfg = Config::from_string("", "test.toml", {set});
      read_bonds(cfg);
    } catch (const InputError& e) {
      return std::string(e.what());
    }
    return std::string();
  };
  for (const char* set :
       {"bonds.normal_stiffness_pa_m=-1.0", "bonds.shear_stiffness_pa_m=0.0",
        "bonds.radius_multiplier=0.0", "bonds.tensile_strength_pa=-5.0",
        "bonds.shear_strength_pa=\"strong\"", "bonds.damping_ratio=1.5",
        "bonds.formation_gap_ratio=2.0", "bonds.depth_band_m=0.0", "bonds.steps_per_period=2.0",
        "bonds.enabled=1", "bonds.scenarios=[\"heap\"]", "bonds.step_bound=\"power\"",
        "bonds.healing.pressure_pa=-1.0", "bonds.healing.time_s=-0.1",
        "bonds.healing.strength_ratio=0.0", "bonds.healing.check_interval_s=0.0",
        "bonds.healing.step_margin=1.5"}) {
    const std::string msg = message(set);
    const std::string key(set, std::string(set).find('='));
    EXPECT_NE(msg.find(key), std::string::npos) << set << " -> " << msg;
  }
  EXPECT_EQ(message("bonds.enabled=true"), "");
  const BondConfig b = read_bonds(
      Config::from_string("", "t", {"bonds.enabled=true", "bonds.scenarios=[\"cone\"]"}));
  EXPECT_TRUE(b.applies("cone"));
  EXPECT_FALSE(b.applies("drill"));
  EXPECT_FALSE(b.applies("repose"));
  EXPECT_FALSE(read_bonds(Config::defaults()).applies("cone"));  // off by default
  EXPECT_EQ(read_bonds(Config::defaults()).step_bound, "lanczos");
}

TEST(BondEngine, BondedDrillBreaksBondsAndReportsThemByDepth) {
  // The small drilling case on a bed of single spheres and 2-sphere clumps (bonds between members
  // of different clumps), bonded after the bed is loaded; the same bed unbonded beside it.
  const auto cache = temp_path("drill_cache");
  const std::vector<std::string> soil{"soil.clump_weights=[1.0, 1.0, 0.0, 0.0]"};
  std::vector<std::string> bonded_sets = soil;
  for (const char* s : {"bonds.enabled=true", "bonds.normal_stiffness_pa_m=4.0e8",
                        "bonds.shear_stiffness_pa_m=1.6e8", "bonds.tensile_strength_pa=2.0e4",
                        "bonds.shear_strength_pa=2.0e4"})
    bonded_sets.emplace_back(s);
  ScenarioOptions opt;
  opt.quiet = true;
  const Config loose_cfg = test_support::small_drill(cache, soil);
  const Config bonded_cfg = test_support::small_drill(cache, bonded_sets);
  const auto loose =
      drill_summary(read_drill(loose_cfg), simulate_drill(read_drill(loose_cfg), opt));
  const auto bonded =
      drill_summary(read_drill(bonded_cfg), simulate_drill(read_drill(bonded_cfg), opt));
  EXPECT_EQ(loose["bonds_formed"], 0);
  EXPECT_EQ(loose["time_step_constraint"], "dem.jkr_adhesion_steps");  // the paper's JKR soil
  const auto formed = bonded["bonds_formed"].get<std::size_t>();
  const auto broken = bonded["bonds_broken"].get<std::size_t>();
  EXPECT_GT(formed,
            bonded["spheres"].get<std::size_t>());  // more than one bond per sphere on average
  EXPECT_GT(broken, 0u);
  EXPECT_LT(broken, formed);
  std::size_t sum_formed = 0, sum_broken = 0;
  for (const auto& band : bonded["bonds_by_depth"]) {
    sum_formed += band["formed"].get<std::size_t>();
    sum_broken += band["broken"].get<std::size_t>();
  }
  EXPECT_EQ(sum_formed, formed);
  EXPECT_EQ(sum_broken, broken);
  // The bonds set the step, and it is their limit.
  EXPECT_EQ(bonded["time_step_constraint"], "bonds");
  EXPECT_EQ(bonded["time_step_s"].get<double>(), bonded["bond_time_step_limit_s"].get<double>());
  // The default step comes from the Lanczos estimate (below the Gershgorin bound), 10 steps on it,
  // shortened for the bonds' damping (ζ 0.1 by default: the fastest mode's ratio is at most ζb).
  EXPECT_EQ(bonded["bond_step_bound"], "lanczos");
  const double w_l = bonded["bond_omega_lanczos_rad_s"].get<double>();
  const double zb = bonded["bond_damping_ratio_bound"].get<double>();
  EXPECT_LT(w_l, bonded["bond_omega_gershgorin_rad_s"].get<double>());
  EXPECT_GT(zb, 0.1);
  EXPECT_NEAR(bonded["time_step_s"].get<double>(),
              2 * kPi / (10 * w_l) * (std::sqrt(1 + zb * zb) - zb), 1e-12 / w_l);
  EXPECT_LT(bonded["time_step_s"].get<double>(), loose["time_step_s"].get<double>());
  EXPECT_EQ(bonded["contact_time_step_s"].get<double>(), loose["time_step_s"].get<double>());
  // Cutting an intact soil takes more torque than cutting the loose one.
  EXPECT_GT(bonded["max_torque_nm"].get<double>(), loose["max_torque_nm"].get<double>());
}

TEST(BondEngine, HealingDrillHealsPressedPairsAndKeepsItsStepMargin) {
  // The bonded small drill with [bonds.healing]: pairs pressed by the auger heal, the step keeps
  // the margin below the bond limit, and the summary's counts add up.
  const auto cache = temp_path("drill_cache");
  std::vector<std::string> sets{"soil.clump_weights=[1.0, 1.0, 0.0, 0.0]"};
  for (const char* s : {"bonds.enabled=true", "bonds.normal_stiffness_pa_m=4.0e8",
                        "bonds.shear_stiffness_pa_m=1.6e8", "bonds.tensile_strength_pa=2.0e4",
                        "bonds.shear_strength_pa=2.0e4", "bonds.healing.pressure_pa=1.0e3",
                        "bonds.healing.time_s=0.002", "bonds.healing.strength_ratio=0.5",
                        "bonds.healing.step_margin=0.8"})
    sets.emplace_back(s);
  ScenarioOptions opt;
  opt.quiet = true;
  const Config cfg = test_support::small_drill(cache, sets);
  const auto s = drill_summary(read_drill(cfg), simulate_drill(read_drill(cfg), opt));
  const auto healed = s["bonds_healed"].get<std::int64_t>();
  EXPECT_GT(healed, 0);
  EXPECT_GE(healed, s["bonds_healed_pairs"].get<std::int64_t>());
  EXPECT_GE(s["bonds_healed_pairs"].get<std::int64_t>(),
            s["bonds_healed_new_pairs"].get<std::int64_t>());
  EXPECT_GE(s["bond_breaks"].get<std::int64_t>(), s["bonds_broken"].get<std::int64_t>());
  // Every record is a bed bond or a new healed pair; intact now = records − those broken now.
  EXPECT_LE(s["bonds_intact_now"].get<std::size_t>(),
            s["bonds_formed"].get<std::size_t>() + s["bonds_healed_new_pairs"].get<std::size_t>());
  EXPECT_EQ(s["time_step_constraint"], "bonds");
  const double w_l = s["bond_omega_lanczos_rad_s"].get<double>();
  const double zb = s["bond_damping_ratio_bound"].get<double>();
  EXPECT_NEAR(s["time_step_s"].get<double>(),
              0.8 * 2 * kPi / (10 * w_l) * (std::sqrt(1 + zb * zb) - zb), 1e-12 / w_l);
  // The re-estimates saw the bonded system and its step never fell below the run's.
  EXPECT_GE(s["bond_healing_omega_max_rad_s"].get<double>(), w_l);
  EXPECT_GT(s["bond_healing_step_required_min_s"].get<double>(), s["time_step_s"].get<double>());
}
