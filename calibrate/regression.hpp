#pragma once
// Least-squares models and their analysis of variance, as Design-Expert users read it.
//
// Models (all with an intercept):
//   linear       y = b0 + Σ b_j x_j
//   interaction  linear + Σ_{i<j} b_ij x_i x_j
//   quadratic    interaction + Σ b_jj x_j²        (the response-surface model of the seed paper)
//   two_way      two categorical factors with interaction (the seed paper's Table 11/12):
//                y = μ + α_i + β_j + (αβ)_ij with effect (sum-to-zero) coding
// Polynomial models are fitted in coded units x = (X − centre)/half_range (design.hpp); their
// coefficients are also given in actual units by expanding each coded monomial.
//
// Formulas (n runs, p model coefficients including the intercept, X the model matrix,
// H = X (XᵀX)⁻¹ Xᵀ, e = y − ŷ):
//   SS_total = Σ (y − ȳ)²,  SS_res = Σ e²,  SS_model = SS_total − SS_res,  df_model = p − 1,
//   df_res = n − p, MS = SS/df, F_model = MS_model/MS_res, p = P(F(df_model, df_res) > F).
//   Term SS: partial ("Type III", Design-Expert's default) = SS_res(model without the term) −
//   SS_res(full model), F = MS_term/MS_res; hierarchical ("Type II") = SS_res(terms not
//   containing it, without it) − SS_res(terms not containing it); or sequential ("Type I") in
//   the listed term order.
//   Pure error: Σ over groups of identical factor settings of Σ (y − ȳ_group)², df = n − groups;
//   lack of fit = residual − pure error, F_lof = MS_lof/MS_pe.
//   R² = 1 − SS_res/SS_total; adjusted R² = 1 − (SS_res/df_res)/(SS_total/(n−1));
//   predicted R² = 1 − PRESS/SS_total, PRESS = Σ (e_i/(1 − h_ii))² (undefined when some h_ii = 1);
//   Std. Dev. σ = √MS_res; C.V. % = 100 σ/ȳ;
//   adequate precision = (max ŷ − min ŷ)/√(mean V(ŷ)) over the design points, where the mean of
//   V(ŷ_i) = σ² h_ii is p σ²/n (Design-Expert's definition; > 4 is "adequate signal").
//   Standard error of b_j = σ √((XᵀX)⁻¹_jj); VIF_j = (XᵀX)⁻¹_jj Σ (x_ij − x̄_j)².
//
// Sum-of-squares type for unbalanced categorical data: Type III with effect coding, i.e. each
// term's SS is the increase of SS_res when its columns are dropped from the full effect-coded
// model. With sum-to-zero coding this tests the hypotheses on unweighted marginal means (each
// main effect "averaged over the levels of the other factor"), which do not depend on the cell
// counts; it is what Design-Expert ("Type III partial") and SAS/SPSS report by default. Type I
// would depend on the order of the terms and Type II tests a main effect ignoring the
// interaction (its hypothesis weights the cells by their counts), which Table 12 shows is
// present. For balanced data all three agree. The seed paper's Table 12 is Type II (its n and v
// sums of squares are reproduced exactly with hierarchical_type2, not with Type III).
#include <Eigen/Dense>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "calibrate/design.hpp"

namespace auger::calibrate {

enum class ModelKind { linear, interaction, quadratic, two_way };
/// "linear", "interaction", "quadratic", "twoway"; InputError otherwise.
ModelKind parse_model_kind(std::string_view text);
std::string to_string(ModelKind kind);

/// partial_type3: each term adjusted for every other term (Design-Expert's default).
/// hierarchical_type2: each term adjusted for every term that does not contain it (A for B but
///   not for AB or A²) — what the seed paper's Table 12 printed.
/// sequential_type1: each term adjusted for the terms listed before it.
enum class SumOfSquares { partial_type3, hierarchical_type2, sequential_type1 };
/// "3"/"III"/"partial", "2"/"II"/"hierarchical", "1"/"I"/"sequential"; InputError otherwise.
SumOfSquares parse_ss_type(std::string_view text);

/// Observations: runs × factors in actual units, and one response.
struct Dataset {
  std::vector<std::string> factor_names;
  Eigen::MatrixXd x;
  Eigen::VectorXd y;
  std::string response = "y";
};

/// Factor ranges from the data: low = min, high = max of each column (for designs whose
/// extreme levels are the factorial ±1, e.g. Box–Behnken, factorial, Plackett–Burman).
std::vector<Factor> ranges_from_data(const Dataset& data);

/// One line of the ANOVA table. `f` and `p` are empty where undefined (no residual df, zero MS).
struct AnovaLine {
  double ss = 0;
  int df = 0;
  double ms = 0;
  std::optional<double> f, p;
};

/// One model term: its coefficients, their standard errors and its line in the ANOVA.
struct TermEstimate {
  std::string name;                      // "A", "AB", "A^2"; "x*y", "x^2" for longer factor names
  std::vector<int> powers;               // polynomial: exponent of each factor
  std::vector<std::size_t> categorical;  // two_way: the factors the term involves
  int df = 1;
  Eigen::VectorXd coef_coded;  // df values (effect-coded levels 1..L−1 for categorical)
  Eigen::VectorXd std_error;
  std::optional<double> coef_actual;  // polynomial terms
  std::optional<double> vif;          // single-column terms
  AnovaLine anova;
};

/// A mean and count of one cell of a two-way layout (levels in actual units).
struct CellMean {
  std::vector<double> levels;
  double mean = 0;
  int count = 0;
};

struct Analysis {
  ModelKind kind = ModelKind::linear;
  SumOfSquares ss_type = SumOfSquares::partial_type3;
  std::string response;
  std::vector<Factor> factors;              // coding ranges (polynomial) or names (two_way)
  std::vector<std::vector<double>> levels;  // two_way: sorted distinct levels of each factor
  int runs = 0;
  int parameters = 0;  // p, including the intercept

  double intercept_coded = 0, intercept_actual = 0, intercept_se = 0;
  std::vector<TermEstimate> terms;

  AnovaLine model, residual, total;
  std::optional<AnovaLine> lack_of_fit, pure_error;
  double r2 = 0, r2_adj = 0;
  std::optional<double> r2_pred, press;
  double std_dev = 0, mean = 0, cv_pct = 0;
  std::optional<double> adeq_precision;
  double t_crit_95 = 0;        // two-sided 95 % t quantile on df_res (confidence intervals;
                               // the "t-value limit" of a Design-Expert Pareto chart)
  double bonferroni_t_95 = 0;  // the same at 5 %/(number of terms): the Pareto chart's
                               // "Bonferroni limit"

  Eigen::MatrixXd x_coded;  // runs × factors
  Eigen::VectorXd y, fitted, leverage;
  std::vector<CellMean> cells;  // two_way

  /// ŷ at a point in coded units (polynomial models); for two_way the cell mean at these actual
  /// levels (InputError when the combination is not in the data).
  double predict_coded(const Eigen::VectorXd& x) const;
  /// ∂ŷ/∂x in coded units (polynomial models).
  Eigen::VectorXd gradient_coded(const Eigen::VectorXd& x) const;
  /// ŷ at a point in actual units.
  double predict_actual(const Eigen::VectorXd& x_actual) const;
  /// "y = 35.29 + 0.76 * G + ... " in coded or actual units (polynomial models).
  std::string equation(bool coded) const;
};

/// Fit `kind` to `data` and analyse it. `ranges` gives the coding of each factor (polynomial
/// models; ignored for two_way). InputError (one line) for: non-finite data, a response that does
/// not vary, too few runs for the model (n ≤ p), a singular model matrix (naming the first term
/// that cannot be estimated), a two_way model without exactly two factors or with an empty cell.
Analysis analyze(const Dataset& data, ModelKind kind, const std::vector<Factor>& ranges,
                 SumOfSquares ss_type = SumOfSquares::partial_type3);

/// P(F(df1, df2) > f): upper tail of the F distribution.
double f_upper_tail(double f, double df1, double df2);

}  // namespace auger::calibrate
