// Linear elasticity of the helical blade with deal.II (step-8 physics, step-40 parallel layout):
// p4est distributed hexahedral mesh of the helicoid, FE_Q(k)^3, PETSc CG + algebraic multigrid.
// All deal.II/PETSc/p4est headers stay in this file (fem's public headers are plain C++).
#include "fem/elasticity.hpp"

#include <deal.II/base/conditional_ostream.h>
#include <deal.II/base/index_set.h>
#include <deal.II/base/mpi.h>
#include <deal.II/base/quadrature_lib.h>
#include <deal.II/base/timer.h>
#include <deal.II/distributed/tria.h>
#include <deal.II/dofs/dof_handler.h>
#include <deal.II/dofs/dof_renumbering.h>
#include <deal.II/dofs/dof_tools.h>
#include <deal.II/fe/fe_q.h>
#include <deal.II/fe/fe_system.h>
#include <deal.II/fe/fe_values.h>
#include <deal.II/fe/mapping_q.h>
#include <deal.II/grid/grid_tools.h>
#include <deal.II/grid/manifold.h>
#include <deal.II/grid/tria.h>
#include <deal.II/lac/affine_constraints.h>
#include <deal.II/lac/dynamic_sparsity_pattern.h>
#include <deal.II/lac/petsc_sparse_matrix.h>
#include <deal.II/lac/petsc_vector.h>
#include <deal.II/lac/sparsity_tools.h>
#include <deal.II/numerics/data_out.h>
#include <deal.II/numerics/vector_tools.h>
#include <fmt/format.h>
#include <p4est.h>
#include <petscksp.h>
#include <sc.h>
#include <spdlog/spdlog.h>
#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <fstream>
#include <numbers>
#include <sstream>

#include "core/error.hpp"
#include "core/files.hpp"

namespace auger::fem {
namespace {

namespace dl = dealii;
constexpr int kDim = 3;
using Point3 = dl::Point<kDim>;

// ------------------------------------------------------------------ MPI / PETSc / p4est runtime
// Started once on first use and finalised at exit (atexit runs after the destructors of every
// object created later, so no PETSc object outlives PetscFinalize). Only what this module
// started is finalised; an MPI started by someone else is left alone.
struct Runtime {
  bool started_mpi = false, started_petsc = false;
};
Runtime& runtime() {
  static Runtime rt;
  return rt;
}

void finalize_runtime() {
  auto& rt = runtime();
  if (rt.started_petsc) {
    sc_finalize();
    PetscFinalize();
  }
  int finalized = 0;
  MPI_Finalized(&finalized);
  if (rt.started_mpi && !finalized) MPI_Finalize();
}

void ensure_runtime() {
  static bool done = false;
  if (done) return;
  done = true;
  int initialized = 0;
  MPI_Initialized(&initialized);
  if (!initialized) {
    int provided = 0;
    MPI_Init_thread(nullptr, nullptr, MPI_THREAD_SERIALIZED, &provided);
    runtime().started_mpi = true;
  }
  PetscBool petsc_up = PETSC_FALSE;
  PetscInitialized(&petsc_up);
  if (!petsc_up) {
    PetscInitializeNoArguments();
    // p4est logs to stdout unless told otherwise; --json needs stdout clean.
    sc_init(MPI_COMM_WORLD, 0, 0, nullptr, SC_LP_SILENT);
    p4est_init(nullptr, SC_LP_SILENT);
    runtime().started_petsc = true;
  }
  std::atexit(finalize_runtime);
}

void petsc_check(PetscErrorCode code, const char* what) {
  if (code != 0)
    throw RunError(fmt::format("fem: PETSc call {} failed with error {}", what, int(code)));
}

// ------------------------------------------------------------------ geometry charts
// Chart coordinates q = (across the width, along the blade, offset s from the mid-surface).
// Helicoid: meshes::HelixChart (X(r, θ, s) = (r cos θ, r sin θ, c θ) + s n(r, θ), c = pitch / 2π).
// Strip: X(x, y, z) = (x, y, z).
class BladeChart : public dl::ChartManifold<kDim, kDim, kDim> {
  static dl::Tensor<1, kDim> period(bool periodic) {
    dl::Tensor<1, kDim> t;
    if (periodic) t[1] = 2.0 * std::numbers::pi;  // a closed annulus: θ repeats every 2π
    return t;
  }

 public:
  BladeChart(double c_m, bool periodic)
      : dl::ChartManifold<kDim, kDim, kDim>(period(periodic)), c_(c_m), periodic_(periodic) {}

  std::unique_ptr<dl::Manifold<kDim, kDim>> clone() const override {
    return std::make_unique<BladeChart>(c_, periodic_);
  }

  Point3 push_forward(const Point3& q) const override {
    const Eigen::Vector3d x = meshes::HelixChart{c_}.point(q[0], q[1], q[2]);
    return Point3(x[0], x[1], x[2]);
  }

  dl::DerivativeForm<1, kDim, kDim> push_forward_gradient(const Point3& q) const override {
    const Eigen::Matrix3d j = meshes::HelixChart{c_}.jacobian(q[0], q[1], q[2]);
    dl::DerivativeForm<1, kDim, kDim> g;
    for (unsigned a = 0; a < kDim; ++a)
      for (unsigned b = 0; b < kDim; ++b) g[a][b] = j(a, b);
    return g;
  }

  // Not meshes::HelixChart::pull_back: the same Newton, but with deal.II's inverse and a
  // tolerance on r + c; the refined mesh and MappingQ's support points depend on its last bits
  // (with HelixChart's the FE results move by ~1e-13 relative), so it stays as the mesh was built.
  Point3 pull_back(const Point3& x) const override {
    const double r0 = std::hypot(x[0], x[1]);
    double th = std::atan2(x[1], x[0]);
    constexpr double kTwoPi = 2.0 * std::numbers::pi;
    if (c_ > 0) {
      th += kTwoPi * std::round((x[2] / c_ - th) / kTwoPi);  // the turn this point lies on
    } else if (th < 0) {
      th += kTwoPi;  // periodic chart: θ in [0, 2π)
    }
    Point3 q(r0, th, c_ > 0 ? (x[2] - c_ * th) * r0 / std::hypot(r0, c_) : x[2]);
    if (c_ == 0) return q;
    // Newton on X(q) = x; the guess is within the plate thickness of the root.
    for (int it = 0; it < 30; ++it) {
      const dl::Tensor<1, kDim> f = push_forward(q) - x;
      if (f.norm() <= 1e-14 * (r0 + c_)) break;
      const auto g = push_forward_gradient(q);
      const dl::Tensor<2, kDim> inv = dl::invert(dl::Tensor<2, kDim>(g));
      q -= inv * f;
    }
    return q;
  }

 private:
  double c_;
  bool periodic_;
};

/// Plain-value chart for post-processing (pull_back without the Manifold machinery).
struct ChartInfo {
  bool strip = false;
  double c_m = 0;
  Point3 pull_back(const Point3& x) const {
    if (strip) return x;
    return BladeChart(c_m, false).pull_back(x);
  }
  /// Unit vector of the first chart direction at x (radial / along the strip).
  dl::Tensor<1, kDim> width_direction(const Point3& x) const {
    if (strip) return dl::Tensor<1, kDim>({1.0, 0.0, 0.0});
    const double r = std::hypot(x[0], x[1]);
    return dl::Tensor<1, kDim>({x[0] / r, x[1] / r, 0.0});
  }
};

enum BoundaryId : dl::types::boundary_id {
  kClamp = 0,  // r = r_inner (weld) / x = 0
  kOuter = 1,  // r = r_outer / x = L (tip)
  kUpper = 2,  // s = +t/2
  kLower = 3,  // s = −t/2
  kEnds = 4,   // θ = 0 and θ = Θ / y = ±b/2
};

double von_mises(const dl::SymmetricTensor<2, kDim>& stress) {
  const auto s = dl::deviator(stress);
  return std::sqrt(1.5 * dl::scalar_product(s, s));
}

}  // namespace

// ------------------------------------------------------------------ the solver
struct BladeModel::Impl {
  explicit Impl(ElasticityParameters p);

  void make_grid();
  void setup_system();
  void assemble_system();
  void solve();
  void postprocess(ElasticityResult& result);
  void output_results(ElasticityResult& result);
  ElasticityResult run();
  FeSurface loaded_surface() const;
  void set_nodal_forces(std::vector<Eigen::Vector3d> forces);

  const ElasticityParameters prm;
  MPI_Comm comm = MPI_COMM_WORLD;
  ChartInfo chart;
  dl::parallel::distributed::Triangulation<kDim> tria;
  dl::FESystem<kDim> fe;
  dl::MappingQ<kDim> mapping;
  dl::DoFHandler<kDim> dof_handler;
  dl::IndexSet locally_owned, locally_relevant;
  dl::AffineConstraints<double> constraints;
  dl::PETScWrappers::MPI::SparseMatrix system_matrix;
  dl::PETScWrappers::MPI::Vector system_rhs, solution;  // solution is ghosted
  std::stringstream timer_log;
  dl::TimerOutput timer;
  double lambda_pa, mu_pa;
  double edge_area_m2 = 0;
  std::vector<Eigen::Vector3d> surface_nodes;  // loaded_surface() node positions
  std::vector<Eigen::Vector3d> nodal_forces;
  int iterations = 0;
  double residual = 0;
};

namespace {
int quadrature_points_1d(int degree) { return degree + 1; }
}  // namespace

BladeModel::Impl::Impl(ElasticityParameters p)
    : prm((ensure_runtime(), p.check(), std::move(p))),
      tria(MPI_COMM_WORLD, dl::Triangulation<kDim>::maximum_smoothing),
      fe(dl::FE_Q<kDim>(prm.element_degree), kDim),
      mapping(prm.element_degree),
      dof_handler(tria),
      timer(comm, timer_log, dl::TimerOutput::never, dl::TimerOutput::wall_times) {
  const double E = prm.steel.youngs_modulus_pa, nu = prm.steel.poisson_ratio;
  lambda_pa = E * nu / ((1 + nu) * (1 - 2 * nu));
  mu_pa = E / (2 * (1 + nu));
  dl::TimerOutput::Scope scope(timer, "make_grid");
  make_grid();
}

// Map a subdivided box in chart coordinates onto the blade. A closed annulus (pitch 0, one
// turn) joins its last column of vertices to the first.
void BladeModel::Impl::make_grid() {
  const auto& m = prm.mesh;
  const int scale = 1 << m.refinement;
  double q_lo[3], q_hi[3];
  int n[3];
  bool closed = false;
  double c = 0;
  if (const auto* blade = std::get_if<BladeGeometry>(&prm.shape)) {
    c = blade->pitch_m / (2.0 * std::numbers::pi);
    closed = blade->pitch_m == 0.0 && blade->turns == 1.0;
    q_lo[0] = blade->r_inner_m, q_hi[0] = blade->r_outer_m;
    q_lo[1] = 0.0, q_hi[1] = 2.0 * std::numbers::pi * blade->turns;
    q_lo[2] = -0.5 * blade->thickness_m, q_hi[2] = 0.5 * blade->thickness_m;
    n[0] = m.cells_radial * scale;
    n[1] = std::max(closed ? 3 : 1, int(std::ceil(m.cells_per_turn * blade->turns)) * scale);
    chart = {false, c};
  } else {
    const auto& strip = std::get<StripGeometry>(prm.shape);
    q_lo[0] = 0.0, q_hi[0] = strip.length_m;
    q_lo[1] = -0.5 * strip.width_m, q_hi[1] = 0.5 * strip.width_m;
    q_lo[2] = -0.5 * strip.thickness_m, q_hi[2] = 0.5 * strip.thickness_m;
    n[0] = m.cells_radial * scale;
    n[1] = m.cells_per_turn * scale;
    chart = {true, 0};
  }
  n[2] = m.cells_thickness;
  const bool strip = chart.strip;
  const BladeChart helicoid(c, closed);
  const int n1_vertices = closed ? n[1] : n[1] + 1;
  auto vertex_index = [&](int i, int j, int k) {
    return (k * n1_vertices + (closed ? j % n[1] : j)) * (n[0] + 1) + i;
  };
  std::vector<Point3> vertices(std::size_t((n[0] + 1) * n1_vertices * (n[2] + 1)));
  for (int k = 0; k <= n[2]; ++k)
    for (int j = 0; j < n1_vertices; ++j)
      for (int i = 0; i <= n[0]; ++i) {
        const Point3 q(q_lo[0] + (q_hi[0] - q_lo[0]) * i / n[0],
                       q_lo[1] + (q_hi[1] - q_lo[1]) * j / n[1],
                       q_lo[2] + (q_hi[2] - q_lo[2]) * k / n[2]);
        vertices[std::size_t(vertex_index(i, j, k))] = strip ? q : helicoid.push_forward(q);
      }
  std::vector<dl::CellData<kDim>> cells;
  cells.reserve(std::size_t(n[0] * n[1] * n[2]));
  for (int k = 0; k < n[2]; ++k)
    for (int j = 0; j < n[1]; ++j)
      for (int i = 0; i < n[0]; ++i) {
        dl::CellData<kDim> cell;
        // deal.II's lexicographic hex vertex order: ξ0 fastest, then ξ1, then ξ2.
        for (int v = 0; v < 8; ++v)
          cell.vertices[std::size_t(v)] =
              unsigned(vertex_index(i + (v & 1), j + ((v >> 1) & 1), k + ((v >> 2) & 1)));
        cells.push_back(cell);
      }
  tria.create_triangulation(vertices, cells, dl::SubCellData());
  // Faces 0/1 ⟂ ξ0 (width), 2/3 ⟂ ξ1 (along), 4/5 ⟂ ξ2 (thickness).
  constexpr dl::types::boundary_id kFaceBoundary[6] = {kClamp, kOuter, kEnds,
                                                       kEnds,  kLower, kUpper};
  for (const auto& cell : tria.active_cell_iterators())
    for (unsigned f = 0; f < 6; ++f)
      if (cell->face(f)->at_boundary()) cell->face(f)->set_boundary_id(kFaceBoundary[f]);
  if (!strip) {
    tria.set_all_manifold_ids(0);
    tria.set_manifold(0, helicoid);
  }
}

void BladeModel::Impl::setup_system() {
  dl::TimerOutput::Scope scope(timer, "setup_system");
  dof_handler.distribute_dofs(fe);
  // The three components of one node next to each other: AMG sees 3×3 nodal blocks and the
  // rigid-body modes can be built from node coordinates.
  dl::DoFRenumbering::support_point_wise(dof_handler);
  locally_owned = dof_handler.locally_owned_dofs();
  {
    // The node-block layout the solver relies on: global DoF % 3 is the component.
    std::vector<dl::types::global_dof_index> idx(fe.n_dofs_per_cell());
    for (const auto& cell : dof_handler.active_cell_iterators())
      if (cell->is_locally_owned()) {
        cell->get_dof_indices(idx);
        for (unsigned i = 0; i < idx.size(); ++i)
          if (idx[i] % kDim != fe.system_to_component_index(i).first)
            throw RunError(
                "fem: DoFs are not numbered node-wise (x, y, z per node); cannot build rigid-body "
                "modes");
      }
  }
  dl::DoFTools::extract_locally_relevant_dofs(dof_handler, locally_relevant);
  constraints.clear();
  constraints.reinit(locally_relevant);
  dl::DoFTools::make_hanging_node_constraints(dof_handler, constraints);
  dl::VectorTools::interpolate_boundary_values(
      mapping, dof_handler, kClamp, dl::Functions::ZeroFunction<kDim>(kDim), constraints);
  constraints.close();
  dl::DynamicSparsityPattern dsp(locally_relevant);
  dl::DoFTools::make_sparsity_pattern(dof_handler, dsp, constraints, false);
  dl::SparsityTools::distribute_sparsity_pattern(dsp, locally_owned, comm, locally_relevant);
  system_matrix.reinit(locally_owned, locally_owned, dsp, comm);
  system_rhs.reinit(locally_owned, comm);
  solution.reinit(locally_owned, locally_relevant, comm);

  // Area of the outer edge, for the uniform edge traction.
  const dl::QGauss<kDim - 1> face_quadrature(quadrature_points_1d(prm.element_degree));
  dl::FEFaceValues<kDim> fv(mapping, fe, face_quadrature, dl::update_JxW_values);
  double area = 0;
  for (const auto& cell : dof_handler.active_cell_iterators())
    if (cell->is_locally_owned())
      for (const auto f : cell->face_indices())
        if (cell->face(f)->at_boundary() && cell->face(f)->boundary_id() == kOuter) {
          fv.reinit(cell, f);
          for (unsigned q = 0; q < fv.n_quadrature_points; ++q) area += fv.JxW(q);
        }
  edge_area_m2 = dl::Utilities::MPI::sum(area, comm);
}

void BladeModel::Impl::assemble_system() {
  dl::TimerOutput::Scope scope(timer, "assemble_system");
  const dl::QGauss<kDim> quadrature(quadrature_points_1d(prm.element_degree));
  const dl::QGauss<kDim - 1> face_quadrature(quadrature_points_1d(prm.element_degree));
  dl::FEValues<kDim> fv(mapping, fe, quadrature, dl::update_gradients | dl::update_JxW_values);
  dl::FEFaceValues<kDim> ffv(mapping, fe, face_quadrature,
                             dl::update_values | dl::update_normal_vectors | dl::update_JxW_values);
  const unsigned dofs_per_cell = fe.n_dofs_per_cell();
  dl::FullMatrix<double> cell_matrix(dofs_per_cell, dofs_per_cell);
  dl::Vector<double> cell_rhs(dofs_per_cell);
  std::vector<dl::types::global_dof_index> dof_indices(dofs_per_cell);
  std::vector<dl::SymmetricTensor<2, kDim>> eps(dofs_per_cell);
  std::vector<double> div(dofs_per_cell);
  const dl::FEValuesExtractors::Vector u(0);
  const dl::types::boundary_id pressure_id = prm.pressure_face == Face::upper ? kUpper : kLower;
  dl::Tensor<1, kDim> edge_traction;
  if (edge_area_m2 > 0)
    for (int d = 0; d < kDim; ++d) edge_traction[d] = prm.edge_force_n[d] / edge_area_m2;

  system_matrix = 0;
  system_rhs = 0;
  for (const auto& cell : dof_handler.active_cell_iterators()) {
    if (!cell->is_locally_owned()) continue;
    cell_matrix = 0;
    cell_rhs = 0;
    fv.reinit(cell);
    for (unsigned q = 0; q < fv.n_quadrature_points; ++q) {
      for (unsigned i = 0; i < dofs_per_cell; ++i) {
        eps[i] = fv[u].symmetric_gradient(i, q);
        div[i] = fv[u].divergence(i, q);
      }
      const double jxw = fv.JxW(q);
      // a(v, w) = ∫ 2μ ε(v):ε(w) + λ div v div w   (isotropic Hooke's law)
      for (unsigned i = 0; i < dofs_per_cell; ++i)
        for (unsigned j = 0; j <= i; ++j)
          cell_matrix(i, j) +=
              (2.0 * mu_pa * (eps[i] * eps[j]) + lambda_pa * div[i] * div[j]) * jxw;
    }
    for (unsigned i = 0; i < dofs_per_cell; ++i)
      for (unsigned j = i + 1; j < dofs_per_cell; ++j) cell_matrix(i, j) = cell_matrix(j, i);
    for (const auto f : cell->face_indices()) {
      if (!cell->face(f)->at_boundary()) continue;
      const auto id = cell->face(f)->boundary_id();
      const bool pressured = id == pressure_id && prm.pressure_pa != 0;
      const bool edge = id == kOuter && edge_area_m2 > 0 && prm.edge_force_n.squaredNorm() > 0;
      if (!pressured && !edge) continue;
      ffv.reinit(cell, f);
      for (unsigned q = 0; q < ffv.n_quadrature_points; ++q) {
        // Pressure pushes into the material: traction = −p n (n the outward normal).
        const dl::Tensor<1, kDim> traction =
            (pressured ? -prm.pressure_pa * ffv.normal_vector(q) : dl::Tensor<1, kDim>()) +
            (edge ? edge_traction : dl::Tensor<1, kDim>());
        for (unsigned i = 0; i < dofs_per_cell; ++i) {
          const unsigned comp = fe.system_to_component_index(i).first;
          cell_rhs(i) += traction[comp] * ffv.shape_value(i, q) * ffv.JxW(q);
        }
      }
    }
    cell->get_dof_indices(dof_indices);
    constraints.distribute_local_to_global(cell_matrix, cell_rhs, dof_indices, system_matrix,
                                           system_rhs);
  }
  // Nodal forces from the coupling: one per surface vertex, added at the vertex DoFs this rank
  // owns.
  if (!nodal_forces.empty()) {
    std::map<std::array<long long, 3>, std::size_t> index_of;
    const double scale = 1e-9;  // vertices match to 1 nm
    auto key = [&](const Point3& p) {
      return std::array<long long, 3>{std::llround(p[0] / scale), std::llround(p[1] / scale),
                                      std::llround(p[2] / scale)};
    };
    for (std::size_t i = 0; i < surface_nodes.size(); ++i) {
      const auto& x = surface_nodes[i];
      index_of[key(Point3(x[0], x[1], x[2]))] = i;
    }
    std::vector<bool> done(surface_nodes.size(), false);
    for (const auto& cell : dof_handler.active_cell_iterators()) {
      if (!cell->is_locally_owned()) continue;
      for (const auto v : cell->vertex_indices()) {
        const auto it = index_of.find(key(cell->vertex(v)));
        if (it == index_of.end() || done[it->second]) continue;
        for (int d = 0; d < kDim; ++d) {
          const auto dof = cell->vertex_dof_index(v, unsigned(d));
          if (!locally_owned.is_element(dof)) continue;
          if (d == 0) done[it->second] = true;
          if (!constraints.is_constrained(dof)) system_rhs(dof) += nodal_forces[it->second][d];
        }
      }
    }
  }
  system_matrix.compress(dl::VectorOperation::add);
  system_rhs.compress(dl::VectorOperation::add);
}

void BladeModel::Impl::solve() {
  dl::TimerOutput::Scope scope(timer, "solve");
  dl::PETScWrappers::MPI::Vector x(locally_owned, comm);
  Mat A = system_matrix.petsc_matrix();
  // Near-null space of elasticity: the six rigid-body modes from the node coordinates
  // (support-point-wise numbering puts the three components of a node in one block of 3).
  Vec coordinates;
  petsc_check(
      VecCreateMPI(comm, PetscInt(locally_owned.n_elements()), PETSC_DETERMINE, &coordinates),
      "VecCreateMPI");
  petsc_check(VecSetBlockSize(coordinates, kDim), "VecSetBlockSize");
  {
    std::map<dl::types::global_dof_index, Point3> support;
    dl::DoFTools::map_dofs_to_support_points(mapping, dof_handler, support);
    PetscScalar* c = nullptr;
    petsc_check(VecGetArray(coordinates, &c), "VecGetArray");
    std::size_t local = 0;
    for (const auto dof : locally_owned) c[local++] = support.at(dof)[int(dof % kDim)];
    petsc_check(VecRestoreArray(coordinates, &c), "VecRestoreArray");
  }
  MatNullSpace near_null;
  petsc_check(MatNullSpaceCreateRigidBody(coordinates, &near_null), "MatNullSpaceCreateRigidBody");
  petsc_check(MatSetNearNullSpace(A, near_null), "MatSetNearNullSpace");

  KSP ksp;
  petsc_check(KSPCreate(comm, &ksp), "KSPCreate");
  petsc_check(KSPSetOperators(ksp, A, A), "KSPSetOperators");
  petsc_check(KSPSetType(ksp, KSPCG), "KSPSetType");
  petsc_check(KSPSetNormType(ksp, KSP_NORM_UNPRECONDITIONED), "KSPSetNormType");
  petsc_check(KSPSetTolerances(ksp, prm.solver_relative_tolerance, 0.0, PETSC_DEFAULT,
                               prm.solver_max_iterations),
              "KSPSetTolerances");
  PC pc;
  petsc_check(KSPGetPC(ksp, &pc), "KSPGetPC");
  // Defaults below; PETSC_OPTIONS in the environment overrides any of them (tuning studies).
  auto set_default = [](const char* name, const char* value) {
    PetscBool given = PETSC_FALSE;
    PetscOptionsHasName(nullptr, nullptr, name, &given);
    if (!given) PetscOptionsSetValue(nullptr, name, value);
  };
  if (prm.preconditioner == "gamg") {
    // Smoothed aggregation with the rigid-body modes as near-null space, 3×3 nodal blocks.
    petsc_check(PCSetType(pc, PCGAMG), "PCSetType(gamg)");
    petsc_check(PCGAMGSetType(pc, PCGAMGAGG), "PCGAMGSetType");
    set_default("-pc_gamg_threshold", "0.01");
    set_default("-pc_gamg_square_graph", "1");
  } else if (prm.preconditioner == "mumps") {
    // Sparse direct factorisation inside CG (one iteration): robust for any plate thickness.
    petsc_check(PCSetType(pc, PCLU), "PCSetType(lu)");
    petsc_check(PCFactorSetMatSolverType(pc, MATSOLVERMUMPS), "PCFactorSetMatSolverType");
  } else {
    petsc_check(PCSetType(pc, PCHYPRE), "PCSetType(hypre)");
    petsc_check(PCHYPRESetType(pc, "boomeramg"), "PCHYPRESetType");
    // Systems AMG for elasticity: 3 unknowns per node, nodal coarsening; a high strength
    // threshold as hypre recommends in 3-D. Interpolation of the rigid-body modes
    // (-pc_hypre_boomeramg_vec_interp_variant) fails in hypre's setup (error 12) with this
    // Debian build, so hypre does not see the near-null space.
    set_default("-pc_hypre_boomeramg_numfunctions", "3");
    set_default("-pc_hypre_boomeramg_nodal_coarsen", "6");
    set_default("-pc_hypre_boomeramg_strong_threshold", "0.5");
    set_default("-pc_hypre_boomeramg_coarsen_type", "HMIS");
    set_default("-pc_hypre_boomeramg_interp_type", "ext+i");
    set_default("-pc_hypre_boomeramg_P_max", "4");
    set_default("-pc_hypre_boomeramg_relax_type_all", "l1scaled-SOR/Jacobi");
  }
  petsc_check(KSPSetFromOptions(ksp), "KSPSetFromOptions");
  Vec b = static_cast<const Vec&>(system_rhs);
  Vec xv = static_cast<const Vec&>(x);
  petsc_check(KSPSolve(ksp, b, xv), "KSPSolve");
  KSPConvergedReason reason;
  PetscInt its = 0;
  PetscReal rnorm = 0;
  KSPGetConvergedReason(ksp, &reason);
  KSPGetIterationNumber(ksp, &its);
  KSPGetResidualNorm(ksp, &rnorm);
  KSPDestroy(&ksp);
  MatNullSpaceDestroy(&near_null);
  VecDestroy(&coordinates);
  iterations = int(its);
  const double bnorm = system_rhs.l2_norm();
  residual = bnorm > 0 ? double(rnorm) / bnorm : double(rnorm);
  if (reason < 0)
    throw RunError(
        fmt::format("fem: CG with {} did not converge (PETSc reason {}, {} iterations, "
                    "relative residual {:.3g}); raise fem.max_iterations or refine less",
                    prm.preconditioner, int(reason), iterations, residual));
  constraints.distribute(x);
  solution = x;
}

void BladeModel::Impl::postprocess(ElasticityResult& result) {
  dl::TimerOutput::Scope scope(timer, "postprocess");
  const dl::QGauss<kDim> quadrature(quadrature_points_1d(prm.element_degree));
  // Peak stress is at the plate surfaces: sample von Mises on Gauss–Lobatto points, which lie on
  // the cell faces (interior Gauss points of one cell through t read ~25 % low in bending).
  const dl::QGaussLobatto<kDim> stress_points(prm.element_degree + 1);
  dl::FEValues<kDim> fv(mapping, fe, stress_points,
                        dl::update_gradients | dl::update_quadrature_points);
  std::vector<dl::Tensor<2, kDim>> grads(stress_points.size());
  const dl::FEValuesExtractors::Vector u(0);
  auto stress_of = [&](const dl::Tensor<2, kDim>& g) {
    const auto e = dl::symmetrize(g);
    return dl::SymmetricTensor<2, kDim>(
        lambda_pa * dl::trace(e) * dl::unit_symmetric_tensor<kDim>() + 2.0 * mu_pa * e);
  };
  double vm_max = 0;
  Point3 vm_at;
  const int n_1d = prm.element_degree + 1;
  // Per cell: width lo/hi, along lo/hi, max von Mises, where (3), then the n² in-plane maxima.
  const std::size_t cell_numbers = 8 + std::size_t(n_1d * n_1d);
  std::vector<double> cells_local;
  for (const auto& cell : dof_handler.active_cell_iterators()) {
    if (!cell->is_locally_owned()) continue;
    fv.reinit(cell);
    fv[u].get_function_gradients(solution, grads);
    double cell_vm = 0;
    Point3 cell_at;
    // Gauss–Lobatto points are a tensor grid, ξ0 fastest: q = i + n j + n² k.
    std::vector<double> in_plane(std::size_t(n_1d * n_1d), 0.0);
    for (unsigned q = 0; q < grads.size(); ++q) {
      const double vm = von_mises(stress_of(grads[q]));
      if (vm > cell_vm) cell_vm = vm, cell_at = fv.quadrature_point(q);
      double& slot = in_plane[q % unsigned(n_1d * n_1d)];
      slot = std::max(slot, vm);
    }
    if (cell_vm > vm_max) vm_max = cell_vm, vm_at = cell_at;
    // The cell's box in chart coordinates, for maps of the unrolled blade.
    double lo[2] = {1e300, 1e300}, hi[2] = {-1e300, -1e300}, along[8];
    for (const auto v : cell->vertex_indices()) {
      const Point3 q = chart.pull_back(cell->vertex(v));
      lo[0] = std::min(lo[0], q[0]), hi[0] = std::max(hi[0], q[0]);
      along[v] = q[1];
    }
    // A closed annulus (pitch 0) pulls θ back into [0, 2π): the cell at the seam spans the jump.
    const double span = *std::max_element(along, along + 8) - *std::min_element(along, along + 8);
    for (double& a : along)
      if (!chart.strip && chart.c_m == 0 && span > std::numbers::pi && a < std::numbers::pi)
        a += 2 * std::numbers::pi;
    lo[1] = *std::min_element(along, along + 8), hi[1] = *std::max_element(along, along + 8);
    cells_local.insert(cells_local.end(),
                       {lo[0], hi[0], lo[1], hi[1], cell_vm, cell_at[0], cell_at[1], cell_at[2]});
    cells_local.insert(cells_local.end(), in_plane.begin(), in_plane.end());
  }
  for (const auto& part : dl::Utilities::MPI::all_gather(comm, cells_local))
    for (std::size_t i = 0; i + cell_numbers <= part.size(); i += cell_numbers) {
      CellStress c{part[i],     part[i + 1], part[i + 2],
                   part[i + 3], part[i + 4], Eigen::Vector3d(part[i + 5], part[i + 6], part[i + 7]),
                   n_1d,        {}};
      c.sample_max_pa.assign(part.begin() + std::ptrdiff_t(i + 8),
                             part.begin() + std::ptrdiff_t(i + cell_numbers));
      result.cell_stress.push_back(std::move(c));
    }
  const dl::QGaussLobatto<1> points_1d(static_cast<unsigned>(n_1d));
  for (const auto& x : points_1d.get_points()) result.cell_sample_points_1d.push_back(x[0]);
  // Largest von Mises over ranks, and where it is (the rank holding the maximum sends it).
  const double global_vm = dl::Utilities::MPI::max(vm_max, comm);
  const int rank = int(dl::Utilities::MPI::this_mpi_process(comm));
  const int holder = dl::Utilities::MPI::min(vm_max == global_vm ? rank : 1 << 30, comm);
  double at[3] = {vm_at[0], vm_at[1], vm_at[2]};
  MPI_Bcast(at, 3, MPI_DOUBLE, holder, comm);
  result.max_von_mises_pa = global_vm;
  result.max_von_mises_at = Eigen::Vector3d(at[0], at[1], at[2]);

  // Nodal |u|: support-point-wise numbering keeps each node's components together.
  double umax = 0;
  for (auto it = locally_owned.begin(); it != locally_owned.end(); ++it) {
    const auto dof = *it;
    if (dof % kDim != 0) continue;
    const double ux = solution(dof), uy = solution(dof + 1), uz = solution(dof + 2);
    umax = std::max(umax, std::sqrt(ux * ux + uy * uy + uz * uz));
  }
  result.max_displacement_m = dl::Utilities::MPI::max(umax, comm);
  result.safety_factor = global_vm > 0 ? prm.steel.yield_strength_pa / global_vm : 0.0;
  result.required_safety_factor = prm.required_safety_factor;

  // Consistent reactions R = K u − f on the clamped DoFs, assembled without constraints on
  // the cells that touch the weld. Σ R balances the applied load; Σ (R·e_1) s is the root moment.
  {
    const dl::QGauss<kDim - 1> face_quadrature(quadrature_points_1d(prm.element_degree));
    dl::FEValues<kDim> cfv(mapping, fe, quadrature, dl::update_gradients | dl::update_JxW_values);
    dl::FEFaceValues<kDim> ffv(
        mapping, fe, face_quadrature,
        dl::update_values | dl::update_normal_vectors | dl::update_JxW_values);
    const unsigned n = fe.n_dofs_per_cell();
    std::vector<dl::types::global_dof_index> dof_indices(n);
    std::vector<dl::Tensor<2, kDim>> g(quadrature.size());
    const dl::types::boundary_id pressure_id = prm.pressure_face == Face::upper ? kUpper : kLower;
    dl::Tensor<1, kDim> edge_traction;
    if (edge_area_m2 > 0)
      for (int d = 0; d < kDim; ++d) edge_traction[d] = prm.edge_force_n[d] / edge_area_m2;
    std::map<dl::types::global_dof_index, double> reaction;  // clamped DoF → this rank's part of R
    for (const auto& cell : dof_handler.active_cell_iterators()) {
      if (!cell->is_locally_owned()) continue;
      bool touches = false;
      for (const auto f : cell->face_indices())
        touches |= cell->face(f)->at_boundary() && cell->face(f)->boundary_id() == kClamp;
      if (!touches) continue;
      cell->get_dof_indices(dof_indices);
      cfv.reinit(cell);
      cfv[u].get_function_gradients(solution, g);
      dl::Vector<double> r(n);
      for (unsigned q = 0; q < g.size(); ++q) {
        const auto sigma = stress_of(g[q]);
        for (unsigned i = 0; i < n; ++i)
          r(i) += dl::scalar_product(sigma, cfv[u].symmetric_gradient(i, q)) * cfv.JxW(q);
      }
      for (const auto f : cell->face_indices()) {
        if (!cell->face(f)->at_boundary()) continue;
        const auto id = cell->face(f)->boundary_id();
        const bool pressured = id == pressure_id && prm.pressure_pa != 0;
        const bool edge = id == kOuter && prm.edge_force_n.squaredNorm() > 0;
        if (!pressured && !edge) continue;
        ffv.reinit(cell, f);
        for (unsigned q = 0; q < ffv.n_quadrature_points; ++q) {
          const dl::Tensor<1, kDim> t =
              (pressured ? -prm.pressure_pa * ffv.normal_vector(q) : dl::Tensor<1, kDim>()) +
              (edge ? edge_traction : dl::Tensor<1, kDim>());
          for (unsigned i = 0; i < n; ++i)
            r(i) -= t[fe.system_to_component_index(i).first] * ffv.shape_value(i, q) * ffv.JxW(q);
        }
      }
      // Every cell adds its share once (on the rank that owns the cell), also to clamped DoFs
      // owned by a neighbour rank: the sums below are over cells, not DoF owners.
      for (unsigned i = 0; i < n; ++i)
        if (constraints.is_constrained(dof_indices[i])) reaction[dof_indices[i]] += r(i);
    }
    std::map<dl::types::global_dof_index, Point3> support;
    dl::DoFTools::map_dofs_to_support_points(mapping, dof_handler, support);
    double force[3] = {0, 0, 0}, moment = 0;
    for (const auto& [dof, value] : reaction) {
      force[dof % kDim] += value;
      const Point3& x = support.at(dof);
      const double s = chart.pull_back(x)[2];
      moment += value * chart.width_direction(x)[int(dof % kDim)] * s;
    }
    for (int d = 0; d < kDim; ++d) force[d] = dl::Utilities::MPI::sum(force[d], comm);
    moment = dl::Utilities::MPI::sum(moment, comm);
    result.clamp_force_n = Eigen::Vector3d(force[0], force[1], force[2]);
    result.clamp_bending_moment_nm = moment;
  }
  result.applied_force_n = result.clamp_force_n.norm();

  // Probes: value and stress at given points, evaluated on the rank that owns the cell.
  for (const auto& p : prm.probes) {
    ProbeResult pr;
    pr.point = p;
    const Point3 x(p[0], p[1], p[2]);
    double data[13] = {0};  // found, u(3), σ(9)
    try {
      const auto found = dl::GridTools::find_active_cell_around_point(mapping, dof_handler, x);
      if (found.first.state() == dl::IteratorState::valid && found.first->is_locally_owned()) {
        const dl::Quadrature<kDim> at(dl::GeometryInfo<kDim>::project_to_unit_cell(found.second));
        dl::FEValues<kDim> pv(mapping, fe, at, dl::update_values | dl::update_gradients);
        pv.reinit(found.first);
        std::vector<dl::Tensor<1, kDim>> val(1);
        std::vector<dl::Tensor<2, kDim>> grad(1);
        pv[u].get_function_values(solution, val);
        pv[u].get_function_gradients(solution, grad);
        const auto sigma = stress_of(grad[0]);
        data[0] = 1;
        for (int d = 0; d < kDim; ++d) data[1 + d] = val[0][d];
        for (int a = 0; a < kDim; ++a)
          for (int b = 0; b < kDim; ++b) data[4 + 3 * a + b] = sigma[a][b];
      }
    } catch (const std::exception&) {
      // not in this rank's part of the mesh
    }
    const int owner = dl::Utilities::MPI::min(data[0] > 0 ? rank : 1 << 30, comm);
    if (owner < (1 << 30)) {
      MPI_Bcast(data, 13, MPI_DOUBLE, owner, comm);
      pr.found = true;
      pr.displacement_m = Eigen::Vector3d(data[1], data[2], data[3]);
      for (int a = 0; a < kDim; ++a)
        for (int b = 0; b < kDim; ++b) pr.stress_pa(a, b) = data[4 + 3 * a + b];
    }
    result.probes.push_back(pr);
  }
}

void BladeModel::Impl::output_results(ElasticityResult& result) {
  if (prm.output_dir.empty()) return;
  dl::TimerOutput::Scope scope(timer, "output_results");
  const dl::QGaussLobatto<kDim> stress_points(prm.element_degree + 1);  // as in postprocess()
  dl::FEValues<kDim> fv(mapping, fe, stress_points, dl::update_gradients);
  std::vector<dl::Tensor<2, kDim>> grads(stress_points.size());
  const dl::FEValuesExtractors::Vector u(0);
  dl::Vector<float> vm_cell(tria.n_active_cells()), sf_cell(tria.n_active_cells()),
      rank_cell(tria.n_active_cells());
  const int rank = int(dl::Utilities::MPI::this_mpi_process(comm));
  for (const auto& cell : dof_handler.active_cell_iterators()) {
    if (!cell->is_locally_owned()) continue;
    fv.reinit(cell);
    fv[u].get_function_gradients(solution, grads);
    double vm = 0;
    for (const auto& g : grads) {
      const auto e = dl::symmetrize(g);
      vm = std::max(vm, von_mises(lambda_pa * dl::trace(e) * dl::unit_symmetric_tensor<kDim>() +
                                  2.0 * mu_pa * e));
    }
    const auto idx = cell->active_cell_index();
    vm_cell[idx] = float(vm);
    sf_cell[idx] = float(vm > 0 ? std::min(prm.steel.yield_strength_pa / vm, 1e6) : 1e6);
    rank_cell[idx] = float(rank);
  }
  dl::DataOut<kDim> data_out;
  data_out.attach_dof_handler(dof_handler);
  const std::vector<std::string> names(kDim, "displacement_m");
  const std::vector<dl::DataComponentInterpretation::DataComponentInterpretation> kinds(
      kDim, dl::DataComponentInterpretation::component_is_part_of_vector);
  data_out.add_data_vector(solution, names, dl::DataOut<kDim>::type_dof_data, kinds);
  data_out.add_data_vector(vm_cell, "von_mises_pa", dl::DataOut<kDim>::type_cell_data);
  data_out.add_data_vector(sf_cell, "safety_factor", dl::DataOut<kDim>::type_cell_data);
  data_out.add_data_vector(rank_cell, "rank", dl::DataOut<kDim>::type_cell_data);
  data_out.build_patches(mapping, unsigned(prm.element_degree),
                         dl::DataOut<kDim>::curved_inner_cells);

  // Written under a hidden temporary folder and renamed into place once complete, so a killed
  // run never leaves half a result.
  namespace fs = std::filesystem;
  const fs::path dir = prm.output_dir;
  const std::string tmp_name =
      broadcast_from_root(fmt::format(".{}.tmp.{}", prm.output_name, ::getpid()));
  const fs::path tmp = dir / tmp_name;
  if (rank == 0) ensure_directory(tmp);
  MPI_Barrier(comm);
  const std::string pvtu =
      data_out.write_vtu_with_pvtu_record(tmp.string() + "/", prm.output_name, 0, comm, 4, 1);
  MPI_Barrier(comm);
  if (rank == 0) {
    std::vector<fs::path> written;
    for (const auto& entry : fs::directory_iterator(tmp))
      written.push_back(entry.path().filename());
    for (const auto& name : written) {
      fs::rename(tmp / name, dir / name);
      result.files.push_back(dir / name);
    }
    fs::remove(tmp);
    const fs::path pvd = dir / (prm.output_name + ".pvd");
    // The FE blade is part 0; the caller's files (DEM loads, wear) follow as parts 1, 2, ….
    write_atomically(pvd, [&](const fs::path& t) {
      std::ofstream out(t);
      out << "<?xml version=\"1.0\"?>\n<VTKFile type=\"Collection\" version=\"0.1\" "
             "byte_order=\"LittleEndian\">\n"
             "  <Collection>\n";
      out << "    <DataSet timestep=\"0\" group=\"\" part=\"0\" file=\"" << pvtu << "\"/>\n";
      for (std::size_t i = 0; i < prm.extra_pvd_files.size(); ++i)
        out << "    <DataSet timestep=\"0\" group=\"\" part=\"" << i + 1 << "\" file=\""
            << prm.extra_pvd_files[i] << "\"/>\n";
      out << "  </Collection>\n</VTKFile>\n";
      if (!out) throw RunError(fmt::format("fem: cannot write {}", t.string()));
    });
    result.files.push_back(pvd);
  }
  // Every rank reports the same file list (each writes the same summary).
  std::string list;
  for (const auto& f : result.files) list += f.string() + "\n";
  list = broadcast_from_root(list);
  result.files.clear();
  for (std::size_t start = 0, end; (end = list.find('\n', start)) != std::string::npos;
       start = end + 1)
    result.files.emplace_back(list.substr(start, end - start));
}

ElasticityResult BladeModel::Impl::run() {
  ElasticityResult result;
  setup_system();
  assemble_system();
  solve();
  postprocess(result);
  output_results(result);
  result.dofs = (long long)dof_handler.n_dofs();
  result.cells = (long long)tria.n_global_active_cells();
  result.ranks = int(dl::Utilities::MPI::n_mpi_processes(comm));
  result.solver_iterations = iterations;
  result.solver_residual = residual;
  for (const auto& [name, seconds] : timer.get_summary_data(dl::TimerOutput::total_wall_time))
    result.timings_s[name] = dl::Utilities::MPI::max(seconds, comm);
  // The applied load seen from the reactions must equal what was put on: report |Σ f| too.
  return result;
}

FeSurface BladeModel::Impl::loaded_surface() const {
  // Each rank lists the faces of its own cells; rank 0 merges by vertex position and every
  // rank receives the same numbering.
  std::vector<double> local;  // 12 numbers per quad
  for (const auto& cell : tria.active_cell_iterators()) {
    if (!cell->is_locally_owned()) continue;
    for (const auto f : cell->face_indices()) {
      if (!cell->face(f)->at_boundary() || cell->face(f)->boundary_id() == kClamp) continue;
      // Face vertices 0,1,3,2 go round the quad.
      constexpr unsigned kRound[4] = {0, 1, 3, 2};
      for (unsigned v : kRound)
        for (int d = 0; d < kDim; ++d) local.push_back(cell->face(f)->vertex(v)[d]);
    }
  }
  const auto all = dl::Utilities::MPI::all_gather(comm, local);
  FeSurface surface;
  std::map<std::array<long long, 3>, int> index_of;
  const double scale = 1e-9;
  for (const auto& part : all)
    for (std::size_t q = 0; q + 12 <= part.size(); q += 12) {
      std::array<int, 4> quad;
      for (int v = 0; v < 4; ++v) {
        const double* x = &part[q + 3 * std::size_t(v)];
        const std::array<long long, 3> key{std::llround(x[0] / scale), std::llround(x[1] / scale),
                                           std::llround(x[2] / scale)};
        auto [it, inserted] = index_of.emplace(key, int(surface.nodes.size()));
        if (inserted) surface.nodes.emplace_back(x[0], x[1], x[2]);
        quad[std::size_t(v)] = it->second;
      }
      surface.quads.push_back(quad);
    }
  return surface;
}

void BladeModel::Impl::set_nodal_forces(std::vector<Eigen::Vector3d> forces) {
  surface_nodes = loaded_surface().nodes;
  if (forces.size() != surface_nodes.size())
    throw InputError(
        fmt::format("fem nodal forces: {} forces given: expected one per surface node ({})",
                    forces.size(), surface_nodes.size()));
  nodal_forces = std::move(forces);
}

// ------------------------------------------------------------------ public wrappers
BladeModel::BladeModel(ElasticityParameters parameters)
    : impl_(std::make_unique<Impl>(std::move(parameters))) {}
BladeModel::~BladeModel() = default;
FeSurface BladeModel::loaded_surface() const { return impl_->loaded_surface(); }
void BladeModel::set_nodal_forces(std::vector<Eigen::Vector3d> forces_n) {
  impl_->set_nodal_forces(std::move(forces_n));
}
ElasticityResult BladeModel::run() { return impl_->run(); }

ElasticityResult solve_elasticity(const ElasticityParameters& parameters) {
  BladeModel model(parameters);
  return model.run();
}

ParallelInfo parallel_info() {
  ensure_runtime();
  ParallelInfo info;
  MPI_Comm_rank(MPI_COMM_WORLD, &info.rank);
  MPI_Comm_size(MPI_COMM_WORLD, &info.size);
  return info;
}

std::string broadcast_from_root(const std::string& text) {
  ensure_runtime();
  int n = int(text.size());
  MPI_Bcast(&n, 1, MPI_INT, 0, MPI_COMM_WORLD);
  std::string out = text;
  out.resize(std::size_t(n));
  MPI_Bcast(out.data(), n, MPI_CHAR, 0, MPI_COMM_WORLD);
  return out;
}

}  // namespace auger::fem
