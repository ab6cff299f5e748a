// TriMesh geometry, primitives and STL I/O against closed forms (areas, volumes, orientation).
#include <gtest/gtest.h>
#include <unistd.h>

#include <Eigen/Geometry>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <numbers>
#include <string>

#include "core/error.hpp"
#include "meshes/trimesh.hpp"

using namespace auger::meshes;
namespace fs = std::filesystem;

namespace {
fs::path temp_dir() {
  fs::path d = fs::temp_directory_path() / ("auger_test_meshes_" + std::to_string(::getpid()));
  fs::create_directories(d);
  return d;
}

std::string error_of(const fs::path& p) {
  try {
    read_stl(p);
  } catch (const auger::InputError& e) {
    return e.what();
  }
  return "";
}

void write_text(const fs::path& p, const std::string& s) {
  std::ofstream(p, std::ios::binary) << s;
}

// True when every edge used by one triangle only lies at height z.
bool boundary_only_at_z(const TriMesh& m, double z, double tol) {
  for (const auto& e : boundary_edges(m))
    if (std::abs(m.vertices[e[0]].z() - z) > tol || std::abs(m.vertices[e[1]].z() - z) > tol)
      return false;
  return true;
}
}  // namespace

TEST(TriMesh, NormalAreaCentroidOfOneTriangle) {
  TriMesh m;
  m.vertices = {{0, 0, 0}, {2, 0, 0}, {0, 1, 0}};
  m.triangles = {{0, 1, 2}};
  EXPECT_DOUBLE_EQ(m.area(0), 1.0);
  EXPECT_TRUE(m.normal(0).isApprox(Eigen::Vector3d(0, 0, 1)));
  EXPECT_TRUE(m.centroid(0).isApprox(Eigen::Vector3d(2.0 / 3, 1.0 / 3, 0)));
  EXPECT_FALSE(m.is_watertight());
}

TEST(TriMesh, ClosedBoxIsWatertightWithOutwardNormalsAndItsVolume) {
  const Eigen::Vector3d lo(-0.1, 0.2, 0.0), hi(0.2, 0.45, 0.1);
  TriMesh box = make_box(lo, hi, false, false, 0.03);
  EXPECT_TRUE(box.is_watertight());
  EXPECT_NEAR(box.volume(), 0.3 * 0.25 * 0.1, 1e-14);
  EXPECT_NEAR(surface_area(box), 2 * (0.3 * 0.25 + 0.3 * 0.1 + 0.25 * 0.1), 1e-13);
  EXPECT_LE(longest_edge(box), 0.03 * (1 + 1e-9));
  const Eigen::Vector3d centre = 0.5 * (lo + hi);
  for (std::size_t t = 0; t < box.size(); ++t)
    EXPECT_GT(box.normal(t).dot(box.centroid(t) - centre), 0);
}

TEST(TriMesh, InwardBoxHasNegativeVolumeAndOpenTopLeavesOnlyTheRim) {
  const Eigen::Vector3d lo(0, 0, 0), hi(0.1, 0.1, 0.05);
  TriMesh closed = make_box(lo, hi, false, true, 0.02);
  EXPECT_TRUE(closed.is_watertight());
  EXPECT_NEAR(closed.volume(), -0.1 * 0.1 * 0.05, 1e-15);
  TriMesh bin = make_box(lo, hi, true, true, 0.02);
  EXPECT_FALSE(bin.is_watertight());
  EXPECT_TRUE(boundary_only_at_z(bin, 0.05, 1e-12));
  const Eigen::Vector3d centre = 0.5 * (lo + hi);
  for (std::size_t t = 0; t < bin.size(); ++t)
    EXPECT_LT(bin.normal(t).dot(bin.centroid(t) - centre), 0);
}

TEST(TriMesh, CylinderBinHasInwardNormalsAPolygonalAreaAndAnOpenRim) {
  const double r = 0.1, z0 = 0.0, z1 = 0.08;
  const int n = 64;  // chord 9.8 mm < max_edge: the rim is not split
  TriMesh bin = make_cylinder_bin(r, z0, z1, n, true, 0.01);
  EXPECT_TRUE(boundary_only_at_z(bin, z1, 1e-12));
  EXPECT_EQ(boundary_edges(bin).size(), std::size_t(n));
  // A regular n-gon prism: side = n·chord·h, bottom = (n/2) r² sin(2π/n).
  const double chord = 2 * r * std::sin(std::numbers::pi / n);
  const double disc = 0.5 * n * r * r * std::sin(2 * std::numbers::pi / n);
  EXPECT_NEAR(surface_area(bin), n * chord * (z1 - z0) + disc, 1e-12);
  EXPECT_LE(longest_edge(bin), 0.01 * (1 + 1e-9));
  for (std::size_t t = 0; t < bin.size(); ++t) {
    const Eigen::Vector3d c = bin.centroid(t), nrm = bin.normal(t);
    if (c.z() < 1e-12) {
      EXPECT_GT(nrm.z(), 0.999);  // bottom points up, into the bin
    } else {
      EXPECT_LT(nrm.dot(Eigen::Vector3d(c.x(), c.y(), 0).normalized()), -0.99);  // towards the axis
    }
  }
  // A lid (the bottom disc of a second bin, mirrored onto the rim) closes it into an inward solid.
  TriMesh lid = make_cylinder_bin(r, 0.0, 1.0, n, true, 0.01);
  TriMesh disc_only;
  disc_only.vertices = lid.vertices;
  for (std::size_t t = 0; t < lid.size(); ++t)
    if (lid.centroid(t).z() < 1e-12) disc_only.triangles.push_back(lid.triangles[t]);
  disc_only.transform(Eigen::Vector3d(1, 1, -1).asDiagonal(), Eigen::Vector3d(0, 0, z1));
  bin.append(disc_only);
  bin.weld(1e-12);
  EXPECT_TRUE(bin.is_watertight());
  EXPECT_NEAR(bin.volume(), -disc * (z1 - z0), 1e-13);
}

TEST(TriMesh, RectangleNormalIsUCrossVAndAreaExact) {
  TriMesh plate = make_rectangle({0, 0, 0.2}, {0.3, 0, 0}, {0, 0.1, 0}, 0.05);
  EXPECT_NEAR(surface_area(plate), 0.03, 1e-14);
  for (std::size_t t = 0; t < plate.size(); ++t) EXPECT_GT(plate.normal(t).z(), 0.999999);
  EXPECT_LE(longest_edge(plate), 0.05 * (1 + 1e-9));
  EXPECT_EQ(boundary_edges(plate).size(), 2u * (9 + 3));  // 0.3/(0.05/√2) → 9 cells, 0.1 → 3
}

TEST(TriMesh, RefineKeepsAreaVolumeAndConformity) {
  TriMesh box = make_box({0, 0, 0}, {1, 0.5, 0.25}, false, false, 0);  // 12 triangles
  ASSERT_EQ(box.size(), 12u);
  ASSERT_TRUE(box.is_watertight());
  const double area = surface_area(box), volume = box.volume();
  const TriMesh coarse = box;
  std::vector<std::size_t> parent = refine_tracked(box, 0.07);
  EXPECT_GT(box.size(), 400u);
  EXPECT_EQ(parent.size(), box.size());
  EXPECT_LE(longest_edge(box), 0.07 * (1 + 1e-9));
  EXPECT_TRUE(box.is_watertight());  // no hanging vertices: every edge has its two triangles
  EXPECT_NEAR(surface_area(box), area, 1e-12);
  EXPECT_NEAR(box.volume(), volume, 1e-12);
  // Children lie in their parent's face: the same normal.
  for (std::size_t t = 0; t < box.size(); ++t)
    EXPECT_TRUE(box.normal(t).isApprox(coarse.normal(parent[t]), 1e-12));
  // refine_to is the same operation.
  TriMesh again = coarse;
  again.refine_to(0.07);
  EXPECT_EQ(again.size(), box.size());
}

TEST(TriMesh, WeldMergesCoincidentCornersAndDropsCollapsedTriangles) {
  TriMesh m;
  m.vertices = {{0, 0, 0}, {1, 0, 0}, {0, 1, 0}, {1, 0, 1e-12},
                {1, 1, 0}, {0, 1, 0}, {0, 0, 0}, {1e-13, 0, 0}};
  m.triangles = {{0, 1, 2}, {3, 4, 5}, {0, 6, 7}};
  const auto kept = weld_tracked(m, 1e-9);
  EXPECT_EQ(m.vertices.size(), 4u);
  ASSERT_EQ(m.size(), 2u);
  EXPECT_EQ(kept, (std::vector<std::size_t>{0, 1}));
  EXPECT_EQ(m.triangles[1][0], m.triangles[0][1]);  // the shared edge now shares indices
  EXPECT_EQ(m.triangles[1][2], m.triangles[0][2]);
}

TEST(TriMesh, TransformRotatesAndAMirrorKeepsOutwardOrientation) {
  TriMesh box = make_box({0, 0, 0}, {1, 2, 3}, false, false, 0);
  const Eigen::Matrix3d rot =
      Eigen::AngleAxisd(0.7, Eigen::Vector3d(1, 2, 3).normalized()).toRotationMatrix();
  box.transform(rot, {5, -1, 2});
  EXPECT_NEAR(box.volume(), 6.0, 1e-12);
  box.transform(Eigen::Vector3d(-1, 1, 1).asDiagonal(), Eigen::Vector3d::Zero());
  EXPECT_NEAR(box.volume(), 6.0, 1e-12);
  EXPECT_TRUE(box.is_watertight());
}

TEST(TriMesh, WatertightDetectsFlippedTriangleAndHole) {
  TriMesh box = make_box({0, 0, 0}, {1, 1, 1}, false, false, 0.5);
  ASSERT_TRUE(box.is_watertight());
  TriMesh flipped = box;
  std::swap(flipped.triangles[3][1], flipped.triangles[3][2]);
  EXPECT_FALSE(flipped.is_watertight());
  TriMesh holed = box;
  holed.triangles.pop_back();
  EXPECT_FALSE(holed.is_watertight());
}

TEST(Stl, BinaryRoundTripKeepsTopologyAndFloatPrecision) {
  TriMesh box = make_box({-0.05, -0.02, 0}, {0.05, 0.03, 0.04}, false, false, 0.01);
  box.name = "testbox";
  const fs::path p = temp_dir() / "box.stl";
  write_stl(p, box);
  EXPECT_EQ(fs::file_size(p), 84 + 50 * box.size());
  TriMesh back = read_stl(p);
  EXPECT_EQ(back.size(), box.size());
  EXPECT_EQ(back.vertices.size(), box.vertices.size());
  EXPECT_TRUE(back.is_watertight());
  EXPECT_NEAR(back.volume(), box.volume(), 1e-9);  // float32 corners: ~1e-8 m at 0.05 m
  for (std::size_t t = 0; t < box.size(); ++t) {
    EXPECT_LT((back.centroid(t) - box.centroid(t)).norm(), 1e-8);
    EXPECT_GT(back.normal(t).dot(box.normal(t)), 0.999999);
  }
  TriMesh mm = read_stl(p, 1000.0);  // scale
  EXPECT_NEAR(mm.volume(), box.volume() * 1e9,
              1e-6 * box.volume() * 1e9);  // float32: ~1e-7 relative
}

TEST(Stl, AsciiIsReadWithScaleAndWelded) {
  // A tetrahedron with 10 mm legs, outward corner order, a header name and uneven spacing.
  const std::string text =
      "solid tetra mm\n"
      " facet normal 0 0 -1\n  outer loop\n   vertex 0 0 0\n   vertex 0 10 0\n   vertex 10 0 0\n  "
      "endloop\n endfacet\n"
      " facet normal 0 -1 0\n  outer loop\n   vertex 0 0 0\n   vertex 10 0 0\n   vertex 0 0 10\n  "
      "endloop\n endfacet\n"
      " facet normal -1 0 0\n  outer loop\n   vertex 0 0 0\n   vertex 0 0 10\n   vertex 0 10 0\n  "
      "endloop\n endfacet\n"
      "facet normal 1 1 1\nouter loop\nvertex 10 0 0\nvertex 0 10 0\nvertex 0 0 "
      "10\nendloop\nendfacet\n"
      "endsolid tetra\n";
  const fs::path p = temp_dir() / "tetra.stl";
  write_text(p, text);
  TriMesh m = read_stl(p, 0.001);
  EXPECT_EQ(m.size(), 4u);
  EXPECT_EQ(m.vertices.size(), 4u);
  EXPECT_TRUE(m.is_watertight());
  EXPECT_NEAR(m.volume(), 0.01 * 0.01 * 0.01 / 6, 1e-18);
  EXPECT_EQ(m.name, "tetra mm");
  // ASCII → binary → read again: the same solid.
  const fs::path q = temp_dir() / "tetra_bin.stl";
  write_stl(q, m);
  TriMesh b = read_stl(q);
  EXPECT_TRUE(b.is_watertight());
  EXPECT_NEAR(b.volume(), m.volume(), 1e-6 * m.volume());  // float32 corners
}

TEST(Stl, BinaryThatStartsWithSolidIsStillBinary) {
  TriMesh box = make_box({0, 0, 0}, {1, 1, 1}, false, false, 0);
  const fs::path p = temp_dir() / "solid_header.stl";
  write_stl(p, box);
  {
    std::fstream f(p, std::ios::in | std::ios::out | std::ios::binary);
    f.write("solid trick", 11);
  }
  EXPECT_NEAR(read_stl(p).volume(), 1.0, 1e-6);
}

TEST(Stl, MalformedFilesAreInputErrorsNamingTheFile) {
  const fs::path d = temp_dir();
  write_text(d / "short.stl", "garbage");
  EXPECT_NE(error_of(d / "short.stl").find("short.stl"), std::string::npos);
  write_text(d / "bad_vertex.stl",
             "solid x\nfacet normal 0 0 1\nouter loop\nvertex 0 0\nvertex 1 0 0\n");
  const std::string m1 = error_of(d / "bad_vertex.stl");
  EXPECT_NE(m1.find("bad_vertex.stl"), std::string::npos) << m1;
  EXPECT_NE(m1.find("line 4"), std::string::npos) << m1;
  write_text(d / "truncated.stl",
             "solid x\nfacet normal 0 0 1\nouter loop\nvertex 0 0 0\nvertex 1 0 0\nvertex 0 1 "
             "0\nendloop\nendfacet\n");
  EXPECT_NE(error_of(d / "truncated.stl").find("ends before 'endsolid'"), std::string::npos);
  write_text(d / "two_corners.stl",
             "solid x\nfacet normal 0 0 1\nouter loop\nvertex 0 0 0\nvertex 1 0 0\nendloop\n");
  EXPECT_NE(error_of(d / "two_corners.stl").find("2 vertices"), std::string::npos);
  write_text(d / "empty.stl", "solid x\nendsolid x\n");
  EXPECT_NE(error_of(d / "empty.stl").find("no triangles"), std::string::npos);
  std::string bin(84 + 50, '\0');  // binary whose count disagrees with its size
  bin[80] = 2;
  write_text(d / "count.stl", bin);
  EXPECT_NE(error_of(d / "count.stl").find("header says 2 triangles"), std::string::npos);
  EXPECT_NE(error_of(d / "missing.stl").find("missing.stl"), std::string::npos);
  write_text(d / "nan.stl",
             "solid x\nfacet normal 0 0 1\nouter loop\nvertex nan 0 0\nvertex 1 0 0\nvertex 0 1 "
             "0\nendloop\nendfacet\nendsolid\n");
  EXPECT_NE(error_of(d / "nan.stl").find("nan.stl"), std::string::npos);
  EXPECT_THROW(read_stl(d / "short.stl", -1.0), auger::InputError);
}
