// Experimental designs: Plackett–Burman, Box–Behnken, central composite, steepest-ascent paths.
#include "calibrate/design.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <numeric>
#include <random>

#include "core/error.hpp"

namespace auger::calibrate {

namespace {

void check_factors(const std::vector<Factor>& factors, std::size_t lo, std::size_t hi,
                   const char* design) {
  if (factors.size() < lo || factors.size() > hi) {
    throw InputError(
        fmt::format("{}: {} factors given: expected {} to {}", design, factors.size(), lo, hi));
  }
  for (const auto& f : factors) {
    if (!(std::isfinite(f.low) && std::isfinite(f.high) && f.high > f.low)) {
      throw InputError(
          fmt::format("{}: factor '{}' low = {}, high = {}: expected finite low < high", design,
                      f.name, f.low, f.high));
    }
  }
}

Design with_standard_order(Design d) {
  d.standard_order.resize(d.runs());
  std::iota(d.standard_order.begin(), d.standard_order.end(), 1);
  return d;
}

}  // namespace

std::vector<Factor> letter_factors(std::size_t count) {
  std::vector<Factor> f;
  for (std::size_t i = 0; i < count; ++i)
    f.push_back({std::string(1, static_cast<char>('A' + i)), -1.0, 1.0});
  return f;
}

Eigen::MatrixXd Design::actual() const {
  Eigen::MatrixXd a = coded;
  for (Eigen::Index j = 0; j < a.cols(); ++j)
    for (Eigen::Index i = 0; i < a.rows(); ++i) a(i, j) = factors[j].to_actual(coded(i, j));
  return a;
}

Design plackett_burman_12(const std::vector<Factor>& factors) {
  check_factors(factors, 1, 11, "Plackett-Burman 12-run design");
  // Generator row for N = 12 (Plackett & Burman 1946, Table for N = 12).
  static constexpr int kGenerator[11] = {+1, +1, -1, +1, +1, +1, -1, -1, -1, +1, -1};
  constexpr int kRuns = 12, kColumns = 11;
  Design d{"pb12", factors, Eigen::MatrixXd(kRuns, static_cast<Eigen::Index>(factors.size())), {}};
  for (int i = 0; i < kColumns; ++i)
    for (std::size_t j = 0; j < factors.size(); ++j)
      d.coded(i, static_cast<Eigen::Index>(j)) =
          kGenerator[(static_cast<int>(j) - i + kColumns) % kColumns];
  d.coded.row(kRuns - 1).setConstant(-1.0);
  return with_standard_order(std::move(d));
}

Design box_behnken(const std::vector<Factor>& factors, int centre_points) {
  check_factors(factors, 3, 5, "Box-Behnken design");
  if (centre_points < 0)
    throw InputError(
        fmt::format("Box-Behnken design: centre points = {}: expected >= 0", centre_points));
  const auto k = static_cast<Eigen::Index>(factors.size());
  std::vector<Eigen::VectorXd> rows;
  for (Eigen::Index a = 0; a < k; ++a)
    for (Eigen::Index b = a + 1; b < k; ++b)
      for (int s = 0; s < 4; ++s) {  // (−,−), (+,−), (−,+), (+,+): first factor of the pair fastest
        Eigen::VectorXd r = Eigen::VectorXd::Zero(k);
        r(a) = (s & 1) ? 1.0 : -1.0;
        r(b) = (s & 2) ? 1.0 : -1.0;
        rows.push_back(r);
      }
  for (int c = 0; c < centre_points; ++c) rows.push_back(Eigen::VectorXd::Zero(k));
  Design d{"bbd", factors, Eigen::MatrixXd(static_cast<Eigen::Index>(rows.size()), k), {}};
  for (std::size_t i = 0; i < rows.size(); ++i)
    d.coded.row(static_cast<Eigen::Index>(i)) = rows[i].transpose();
  return with_standard_order(std::move(d));
}

double ccd_alpha(int k, CcdKind kind) {
  // Rotatability (Box & Hunter 1957): α⁴ = number of factorial runs.
  return kind == CcdKind::face_centred ? 1.0 : std::pow(std::pow(2.0, k), 0.25);
}

Design central_composite(const std::vector<Factor>& factors, CcdKind kind, int centre_points) {
  check_factors(factors, 2, 6, "central composite design");
  if (centre_points < 0)
    throw InputError(
        fmt::format("central composite design: centre points = {}: expected >= 0", centre_points));
  const int k = static_cast<int>(factors.size());
  const double alpha = ccd_alpha(k, kind);
  const int factorial = 1 << k;
  const int runs = factorial + 2 * k + centre_points;
  Design d{kind == CcdKind::rotatable ? "ccd-rotatable" : "ccd-face-centred",
           factors,
           Eigen::MatrixXd::Zero(runs, k),
           {}};
  for (int i = 0; i < factorial; ++i)
    for (int j = 0; j < k; ++j) d.coded(i, j) = ((i >> j) & 1) ? 1.0 : -1.0;
  for (int j = 0; j < k; ++j) {
    d.coded(factorial + 2 * j, j) = -alpha;
    d.coded(factorial + 2 * j + 1, j) = alpha;
  }
  return with_standard_order(std::move(d));
}

Design steepest_path_fixed_steps(const std::vector<Factor>& factors,
                                 const std::vector<double>& coef_coded,
                                 const std::vector<double>& start_actual,
                                 const std::vector<double>& step_actual, int points, bool ascent) {
  check_factors(factors, 1, 64, "steepest path");
  const std::size_t k = factors.size();
  if (coef_coded.size() != k || start_actual.size() != k || step_actual.size() != k) {
    throw InputError(
        fmt::format("steepest path: {} factors but {} coefficients, {} start values, {} steps: "
                    "expected one of each per factor",
                    k, coef_coded.size(), start_actual.size(), step_actual.size()));
  }
  if (points < 2)
    throw InputError(fmt::format("steepest path: points = {}: expected >= 2", points));
  Design d{"steepest", factors, Eigen::MatrixXd(points, static_cast<Eigen::Index>(k)), {}};
  for (std::size_t j = 0; j < k; ++j) {
    if (!(std::abs(step_actual[j]) >= 0) || !std::isfinite(step_actual[j]))
      throw InputError(fmt::format("steepest path: step of '{}' = {}: expected a finite number",
                                   factors[j].name, step_actual[j]));
    // Direction: up the fitted slope for ascent, down it for descent; a zero effect stays put.
    const double sign = (coef_coded[j] > 0   ? 1.0
                         : coef_coded[j] < 0 ? -1.0
                                             : 0.0) *
                        (ascent ? 1.0 : -1.0);
    for (int i = 0; i < points; ++i)
      d.coded(i, static_cast<Eigen::Index>(j)) =
          factors[j].to_coded(start_actual[j] + sign * std::abs(step_actual[j]) * i);
  }
  return with_standard_order(std::move(d));
}

Design steepest_path_gradient(const std::vector<Factor>& factors,
                              const std::vector<double>& coef_coded,
                              const std::vector<double>& start_coded, double base_step_coded,
                              int points, bool ascent) {
  check_factors(factors, 1, 64, "steepest path");
  const std::size_t k = factors.size();
  if (coef_coded.size() != k || start_coded.size() != k) {
    throw InputError(
        fmt::format("steepest path: {} factors but {} coefficients and {} start values: expected "
                    "one of each per factor",
                    k, coef_coded.size(), start_coded.size()));
  }
  if (points < 2)
    throw InputError(fmt::format("steepest path: points = {}: expected >= 2", points));
  double bmax = 0;
  for (double b : coef_coded) bmax = std::max(bmax, std::abs(b));
  if (!(bmax > 0))
    throw InputError("steepest path: every coefficient is zero: expected a non-zero slope");
  Design d{"steepest", factors, Eigen::MatrixXd(points, static_cast<Eigen::Index>(k)), {}};
  const double direction = ascent ? 1.0 : -1.0;
  for (std::size_t j = 0; j < k; ++j)
    for (int i = 0; i < points; ++i)
      d.coded(i, static_cast<Eigen::Index>(j)) =
          start_coded[j] + direction * base_step_coded * (coef_coded[j] / bmax) * i;
  return with_standard_order(std::move(d));
}

void randomise_run_order(Design& design, std::uint64_t seed) {
  std::mt19937_64 rng(seed);
  const std::size_t n = design.runs();
  std::vector<std::size_t> order(n);
  std::iota(order.begin(), order.end(), 0);
  // Fisher–Yates with rejection sampling: std::uniform_int_distribution is implementation-defined,
  // this is not, so a seed reproduces the order everywhere.
  for (std::size_t i = n; i > 1; --i) {
    const std::uint64_t bound = i;
    const std::uint64_t limit = std::numeric_limits<std::uint64_t>::max() -
                                std::numeric_limits<std::uint64_t>::max() % bound;
    std::uint64_t r;
    do r = rng();
    while (r >= limit);
    std::swap(order[i - 1], order[static_cast<std::size_t>(r % bound)]);
  }
  Eigen::MatrixXd coded(design.coded.rows(), design.coded.cols());
  std::vector<int> standard(n);
  for (std::size_t i = 0; i < n; ++i) {
    coded.row(static_cast<Eigen::Index>(i)) = design.coded.row(static_cast<Eigen::Index>(order[i]));
    standard[i] = design.standard_order[order[i]];
  }
  design.coded = std::move(coded);
  design.standard_order = std::move(standard);
}

std::vector<double> main_effects(const Eigen::MatrixXd& coded, const Eigen::VectorXd& y) {
  if (coded.rows() != y.size())
    throw InputError("main effects: the design and the response differ in length");
  std::vector<double> effects;
  for (Eigen::Index j = 0; j < coded.cols(); ++j) {
    double hi = 0, lo = 0;
    int nh = 0, nl = 0;
    for (Eigen::Index i = 0; i < coded.rows(); ++i) {
      if (coded(i, j) > 0)
        hi += y(i), ++nh;
      else if (coded(i, j) < 0)
        lo += y(i), ++nl;
    }
    if (nh == 0 || nl == 0)
      throw InputError(
          fmt::format("main effects: factor {} has no run at one of its levels", j + 1));
    effects.push_back(hi / nh - lo / nl);
  }
  return effects;
}

}  // namespace auger::calibrate
