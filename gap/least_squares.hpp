#pragma once
// Bounded nonlinear least squares for the few parameters of one effect: Levenberg-Marquardt
// (Marquardt's diagonal scaling) on coordinates scaled to [0, 1], steps projected onto the
// bounds, forward-difference Jacobian. A coarse grid picks the starting points, since
// effects such as a sensor delay make the cost multi-modal.
#include <functional>
#include <vector>

namespace auger::gap {

struct BoundedFit {
  std::vector<double> x;  // best parameters (within bounds)
  double cost = 0.0;      // 0.5 * sum of squared residuals at x
  int iterations = 0, evaluations = 0;
};

struct LeastSquaresOptions {
  int max_iterations = 40;
  int grid_points_per_axis = 3;  // starting grid (per scaled axis: 1/6, 1/2, 5/6 for 3)
  int starts = 2;                // LM runs from the best grid points
  double fd_step = 1e-3;         // forward-difference step, scaled units
  double tolerance = 1e-9;       // relative cost decrease that counts as converged
  /// Only the first grid_dims parameters span the starting grid (-1: all); the others sit at
  /// `start` there (a joint fit of an effect and the model discrepancy grids the effect only).
  int grid_dims = -1;
};

using ResidualFunction = std::function<std::vector<double>(const std::vector<double>& x)>;

/// Minimise 0.5 |r(x)|^2 over lower <= x <= upper. `start` (optional, may be empty) is tried
/// in addition to the grid.
BoundedFit bounded_least_squares(const ResidualFunction& r, const std::vector<double>& lower,
                                 const std::vector<double>& upper,
                                 const std::vector<double>& start = {},
                                 const LeastSquaresOptions& options = {});

}  // namespace auger::gap
