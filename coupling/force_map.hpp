#pragma once
// Conservative mapping of DEM triangle forces onto FE surface nodes (preCICE's rule for forces:
// the sums are kept). Method:
//  1. each DEM load point is projected onto its nearest FE face (closest point of the bilinear
//     patch, Gauss–Newton in (ξ, η) clamped to the unit square);
//  2. its force is spread to that face's nodes with the bilinear shape weights N_a(ξ, η), which
//     keeps the total force exactly and moves the moment by (p − x) × F (p the projected point);
//  3. a minimal-norm correction δf over the nodes of the loaded faces restores the total force
//     and all three components of the total moment: δf = Cᵀ (C Cᵀ)⁻¹ d, with C the 6 × 3n map
//     δf ↦ (Σ δf_a, Σ r_a × δf_a) and d the residual; so δf_a = y_F + y_M × r_a.
// After it, total force and moment about `axis_point` equal the DEM's to rounding (1e-10 relative
// is checked by the tests).
#include <Eigen/Core>
#include <vector>

#include "coupling/loads.hpp"

namespace auger::coupling {

struct ForceMapping {
  std::vector<Eigen::Vector3d> nodal_force;  // N, one per FeSurface node
  ForceResultant dem;                    // the DEM's total force and moment (about the axis point)
  ForceResultant fe;                     // the same of the nodal forces
  double dem_torque_nm = 0;              // dem.moment · axis_dir
  double max_projection_distance_m = 0;  // how far a DEM load point was from the FE surface
  double correction_ratio = 0;  // |δf| / |spread forces| (2-norms): small when the surfaces agree
  int loaded_faces = 0;
};

/// Full result (with diagnostics). `axis_dir` only orients the reported torque: all three moment
/// components are kept, so the nodal forces do not depend on it.
ForceMapping map_forces(const TriangleLoads& loads, const FeSurface& surface,
                        const Eigen::Vector3d& axis_point, const Eigen::Vector3d& axis_dir);

/// The nodal forces alone.
std::vector<Eigen::Vector3d> map_forces_conservative(const TriangleLoads& loads,
                                                     const FeSurface& surface,
                                                     const Eigen::Vector3d& axis_point,
                                                     const Eigen::Vector3d& axis_dir);

/// Closest point of bilinear quad `q` of `surface` to x: parameters in [0,1]², point, distance².
struct FaceProjection {
  int face = -1;
  double xi = 0, eta = 0;
  Eigen::Vector3d point = Eigen::Vector3d::Zero();
  double distance2 = 0;
};
FaceProjection project_onto_face(const FeSurface& surface, int q, const Eigen::Vector3d& x);
/// Bilinear shape weights at (ξ, η) for the corners in FeSurface order.
std::array<double, 4> bilinear_weights(double xi, double eta);

}  // namespace auger::coupling
