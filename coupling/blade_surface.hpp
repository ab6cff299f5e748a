#pragma once
// Where on the flight solid a point lies, from its helix coordinates (coupling/blade_map.hpp
// helix_coordinates): the unit vectors of the helicoid there, and which of the solid's surfaces
// (upper or lower face, outer rim, end faces) it belongs to. Used to classify DEM triangles and to
// estimate their normals when a run's triangles cannot be recovered (coupling/drill_loads.hpp).
#include <Eigen/Core>

#include "coupling/blade_map.hpp"
#include "meshes/helicoid.hpp"

namespace auger::coupling {

/// Unit vectors of the constant-pitch helicoid at a point: the normal (+z side), the radial
/// direction and the direction along the helix (growing θ); meshes::HelixChart::frame.
using HelixFrame = meshes::HelixChart::Frame;
HelixFrame helix_frame(const HelixPoint& h, double pitch_m);

/// The surfaces of the flight solid.
enum class SurfaceKind { upper, lower, rim, end };

/// The faces lie at |s| ≈ t/2 (a chord of the curved face at most the chord tolerance inside),
/// the rim and the end faces near the mid-surface (|s| < t/4): the rim in the outer half of the
/// width away from the ends, the end faces within 0.02 rad of θ = 0 or θ_end.
SurfaceKind surface_kind(const HelixPoint& h, const meshes::HelicoidParam& blade);

/// Outward unit normal of the surface `kind` at `h`: ± the helicoid normal on the faces, radial
/// on the rim, −along at the start face and +along at the end face.
Eigen::Vector3d surface_normal(const HelixPoint& h, const meshes::HelicoidParam& blade);

}  // namespace auger::coupling
