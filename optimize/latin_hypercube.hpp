#pragma once
// Space-filling designs in the unit cube [0,1]^d.
//
// latin_hypercube: a centred Latin hypercube (each variable's n levels are the midpoints
// (k + 1/2)/n, each used once) improved for the maximin criterion of Johnson, Moore & Ylvisaker
// (1990) / Morris & Mitchell (1995): the smallest distance between two points is made as large
// as possible, by keeping the best of several random hypercubes and then exchanging levels
// within a column while that does not lower the smallest distance (and lowers the number of pairs
// at it). Deterministic for a given seed.
#include <Eigen/Dense>
#include <cstdint>

namespace auger::optimize {

/// n points (rows) in d dimensions. n >= 1, d >= 1.
Eigen::MatrixXd latin_hypercube(int n, int d, std::uint64_t seed, int exchange_iterations = 2000);

/// Smallest Euclidean distance between two rows (infinity for fewer than two rows).
double min_pairwise_distance(const Eigen::MatrixXd& points);

/// k new points inside the box [lo, hi] (scaled coordinates) chosen greedily from a seeded
/// Latin-hypercube candidate set so that each lies as far as possible from `existing` (rows)
/// and from the points already chosen: the infill points of a trust-region round.
Eigen::MatrixXd maximin_infill(const Eigen::MatrixXd& existing, const Eigen::VectorXd& lo,
                               const Eigen::VectorXd& hi, int k, std::uint64_t seed);

}  // namespace auger::optimize
