// STL input/output. Binary STL: 80-byte header, uint32 triangle count, then per triangle 12
// little-endian float32 (normal, three corners) and a uint16 attribute. ASCII STL: "solid",
// then "facet normal / outer loop / vertex ×3 / endloop / endfacet" blocks, "endsolid".
// The facet normals of a file are not used: orientation comes from the corner order (the STL
// rule: counter-clockwise seen from outside), since many exporters write zero normals.
#include <fmt/format.h>

#include <Eigen/Dense>
#include <algorithm>
#include <bit>
#include <cctype>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <sstream>

#include "core/error.hpp"
#include "core/files.hpp"
#include "meshes/trimesh.hpp"

namespace auger::meshes {

namespace {
static_assert(std::endian::native == std::endian::little, "STL I/O assumes a little-endian host");

constexpr std::size_t kHeaderBytes = 80;
constexpr std::size_t kFacetBytes = 50;  // 12 floats + uint16

// Corners of a triangle soup become shared vertices when they coincide to this fraction of the
// model's size: STL repeats each corner per facet, bit-identical in a well-formed file.
constexpr double kWeldRelativeTolerance = 1e-9;

[[noreturn]] void malformed(const std::filesystem::path& path, const std::string& what) {
  throw InputError(fmt::format("{}: not a valid STL file: {}", path.string(), what));
}

void finish(TriMesh& mesh, const std::filesystem::path& path) {
  if (mesh.triangles.empty())
    malformed(path, "it holds no triangles (expected at least one facet)");
  Eigen::Vector3d lo = mesh.vertices.front(), hi = lo;
  for (const auto& v : mesh.vertices) {
    if (!v.allFinite()) malformed(path, "a vertex coordinate is not a finite number");
    lo = lo.cwiseMin(v);
    hi = hi.cwiseMax(v);
  }
  mesh.weld(kWeldRelativeTolerance * (hi - lo).norm());
  if (mesh.triangles.empty()) malformed(path, "every facet is degenerate (zero area)");
}

TriMesh parse_binary(const std::string& bytes, double scale) {
  std::uint32_t count = 0;
  std::memcpy(&count, bytes.data() + kHeaderBytes, sizeof count);
  TriMesh mesh;
  mesh.vertices.reserve(3ULL * count);
  mesh.triangles.reserve(count);
  for (std::uint32_t f = 0; f < count; ++f) {
    const char* p =
        bytes.data() + kHeaderBytes + 4 + static_cast<std::size_t>(f) * kFacetBytes + 12;
    for (int k = 0; k < 3; ++k) {
      float xyz[3];
      std::memcpy(xyz, p + 12 * k, sizeof xyz);
      mesh.vertices.emplace_back(scale * xyz[0], scale * xyz[1], scale * xyz[2]);
    }
    const int b = static_cast<int>(3 * f);
    mesh.triangles.push_back({b, b + 1, b + 2});
  }
  return mesh;
}

TriMesh parse_ascii(const std::string& text, const std::filesystem::path& path, double scale) {
  std::istringstream in(text);
  std::string line, word;
  int line_no = 0;
  TriMesh mesh;
  int corners = 0;  // corners read in the current facet
  enum class State { kStart, kSolid, kFacet, kLoop, kEndLoop, kEnd } state = State::kStart;
  auto fail = [&](const std::string& what) {
    malformed(path, fmt::format("line {}: {}", line_no, what));
  };
  while (std::getline(in, line)) {
    ++line_no;
    std::istringstream ls(line);
    if (!(ls >> word)) continue;
    std::transform(word.begin(), word.end(), word.begin(),
                   [](unsigned char c) { return std::tolower(c); });
    switch (state) {
      case State::kStart:
        if (word != "solid") fail("expected 'solid'");
        state = State::kSolid;
        if (std::string name; std::getline(ls >> std::ws, name)) mesh.name = name;
        break;
      case State::kSolid:
        if (word == "endsolid") {
          state = State::kEnd;
        } else if (word == "facet") {
          state = State::kFacet;
        } else {
          fail(fmt::format("expected 'facet' or 'endsolid', found '{}'", word));
        }
        break;
      case State::kFacet:
        if (word != "outer") fail(fmt::format("expected 'outer loop', found '{}'", word));
        state = State::kLoop;
        corners = 0;
        break;
      case State::kLoop: {
        if (word == "endloop") {
          if (corners != 3) fail(fmt::format("a facet has {} vertices (expected 3)", corners));
          state = State::kEndLoop;
          break;
        }
        if (word != "vertex") fail(fmt::format("expected 'vertex', found '{}'", word));
        double x, y, z;
        if (!(ls >> x >> y >> z)) fail("expected three numbers after 'vertex'");
        if (++corners > 3) fail("a facet has more than 3 vertices");
        mesh.vertices.emplace_back(scale * x, scale * y, scale * z);
        if (corners == 3) {
          const int b = static_cast<int>(mesh.vertices.size()) - 3;
          mesh.triangles.push_back({b, b + 1, b + 2});
        }
        break;
      }
      case State::kEndLoop:
        if (word != "endfacet") fail(fmt::format("expected 'endfacet', found '{}'", word));
        state = State::kSolid;
        break;
      case State::kEnd:
        // Some exporters concatenate several solids in one file.
        if (word != "solid") fail(fmt::format("unexpected '{}' after 'endsolid'", word));
        state = State::kSolid;
        break;
    }
  }
  if (state != State::kEnd) malformed(path, "the file ends before 'endsolid'");
  return mesh;
}
}  // namespace

TriMesh read_stl(const std::filesystem::path& path, double scale) {
  if (!(scale > 0) || !std::isfinite(scale))
    throw InputError(
        fmt::format("{}: STL scale = {}: expected a positive number", path.string(), scale));
  const std::string bytes = read_file(path);
  // Binary when the size matches the count in the header: binary files may also begin with
  // "solid", so the keyword alone does not decide.
  bool binary = false;
  if (bytes.size() >= kHeaderBytes + 4) {
    std::uint32_t count = 0;
    std::memcpy(&count, bytes.data() + kHeaderBytes, sizeof count);
    binary = bytes.size() == kHeaderBytes + 4 + static_cast<std::size_t>(count) * kFacetBytes;
  }
  std::size_t first = 0;
  while (first < bytes.size() && std::isspace(static_cast<unsigned char>(bytes[first]))) ++first;
  const bool ascii = !binary && bytes.compare(first, 5, "solid") == 0;
  if (!binary && !ascii) {
    if (bytes.size() >= kHeaderBytes + 4) {
      std::uint32_t count = 0;
      std::memcpy(&count, bytes.data() + kHeaderBytes, sizeof count);
      malformed(
          path,
          fmt::format("binary header says {} triangles ({} bytes) but the file has {} bytes", count,
                      kHeaderBytes + 4 + std::size_t{count} * kFacetBytes, bytes.size()));
    }
    malformed(path, fmt::format("{} bytes, too short for binary STL and not starting with 'solid'",
                                bytes.size()));
  }
  TriMesh mesh = binary ? parse_binary(bytes, scale) : parse_ascii(bytes, path, scale);
  if (mesh.name.empty()) mesh.name = path.stem().string();
  finish(mesh, path);
  return mesh;
}

void write_stl(const std::filesystem::path& path, const TriMesh& mesh) {
  std::string out(kHeaderBytes + 4 + mesh.size() * kFacetBytes, '\0');
  const std::string header = fmt::format("binary STL {} (auger, m)", mesh.name);
  // The header must not start with "solid" or readers would take it for ASCII.
  std::memcpy(out.data(), header.data(), std::min(header.size(), kHeaderBytes));
  const auto count = static_cast<std::uint32_t>(mesh.size());
  std::memcpy(out.data() + kHeaderBytes, &count, sizeof count);
  char* p = out.data() + kHeaderBytes + 4;
  for (std::size_t t = 0; t < mesh.size(); ++t, p += kFacetBytes) {
    float f[12];
    const Eigen::Vector3d n = mesh.normal(t);
    for (int i = 0; i < 3; ++i) f[i] = static_cast<float>(n[i]);
    for (int k = 0; k < 3; ++k)
      for (int i = 0; i < 3; ++i)
        f[3 + 3 * k + i] = static_cast<float>(mesh.vertices[mesh.triangles[t][k]][i]);
    std::memcpy(p, f, sizeof f);  // the uint16 attribute stays 0
  }
  write_file_atomic(path, out);
}

}  // namespace auger::meshes
