// Small FEM cases: cantilever against beam theory, coarse annular plate against Kirchhoff,
// load balance, the blade under the default test load, nodal forces and bad input.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <numbers>

#include "core/config.hpp"
#include "core/error.hpp"
#include "fem/elasticity.hpp"
#include "fem/verification.hpp"
#include "meshes/auger.hpp"

namespace {
using namespace auger::fem;

TEST(Cantilever, TipDeflectionAndStressMatchBeamTheory) {
  const Cantilever beam = reference_cantilever();
  const auto r = solve_elasticity(cantilever_parameters(20));
  ASSERT_TRUE(r.probes.at(0).found);
  ASSERT_TRUE(r.probes.at(1).found);
  const double tip = -r.probes[0].displacement_m.z();
  // Converged, the solid sits 0.8 % below the Timoshenko beam (its built-in end also stops the
  // Poisson contraction); 20 cells are at −1.0 %.
  EXPECT_NEAR(tip / beam.tip_deflection_m(), 1.0, 0.015)
      << tip << " vs " << beam.tip_deflection_m();
  EXPECT_NEAR(r.probes[1].stress_pa(0, 0) / beam.surface_stress_pa(0.5 * beam.length_m), 1.0, 0.01);
  // Statics: the weld carries the tip force and the moment P L.
  EXPECT_NEAR(r.clamp_force_n.z() / beam.tip_force_n, 1.0, 1e-6);
  EXPECT_NEAR(std::abs(r.clamp_bending_moment_nm) / (beam.tip_force_n * beam.length_m), 1.0, 1e-6);
}

TEST(Cantilever, LinearElementsLockAndQ2DoesNot) {
  // Q1 hexes are far too stiff in bending at this aspect ratio: the reason for Q2.
  const Cantilever beam = reference_cantilever();
  const auto q1 = solve_elasticity(cantilever_parameters(20, 1));
  const auto q2 = solve_elasticity(cantilever_parameters(20, 2));
  const double e1 = std::abs(-q1.probes.at(0).displacement_m.z() / beam.tip_deflection_m() - 1.0);
  const double e2 = std::abs(-q2.probes.at(0).displacement_m.z() / beam.tip_deflection_m() - 1.0);
  EXPECT_GT(e1, 0.05);
  EXPECT_LT(e2, 0.015);
}

TEST(Solver, AmgPreconditionersAgreeWithDirect) {
  // CG + hypre BoomerAMG and CG + PETSc GAMG (rigid-body modes) reach the MUMPS solution.
  auto p = cantilever_parameters(10);
  p.preconditioner = "mumps";
  const auto direct = solve_elasticity(p);
  for (const char* pc : {"boomeramg", "gamg"}) {
    SCOPED_TRACE(pc);
    p.preconditioner = pc;
    const auto r = solve_elasticity(p);
    EXPECT_GT(r.solver_iterations, 1);
    EXPECT_LE(r.solver_residual, 1e-9);
    EXPECT_NEAR(r.probes.at(0).displacement_m.z() / direct.probes.at(0).displacement_m.z(), 1.0,
                1e-6);
    EXPECT_NEAR(r.max_von_mises_pa / direct.max_von_mises_pa, 1.0, 1e-6);
  }
}

TEST(AnnularPlate, VerificationMeshWithinTwoPercentOfKirchhoff) {
  const AnnularPlate plate = reference_annular_plate();
  const auto rows = annular_plate_convergence(12, 1);
  ASSERT_EQ(rows.size(), 1u);
  EXPECT_LT(rows[0].deflection_rel_error, 0.02)
      << rows[0].deflection_m << " vs " << plate.max_deflection_m();
  EXPECT_LT(rows[0].radial_stress_rel_error, 0.02)
      << rows[0].radial_stress_pa << " vs " << plate.max_radial_stress_pa();
}

TEST(AnnularPlate, ReactionsBalanceThePressure) {
  const AnnularPlate plate = reference_annular_plate();
  auto p = annular_plate_parameters(4);
  const auto r = solve_elasticity(p);
  // The upper face's area is π (a² − b²); the pressure pushes down, the weld pulls up. The
  // quadratic mapping of 16 cells around the circle misses its area by ~5e-5.
  const double load = plate.pressure_pa * std::numbers::pi *
                      (plate.r_outer_m * plate.r_outer_m - plate.r_inner_m * plate.r_inner_m);
  EXPECT_NEAR(r.clamp_force_n.z() / load, 1.0, 2e-4);
  EXPECT_NEAR(r.clamp_force_n.x() / load, 0.0, 1e-8);
  EXPECT_NEAR(r.clamp_force_n.y() / load, 0.0, 1e-8);
  // Axisymmetric: the rim deflects the same at every angle.
  p.probes = {
      Eigen::Vector3d(plate.r_outer_m, 0, 0), Eigen::Vector3d(0, plate.r_outer_m, 0),
      Eigen::Vector3d(-plate.r_outer_m * std::sqrt(0.5), -plate.r_outer_m * std::sqrt(0.5), 0)};
  const auto s = solve_elasticity(p);
  for (const auto& probe : s.probes) {
    ASSERT_TRUE(probe.found);
    EXPECT_NEAR(probe.displacement_m.z() / s.probes[0].displacement_m.z(), 1.0, 2e-3);
  }
}

TEST(Blade, DefaultBladeUnderTestLoad) {
  const auto cfg = auger::Config::defaults();
  auto p = read_parameters(cfg);
  const auto& g = std::get<BladeGeometry>(p.shape);
  EXPECT_DOUBLE_EQ(g.r_outer_m, 0.040);
  EXPECT_DOUBLE_EQ(g.r_inner_m, 0.0125);
  EXPECT_NEAR(p.steel.youngs_modulus_pa, 206.44e9, 1e6);  // 2 G (1 + ν), Table 2
  p.mesh.cells_per_turn = 16;                             // coarse for a quick test
  const auto r = solve_elasticity(p);
  EXPECT_GT(r.dofs, 0);
  EXPECT_GT(r.max_von_mises_pa, 0.0);
  EXPECT_GT(r.max_displacement_m, 0.0);
  EXPECT_NEAR(r.safety_factor, p.steel.yield_strength_pa / r.max_von_mises_pa,
              1e-9 * r.safety_factor);
  // The weld carries the whole pressure resultant; on the helicoid's upper face its axial part is
  // p × (projected annulus area) × turns.
  const double projected =
      std::numbers::pi * (g.r_outer_m * g.r_outer_m - g.r_inner_m * g.r_inner_m) * g.turns;
  EXPECT_NEAR(r.clamp_force_n.z() / (p.pressure_pa * projected), 1.0, 0.02);
  // Thin-plate scale: the root stress of a clamped strip of the blade's width under the same
  // pressure, 3 q w² / t², bounds the stress level within a factor of a few.
  const double w = g.r_outer_m - g.r_inner_m;
  const double strip_root_stress = 3 * p.pressure_pa * w * w / (g.thickness_m * g.thickness_m);
  EXPECT_GT(r.max_von_mises_pa, 0.3 * strip_root_stress);
  EXPECT_LT(r.max_von_mises_pa, 3.0 * strip_root_stress);
  // Per-cell stress for the maps: one entry per cell, chart boxes tiling r × θ of the blade,
  // in-plane samples bounded by the cell maximum, and the largest cell value the reported maximum.
  ASSERT_EQ(static_cast<long long>(r.cell_stress.size()), r.cells);
  ASSERT_EQ(r.cell_sample_points_1d.size(), std::size_t(p.element_degree + 1));
  EXPECT_DOUBLE_EQ(r.cell_sample_points_1d.front(), 0.0);
  EXPECT_DOUBLE_EQ(r.cell_sample_points_1d.back(), 1.0);
  double box_area = 0, cell_max = 0;
  for (const auto& c : r.cell_stress) {
    EXPECT_GE(c.width_lo_m, g.r_inner_m - 1e-12);
    EXPECT_LE(c.width_hi_m, g.r_outer_m + 1e-12);
    EXPECT_GE(c.along_lo, -1e-12);
    EXPECT_LE(c.along_hi, 2 * std::numbers::pi * g.turns + 1e-12);
    box_area += (c.width_hi_m - c.width_lo_m) * (c.along_hi - c.along_lo);
    ASSERT_EQ(c.sample_max_pa.size(), std::size_t(c.samples_1d * c.samples_1d));
    const double sample_max = *std::max_element(c.sample_max_pa.begin(), c.sample_max_pa.end());
    EXPECT_DOUBLE_EQ(sample_max, c.max_von_mises_pa);
    cell_max = std::max(cell_max, c.max_von_mises_pa);
  }
  EXPECT_NEAR(box_area, (g.r_outer_m - g.r_inner_m) * 2 * std::numbers::pi * g.turns, 1e-9);
  EXPECT_DOUBLE_EQ(cell_max, r.max_von_mises_pa);
}

TEST(Blade, NodalForcesKeepTheirResultant) {
  ElasticityParameters p = annular_plate_parameters(4);
  p.pressure_pa = 0;
  BladeModel model(p);
  const FeSurface surface = model.loaded_surface();
  ASSERT_FALSE(surface.nodes.empty());
  ASSERT_FALSE(surface.quads.empty());
  for (const auto& q : surface.quads)
    for (int i : q) ASSERT_TRUE(i >= 0 && i < int(surface.nodes.size()));
  // A vertical force on every node of the upper face (z = +t/2), nothing elsewhere.
  std::vector<Eigen::Vector3d> f(surface.nodes.size(), Eigen::Vector3d::Zero());
  double total = 0;
  const double t = std::get<BladeGeometry>(p.shape).thickness_m;
  for (std::size_t i = 0; i < surface.nodes.size(); ++i)
    if (std::abs(surface.nodes[i].z() - 0.5 * t) < 1e-9 &&
        surface.nodes[i].head<2>().norm() > 0.0125 + 1e-9) {
      f[i] = Eigen::Vector3d(0, 0, -0.01);
      total += 0.01;
    }
  ASSERT_GT(total, 0);
  model.set_nodal_forces(f);
  const auto r = model.run();
  // The weld reaction balances exactly what was applied (nodes on the weld carry nothing).
  EXPECT_NEAR(r.clamp_force_n.z() / total, 1.0, 1e-6);
  EXPECT_GT(r.max_displacement_m, 0);
  EXPECT_THROW(model.set_nodal_forces(std::vector<Eigen::Vector3d>(3)), auger::InputError);
}

// One reader of [auger] for the DEM mesh and the FE blade: the same values pass, the same values
// fail with the same message (fem/ used to accept 0.05 turns that meshes/ refused).
TEST(Config, TheFeBladeReadsAugerWithTheMeshesRules) {
  const auto message = [](auto&& read, const std::string& toml) {
    try {
      read(auger::Config::from_string(toml, "a.toml"));
    } catch (const auger::InputError& e) {
      return std::string(e.what());
    }
    return std::string();
  };
  const auto fe = [](const auger::Config& c) { read_blade(c); };
  const auto dem = [](const auger::Config& c) { auger::meshes::read_auger(c); };
  for (const std::string toml :
       {"[auger]\nturns = 0.07\n", "[auger]\nblade_thickness_m = 0.03\n",
        "[auger]\npitch_m = 0.0\n", "[auger]\nshaft_diameter_m = 0.09\n"}) {
    const std::string m = message(fe, toml);
    EXPECT_NE(m, "") << toml;
    EXPECT_EQ(m, message(dem, toml)) << toml;
    EXPECT_NE(m.find("a.toml"), std::string::npos) << m;
  }
  const BladeGeometry b = read_blade(auger::Config::defaults());
  const auger::meshes::HelicoidParam h =
      auger::meshes::read_auger(auger::Config::defaults()).helicoid();
  EXPECT_EQ(b.r_inner_m, h.r_inner_m);
  EXPECT_EQ(b.r_outer_m, h.r_outer_m);
  EXPECT_EQ(b.pitch_m, h.pitch_m);
  EXPECT_EQ(b.thickness_m, h.thickness_m);
  EXPECT_EQ(b.turns, h.turns);
  // The FE chart has one pitch: a varying pitch is refused, naming the key.
  EXPECT_NE(message(fe, "[auger]\npitch_end_m = 0.09\n").find("auger.pitch_end_m"),
            std::string::npos);
  EXPECT_EQ(message(dem, "[auger]\npitch_end_m = 0.09\n"), "");
}

TEST(Config, BadValuesAreInputErrors) {
  EXPECT_THROW(read_parameters(auger::Config::from_string("[fem]\nelement_degree = 9\n")),
               auger::InputError);
  EXPECT_THROW(read_parameters(auger::Config::from_string("[fem]\npreconditioner = \"ilu\"\n")),
               auger::InputError);
  EXPECT_THROW(read_blade(auger::Config::from_string("[auger]\nshaft_diameter_m = 0.09\n")),
               auger::InputError);
  EXPECT_THROW(read_blade(auger::Config::from_string("[auger]\npitch_m = 0.0\n")),
               auger::InputError);
  try {
    read_parameters(auger::Config::from_string("[fem]\nyield_strength_pa = -5.0\n", "my.toml"));
    FAIL() << "no error";
  } catch (const auger::InputError& e) {
    const std::string m = e.what();
    EXPECT_NE(m.find("my.toml"), std::string::npos) << m;
    EXPECT_NE(m.find("fem.yield_strength_pa"), std::string::npos) << m;
  }
  ElasticityParameters p;
  p.steel.poisson_ratio = 0.5;
  EXPECT_THROW(p.check(), auger::InputError);
}
}  // namespace
