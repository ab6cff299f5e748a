#pragma once
// The cone penetrometer as a DEM tool (ASABE S313.3 / EP542 style): a right circular cone of
// base diameter D and included angle α, tip at the origin pointing down (−z), base at
// z = h = (D/2) / tan(α/2); a flat annulus at the base up to the shaft radius; a cylindrical
// shaft of diameter d < D from z = h to z = h + L, closed by a disc. Normals point outward.
// Each triangle is tagged cone (lateral surface and the base annulus: the load cell of a cone
// meter measures the cone body) or shaft.
#include <vector>

#include "meshes/trimesh.hpp"

namespace auger::meshes {

inline constexpr int kConePart = 0;
inline constexpr int kShaftPart = 1;

struct ConeGeometry {
  double base_diameter_m = 0.02;     // D
  double included_angle_deg = 30.0;  // α
  double shaft_diameter_m = 0.016;   // d (ASABE: 15.88 mm for the 20.27 mm cone)
  double shaft_length_m = 0.2;       // L
  double max_edge_m = 0.003;         // triangles no longer than this (DEM broad phase)

  double height_m() const;      // h = (D/2) / tan(α/2)
  double base_area_m2() const;  // π D² / 4: the cone index divides by it
};

struct ConeMesh {
  TriMesh mesh;
  std::vector<int> part;  // kConePart or kShaftPart per triangle
};

/// Builds the watertight cone + shaft. InputError (no config key known here: the caller checks
/// its keys) when d ≥ D, α outside (0°, 180°) or a length is not positive.
ConeMesh make_cone_penetrometer(const ConeGeometry& g);

}  // namespace auger::meshes
