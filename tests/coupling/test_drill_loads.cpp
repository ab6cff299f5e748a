// A drilling run's drill_loads.h5 into blade loads (coupling/drill_loads.hpp), on stand-in files
// written with the names of core/drill_loads_file.hpp as dem/scenario_drill.cpp writes them: the
// stored corners give the run's triangles exactly; an old file without them is rebuilt from its
// config to the same bits; a file whose mesh cannot be rebuilt falls back to surface normals;
// only flight triangles are kept, moved into the FE frame; bad files are InputErrors. Then the
// surfaces of the flight in helix coordinates (coupling/blade_surface.hpp) and the maps and
// fields of coupling/analysis_maps.hpp.
#include <gtest/gtest.h>
#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <numbers>
#include <string>
#include <vector>

#include "core/config.hpp"
#include "core/drill_loads_file.hpp"
#include "core/error.hpp"
#include "coupling/analysis_maps.hpp"
#include "coupling/blade_surface.hpp"
#include "coupling/drill_loads.hpp"
#include "io/hdf5.hpp"
#include "meshes/auger.hpp"

namespace cp = auger::coupling;
namespace dl = auger::drill_loads;
namespace fs = std::filesystem;

namespace {

constexpr double kPi = std::numbers::pi;

// A small auger (as the quick drilling tests use) so the mesh is built in milliseconds.
const std::vector<std::string> kSmallAuger = {
    "auger.outer_diameter_m=0.03", "auger.shaft_diameter_m=0.01",
    "auger.pitch_m=0.02",          "auger.turns=1.5",
    "auger.tip_length_m=0.01",     "auger.max_edge_m=0.004"};

auger::Config small_config(std::vector<std::string> extra = {}) {
  std::vector<std::string> sets = kSmallAuger;
  sets.insert(sets.end(), extra.begin(), extra.end());
  return auger::Config::from_string("", "test", sets);
}

fs::path scratch(const std::string& name) {
  const fs::path dir =
      fs::temp_directory_path() / ("auger_drill_loads_" + name + "_" + std::to_string(::getpid()));
  fs::remove_all(dir);
  fs::create_directories(dir);
  return dir;
}

/// The force ON the auger on triangle `tri` at sample `k`: into the surface, growing with k (so
/// the last sample has the largest torque).
Eigen::Vector3d stand_in_force(const auger::meshes::TriMesh& m, std::size_t tri, std::size_t k) {
  return -(0.01 * static_cast<double>(k + 1) * static_cast<double>(tri % 7 + 1)) * m.normal(tri) +
         Eigen::Vector3d(0.002 * static_cast<double>(k + 1), 0.0, 0.0);
}

/// drill_loads.h5 in `dir` for the auger of `mesh_cfg`, with `stored_cfg` as the run's config.
void write_stand_in(const fs::path& dir, const auger::Config& mesh_cfg,
                    const auger::Config& stored_cfg, bool with_corners, std::size_t samples = 3) {
  const auger::meshes::AugerMesh a = auger::meshes::load_auger_parts(mesh_cfg);
  const std::size_t n = a.mesh.size();
  std::vector<double> centroid, corners, area, part, wear, time, force;
  for (std::size_t t = 0; t < n; ++t) {
    const Eigen::Vector3d c = a.mesh.centroid(t);
    centroid.insert(centroid.end(), {c.x(), c.y(), c.z()});
    for (const int v : a.mesh.triangles[t]) {
      const Eigen::Vector3d& x = a.mesh.vertices[std::size_t(v)];
      corners.insert(corners.end(), {x.x(), x.y(), x.z()});
    }
    area.push_back(a.mesh.area(t));
    part.push_back(a.part[t]);
    wear.push_back(1e-12 * static_cast<double>(t + 1));
  }
  for (std::size_t k = 0; k < samples; ++k) {
    time.push_back(0.1 * static_cast<double>(k));
    for (std::size_t t = 0; t < n; ++t) {
      const Eigen::Vector3d f = stand_in_force(a.mesh, t, k);
      force.insert(force.end(), {f.x(), f.y(), f.z()});
    }
  }
  auger::io::H5Results h5(dir / dl::kFileName, stored_cfg.to_toml(), 1);
  h5.write_array(dl::kCentroid, centroid, 3);
  if (with_corners) h5.write_array(dl::kVertices, corners, 9);
  h5.write_array(dl::kArea, area);
  h5.write_array(dl::kPart, part);
  h5.write_array(dl::kWearVolume, wear);
  h5.write_array(dl::kTime, time);
  h5.write_array(dl::kForce, force, 3);
  h5.close();
}

std::size_t flight_triangles(const auger::meshes::AugerMesh& a) {
  return static_cast<std::size_t>(
      std::count(a.part.begin(), a.part.end(), int(auger::meshes::kFlight)));
}

}  // namespace

TEST(DrillLoads, StoredCornersAreTheRunsFlightTrianglesInTheFeFrame) {
  const fs::path dir = scratch("stored");
  const auger::Config cfg = small_config();
  write_stand_in(dir, cfg, cfg, true);
  const cp::BladeLoads d = cp::read_blade_loads(dir, cp::read_coupling(cfg));
  const auger::meshes::AugerMesh a = auger::meshes::load_auger_parts(cfg);
  const double z0 = auger::meshes::read_auger(cfg).helicoid().z_start_m;
  EXPECT_EQ(d.corners_source, "stored");
  ASSERT_EQ(d.triangles(), flight_triangles(a));
  ASSERT_EQ(d.corners.size(), d.triangles());
  ASSERT_EQ(d.normal.size(), d.triangles());
  EXPECT_DOUBLE_EQ(d.blade.z_start_m, z0);
  std::size_t i = 0;
  for (std::size_t t = 0; t < a.mesh.size(); ++t) {
    if (a.part[t] != auger::meshes::kFlight) continue;
    for (int v = 0; v < 3; ++v) {
      const Eigen::Vector3d expected =
          a.mesh.vertices[std::size_t(a.mesh.triangles[t][std::size_t(v)])] -
          Eigen::Vector3d(0, 0, z0);
      EXPECT_EQ(d.corners[i][std::size_t(v)], expected) << "triangle " << t;
    }
    EXPECT_EQ(d.normal[i], a.mesh.normal(t));
    EXPECT_EQ(d.series.centroid[i], a.mesh.centroid(t) - Eigen::Vector3d(0, 0, z0));
    ++i;
  }
  fs::remove_all(dir);
}

TEST(DrillLoads, AnOldFileWithoutCornersIsRebuiltFromItsConfigToTheSameBits) {
  const fs::path with = scratch("with"), without = scratch("without");
  const auger::Config cfg = small_config();
  write_stand_in(with, cfg, cfg, true);
  write_stand_in(without, cfg, cfg, false);
  const cp::BladeLoads a = cp::read_blade_loads(with, cp::read_coupling(cfg));
  const cp::BladeLoads b = cp::read_blade_loads(without, cp::read_coupling(cfg));
  EXPECT_EQ(b.corners_source, "rebuilt");
  ASSERT_EQ(a.corners.size(), b.corners.size());
  for (std::size_t i = 0; i < a.corners.size(); ++i) {
    for (int v = 0; v < 3; ++v)
      EXPECT_EQ(a.corners[i][std::size_t(v)], b.corners[i][std::size_t(v)]);
    EXPECT_EQ(a.normal[i], b.normal[i]);
  }
  fs::remove_all(with);
  fs::remove_all(without);
}

TEST(DrillLoads, AMeshThatCannotBeRebuiltFallsBackToTheSurfaceNormals) {
  // The run's config says a finer mesh than the triangles in the file (a builder change).
  const fs::path dir = scratch("mismatch");
  const auger::Config mesh_cfg = small_config();
  write_stand_in(dir, mesh_cfg, small_config({"auger.max_edge_m=0.003"}), false);
  const cp::BladeLoads d = cp::read_blade_loads(dir, cp::read_coupling(mesh_cfg));
  EXPECT_EQ(d.corners_source, "none");
  EXPECT_TRUE(d.corners.empty());
  ASSERT_EQ(d.normal.size(), d.triangles());
  // The estimated normals are those of the true triangles wherever a triangle lies on one face.
  const auger::meshes::AugerMesh a = auger::meshes::load_auger_parts(mesh_cfg);
  std::size_t i = 0, close = 0;
  for (std::size_t t = 0; t < a.mesh.size(); ++t) {
    if (a.part[t] != auger::meshes::kFlight) continue;
    EXPECT_NEAR(d.normal[i].norm(), 1.0, 1e-12);
    close += d.normal[i].dot(a.mesh.normal(t)) > 0.9;
    ++i;
  }
  EXPECT_GT(static_cast<double>(close), 0.9 * static_cast<double>(d.triangles()));
  fs::remove_all(dir);
}

TEST(DrillLoads, ThePeakTorqueWindowIsTheLastSampleOfTheStandIn) {
  const fs::path dir = scratch("window");
  const auger::Config cfg = small_config();
  write_stand_in(dir, cfg, cfg, true, 4);
  const cp::BladeLoads d =
      cp::read_blade_loads(dir, cp::read_coupling(cfg));  // default: peak_torque
  EXPECT_EQ(d.window_name, "peak_torque");
  EXPECT_EQ(d.choice.peak_sample, 3u);
  ASSERT_EQ(d.series.force.size(), 4u);
  ASSERT_EQ(d.window.size(), d.triangles());
  for (std::size_t i = 0; i < d.window.size(); ++i)
    EXPECT_EQ(d.window.force[i], d.series.force[3][i]);
  fs::remove_all(dir);
}

TEST(DrillLoads, AFolderWithoutTheFileOrWithDisagreeingSizesIsAnInputError) {
  const fs::path dir = scratch("bad");
  const auger::Config cfg = small_config();
  try {
    cp::read_blade_loads(dir, cp::read_coupling(cfg));
    FAIL() << "expected an InputError";
  } catch (const auger::InputError& e) {
    EXPECT_NE(std::string(e.what()).find(dl::kFileName), std::string::npos) << e.what();
  }
  {
    auger::io::H5Results h5(dir / dl::kFileName, cfg.to_toml(), 1);
    h5.write_array(dl::kCentroid, {0, 0, 0, 1, 1, 1}, 3);
    h5.write_array(dl::kArea, {1.0});  // two triangles, one area
    h5.write_array(dl::kPart, {1.0, 1.0});
    h5.write_array(dl::kWearVolume, {0.0, 0.0});
    h5.write_array(dl::kTime, {0.0});
    h5.write_array(dl::kForce, {0, 0, 0, 0, 0, 0}, 3);
    h5.close();
  }
  try {
    cp::read_blade_loads(dir, cp::read_coupling(cfg));
    FAIL() << "expected an InputError";
  } catch (const auger::InputError& e) {
    EXPECT_NE(std::string(e.what()).find("disagree"), std::string::npos) << e.what();
  }
  fs::remove_all(dir);
}

TEST(BladeSurface, TheHelixFrameIsOrthonormalWithTheHelicoidsNormal) {
  auger::meshes::HelicoidParam h;
  h.r_inner_m = 0.0125, h.r_outer_m = 0.04, h.pitch_m = 0.06, h.thickness_m = 0.003, h.turns = 2.5;
  for (double r : {0.0125, 0.025, 0.04})
    for (double th : {0.0, 1.0, 4.0, 14.0}) {
      const cp::HelixFrame e = cp::helix_frame({r, th, 0.0}, h.pitch_m);
      EXPECT_NEAR(e.normal.norm(), 1.0, 1e-14);
      EXPECT_NEAR(e.radial.norm(), 1.0, 1e-14);
      EXPECT_NEAR(e.along.norm(), 1.0, 1e-14);
      EXPECT_NEAR(e.normal.dot(e.radial), 0.0, 1e-14);
      EXPECT_NEAR(e.normal.dot(e.along), 0.0, 1e-14);
      EXPECT_NEAR(e.radial.dot(e.along), 0.0, 1e-14);
      EXPECT_LT((e.normal - h.normal(r, th)).norm(), 1e-14);
    }
}

TEST(BladeSurface, PointsOnEachSurfaceOfTheFlightAreClassifiedWithTheirOutwardNormal) {
  auger::meshes::HelicoidParam h;
  h.r_inner_m = 0.0125, h.r_outer_m = 0.04, h.pitch_m = 0.06, h.thickness_m = 0.003, h.turns = 2.5;
  const auto at = [&](double r, double th, double s) {
    return cp::helix_coordinates(h.point(r, th, s), h.pitch_m);
  };
  const auto frame = [&](double r, double th) { return cp::helix_frame({r, th, 0.0}, h.pitch_m); };
  EXPECT_EQ(cp::surface_kind(at(0.02, 3.0, 1.0), h), cp::SurfaceKind::upper);
  EXPECT_EQ(cp::surface_kind(at(0.02, 3.0, -1.0), h), cp::SurfaceKind::lower);
  EXPECT_EQ(cp::surface_kind(at(0.04, 3.0, 0.0), h), cp::SurfaceKind::rim);
  EXPECT_EQ(cp::surface_kind(at(0.02, 0.01, 0.0), h), cp::SurfaceKind::end);
  EXPECT_EQ(cp::surface_kind(at(0.02, h.theta_end() - 0.01, 0.0), h), cp::SurfaceKind::end);
  EXPECT_LT((cp::surface_normal(at(0.02, 3.0, 1.0), h) - frame(0.02, 3.0).normal).norm(), 1e-9);
  EXPECT_LT((cp::surface_normal(at(0.02, 3.0, -1.0), h) + frame(0.02, 3.0).normal).norm(), 1e-9);
  EXPECT_LT((cp::surface_normal(at(0.04, 3.0, 0.0), h) - frame(0.04, 3.0).radial).norm(), 1e-9);
  EXPECT_LT((cp::surface_normal(at(0.02, 0.01, 0.0), h) + frame(0.02, 0.01).along).norm(), 1e-9);
  const double end = h.theta_end() - 0.01;
  EXPECT_LT((cp::surface_normal(at(0.02, end, 0.0), h) - frame(0.02, end).along).norm(), 1e-9);
}

TEST(AnalysisMaps, DemFieldsAreTheNormalPressureAndTheWearPerHole) {
  const fs::path dir = scratch("fields");
  const auger::Config cfg = small_config();
  write_stand_in(dir, cfg, cfg, true);
  const cp::BladeLoads d = cp::read_blade_loads(dir, cp::read_coupling(cfg));
  const cp::DemFields f = cp::dem_fields(d, 0.5);
  ASSERT_EQ(f.pressure_pa.size(), d.triangles());
  for (std::size_t i = 0; i < d.triangles(); ++i) {
    EXPECT_DOUBLE_EQ(f.pressure_pa[i],
                     std::abs(d.window.force[i].dot(d.normal[i])) / d.window.area_m2[i]);
    EXPECT_DOUBLE_EQ(f.wear_per_hole_m[i], d.window.wear_volume_m3[i] / d.window.area_m2[i] / 0.5);
  }
  // The maps mark the largest value of each field; the .vtp is written beside them.
  const nlohmann::json maps = cp::write_dem_maps(dir, d, f, "stand-in");
  EXPECT_TRUE(fs::exists(dir / "wear_map.svg"));
  EXPECT_TRUE(fs::exists(dir / "pressure_map.svg"));
  EXPECT_DOUBLE_EQ(maps["pressure"]["value"].get<double>(),
                   *std::max_element(f.pressure_pa.begin(), f.pressure_pa.end()));
  EXPECT_DOUBLE_EQ(maps["wear"]["value"].get<double>(),
                   *std::max_element(f.wear_per_hole_m.begin(), f.wear_per_hole_m.end()));
  cp::write_dem_vtp(dir / "dem_loads.vtp", d, f);
  EXPECT_GT(fs::file_size(dir / "dem_loads.vtp"), 0u);
  fs::remove_all(dir);
}

TEST(AnalysisMaps, StressMapsMarkTheLargestStressAndTheSmallestSafetyFactor) {
  const fs::path dir = scratch("stress");
  auger::meshes::HelicoidParam h;
  h.r_inner_m = 0.0125, h.r_outer_m = 0.04, h.pitch_m = 0.06, h.thickness_m = 0.003, h.turns = 1.0;
  cp::StressField field;
  field.sample_points_1d = {0.0, 1.0};
  field.yield_pa = 235e6;
  field.required_safety_factor = 1.5;
  const double c = h.pitch_m / (2 * kPi);
  for (int j = 0; j < 2; ++j) {
    cp::StressCell cell;
    cell.r_lo_m = 0.0125, cell.r_hi_m = 0.04;
    cell.theta_lo_rad = kPi * j, cell.theta_hi_rad = kPi * (j + 1);
    cell.samples_1d = 2;
    cell.sample_max_pa = {10e6 * (j + 1), 20e6 * (j + 1), 5e6, 40e6 * (j + 1)};
    cell.max_von_mises_pa = 40e6 * (j + 1);
    cell.at_m = {0.04 * std::cos(kPi * (j + 1)), 0.04 * std::sin(kPi * (j + 1)), c * kPi * (j + 1)};
    field.cells.push_back(cell);
  }
  const nlohmann::json maps = cp::write_stress_maps(dir, field, h, "stand-in");
  EXPECT_DOUBLE_EQ(maps["stress"]["value"].get<double>(), 80e6);
  EXPECT_DOUBLE_EQ(maps["safety"]["value"].get<double>(), 235e6 / 80e6);
  EXPECT_NEAR(maps["stress"]["r_m"].get<double>(), 0.04, 1e-9);
  field.cells[1].sample_max_pa.pop_back();  // three samples for a 2 × 2 grid
  EXPECT_THROW(cp::write_stress_maps(dir, field, h, "bad"), auger::RunError);
  fs::remove_all(dir);
}
