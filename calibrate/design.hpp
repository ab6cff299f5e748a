#pragma once
// Experimental designs in coded units and their actual-unit values.
//
// Coding (Design-Expert's convention): a factor with levels low..high is coded
//   x = (X − centre) / half_range,  centre = (low + high)/2,  half_range = (high − low)/2,
// so the factorial levels are ±1. Axial points of a rotatable central composite design lie at
// ±α with α > 1, i.e. outside low..high in actual units.
//
// Designs come in standard order; randomise_run_order() shuffles the runs with a seed and keeps
// each run's standard-order number.
#include <Eigen/Dense>
#include <cstdint>
#include <string>
#include <vector>

namespace auger::calibrate {

/// A numeric factor and its coding range.
struct Factor {
  std::string name;
  double low = -1.0;
  double high = 1.0;

  double centre() const { return 0.5 * (low + high); }
  double half_range() const { return 0.5 * (high - low); }
  double to_coded(double actual) const { return (actual - centre()) / half_range(); }
  double to_actual(double coded) const { return centre() + coded * half_range(); }
};

/// Factors named A, B, C, ... coded −1..1 (the default when a user gives no names or ranges).
std::vector<Factor> letter_factors(std::size_t count);

/// A list of runs. `coded` is runs × factors; `standard_order` is the 1-based standard-order
/// number of each row (equal to the row number until the runs are randomised).
struct Design {
  std::string kind;  // "pb12", "bbd", "ccd-rotatable", "ccd-face-centred", "steepest"
  std::vector<Factor> factors;
  Eigen::MatrixXd coded;
  std::vector<int> standard_order;

  std::size_t runs() const { return static_cast<std::size_t>(coded.rows()); }
  /// The runs in actual units (runs × factors).
  Eigen::MatrixXd actual() const;
};

/// Plackett–Burman screening design with N = 12 runs for 1..11 two-level factors
/// (Plackett & Burman 1946). Rows 1..11 are the cyclic shifts of the generator
/// + + − + + + − − − + −, each shifted right by one; row 12 has every factor low. The factors
/// take the first columns. The seed paper's Table 4 is this design (7 factors) in random order.
Design plackett_burman_12(const std::vector<Factor>& factors);

/// Box–Behnken design for 3..5 factors (Box & Behnken 1960): for every pair of factors (in the
/// order (1,2), (1,3), ..., (k−1,k)) the 2² factorial (−−, +−, −+, ++) with the other factors at
/// the centre, then `centre_points` centre runs. 3 factors: 12 + centre runs, the order of the
/// seed paper's Table 7; 4 factors: 24 + centre; 5 factors: 40 + centre.
Design box_behnken(const std::vector<Factor>& factors, int centre_points);

enum class CcdKind {
  rotatable,     // α = (2^k)^(1/4): the prediction variance depends only on the distance from the
                 // centre
  face_centred,  // α = 1: every run inside low..high
};

/// Central composite design for 2..6 factors: the full 2^k factorial in standard (Yates) order
/// (first factor changes fastest), the 2k axial runs (−α, +α per factor), then the centre runs.
Design central_composite(const std::vector<Factor>& factors, CcdKind kind, int centre_points);

/// α of a central composite design with `k` factors.
double ccd_alpha(int k, CcdKind kind);

/// Path of steepest ascent (descent when `ascent` is false) from fitted first-order coefficients
/// in coded units. Each factor moves `step_actual[j]` (a magnitude, in actual units) per step in
/// the direction of the sign of its coefficient (opposite for descent), starting from
/// `start_actual`; `points` rows including the start. This is how the seed paper's Table 6 was
/// laid out (G, A, E each stepped from its low level by a chosen step).
Design steepest_path_fixed_steps(const std::vector<Factor>& factors,
                                 const std::vector<double>& coef_coded,
                                 const std::vector<double>& start_actual,
                                 const std::vector<double>& step_actual, int points, bool ascent);

/// Classical path of steepest ascent/descent (Box & Wilson 1951; Montgomery, Design and Analysis
/// of Experiments, §11.2): the factor with the largest |b_j| moves `base_step_coded` coded units
/// per step, every other factor moves Δx_j = base_step_coded · b_j / |b_max| coded units, i.e.
/// along the gradient of the first-order model. Starts at `start_coded`.
Design steepest_path_gradient(const std::vector<Factor>& factors,
                              const std::vector<double>& coef_coded,
                              const std::vector<double>& start_coded, double base_step_coded,
                              int points, bool ascent);

/// Shuffle the runs (Fisher–Yates driven by std::mt19937_64 with `seed`; the same seed gives the
/// same order on every platform) keeping each run's standard-order number.
void randomise_run_order(Design& design, std::uint64_t seed);

/// Main effects of a two-level design: mean response at +1 minus mean response at −1 per factor
/// (twice the coded first-order coefficient for an orthogonal design).
std::vector<double> main_effects(const Eigen::MatrixXd& coded, const Eigen::VectorXd& y);

}  // namespace auger::calibrate
