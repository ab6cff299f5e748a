// `auger mesh [CONFIG]`: the auger's triangle mesh (parametric from [auger], or auger.stl_file)
// written as binary STL to the output folder, whole and per part.
#ifdef HAVE_AUGER_MESHES
#include <fmt/format.h>
#include <spdlog/spdlog.h>

#include <algorithm>
#include <cmath>

#include "apps/command.hpp"
#include "meshes/auger.hpp"

namespace {
nlohmann::json mesh(auger::app::RunContext& ctx) {
  using namespace auger::meshes;
  const bool from_stl = !ctx.config.string("auger.stl_file").empty();
  const AugerMesh a = load_auger_parts(ctx.config);
  write_stl(ctx.out_dir / "auger.stl", a.mesh);
  std::array<int, 3> counts{};
  for (int p : a.part) ++counts.at(p);
  if (!from_stl) {
    write_stl(ctx.out_dir / "auger_shaft.stl", a.part_mesh(kShaft));
    write_stl(ctx.out_dir / "auger_flight.stl", a.part_mesh(kFlight));
    write_stl(ctx.out_dir / "auger_tip.stl", a.part_mesh(kTip));
  }
  // Diameter and length as measured from the vertices (for an STL the only source).
  double r_max = 0, z_min = INFINITY, z_max = -INFINITY;
  for (const auto& v : a.mesh.vertices) {
    r_max = std::max(r_max, std::hypot(v.x(), v.y()));
    z_min = std::min(z_min, v.z());
    z_max = std::max(z_max, v.z());
  }
  const bool watertight = a.mesh.is_watertight();
  nlohmann::json j{{"source", from_stl ? ctx.config.string("auger.stl_file") : "parametric"},
                   {"triangles", a.mesh.size()},
                   {"vertices", a.mesh.vertices.size()},
                   {"watertight", watertight},
                   {"volume_m3", a.mesh.volume()},
                   {"surface_area_m2", surface_area(a.mesh)},
                   {"longest_edge_m", longest_edge(a.mesh)},
                   {"outer_diameter_m", 2 * r_max},
                   {"length_m", z_max - z_min},
                   {"stl", (ctx.out_dir / "auger.stl").string()}};
  if (from_stl) {
    j["pitch_m"] = nullptr;  // an STL carries no pitch
  } else {
    const AugerGeometry g = read_auger(ctx.config);
    j["pitch_m"] = g.pitch_m;
    j["pitch_end_m"] = g.pitch_end_m > 0 ? g.pitch_end_m : g.pitch_m;
    j["exact_volume_m3"] = g.exact_volume_m3();
    j["tip"] = to_string(g.tip);
    j["parts"] = {{"shaft_triangles", counts[kShaft]},
                  {"flight_triangles", counts[kFlight]},
                  {"tip_triangles", counts[kTip]}};
  }
  if (!watertight)
    spdlog::warn("the auger mesh is not watertight (open edges or inconsistent orientation)");
  if (!ctx.json) {
    fmt::print(
        "auger mesh: {} triangles, {}watertight, volume {:.6g} m³, Ø{:.4g} m, length {:.4g} m\n",
        a.mesh.size(), watertight ? "" : "NOT ", a.mesh.volume(), 2 * r_max, z_max - z_min);
    fmt::print("wrote {}\n", (ctx.out_dir / "auger.stl").string());
  }
  return j;
}
}  // namespace

AUGER_COMMAND("mesh",
              "write the auger's triangle mesh (STL) from [auger] and report its size and volume",
              15,
              [](CLI::App& sub, auger::app::Leaves& leaves) { leaves.add(&sub, "mesh", mesh); });
#endif
