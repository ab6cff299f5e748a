#pragma once
// Target optimisation on a fitted response surface (Design-Expert's "Optimization" step).
//
// Desirability of one response (Derringer & Suich 1980, J. Qual. Technol. 12:214):
//   target T with limits L < T < U:  d = ((y − L)/(T − L))^s for L ≤ y ≤ T,
//                                     d = ((U − y)/(U − T))^t for T ≤ y ≤ U, 0 outside;
//   maximise: d = ((y − L)/(U − L))^s clipped to 0..1;  minimise: d = ((U − y)/(U − L))^t.
// A target on a response surface is usually met on a whole curve or surface of settings, so
// the search is multi-start: from every design point and from seeded random points in the
// coded box −1..1 it moves to the nearest setting where d is largest (projected gradient descent
// on the squared distance of ŷ to the d = 1 set), then clusters the end points and reports every
// distinct solution within `tolerance` of the best desirability, not only one.
#include <Eigen/Dense>
#include <cstdint>
#include <vector>

#include "calibrate/regression.hpp"

namespace auger::calibrate {

enum class Goal { target, maximize, minimize };

struct ResponseGoal {
  Goal goal = Goal::target;
  double target = 0;       // T (Goal::target)
  double lower = 0;        // L
  double upper = 0;        // U
  double weight_low = 1;   // s
  double weight_high = 1;  // t
};

/// A target goal with limits at the observed response range (Design-Expert's default limits);
/// InputError when the target lies outside it.
ResponseGoal target_goal(const Analysis& analysis, double target);

/// d(y) of Derringer & Suich.
double desirability(const ResponseGoal& goal, double y);

struct TargetSearchOptions {
  int random_starts = 200;  // besides the design points
  std::uint64_t seed = 1;
  double cluster_radius_coded =
      0.2;                  // end points closer than this (Euclidean, coded) are one solution
  double tolerance = 1e-3;  // solutions with d ≥ d_best − tolerance are reported
  int max_iterations = 2000;
  int max_solutions = 100;
};

struct TargetSolution {
  Eigen::VectorXd coded, actual;
  double predicted = 0;
  double desirability = 0;
};

/// All distinct near-best settings (d ≥ d_best − tolerance) inside the coded box −1..1 of a
/// polynomial model, nearest to the design centre first (the better-supported predictions).
std::vector<TargetSolution> optimise_target(const Analysis& analysis, const ResponseGoal& goal,
                                            const TargetSearchOptions& options = {});

}  // namespace auger::calibrate
