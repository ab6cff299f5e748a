#pragma once
// Linear elasticity of the auger's helical blade (PHYSICS.md "Helical blade structure").
//
// Plain C++ interface: no deal.II, PETSc or MPI header leaks out of fem/*.cpp, so apps/ and
// optimize/ include this freely. The solver runs on every rank of MPI_COMM_WORLD (p4est
// distributed mesh, PETSc CG + algebraic multigrid) and returns the same result on every rank.
#include <Eigen/Core>
#include <array>
#include <filesystem>
#include <map>
#include <memory>
#include <optional>
#include <string>
#include <variant>
#include <vector>

#include "meshes/helicoid.hpp"

namespace auger {
class Config;
}

namespace auger::fem {

/// The helicoid strip of the flight: from the shaft radius to the outer radius, right-handed,
/// rising `pitch_m` per turn. `thickness_m` is measured along the surface normal (plate
/// thickness). pitch_m = 0 with turns = 1 is a closed annular plate (the verification case).
struct BladeGeometry {
  double r_inner_m = 0.0125;   // shaft radius: the blade is welded (clamped) here
  double r_outer_m = 0.040;    // flight radius
  double pitch_m = 0.060;      // axial rise per turn
  double thickness_m = 0.003;  // plate thickness
  double turns = 2.5;          // number of turns
};

/// A straight rectangular strip clamped at x = 0 (the cantilever verification case):
/// x ∈ [0, length], y ∈ [-width/2, width/2], z ∈ [-thickness/2, thickness/2].
struct StripGeometry {
  double length_m = 0.060;
  double width_m = 0.006;
  double thickness_m = 0.003;
};

/// The FE blade of a helicoid (meshes/helicoid.hpp): the same radii, pitch, thickness and turns.
/// InputError when its pitch varies (pitch_end_m > 0): the FE chart has one pitch.
BladeGeometry blade_geometry(const meshes::HelicoidParam& h);
/// The blade of the [auger] section, read by meshes::read_auger (the one reader of [auger], with
/// its checks and messages): blade_geometry(read_auger(cfg).helicoid()).
BladeGeometry read_blade(const Config& cfg);

/// Steel from the seed paper's Table 2 (G = 79.4 GPa, ν = 0.3, so E = 2G(1+ν) = 206.44 GPa);
/// Q235 yield strength.
struct Steel {
  double youngs_modulus_pa = 2.0 * 7.94e10 * 1.3;
  double poisson_ratio = 0.30;
  double yield_strength_pa = 235e6;
};

/// Which face of the plate a uniform pressure acts on. "upper" is the face whose normal points
/// up the axis (+z), the side that carries the lifted soil.
enum class Face { upper, lower };

/// Mesh resolution: cells across the width (radial / along the strip), along the helix per
/// turn (across the strip for the strip) and through the thickness; each refinement level
/// halves the in-plane cell size (the thickness count stays: Q2 bends well with one cell).
struct MeshResolution {
  int cells_radial = 4;
  int cells_per_turn = 48;
  int cells_thickness = 1;
  int refinement = 0;
};

/// The boundary faces of the blade that can carry loads (everything but the weld): vertices of
/// the active mesh and quadrilaterals of four node indices, identical on every rank. This is the
/// same plain struct as coupling/'s FeSurface; the caller copies between the two.
struct FeSurface {
  std::vector<Eigen::Vector3d> nodes;
  std::vector<std::array<int, 4>> quads;
};

/// Everything the solver needs; check() range-checks it (InputError on a bad value).
struct ElasticityParameters {
  std::variant<BladeGeometry, StripGeometry> shape = BladeGeometry{};
  Steel steel;
  MeshResolution mesh;
  int element_degree = 2;  // Q2: a quadratic through the thickness bends without locking
  double pressure_pa = 0;  // uniform pressure on `pressure_face` (the test load)
  Face pressure_face = Face::upper;
  /// Total force spread as a uniform traction over the outer edge (blade rim; strip tip).
  Eigen::Vector3d edge_force_n = Eigen::Vector3d::Zero();
  double required_safety_factor = 1.5;
  // "mumps" (sparse direct inside CG, the default: see fem/README.md for why), "boomeramg"
  // (hypre systems AMG) or "gamg" (PETSc smoothed aggregation), both with the rigid-body modes.
  std::string preconditioner = "mumps";
  double solver_relative_tolerance = 1e-10;  // on the unpreconditioned residual
  int solver_max_iterations = 5000;
  /// Points where displacement and stress are reported (verification probes).
  std::vector<Eigen::Vector3d> probes;
  /// Where .pvd/.vtu go ("" = no output files).
  std::filesystem::path output_dir;
  std::string output_name = "blade";
  /// Files the caller has written into output_dir (e.g. the DEM loads and wear as .vtp), listed
  /// in the .pvd as parts 1, 2, … beside the FE blade (part 0), so ParaView opens them together.
  std::vector<std::string> extra_pvd_files;
  void check() const;
};

/// The [fem] section (with [auger] for the geometry).
ElasticityParameters read_parameters(const Config& cfg);

struct ProbeResult {
  Eigen::Vector3d point = Eigen::Vector3d::Zero();
  bool found = false;
  Eigen::Vector3d displacement_m = Eigen::Vector3d::Zero();
  Eigen::Matrix3d stress_pa = Eigen::Matrix3d::Zero();
};

/// One cell's stress, for maps of the blade: its box in chart coordinates (blade: r across the
/// width, θ along the helix, unwrapped; strip: x, y) and its largest von Mises stress over the
/// Gauss–Lobatto points (the value the .vtu shows), with the point where it is reached.
struct CellStress {
  double width_lo_m = 0, width_hi_m = 0;  // r (blade) or x (strip)
  double along_lo = 0, along_hi = 0;      // θ in rad (blade) or y in m (strip)
  double max_von_mises_pa = 0;
  Eigen::Vector3d at_m = Eigen::Vector3d::Zero();
  /// The same over the cell's n × n × n Gauss–Lobatto grid (n = degree + 1), as the largest
  /// through the thickness at each of the n × n in-plane positions; index i + n j, i across the
  /// width (ξ0: r), j along (ξ1: θ), the points at reference coordinates 0, …, 1 of the box.
  int samples_1d = 0;
  std::vector<double> sample_max_pa;
};

struct ElasticityResult {
  long long dofs = 0;
  long long cells = 0;
  int ranks = 1;
  double max_von_mises_pa = 0;  // over the Gauss–Lobatto points (cell faces included)
  Eigen::Vector3d max_von_mises_at = Eigen::Vector3d::Zero();
  double max_displacement_m = 0;  // largest nodal |u|
  double safety_factor = 0;       // yield strength / max von Mises
  double required_safety_factor = 0;
  /// Reactions at the weld (consistent nodal reactions K u − f on the clamped DoFs).
  Eigen::Vector3d clamp_force_n = Eigen::Vector3d::Zero();
  /// Root bending moment: Σ (R · e_1) s over the clamped nodes, e_1 the chart direction
  /// across the width (radial / along the strip) and s the offset from the mid-surface.
  /// For the annular plate it is 2π r_inner M_r(r_inner); for the strip the root moment.
  double clamp_bending_moment_nm = 0;
  double applied_force_n = 0;  // |Σ applied forces|
  int solver_iterations = 0;
  double solver_residual = 0;
  std::map<std::string, double> timings_s;  // TimerOutput sections (wall, max over ranks)
  std::vector<ProbeResult> probes;
  std::vector<CellStress> cell_stress;        // every active cell, the same on every rank
  std::vector<double> cell_sample_points_1d;  // reference coordinates (0 … 1) of CellStress samples
  std::vector<std::filesystem::path> files;  // written output
};

/// One blade analysis in the deal.II tutorial structure (setup_system, assemble_system, solve,
/// postprocess, output_results). Construct on every rank.
class BladeModel {
 public:
  explicit BladeModel(ElasticityParameters parameters);
  ~BladeModel();
  BladeModel(const BladeModel&) = delete;
  BladeModel& operator=(const BladeModel&) = delete;

  /// Loaded boundary faces (all but the weld) of the mesh that will be solved on.
  FeSurface loaded_surface() const;
  /// One force per loaded_surface().nodes entry, applied at that mesh vertex (added to the
  /// pressure load). Sums and moments of the given forces are kept exactly.
  void set_nodal_forces(std::vector<Eigen::Vector3d> forces_n);
  ElasticityResult run();

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

/// Convenience: build, solve, return.
ElasticityResult solve_elasticity(const ElasticityParameters& parameters);

/// MPI facts for callers that must act on one rank only (MPI is started on first use).
struct ParallelInfo {
  int rank = 0;
  int size = 1;
};
ParallelInfo parallel_info();
/// Rank 0's string on every rank (e.g. the output folder name).
std::string broadcast_from_root(const std::string& text);

}  // namespace auger::fem
