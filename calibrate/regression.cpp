// Least-squares fitting and ANOVA (formulas in regression.hpp).
#include "calibrate/regression.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <boost/math/distributions/fisher_f.hpp>
#include <boost/math/distributions/students_t.hpp>
#include <cmath>
#include <map>

#include "core/error.hpp"
#include "core/least_squares_fit.hpp"

namespace auger::calibrate {

namespace {

/// Two factor settings count as the same (replicates) within this relative tolerance.
constexpr double kReplicateRelTol = 1e-9;
/// A residual SS this small relative to the total is round-off of an exact fit: no F tests.
constexpr double kExactFitRelTol = 1e-20;
/// Leverage this close to 1 makes a PRESS residual undefined (a run the model passes through).
constexpr double kLeverageOneTol = 1e-9;

bool single_letters(const std::vector<std::string>& names) {
  return std::all_of(names.begin(), names.end(),
                     [](const std::string& s) { return s.size() == 1; });
}

std::string product_name(const std::vector<std::string>& names,
                         const std::vector<std::size_t>& idx) {
  std::string s;
  const bool letters = single_letters(names);
  for (std::size_t k = 0; k < idx.size(); ++k) {
    if (k && !letters) s += "*";
    s += names[idx[k]];
  }
  return s;
}

std::vector<TermEstimate> polynomial_terms(const std::vector<std::string>& names, ModelKind kind) {
  const std::size_t k = names.size();
  std::vector<TermEstimate> terms;
  auto add = [&](std::vector<int> powers, std::string name) {
    TermEstimate t;
    t.name = std::move(name);
    t.powers = std::move(powers);
    terms.push_back(std::move(t));
  };
  for (std::size_t j = 0; j < k; ++j) {
    std::vector<int> p(k, 0);
    p[j] = 1;
    add(p, names[j]);
  }
  if (kind == ModelKind::interaction || kind == ModelKind::quadratic) {
    for (std::size_t a = 0; a < k; ++a)
      for (std::size_t b = a + 1; b < k; ++b) {
        std::vector<int> p(k, 0);
        p[a] = p[b] = 1;
        add(p, product_name(names, {a, b}));
      }
  }
  if (kind == ModelKind::quadratic) {
    for (std::size_t j = 0; j < k; ++j) {
      std::vector<int> p(k, 0);
      p[j] = 2;
      add(p, names[j] + "^2");
    }
  }
  return terms;
}

double monomial(const Eigen::VectorXd& x, const std::vector<int>& powers) {
  double v = 1;
  for (std::size_t j = 0; j < powers.size(); ++j)
    for (int e = 0; e < powers[j]; ++e) v *= x(static_cast<Eigen::Index>(j));
  return v;
}

bool same_setting(const Eigen::MatrixXd& x, Eigen::Index a, Eigen::Index b) {
  for (Eigen::Index j = 0; j < x.cols(); ++j) {
    const double scale = std::max({std::abs(x(a, j)), std::abs(x(b, j)), 1.0});
    if (std::abs(x(a, j) - x(b, j)) > kReplicateRelTol * scale) return false;
  }
  return true;
}

/// Residual sum of squares of the least-squares fit of y on the columns `cols` of X.
double rss_on(const Eigen::MatrixXd& X, const std::vector<Eigen::Index>& cols,
              const Eigen::VectorXd& y) {
  Eigen::MatrixXd S(X.rows(), static_cast<Eigen::Index>(cols.size()));
  for (std::size_t c = 0; c < cols.size(); ++c)
    S.col(static_cast<Eigen::Index>(c)) = X.col(cols[c]);
  Eigen::ColPivHouseholderQR<Eigen::MatrixXd> qr(S);
  const Eigen::VectorXd b = qr.solve(y);
  return (y - S * b).squaredNorm();
}

AnovaLine line(double ss, int df, double ms_error, int df_error) {
  AnovaLine l;
  l.ss = ss;
  l.df = df;
  l.ms = df > 0 ? ss / df : 0.0;
  if (df > 0 && df_error > 0 && ms_error > 0) {
    l.f = l.ms / ms_error;
    l.p = f_upper_tail(*l.f, df, df_error);
  }
  return l;
}

/// Σ_m C(p, m) a^m b^(p−m) X^m: expansion of (a X + b)^p, the coded monomial x = (X − c)/h.
std::vector<double> binomial_expansion(int p, double a, double b) {
  std::vector<double> c(static_cast<std::size_t>(p) + 1);
  for (int m = 0; m <= p; ++m) {
    double binom = 1;
    for (int i = 1; i <= m; ++i) binom = binom * (p - m + i) / i;
    c[static_cast<std::size_t>(m)] = binom * std::pow(a, m) * std::pow(b, p - m);
  }
  return c;
}

/// Whether term `u` contains term `t` (marginality): every factor of t appears in u with at least
/// its power (AB and A² contain A; the n·v interaction contains n).
bool contains(const TermEstimate& u, const TermEstimate& t) {
  if (!t.powers.empty()) {
    for (std::size_t j = 0; j < t.powers.size(); ++j)
      if (u.powers[j] < t.powers[j]) return false;
    return true;
  }
  for (std::size_t f : t.categorical)
    if (std::find(u.categorical.begin(), u.categorical.end(), f) == u.categorical.end())
      return false;
  return true;
}

}  // namespace

double f_upper_tail(double f, double df1, double df2) {
  if (!(f >= 0) || !std::isfinite(f)) return f > 0 ? 0.0 : 1.0;
  boost::math::fisher_f dist(df1, df2);
  return boost::math::cdf(boost::math::complement(dist, f));
}

ModelKind parse_model_kind(std::string_view text) {
  if (text == "linear") return ModelKind::linear;
  if (text == "interaction" || text == "2fi") return ModelKind::interaction;
  if (text == "quadratic") return ModelKind::quadratic;
  if (text == "twoway" || text == "two_way") return ModelKind::two_way;
  throw InputError(
      fmt::format("model = '{}': expected linear, interaction, quadratic or twoway", text));
}

SumOfSquares parse_ss_type(std::string_view text) {
  if (text == "3" || text == "III" || text == "partial") return SumOfSquares::partial_type3;
  if (text == "2" || text == "II" || text == "hierarchical")
    return SumOfSquares::hierarchical_type2;
  if (text == "1" || text == "I" || text == "sequential") return SumOfSquares::sequential_type1;
  throw InputError(fmt::format(
      "sum-of-squares type = '{}': expected 3 (partial), 2 (hierarchical) or 1 (sequential)",
      text));
}

std::string to_string(ModelKind kind) {
  switch (kind) {
    case ModelKind::linear:
      return "linear";
    case ModelKind::interaction:
      return "interaction";
    case ModelKind::quadratic:
      return "quadratic";
    case ModelKind::two_way:
      return "twoway";
  }
  return "?";
}

std::vector<Factor> ranges_from_data(const Dataset& data) {
  std::vector<Factor> f;
  for (Eigen::Index j = 0; j < data.x.cols(); ++j)
    f.push_back({data.factor_names[static_cast<std::size_t>(j)], data.x.col(j).minCoeff(),
                 data.x.col(j).maxCoeff()});
  return f;
}

Analysis analyze(const Dataset& data, ModelKind kind, const std::vector<Factor>& ranges,
                 SumOfSquares ss_type) {
  const Eigen::Index n = data.x.rows();
  const Eigen::Index k = data.x.cols();
  if (data.y.size() != n || static_cast<Eigen::Index>(data.factor_names.size()) != k || k == 0)
    throw InputError(
        "analysis: factor names, factor columns and response differ in size or are empty");
  if (!data.x.allFinite() || !data.y.allFinite())
    throw InputError(
        fmt::format("analysis of '{}': the data contain a non-finite value", data.response));

  Analysis a;
  a.kind = kind;
  a.ss_type = ss_type;
  a.response = data.response;
  a.runs = static_cast<int>(n);
  a.y = data.y;

  // ---- model matrix: intercept, then each term's columns
  std::vector<std::vector<Eigen::Index>> term_cols;
  std::vector<Eigen::VectorXd> columns;
  columns.push_back(Eigen::VectorXd::Ones(n));
  if (kind == ModelKind::two_way) {
    if (k != 2)
      throw InputError(
          fmt::format("twoway model: {} factors given: expected exactly 2 categorical factors", k));
    for (Eigen::Index j = 0; j < k; ++j)
      a.factors.push_back({data.factor_names[static_cast<std::size_t>(j)], 0, 1});
    std::vector<std::vector<int>> level_of(2, std::vector<int>(static_cast<std::size_t>(n)));
    for (int j = 0; j < 2; ++j) {
      std::vector<double> lv;
      for (Eigen::Index i = 0; i < n; ++i) {
        const double v = data.x(i, j);
        auto it = std::find_if(lv.begin(), lv.end(), [&](double u) {
          return std::abs(u - v) <= kReplicateRelTol * std::max({std::abs(u), std::abs(v), 1.0});
        });
        if (it == lv.end()) lv.push_back(v);
      }
      std::sort(lv.begin(), lv.end());
      if (lv.size() < 2)
        throw InputError(fmt::format("twoway model: factor '{}' has {} level: expected at least 2",
                                     data.factor_names[static_cast<std::size_t>(j)], lv.size()));
      for (Eigen::Index i = 0; i < n; ++i) {
        const double v = data.x(i, j);
        level_of[static_cast<std::size_t>(j)][static_cast<std::size_t>(i)] =
            static_cast<int>(std::min_element(lv.begin(), lv.end(),
                                              [&](double p, double q) {
                                                return std::abs(p - v) < std::abs(q - v);
                                              }) -
                             lv.begin());
      }
      a.levels.push_back(lv);
    }
    // Effect (sum-to-zero) coding: level l < L−1 → +1 in its column, level L−1 → −1 in all.
    auto effect_columns = [&](int j) {
      const int L = static_cast<int>(a.levels[static_cast<std::size_t>(j)].size());
      std::vector<Eigen::VectorXd> cols;
      for (int c = 0; c < L - 1; ++c) {
        Eigen::VectorXd v(n);
        for (Eigen::Index i = 0; i < n; ++i) {
          const int l = level_of[static_cast<std::size_t>(j)][static_cast<std::size_t>(i)];
          v(i) = l == c ? 1.0 : l == L - 1 ? -1.0 : 0.0;
        }
        cols.push_back(v);
      }
      return cols;
    };
    const auto c0 = effect_columns(0), c1 = effect_columns(1);
    auto add_term = [&](std::string name, std::vector<std::size_t> facs,
                        const std::vector<Eigen::VectorXd>& cols) {
      TermEstimate t;
      t.name = std::move(name);
      t.categorical = std::move(facs);
      t.df = static_cast<int>(cols.size());
      std::vector<Eigen::Index> idx;
      for (const auto& c : cols) {
        idx.push_back(static_cast<Eigen::Index>(columns.size()));
        columns.push_back(c);
      }
      term_cols.push_back(idx);
      a.terms.push_back(std::move(t));
    };
    add_term(data.factor_names[0], {0}, c0);
    add_term(data.factor_names[1], {1}, c1);
    std::vector<Eigen::VectorXd> inter;
    for (const auto& u : c0)
      for (const auto& v : c1) inter.push_back(u.cwiseProduct(v));
    add_term(product_name(data.factor_names, {0, 1}), {0, 1}, inter);
    // Cell means, and a refusal of empty cells (the interaction would not be estimable).
    for (std::size_t l0 = 0; l0 < a.levels[0].size(); ++l0)
      for (std::size_t l1 = 0; l1 < a.levels[1].size(); ++l1) {
        CellMean cell{{a.levels[0][l0], a.levels[1][l1]}, 0.0, 0};
        for (Eigen::Index i = 0; i < n; ++i)
          if (level_of[0][static_cast<std::size_t>(i)] == static_cast<int>(l0) &&
              level_of[1][static_cast<std::size_t>(i)] == static_cast<int>(l1))
            cell.mean += data.y(i), ++cell.count;
        if (cell.count == 0)
          throw InputError(fmt::format(
              "twoway model: no run at {} = {}, {} = {}: expected every combination of "
              "levels at least once (the interaction is not estimable)",
              data.factor_names[0], a.levels[0][l0], data.factor_names[1], a.levels[1][l1]));
        cell.mean /= cell.count;
        a.cells.push_back(cell);
      }
    a.x_coded = data.x;
  } else {
    if (static_cast<Eigen::Index>(ranges.size()) != k)
      throw InputError(fmt::format("analysis: {} factor ranges for {} factors", ranges.size(), k));
    a.factors = ranges;
    for (const auto& f : ranges)
      if (!(f.high > f.low) || !std::isfinite(f.low) || !std::isfinite(f.high))
        throw InputError(fmt::format("factor '{}': low = {}, high = {}: expected finite low < high",
                                     f.name, f.low, f.high));
    a.x_coded.resize(n, k);
    for (Eigen::Index j = 0; j < k; ++j)
      for (Eigen::Index i = 0; i < n; ++i)
        a.x_coded(i, j) = ranges[static_cast<std::size_t>(j)].to_coded(data.x(i, j));
    a.terms = polynomial_terms(data.factor_names, kind);
    for (const auto& t : a.terms) {
      Eigen::VectorXd c(n);
      for (Eigen::Index i = 0; i < n; ++i) c(i) = monomial(a.x_coded.row(i).transpose(), t.powers);
      term_cols.push_back({static_cast<Eigen::Index>(columns.size())});
      columns.push_back(c);
    }
  }
  const auto p = static_cast<Eigen::Index>(columns.size());
  a.parameters = static_cast<int>(p);
  if (n <= p)
    throw InputError(
        fmt::format("{} model of '{}': {} coefficients but {} runs: expected at least {} runs",
                    to_string(kind), data.response, p, n, p + 1));
  Eigen::MatrixXd X(n, p);
  for (Eigen::Index c = 0; c < p; ++c) X.col(c) = columns[static_cast<std::size_t>(c)];

  // ---- full fit; a rank-deficient matrix names the first term that cannot be estimated
  Eigen::ColPivHouseholderQR<Eigen::MatrixXd> qr(X);
  if (qr.rank() < p) {
    Eigen::Index used = 1;
    for (std::size_t t = 0; t < a.terms.size(); ++t) {
      used += static_cast<Eigen::Index>(term_cols[t].size());
      Eigen::ColPivHouseholderQR<Eigen::MatrixXd> part(X.leftCols(used));
      if (part.rank() < used)
        throw InputError(fmt::format(
            "{} model of '{}': singular design: term {} is not estimable from these runs "
            "(its column depends on the others): expected a design that supports the model",
            to_string(kind), data.response, a.terms[t].name));
    }
    throw InputError(
        fmt::format("{} model of '{}': singular design", to_string(kind), data.response));
  }
  // The fit, its leverages and PRESS: the shared least squares (core/least_squares_fit.hpp).
  const LeastSquaresFit fit = fit_least_squares(X, data.y);
  const Eigen::VectorXd& beta = fit.coefficients;
  a.fitted = fit.fitted;
  const Eigen::VectorXd& e = fit.residuals;
  const double ss_res = e.squaredNorm();
  a.mean = data.y.mean();
  const double ss_tot = (data.y.array() - a.mean).square().sum();
  if (!(ss_tot > 0))
    throw InputError(
        fmt::format("response '{}' does not vary: expected different values", data.response));

  const int df_res = static_cast<int>(n - p);
  const double ms_res = ss_res > kExactFitRelTol * ss_tot ? ss_res / df_res : 0.0;
  a.residual = line(ss_res, df_res, 0, 0);
  a.total = line(ss_tot, static_cast<int>(n - 1), 0, 0);
  a.model = line(ss_tot - ss_res, static_cast<int>(p - 1), ms_res, df_res);

  // ---- coefficient covariance (XᵀX)⁻¹, leverages
  const Eigen::MatrixXd XtX_inv = (X.transpose() * X).ldlt().solve(Eigen::MatrixXd::Identity(p, p));
  a.leverage = fit.leverage;
  a.intercept_coded = beta(0);
  a.intercept_se = std::sqrt(ms_res * XtX_inv(0, 0));
  if (df_res > 0) {
    const boost::math::students_t t_dist(df_res);
    a.t_crit_95 = boost::math::quantile(boost::math::complement(t_dist, 0.025));
    const double terms = static_cast<double>(std::max<std::size_t>(a.terms.size(), 1));
    a.bonferroni_t_95 = boost::math::quantile(boost::math::complement(t_dist, 0.025 / terms));
  }

  // ---- term sums of squares
  std::vector<Eigen::Index> all(static_cast<std::size_t>(p));
  for (Eigen::Index c = 0; c < p; ++c) all[static_cast<std::size_t>(c)] = c;
  double rss_prev = ss_tot;  // intercept-only model
  std::vector<Eigen::Index> seq{0};
  for (std::size_t t = 0; t < a.terms.size(); ++t) {
    auto& term = a.terms[t];
    const auto& cols = term_cols[t];
    term.df = static_cast<int>(cols.size());
    term.coef_coded.resize(term.df);
    term.std_error.resize(term.df);
    for (int c = 0; c < term.df; ++c) {
      term.coef_coded(c) = beta(cols[static_cast<std::size_t>(c)]);
      term.std_error(c) = std::sqrt(
          ms_res * XtX_inv(cols[static_cast<std::size_t>(c)], cols[static_cast<std::size_t>(c)]));
    }
    if (term.df == 1) {
      const Eigen::Index c = cols[0];
      term.vif = XtX_inv(c, c) * (X.col(c).array() - X.col(c).mean()).square().sum();
    }
    double ss;
    if (ss_type == SumOfSquares::partial_type3) {
      std::vector<Eigen::Index> reduced;
      for (Eigen::Index c : all)
        if (std::find(cols.begin(), cols.end(), c) == cols.end()) reduced.push_back(c);
      ss = rss_on(X, reduced, data.y) - ss_res;
    } else if (ss_type == SumOfSquares::hierarchical_type2) {
      // Keep the intercept and every other term that does not contain this one.
      std::vector<Eigen::Index> without{0}, with{0};
      for (std::size_t u = 0; u < a.terms.size(); ++u) {
        if (u == t) continue;
        if (contains(a.terms[u], term)) continue;
        without.insert(without.end(), term_cols[u].begin(), term_cols[u].end());
      }
      with = without;
      with.insert(with.end(), cols.begin(), cols.end());
      ss = rss_on(X, without, data.y) - rss_on(X, with, data.y);
    } else {
      seq.insert(seq.end(), cols.begin(), cols.end());
      const double rss = rss_on(X, seq, data.y);
      ss = rss_prev - rss;
      rss_prev = rss;
    }
    term.anova = line(std::max(ss, 0.0), term.df, ms_res, df_res);
  }

  // ---- pure error from replicated settings, lack of fit as the rest of the residual
  std::vector<int> group(static_cast<std::size_t>(n), -1);
  int groups = 0;
  double ss_pe = 0;
  for (Eigen::Index i = 0; i < n; ++i) {
    if (group[static_cast<std::size_t>(i)] >= 0) continue;
    std::vector<Eigen::Index> members{i};
    group[static_cast<std::size_t>(i)] = groups;
    for (Eigen::Index j = i + 1; j < n; ++j)
      if (group[static_cast<std::size_t>(j)] < 0 && same_setting(data.x, i, j)) {
        group[static_cast<std::size_t>(j)] = groups;
        members.push_back(j);
      }
    double m = 0;
    for (auto r : members) m += data.y(r);
    m /= static_cast<double>(members.size());
    for (auto r : members) ss_pe += (data.y(r) - m) * (data.y(r) - m);
    ++groups;
  }
  const int df_pe = static_cast<int>(n) - groups;
  const int df_lof = df_res - df_pe;
  if (df_pe > 0) {
    a.pure_error = line(ss_pe, df_pe, 0, 0);
    if (df_lof > 0)
      a.lack_of_fit = line(std::max(ss_res - ss_pe, 0.0), df_lof, ss_pe / df_pe, df_pe);
  }

  // ---- summary statistics
  a.r2 = 1 - ss_res / ss_tot;
  a.r2_adj = 1 - ms_res / (ss_tot / static_cast<double>(n - 1));
  a.std_dev = std::sqrt(ms_res);
  a.cv_pct = 100.0 * a.std_dev / std::abs(a.mean);
  a.press = fit.press(kLeverageOneTol);
  if (a.press) a.r2_pred = 1 - *a.press / ss_tot;
  if (ms_res > 0) {
    const double mean_var = static_cast<double>(p) * ms_res / static_cast<double>(n);
    a.adeq_precision = (a.fitted.maxCoeff() - a.fitted.minCoeff()) / std::sqrt(mean_var);
  }

  // ---- coefficients in actual units: expand each coded monomial Π ((X_j − c_j)/h_j)^p_j
  if (kind != ModelKind::two_way) {
    std::map<std::vector<int>, double> actual;
    auto expand = [&](const std::vector<int>& powers, double coef) {
      std::map<std::vector<int>, double> acc{
          {std::vector<int>(static_cast<std::size_t>(k), 0), coef}};
      for (Eigen::Index j = 0; j < k; ++j) {
        const int pj = powers[static_cast<std::size_t>(j)];
        if (pj == 0) continue;
        const auto& f = ranges[static_cast<std::size_t>(j)];
        const auto c = binomial_expansion(pj, 1.0 / f.half_range(), -f.centre() / f.half_range());
        std::map<std::vector<int>, double> next;
        for (const auto& [pw, v] : acc)
          for (int m = 0; m <= pj; ++m) {
            auto q = pw;
            q[static_cast<std::size_t>(j)] += m;
            next[q] += v * c[static_cast<std::size_t>(m)];
          }
        acc = std::move(next);
      }
      for (const auto& [pw, v] : acc) actual[pw] += v;
    };
    expand(std::vector<int>(static_cast<std::size_t>(k), 0), beta(0));
    for (const auto& t : a.terms) expand(t.powers, t.coef_coded(0));
    a.intercept_actual = actual[std::vector<int>(static_cast<std::size_t>(k), 0)];
    for (auto& t : a.terms) t.coef_actual = actual[t.powers];
  }
  return a;
}

double Analysis::predict_coded(const Eigen::VectorXd& x) const {
  if (kind == ModelKind::two_way) {
    // The saturated two-way model predicts the mean of the cell at these (actual) levels.
    for (const auto& c : cells)
      if (std::abs(c.levels[0] - x(0)) <= kReplicateRelTol * std::max(std::abs(x(0)), 1.0) &&
          std::abs(c.levels[1] - x(1)) <= kReplicateRelTol * std::max(std::abs(x(1)), 1.0))
        return c.mean;
    throw InputError(
        fmt::format("twoway model: {} = {}, {} = {} is not a level combination of the data",
                    factors[0].name, x(0), factors[1].name, x(1)));
  }
  double y_hat = intercept_coded;
  for (const auto& t : terms) y_hat += t.coef_coded(0) * monomial(x, t.powers);
  return y_hat;
}

Eigen::VectorXd Analysis::gradient_coded(const Eigen::VectorXd& x) const {
  Eigen::VectorXd g = Eigen::VectorXd::Zero(x.size());
  for (const auto& t : terms) {
    for (std::size_t j = 0; j < t.powers.size(); ++j) {
      if (t.powers[j] == 0) continue;
      auto dp = t.powers;
      dp[j] -= 1;
      g(static_cast<Eigen::Index>(j)) += t.coef_coded(0) * t.powers[j] * monomial(x, dp);
    }
  }
  return g;
}

double Analysis::predict_actual(const Eigen::VectorXd& x_actual) const {
  if (kind == ModelKind::two_way) return predict_coded(x_actual);
  Eigen::VectorXd x(x_actual.size());
  for (Eigen::Index j = 0; j < x.size(); ++j)
    x(j) = factors[static_cast<std::size_t>(j)].to_coded(x_actual(j));
  return predict_coded(x);
}

std::string Analysis::equation(bool coded) const {
  std::string s = fmt::format("{} = {:.6g}", response, coded ? intercept_coded : intercept_actual);
  for (const auto& t : terms) {
    if (t.powers.empty()) continue;
    const double c = coded ? t.coef_coded(0) : t.coef_actual.value_or(0.0);
    s += fmt::format(" {} {:.6g} * {}", c < 0 ? "-" : "+", std::abs(c), t.name);
  }
  return s;
}

}  // namespace auger::calibrate
