#pragma once
// A cheap analytic stand-in for the DEM + FEM drilling evaluator, with a known constrained
// optimum, for the trust-region tests.
//
//   torque   M(n, v) = M0 + k1 * 60 v / n          (N·m; n rpm, v m/s; bite 60 v / n in m/rev)
//   power    P = M * 2 pi n / 60                   (W)
//   cost     f = P + w * depth / v                 (W: time per hole priced at w W/s)
//   limit    M <= M_max                            (a stress-like limit: blade stress ~ torque)
//
// P = alpha n + beta v with alpha = 2 pi M0 / 60, beta = 2 pi k1, so f decreases with n down to
// the torque limit, which is active: n = kappa v, kappa = 60 k1 / (M_max - M0). On it
// f(v) = (alpha kappa + beta) v + w depth / v, minimal at v* = sqrt(w depth / (alpha kappa +
// beta)). With the constants below: v* = 0.050463 m/s, n* = 151.39 rpm, f* = 951.1 W. Noise: both
// outputs are multiplied by (1 + sigma e(x)), e a deterministic pseudo-random number in [-1, 1]
// drawn from x, so a point evaluated twice gives the same value (a seeded simulator).
#include <array>
#include <atomic>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <functional>
#include <mutex>
#include <numbers>
#include <vector>

#include "optimize/design.hpp"

namespace auger::optimize::testing {

struct AnalyticDrill {
  static constexpr double kBaseTorqueNm = 20.0;
  static constexpr double kTorquePerBiteNmPerM = 500.0;
  static constexpr double kMaxTorqueNm = 30.0;
  static constexpr double kTimeCostWPerS = 300.0;
  static constexpr double kDepthM = 0.08;
  static double alpha() { return 2.0 * std::numbers::pi * kBaseTorqueNm / 60.0; }
  static double beta() { return 2.0 * std::numbers::pi * kTorquePerBiteNmPerM; }
  static double kappa() { return 60.0 * kTorquePerBiteNmPerM / (kMaxTorqueNm - kBaseTorqueNm); }
  static double feed_opt() {
    return std::sqrt(kTimeCostWPerS * kDepthM / (alpha() * kappa() + beta()));
  }
  static double speed_opt() { return kappa() * feed_opt(); }
  static double cost_opt() {
    return 2.0 * std::sqrt((alpha() * kappa() + beta()) * kTimeCostWPerS * kDepthM);
  }
  static double torque(double n, double v) {
    return kBaseTorqueNm + kTorquePerBiteNmPerM * 60.0 * v / n;
  }
  static double cost(double n, double v) {
    return torque(n, v) * 2.0 * std::numbers::pi * n / 60.0 + kTimeCostWPerS * kDepthM / v;
  }
};

/// Deterministic "noise" in [-1, 1] from the bits of x.
inline double hash_noise(const Eigen::VectorXd& x, std::uint64_t salt) {
  std::uint64_t h = 1469598103934665603ull ^ salt;
  for (Eigen::Index i = 0; i < x.size(); ++i) {
    std::uint64_t bits;
    const double xi = x(i);
    std::memcpy(&bits, &xi, sizeof bits);
    h = (h ^ bits) * 1099511628211ull;
    h ^= h >> 29;
  }
  return static_cast<double>(h % 2000001ull) / 1000000.0 - 1.0;
}

/// x = (speed_rpm, feed_m_s, ...geometry ignored). Thread-safe; counts and records its calls.
class AnalyticDrillEvaluator : public Evaluator {
 public:
  explicit AnalyticDrillEvaluator(double noise = 0.0) : noise_(noise) {}
  Evaluation evaluate(const Eigen::VectorXd& x) override {
    if (before_) before_(x);
    Evaluation e;
    e.x = x;
    const double n = x(0), v = x(1);
    e.objective = AnalyticDrill::cost(n, v) * (1.0 + noise_ * hash_noise(x, 1));
    e.constraints = Eigen::VectorXd::Constant(
        1, AnalyticDrill::torque(n, v) * (1.0 + noise_ * hash_noise(x, 2)));
    e.ok = true;
    {
      std::lock_guard lock(mutex_);
      seen_.push_back(x);
    }
    ++calls_;
    return e;
  }
  std::vector<ConstraintSpec> constraints() const override {
    return {{"torque_nm", AnalyticDrill::kMaxTorqueNm, AnalyticDrill::kMaxTorqueNm}};
  }
  std::string objective_name() const override { return "cost_w"; }
  int calls() const { return calls_; }
  std::vector<Eigen::VectorXd> seen() const {
    std::lock_guard lock(mutex_);
    return seen_;
  }
  /// Called before each evaluation (the kill switch of the resume test).
  void before_each(std::function<void(const Eigen::VectorXd&)> f) { before_ = std::move(f); }

 private:
  double noise_;
  std::atomic<int> calls_{0};
  mutable std::mutex mutex_;
  std::vector<Eigen::VectorXd> seen_;
  std::function<void(const Eigen::VectorXd&)> before_;
};

}  // namespace auger::optimize::testing

namespace auger::optimize::testing {

/// The drill with geometry: the cost of AnalyticDrill plus a bowl in each geometry variable
/// around a known best value inside its range (pitch, thickness, diameter), so the 5-variable
/// optimum is (n*, v*, pitch*, thickness*, diameter*) with cost f* + 0.
///   f = cost(n, v) + kGeometryWeightW * sum_k ((x_k - best_k) / range_k)^2
class AnalyticDrillWithGeometry final : public AnalyticDrillEvaluator {
 public:
  static constexpr double kGeometryWeightW = 200.0;
  static constexpr std::array<double, 3> kBest{0.066, 0.0032,
                                               0.076};  // m: pitch, thickness, diameter
  static constexpr std::array<double, 3> kRange{0.030, 0.003, 0.020};  // m: the [optimize.*] ranges
  using AnalyticDrillEvaluator::AnalyticDrillEvaluator;
  Evaluation evaluate(const Eigen::VectorXd& x) override {
    Evaluation e = AnalyticDrillEvaluator::evaluate(x);
    for (std::size_t k = 0; k < 3; ++k) {
      const double t = (x(static_cast<Eigen::Index>(k) + 2) - kBest[k]) / kRange[k];
      e.objective += kGeometryWeightW * t * t;
    }
    return e;
  }
};

}  // namespace auger::optimize::testing
