#include "optimize/latin_hypercube.hpp"

#include <algorithm>
#include <limits>
#include <numeric>
#include <random>
#include <stdexcept>
#include <vector>

namespace auger::optimize {
namespace {

Eigen::MatrixXd random_centred_lhs(int n, int d, std::mt19937_64& rng) {
  Eigen::MatrixXd p(n, d);
  std::vector<int> perm(static_cast<std::size_t>(n));
  for (int j = 0; j < d; ++j) {
    std::iota(perm.begin(), perm.end(), 0);
    std::shuffle(perm.begin(), perm.end(), rng);
    for (int i = 0; i < n; ++i) p(i, j) = (perm[static_cast<std::size_t>(i)] + 0.5) / n;
  }
  return p;
}

// (smallest distance, number of pairs within a hair of it): the maximin criterion with the
// Morris–Mitchell tie-break.
std::pair<double, int> maximin_score(const Eigen::MatrixXd& p) {
  double best = std::numeric_limits<double>::infinity();
  int count = 0;
  for (Eigen::Index a = 0; a < p.rows(); ++a)
    for (Eigen::Index b = a + 1; b < p.rows(); ++b) {
      const double dist = (p.row(a) - p.row(b)).norm();
      if (dist < best - 1e-12) {
        best = dist;
        count = 1;
      } else if (dist <= best + 1e-12) {
        ++count;
      }
    }
  return {best, count};
}

bool better(const std::pair<double, int>& a, const std::pair<double, int>& b) {
  if (a.first > b.first + 1e-12) return true;
  if (a.first < b.first - 1e-12) return false;
  return a.second < b.second;
}

}  // namespace

double min_pairwise_distance(const Eigen::MatrixXd& points) { return maximin_score(points).first; }

Eigen::MatrixXd latin_hypercube(int n, int d, std::uint64_t seed, int exchange_iterations) {
  if (n < 1 || d < 1) throw std::invalid_argument("latin_hypercube: need n >= 1 and d >= 1");
  std::mt19937_64 rng(seed);
  constexpr int kRandomStarts = 20;
  Eigen::MatrixXd best = random_centred_lhs(n, d, rng);
  auto best_score = maximin_score(best);
  for (int s = 1; s < kRandomStarts; ++s) {
    Eigen::MatrixXd p = random_centred_lhs(n, d, rng);
    const auto score = maximin_score(p);
    if (better(score, best_score)) {
      best = p;
      best_score = score;
    }
  }
  if (n < 3) return best;
  // Exchanging two levels of one column keeps the Latin property.
  std::uniform_int_distribution<int> row(0, n - 1), col(0, d - 1);
  for (int it = 0; it < exchange_iterations; ++it) {
    const int j = col(rng), a = row(rng), b = row(rng);
    if (a == b) continue;
    std::swap(best(a, j), best(b, j));
    const auto score = maximin_score(best);
    if (better(score, best_score))
      best_score = score;
    else
      std::swap(best(a, j), best(b, j));
  }
  return best;
}

Eigen::MatrixXd maximin_infill(const Eigen::MatrixXd& existing, const Eigen::VectorXd& lo,
                               const Eigen::VectorXd& hi, int k, std::uint64_t seed) {
  const auto d = static_cast<int>(lo.size());
  Eigen::MatrixXd chosen(std::max(k, 0), d);
  if (k <= 0) return chosen;
  constexpr int kCandidatesPerPoint = 50;
  const Eigen::MatrixXd unit = latin_hypercube(kCandidatesPerPoint * k, d, seed, 0);
  Eigen::MatrixXd cand = unit;
  for (Eigen::Index i = 0; i < cand.rows(); ++i)
    cand.row(i) = lo.transpose().array() + unit.row(i).array() * (hi - lo).transpose().array();
  std::vector<double> nearest(static_cast<std::size_t>(cand.rows()),
                              std::numeric_limits<double>::infinity());
  auto account = [&](const Eigen::RowVectorXd& q) {
    for (Eigen::Index i = 0; i < cand.rows(); ++i)
      nearest[static_cast<std::size_t>(i)] =
          std::min(nearest[static_cast<std::size_t>(i)], (cand.row(i) - q).norm());
  };
  for (Eigen::Index e = 0; e < existing.rows(); ++e) account(existing.row(e));
  for (int c = 0; c < k; ++c) {
    const auto it = std::max_element(nearest.begin(), nearest.end());
    const auto i = static_cast<Eigen::Index>(it - nearest.begin());
    chosen.row(c) = cand.row(i);
    account(cand.row(i));
  }
  return chosen;
}

}  // namespace auger::optimize
