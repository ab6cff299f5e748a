#pragma once
// Loads crossing from the DEM to the FE model as plain data (ARCHITECTURE.md: no dem or deal.II
// types here).
#include <Eigen/Core>
#include <array>
#include <cstddef>
#include <vector>

namespace auger::coupling {

/// Per DEM wall triangle over one load window. Positions and forces in the frame that turns with
/// the auger (the mesh's reference configuration, which is also the FE frame).
struct TriangleLoads {
  std::vector<Eigen::Vector3d> centroid;  // m, the load point of each triangle
  std::vector<Eigen::Vector3d> force;     // N, force ON the blade (soil on steel)
  std::vector<double> area_m2;            // m²
  std::vector<double> wear_volume_m3;     // m³, Archard wear volume over the whole run
  std::size_t size() const { return centroid.size(); }
  /// RunError unless all arrays have one entry per triangle (wear may be empty) and are finite.
  void check() const;
};

/// FE boundary faces: bilinear quadrilaterals whose four node indices go round the face, i.e.
/// corners at (ξ, η) = (0, 0), (1, 0), (1, 1), (0, 1). (deal.II face vertices 0, 1, 3, 2.)
struct FeSurface {
  std::vector<Eigen::Vector3d> nodes;
  std::vector<std::array<int, 4>> quads;
};

/// Sum of the forces and their moment Σ (x − p) × F about `point`.
struct ForceResultant {
  Eigen::Vector3d force = Eigen::Vector3d::Zero();
  Eigen::Vector3d moment = Eigen::Vector3d::Zero();
};
ForceResultant resultant(const std::vector<Eigen::Vector3d>& points,
                         const std::vector<Eigen::Vector3d>& forces, const Eigen::Vector3d& point);

}  // namespace auger::coupling
