// Latin hypercube: the Latin property, the maximin improvement, determinism; infill.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <numeric>
#include <random>
#include <vector>

#include "optimize/latin_hypercube.hpp"

namespace {
using namespace auger::optimize;

TEST(LatinHypercube, EachColumnUsesEveryLevelOnce) {
  const int n = 13, d = 4;
  const Eigen::MatrixXd p = latin_hypercube(n, d, 42);
  ASSERT_EQ(p.rows(), n);
  ASSERT_EQ(p.cols(), d);
  for (int j = 0; j < d; ++j) {
    std::vector<int> levels;
    for (int i = 0; i < n; ++i) {
      const double level = p(i, j) * n - 0.5;  // centred: (k + 1/2) / n
      EXPECT_NEAR(level, std::round(level), 1e-12);
      levels.push_back(static_cast<int>(std::lround(level)));
    }
    std::sort(levels.begin(), levels.end());
    for (int k = 0; k < n; ++k) EXPECT_EQ(levels[static_cast<std::size_t>(k)], k);
  }
}

TEST(LatinHypercube, SameSeedSameDesignOtherSeedOtherDesign) {
  EXPECT_TRUE(latin_hypercube(10, 3, 7).isApprox(latin_hypercube(10, 3, 7)));
  EXPECT_FALSE(latin_hypercube(10, 3, 7).isApprox(latin_hypercube(10, 3, 8)));
}

TEST(LatinHypercube, MaximinBeatsRandomHypercubes) {
  const int n = 12, d = 3;
  const double optimised = min_pairwise_distance(latin_hypercube(n, d, 1));
  // Plain random centred hypercubes (no selection, no exchanges) for comparison.
  std::mt19937_64 rng(99);
  int beaten = 0;
  const int trials = 200;
  for (int t = 0; t < trials; ++t) {
    Eigen::MatrixXd p(n, d);
    for (int j = 0; j < d; ++j) {
      std::vector<int> perm(n);
      std::iota(perm.begin(), perm.end(), 0);
      std::shuffle(perm.begin(), perm.end(), rng);
      for (int i = 0; i < n; ++i) p(i, j) = (perm[static_cast<std::size_t>(i)] + 0.5) / n;
    }
    if (optimised > min_pairwise_distance(p)) ++beaten;
  }
  EXPECT_GE(beaten, trials * 95 / 100);
  // Two rows of a Latin design differ by at least one level in every column, so sqrt(2)/n is
  // the floor; the lattice (i, 2i mod 9) reaches sqrt(5)/9, which the maximin search must find.
  EXPECT_GE(min_pairwise_distance(latin_hypercube(9, 2, 3)), std::sqrt(5.0) / 9 - 1e-12);
}

TEST(LatinHypercube, MinPairwiseDistanceOfAKnownSet) {
  Eigen::MatrixXd p(3, 2);
  p << 0, 0, 3, 4, 0, 1;
  EXPECT_DOUBLE_EQ(min_pairwise_distance(p), 1.0);
}

TEST(MaximinInfill, PointsStayInTheBoxAndAwayFromExistingOnes) {
  Eigen::MatrixXd existing(2, 2);
  existing << 0.3, 0.3, 0.35, 0.35;
  const Eigen::Vector2d lo(0.2, 0.2), hi(0.5, 0.5);
  const Eigen::MatrixXd add = maximin_infill(existing, lo, hi, 3, 5);
  ASSERT_EQ(add.rows(), 3);
  for (Eigen::Index i = 0; i < add.rows(); ++i) {
    EXPECT_GE(add(i, 0), 0.2);
    EXPECT_LE(add(i, 0), 0.5);
    EXPECT_GE(add(i, 1), 0.2);
    EXPECT_LE(add(i, 1), 0.5);
    for (Eigen::Index e = 0; e < existing.rows(); ++e)
      EXPECT_GT((add.row(i) - existing.row(e)).norm(), 0.05);
  }
  // The first point goes to the corner farthest from both existing points, near (0.5, 0.5)
  // or one of the other far corners.
  EXPECT_GT((add.row(0) - existing.row(0)).norm(), 0.2);
}

}  // namespace
