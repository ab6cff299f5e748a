// VTK XML output: points and meshes read back through VTK's own reader; failed writes leave no
// file; the .pvd is valid XML after every add.
#include <gtest/gtest.h>

#include <boost/property_tree/ptree.hpp>
#include <boost/property_tree/xml_parser.hpp>
#include <fstream>
#include <sstream>

#include "core/error.hpp"
#include "core/files.hpp"
#include "io/vtk.hpp"
#include "support_io.hpp"

namespace fs = std::filesystem;
namespace pt = boost::property_tree;
using auger::InputError;
using auger::RunError;
using namespace auger::io;
using auger::io::testing::file_names;
using auger::io::testing::message_of;

namespace {
class Vtk : public auger::io::testing::ScratchDir {};

/// The two triangles of the unit square in z = 0, with pressure and force per triangle.
SurfaceMesh unit_square() {
  SurfaceMesh m;
  m.xyz = {0, 0, 0, 1, 0, 0, 1, 1, 0, 0, 1, 0};
  m.triangles = {0, 1, 2, 0, 2, 3};
  m.cell_fields = {{"pressure_pa", 1, {1.5e5, -2.0}}, {"force_n", 3, {1, 2, 3, 4, 5, 6}}};
  return m;
}

PointCloud particles(std::size_t n) {
  PointCloud c;
  Field radius{"radius_m", 1, {}}, velocity{"velocity_m_s", 3, {}};
  for (std::size_t i = 0; i < n; ++i) {
    const double s = static_cast<double>(i);
    c.xyz.insert(c.xyz.end(), {0.1 * s, 1.0 / (s + 3.0), -s});
    radius.values.push_back(0.004 * (1.0 + 0.01 * s));
    velocity.values.insert(velocity.values.end(), {s, 0.5, -1e-7 * s});
  }
  c.fields = {radius, velocity};
  return c;
}

const Field* find_field(const std::vector<Field>& fields, const std::string& name) {
  for (const auto& f : fields) {
    if (f.name == name) return &f;
  }
  return nullptr;
}
}  // namespace

TEST_F(Vtk, PointsRoundTripThroughVtkReader) {
  const fs::path p = dir / "particles" / "p_000010.vtp";
  const PointCloud c = particles(500);
  write_vtp_points(p, c);
  const PointCloud back = read_vtp_points(p);
  EXPECT_EQ(back.xyz, c.xyz);  // float64 kept exactly
  for (const Field& f : c.fields) {
    const Field* g = find_field(back.fields, f.name);
    ASSERT_NE(g, nullptr) << f.name;
    EXPECT_EQ(g->components, f.components);
    EXPECT_EQ(g->values, f.values);
  }
  // Appended, raw and zlib-compressed, as the writer was asked.
  const std::string text = auger::read_file(p);
  EXPECT_NE(text.find("compressor=\"vtkZLibDataCompressor\""), std::string::npos);
  EXPECT_NE(text.find("format=\"appended\""), std::string::npos);
  EXPECT_NE(text.find("encoding=\"raw\""), std::string::npos);
  EXPECT_NE(text.find("<Verts>"), std::string::npos);  // vertex cells: ParaView shows points as is
  EXPECT_EQ(file_names(p.parent_path()), std::vector<std::string>{"p_000010.vtp"});
}

TEST_F(Vtk, EmptyCloudIsAValidFile) {
  write_vtp_points(dir / "none.vtp", PointCloud{});
  EXPECT_TRUE(read_vtp_points(dir / "none.vtp").xyz.empty());
}

TEST_F(Vtk, MeshRoundTripWithCellData) {
  const fs::path p = dir / "auger.vtp";
  const SurfaceMesh m = unit_square();
  write_vtp_mesh(p, m);
  const SurfaceMesh back = read_vtp_mesh(p);
  EXPECT_EQ(back.xyz, m.xyz);
  EXPECT_EQ(back.triangles, m.triangles);
  ASSERT_EQ(back.cell_fields.size(), 2u);
  EXPECT_EQ(find_field(back.cell_fields, "pressure_pa")->values, m.cell_fields[0].values);
  EXPECT_EQ(find_field(back.cell_fields, "force_n")->components, 3);
  EXPECT_EQ(find_field(back.cell_fields, "force_n")->values, m.cell_fields[1].values);
  // A particle file is not a triangle surface.
  write_vtp_points(dir / "pts.vtp", particles(3));
  EXPECT_NE(message_of<InputError>([&] {
              read_vtp_mesh(dir / "pts.vtp");
            }).find("expected a triangle surface"),
            std::string::npos);
}

TEST_F(Vtk, InconsistentDataIsRefusedAndLeavesNoFile) {
  PointCloud c = particles(4);
  c.fields[1].values.pop_back();
  const fs::path p = dir / "bad.vtp";
  const std::string m = message_of<RunError>([&] { write_vtp_points(p, c); });
  EXPECT_NE(
      m.find("point field 'velocity_m_s' has 11 values, expected 3 components x 4 points = 12"),
      std::string::npos)
      << m;
  c = particles(4);
  c.xyz.pop_back();
  EXPECT_THROW(write_vtp_points(p, c), RunError);
  c = particles(4);
  c.fields.push_back(c.fields[0]);
  EXPECT_NE(message_of<RunError>([&] { write_vtp_points(p, c); }).find("given twice"),
            std::string::npos);

  SurfaceMesh mesh = unit_square();
  mesh.triangles[4] = 4;  // only 4 vertices
  EXPECT_NE(message_of<RunError>([&] {
              write_vtp_mesh(p, mesh);
            }).find("triangle 1 refers to vertex 4, expected 0 to 3"),
            std::string::npos);
  mesh = unit_square();
  mesh.cell_fields[0].values.push_back(0.0);
  EXPECT_THROW(write_vtp_mesh(p, mesh), RunError);
  EXPECT_TRUE(file_names(dir).empty());
}

TEST_F(Vtk, ReadingANonVtpFileIsAnInputError) {
  const fs::path text = dir / "x.vtp";
  std::ofstream(text) << "hello\n";
  EXPECT_NE(message_of<InputError>([&] { read_vtp_points(text); }).find(text.string()),
            std::string::npos);
  EXPECT_NE(message_of<InputError>([&] {
              read_vtp_points(dir / "missing.vtp");
            }).find("cannot read the file"),
            std::string::npos);
}

TEST_F(Vtk, PvdIsValidAfterEveryAdd) {
  const fs::path p = dir / "run" / "particles.pvd";
  PvdSeries series(p);
  auto datasets = [&] {
    pt::ptree tree;
    std::istringstream in(auger::read_file(p));
    pt::read_xml(in, tree);
    std::vector<pt::ptree> out;
    EXPECT_EQ(tree.get<std::string>("VTKFile.<xmlattr>.type"), "Collection");
    for (const auto& [key, child] : tree.get_child("VTKFile.Collection")) {
      if (key == "DataSet") out.push_back(child);
    }
    return out;
  };
  EXPECT_TRUE(datasets().empty());  // a valid, empty collection from the start
  series.add(0.0, "particles/p_000000.vtp");
  series.add(0.02, "particles/p_000001.vtp");
  series.add(0.02, "walls/auger_000001.vtp", 1);
  ASSERT_EQ(datasets().size(), 3u);
  series.add(0.02, "particles/p_000001b.vtp");  // same time and part: replaced
  series.add(0.1 + 0.2, "a&b<c>.vtp");          // escaped; time kept to the last bit
  const auto d = datasets();
  ASSERT_EQ(d.size(), 4u);
  EXPECT_EQ(series.size(), 4u);
  EXPECT_EQ(d[1].get<std::string>("<xmlattr>.file"), "particles/p_000001b.vtp");
  EXPECT_EQ(d[2].get<std::string>("<xmlattr>.part"), "1");
  EXPECT_EQ(d[3].get<std::string>("<xmlattr>.file"), "a&b<c>.vtp");
  EXPECT_EQ(std::stod(d[3].get<std::string>("<xmlattr>.timestep")), 0.1 + 0.2);
  EXPECT_EQ(file_names(p.parent_path()), std::vector<std::string>{"particles.pvd"});
  EXPECT_THROW(series.add(std::nan(""), "x.vtp"), RunError);
  EXPECT_THROW(series.add(1.0, ""), RunError);
  EXPECT_THROW(series.add(1.0, "x.vtp", -1), RunError);
  EXPECT_EQ(datasets().size(), 4u);
}
