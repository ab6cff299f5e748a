#pragma once
// The parametric soil auger: shaft + helical flight (with thickness) + tip, as one watertight
// triangle mesh for the DEM, each triangle tagged with the part it belongs to.
//
// Frame: axis +z; the tip's lowest point at z = 0 pointing down (−z); the flight above it.
// Handedness: the flight is RIGHT-HANDED (z grows with the counter-clockwise angle seen from
// above, like a standard screw thread). Turned CLOCKWISE seen from above (angular velocity
// −ω e_z), the auger screws itself down into the soil and its flight lifts the soil: the usual
// earth auger. The flight starts at angle 0 (the +x axis) one blade thickness above the tip.
#include <filesystem>
#include <string>
#include <vector>

#include "meshes/helicoid.hpp"
#include "meshes/trimesh.hpp"

namespace auger {
class Config;
}

namespace auger::meshes {

enum class TipShape { kCone, kFishtail, kFlat };

struct AugerGeometry {
  double outer_diameter_m = 0.080;
  double shaft_diameter_m = 0.025;
  double pitch_m = 0.060;            // at the flight start (bottom)
  double pitch_end_m = 0.0;          // at the flight end (top); 0 = constant pitch; linear in angle
  double blade_thickness_m = 0.003;  // normal to the blade
  double turns = 2.5;
  TipShape tip = TipShape::kCone;
  double tip_length_m = 0.030;
  double chord_tolerance_m = 0.0005;  // max distance between a true circle/helix and its chords
  double max_edge_m = 0.008;          // longest triangle edge
  double shaft_extension_m = 0.050;   // shaft above the flight's end
  /// auger.stl_file: a user STL instead of the parametric auger (load_auger_parts).
  struct Stl {
    std::string file;            // as given; "" = the parametric auger
    std::filesystem::path path;  // relative paths taken from the folder of the file that set it
    double scale = 1.0;          // auger.stl_scale: STL units to m
    std::string origin;          // where auger.stl_file was set (named in load_auger_parts' error)
  } stl;

  double outer_radius_m() const { return outer_diameter_m / 2; }
  double shaft_radius_m() const { return shaft_diameter_m / 2; }
  /// The blade's mid-surface (same frame and angles as the mesh).
  HelicoidParam helicoid() const;
  /// Half the axial thickness of the flight at radius r and angle θ: the flight solid is
  /// |z − Z(θ)| ≤ w(r, θ) = (t/2) sqrt(1 + (Z'(θ)/r)²), which has normal thickness t.
  double half_axial_thickness_m(double r, double theta) const;
  double flight_top_z_m() const;  // highest point of the flight (its root at the end)
  double shaft_top_z_m() const { return flight_top_z_m() + shaft_extension_m; }
  /// Volume of the exact solid the mesh approximates (shaft cylinder, flight, tip), m³.
  double exact_volume_m3() const;
  /// Flight alone: t ∫∫ sqrt(r² + Z'(θ)²) dr dθ (closed form in r, Simpson in θ), m³.
  double flight_volume_m3() const;
};

/// Part of the auger a triangle belongs to (AugerMesh::part), so the DEM can report blade loads
/// and wear apart from the shaft and tip.
enum AugerPart : int { kShaft = 0, kFlight = 1, kTip = 2 };

struct AugerMesh {
  TriMesh mesh;
  std::vector<int> part;  // per triangle: AugerPart
  /// The triangles of one part as a mesh of their own (vertices shared with nothing else).
  TriMesh part_mesh(AugerPart p) const;
};

/// Read [auger] with range checks (outer > shaft, flight turns do not overlap, ...): the one
/// reader of [auger] (the geometry and auger.stl_file / auger.stl_scale).
AugerGeometry read_auger(const Config& cfg);
/// The watertight, tagged mesh.
AugerMesh make_auger(const AugerGeometry& g);
/// make_auger(g).mesh.
TriMesh make_auger_mesh(const AugerGeometry& g);
/// `g.stl` when set (auger.stl_file read with auger.stl_scale; its axis must already be +z with
/// the tip at z = 0, which is not checked; every triangle is tagged kFlight because an STL carries
/// no parts), else the parametric auger. A relative path is taken from the folder of the config
/// file that set it, else from the working directory; a missing file is an InputError naming
/// auger.stl_file.
AugerMesh load_auger_parts(const AugerGeometry& g);
/// read_auger then load_auger_parts (commands that need the mesh alone).
AugerMesh load_auger_parts(const Config& cfg);
TriMesh load_auger(const Config& cfg);

const char* to_string(TipShape tip);

}  // namespace auger::meshes
