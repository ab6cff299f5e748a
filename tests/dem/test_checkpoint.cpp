// The checkpoint format (dem/checkpoint.hpp, AUGDEM07): a restart of clumps from the factory on a
// rotating mesh and a plane continues bit for bit; another version, a foreign file and a field
// of another element size or name are refused with a message naming the file, what was found
// and what was expected.
#include <gtest/gtest.h>

#include <cstring>
#include <filesystem>
#include <fstream>
#include <functional>
#include <memory>
#include <string>

#include "core/error.hpp"
#include "core/hash.hpp"
#include "dem/checkpoint.hpp"
#include "dem/clump.hpp"
#include "dem/simulation.hpp"
#include "meshes/trimesh.hpp"
#include "tests/dem/support_cases.hpp"

using namespace auger;
using namespace auger::dem;

namespace {
std::filesystem::path temp_path(const std::string& name) {
  return test_support::temp_path("auger_test_checkpoint", name);
}

std::string read_bytes(const std::filesystem::path& p) {
  std::ifstream f(p, std::ios::binary);
  return std::string((std::istreambuf_iterator<char>(f)), {});
}

/// Writes `bytes` with the checksum (the last 8 bytes) recomputed, so that only the change
/// itself can make the reader refuse the file.
std::filesystem::path write_resealed(std::string bytes, const std::string& name) {
  const std::uint64_t h = fnv1a64_update(kFnv1a64Basis, bytes.data() + 8, bytes.size() - 16);
  std::memcpy(bytes.data() + bytes.size() - 8, &h, sizeof h);
  const auto path = temp_path(name);
  std::ofstream(path, std::ios::binary) << bytes;
  return path;
}

const auto input_error = test_support::error_of<InputError>;

/// Clumps and single spheres from the factory falling onto a slowly turning tilted mesh above a
/// floor plane, with rolling resistance and cohesion: every part of the state a checkpoint holds
/// (sphere and clump arrays, run-time templates, neighbour, plane and mesh history, mesh
/// accumulators, the factory's generator).
std::unique_ptr<Simulation> clumps_on_a_mesh(std::uint64_t seed) {
  SimulationSettings s;
  s.time_step_s = 2e-5;
  s.skin_m = 0.0004;
  s.sort_interval_steps = 200;
  auto sim = std::make_unique<Simulation>(s);
  const int soil = sim->add_material(Material{"soil", 1e6, 0.35, 1570});
  const int steel = sim->add_material(Material{"steel", 7.94e10, 0.30, 7850});
  PairProperties soil_soil;
  soil_soil.restitution = 0.65;
  soil_soil.static_friction = 0.4;
  soil_soil.rolling_friction = 0.1;
  soil_soil.surface_energy_j_m2 = 0.05;
  sim->set_pair(soil, soil, soil_soil);
  PairProperties soil_steel;
  soil_steel.restitution = 0.2;
  soil_steel.static_friction = 0.5;
  sim->set_pair(soil, steel, soil_steel);
  PlaneWall floor;
  floor.name = "floor";
  floor.material = steel;
  floor.point_m = Vector3(0, 0, 0.003);
  sim->add_plane(floor);
  MeshWall ramp;
  ramp.name = "ramp";
  ramp.material = steel;
  ramp.mesh = meshes::make_rectangle(Vector3(-0.005, -0.005, 0.006), Vector3(0.017, 0, 0.004),
                                     Vector3(0, 0.03, 0), 0.004);  // over half the floor
  ramp.motion.axis_point_m = Vector3(0.004, 0.01, 0);
  ramp.motion.angular_speed_rad_s = 2.0;
  sim->add_mesh(ramp);
  for (const ClumpTemplate& t : seed_paper_templates(0.002)) sim->add_clump_template(t);
  FactorySettings f;
  f.box_lo_m = Vector3(0, 0, 0.012);
  f.box_hi_m = Vector3(0.02, 0.02, 0.026);
  f.velocity_m_s = Vector3(0, 0, -0.8);  // thrown down: on the mesh within a few ms
  f.rate_per_s = 6000;
  f.count = 60;
  f.radius_min_m = 0.0015;
  f.radius_max_m = 0.002;
  f.templates = {0, 1, 3};
  f.template_weights = {1, 1, 1};
  f.material = soil;
  sim->set_factory(f, seed);
  return sim;
}
}  // namespace

TEST(Checkpoint, ClumpsOnAMovingMeshRestartBitForBit) {
  auto whole = clumps_on_a_mesh(3);
  auto first = clumps_on_a_mesh(3);
  whole->run(1600);
  first->run(800);
  ASSERT_GT(first->clumps().size(), 5u);
  ASSERT_GT(first->meshes()[0].force_n.norm(), 0) << "bodies should touch the mesh at the save";
  ASSERT_GT(first->planes()[0].force_n.norm(), 0) << "and the floor";
  const auto path = temp_path("clumps_mesh.bin");
  first->save_checkpoint(path);
  auto resumed = clumps_on_a_mesh(4);  // another seed: the state must come from the file
  resumed->load_checkpoint(path);
  EXPECT_EQ(resumed->step_count(), 800);
  resumed->run(800);
  EXPECT_TRUE(test_support::same_state(*whole, *resumed));
  EXPECT_EQ(whole->clumps().size(), resumed->clumps().size());
  for (std::size_t c = 0; c < whole->clumps().size(); ++c) {
    EXPECT_EQ(whole->clumps().q[c].coeffs(), resumed->clumps().q[c].coeffs());
    EXPECT_EQ(whole->clumps().angular_momentum[c], resumed->clumps().angular_momentum[c]);
  }
  EXPECT_EQ(whole->meshes()[0].wear_volume_m3, resumed->meshes()[0].wear_volume_m3);
  EXPECT_EQ(whole->meshes()[0].torque_nm, resumed->meshes()[0].torque_nm);
  EXPECT_EQ(whole->planes()[0].force_n, resumed->planes()[0].force_n);
  double touched = 0;
  for (const double q : whole->meshes()[0].normal_impulse_ns) touched += q;
  EXPECT_GT(touched, 0) << "the bodies should have hit the mesh";
  // Equal states write equal files.
  const auto a = temp_path("clumps_mesh_resumed.bin"), b = temp_path("clumps_mesh_whole.bin");
  resumed->save_checkpoint(a);
  whole->save_checkpoint(b);
  EXPECT_EQ(read_bytes(a), read_bytes(b));
}

TEST(Checkpoint, FileListsNamedTypedSizedFields) {
  auto sim = clumps_on_a_mesh(3);
  sim->run(300);
  const auto path = temp_path("fields.bin");
  sim->save_checkpoint(path);
  const std::vector<CheckpointField> fields = checkpoint_fields(path);
  ASSERT_GT(fields.size(), 40u);
  EXPECT_EQ(fields.front().tag, "time_s");
  bool saw_x = false, saw_q = false;
  for (const CheckpointField& f : fields) {
    if (f.tag == "spheres.x") {
      saw_x = true;
      EXPECT_EQ(f.type, 'd');
      EXPECT_EQ(f.element_bytes, 24u);
      EXPECT_EQ(f.count, sim->spheres().size());
    }
    if (f.tag == "clumps.q") {
      saw_q = true;
      EXPECT_EQ(f.element_bytes, 32u);
      EXPECT_EQ(f.count, sim->clumps().size());
    }
  }
  EXPECT_TRUE(saw_x && saw_q);
  // The fields and the checksum fill the file exactly.
  const CheckpointField& last = fields.back();
  EXPECT_EQ(last.offset + 1 + last.tag.size() + 1 + 4 + 8 + last.count * last.element_bytes + 8,
            std::filesystem::file_size(path));
}

TEST(Checkpoint, AnOlderVersionIsRefusedNamingItsVersion) {
  auto sim = clumps_on_a_mesh(3);
  sim->run(50);
  const auto path = temp_path("current.bin");
  sim->save_checkpoint(path);
  std::string bytes = read_bytes(path);
  ASSERT_EQ(bytes.substr(0, 8), "AUGDEM07");
  bytes[7] = '6';  // an AUGDEM06 file (the previous format, without the healing fields)
  const auto old = write_resealed(bytes, "old.bin");
  const std::string e = input_error([&] { sim->load_checkpoint(old); });
  EXPECT_NE(e.find(old.string()), std::string::npos) << e;
  EXPECT_NE(e.find("version 06"), std::string::npos) << e;
  EXPECT_NE(e.find("expected version 07"), std::string::npos) << e;
  EXPECT_EQ(e.find('\n'), std::string::npos) << "one line: " << e;
  // A foreign file: what it starts with and what was expected.
  const auto foreign = temp_path("foreign.bin");
  std::ofstream(foreign, std::ios::binary) << "PK\x03\x04 not a checkpoint at all, a zip file";
  const std::string f = input_error([&] { sim->load_checkpoint(foreign); });
  EXPECT_NE(f.find("not an auger DEM checkpoint"), std::string::npos) << f;
  EXPECT_NE(f.find("PK\\x03\\x04"), std::string::npos) << f;
  EXPECT_NE(f.find("AUGDEM07"), std::string::npos) << f;
}

TEST(Checkpoint, AFieldOfAnotherElementSizeOrNameIsRefused) {
  auto sim = clumps_on_a_mesh(3);
  sim->run(300);
  const auto path = temp_path("sized.bin");
  sim->save_checkpoint(path);
  const std::string bytes = read_bytes(path);
  const std::vector<CheckpointField> fields = checkpoint_fields(path);
  const CheckpointField* radius = nullptr;
  for (const CheckpointField& f : fields)
    if (f.tag == "spheres.radius") radius = &f;
  ASSERT_NE(radius, nullptr);
  ASSERT_EQ(radius->element_bytes, 8u);
  // The same field claiming 4-byte elements (a float build, say), checksum resealed.
  std::string changed = bytes;
  const std::uint32_t four = 4;
  const std::size_t size_at = radius->offset + 1 + radius->tag.size() + 1;
  std::memcpy(changed.data() + size_at, &four, sizeof four);
  const auto sized = write_resealed(changed, "sized_changed.bin");
  const std::string e = input_error([&] { sim->load_checkpoint(sized); });
  EXPECT_NE(e.find(sized.string()), std::string::npos) << e;
  EXPECT_NE(e.find("'spheres.radius'"), std::string::npos) << e;
  EXPECT_NE(e.find("4 bytes: expected type 'd' and 8 bytes"), std::string::npos) << e;
  // A renamed field (another layout): the found and the expected tag.
  std::string renamed = bytes;
  renamed[radius->offset + 1 + std::strlen("spheres.")] = 'R';
  const auto other = write_resealed(renamed, "renamed.bin");
  const std::string n = input_error([&] { sim->load_checkpoint(other); });
  EXPECT_NE(n.find("'spheres.Radius' found where 'spheres.radius' was expected"), std::string::npos)
      << n;
  // Unchanged bytes still load (the resealing itself is not what is refused).
  EXPECT_EQ(input_error([&] { sim->load_checkpoint(write_resealed(bytes, "same.bin")); }), "");
}
