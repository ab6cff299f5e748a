#pragma once
// Fuzz drivers of the STL reader (binary and ASCII), shared by test_stl_fuzz.cpp (quick) and
// slow_stl_fuzz.cpp: mutants of a small closed box written by write_stl, and of its ASCII form.
#include <fmt/format.h>

#include <filesystem>
#include <stdexcept>
#include <string>

#include "meshes/trimesh.hpp"
#include "tests/fuzz/mutation.hpp"

namespace auger::fuzz {

inline meshes::TriMesh fuzz_box() {
  return meshes::make_box({0, 0, 0}, {0.02, 0.01, 0.03}, false, false, 0.01);
}

inline std::string ascii_stl(const meshes::TriMesh& m) {
  std::string s = "solid box\n";
  for (const auto& t : m.triangles) {
    s += "  facet normal 0 0 0\n    outer loop\n";
    for (int k = 0; k < 3; ++k) {
      const auto& v = m.vertices[static_cast<std::size_t>(t[static_cast<std::size_t>(k)])];
      s += fmt::format("      vertex {:.9g} {:.9g} {:.9g}\n", v.x(), v.y(), v.z());
    }
    s += "    endloop\n  endfacet\n";
  }
  return s + "endsolid box\n";
}

/// An accepted mesh must be usable: triangles, indices in range, finite corners.
inline void check_mesh(const meshes::TriMesh& m) {
  if (m.triangles.empty()) throw std::logic_error("accepted an STL without triangles");
  for (const auto& t : m.triangles)
    for (int i : t)
      if (i < 0 || static_cast<std::size_t>(i) >= m.vertices.size())
        throw std::logic_error("a vertex index out of range");
  for (const auto& v : m.vertices)
    if (!v.allFinite()) throw std::logic_error("accepted a non-finite vertex");
}

inline FuzzCounts fuzz_stl(bool binary, int inputs, std::uint64_t seed) {
  const auto dir = fuzz_dir(binary ? "stl_binary" : "stl_ascii");
  const auto file = dir / (binary ? "mesh_bin.stl" : "mesh_ascii.stl");
  std::string valid;
  if (binary) {
    meshes::write_stl(file, fuzz_box());
    valid = read_bytes(file);
  } else {
    valid = ascii_stl(fuzz_box());
  }
  return run_fuzz(binary ? "stl_binary" : "stl_ascii", valid, !binary, inputs, seed,
                  [&](const std::string& bytes) {
                    write_bytes(file, bytes);
                    check_mesh(meshes::read_stl(file));
                  });
}

}  // namespace auger::fuzz
