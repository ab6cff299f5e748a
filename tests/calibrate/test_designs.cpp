// Designs: structure (orthogonality, balance, rotatability) and the seed paper's Tables 4, 6, 7.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <set>

#include "calibrate/design.hpp"
#include "calibrate/regression.hpp"
#include "core/error.hpp"
#include "support_tables.hpp"

using namespace auger::calibrate;
using auger::InputError;
using auger::calibrate::testing::seed_table;

namespace {
std::vector<Factor> table03_factors(const std::string& letters) {
  // Table 3 levels (factor, low, high).
  const auto t = seed_table("table03_pb_levels.csv");
  std::vector<Factor> f;
  for (char c : letters) {
    const std::size_t row = static_cast<std::size_t>(c - 'A');
    f.push_back({std::string(1, c), t.rows[row][2], t.rows[row][3]});
  }
  return f;
}
}  // namespace

TEST(Factor, CodedActualRoundTrip) {
  const Factor g{"G", 3.5, 8.2};
  EXPECT_DOUBLE_EQ(g.to_coded(3.5), -1.0);
  EXPECT_DOUBLE_EQ(g.to_coded(8.2), 1.0);
  EXPECT_DOUBLE_EQ(g.to_coded(5.85), 0.0);
  EXPECT_NEAR(g.to_actual(g.to_coded(7.1)), 7.1, 1e-14);
}

TEST(PlackettBurman, OrthogonalAndBalanced) {
  const Design d = plackett_burman_12(letter_factors(11));
  ASSERT_EQ(d.runs(), 12u);
  // Every column has six + and six −, every pair of columns is orthogonal: XᵀX = 12 I.
  const Eigen::MatrixXd xtx = d.coded.transpose() * d.coded;
  EXPECT_TRUE(xtx.isApprox(12.0 * Eigen::MatrixXd::Identity(11, 11)));
  EXPECT_TRUE((d.coded.colwise().sum().array() == 0).all());
  // The generator row (Plackett & Burman 1946) and the all-low last run.
  const double gen[11] = {1, 1, -1, 1, 1, 1, -1, -1, -1, 1, -1};
  for (int j = 0; j < 11; ++j) EXPECT_EQ(d.coded(0, j), gen[j]);
  EXPECT_TRUE((d.coded.row(11).array() == -1).all());
  // Each row is the previous shifted right by one.
  for (int i = 1; i < 11; ++i)
    for (int j = 0; j < 11; ++j) EXPECT_EQ(d.coded(i, (j + 1) % 11), d.coded(i - 1, j));
}

TEST(PlackettBurman, SeedPaperTable4IsThisDesignInRandomOrder) {
  const auto factors = table03_factors("ABCDEFG");
  const Design d = plackett_burman_12(factors);
  const auto t = seed_table("table04_plackett_burman.csv");
  std::multiset<std::vector<int>> published, ours;
  for (const auto& r : t.rows) {
    std::vector<int> s;
    for (std::size_t j = 0; j < 7; ++j)
      s.push_back(static_cast<int>(std::lround(factors[j].to_coded(r[j + 1]))));
    published.insert(s);
  }
  for (std::size_t i = 0; i < d.runs(); ++i) {
    std::vector<int> s;
    for (int j = 0; j < 7; ++j)
      s.push_back(static_cast<int>(d.coded(static_cast<Eigen::Index>(i), j)));
    ours.insert(s);
  }
  EXPECT_EQ(published, ours);
  // Actual levels come from Table 3.
  EXPECT_DOUBLE_EQ(d.actual()(0, 0), 0.80);  // generator + for A
  EXPECT_DOUBLE_EQ(d.actual()(0, 6), 3.5);   // generator − for G
  EXPECT_DOUBLE_EQ(d.actual()(11, 0), 0.35);
}

TEST(PlackettBurman, RefusesTwelveFactors) {
  EXPECT_THROW(plackett_burman_12(letter_factors(12)), InputError);
}

TEST(BoxBehnken, ThreeFactorsInTheOrderOfTable7) {
  const std::vector<Factor> f{{"G", 3.5, 8.2}, {"A", 0.35, 0.65}, {"E", 0.5, 0.7}};
  const Design d = box_behnken(f, 5);
  ASSERT_EQ(d.runs(), 17u);
  const auto t = seed_table("table07_box_behnken.csv");
  const Eigen::MatrixXd actual = d.actual();
  for (std::size_t i = 0; i < 17; ++i)
    for (std::size_t j = 0; j < 3; ++j)
      EXPECT_NEAR(actual(static_cast<Eigen::Index>(i), static_cast<Eigen::Index>(j)),
                  t.rows[i][j + 1], 1e-12)
          << "run " << i + 1 << " factor " << f[j].name;
}

TEST(BoxBehnken, FourAndFiveFactorsBalancedThreeLevel) {
  for (int k : {4, 5}) {
    const Design d = box_behnken(letter_factors(static_cast<std::size_t>(k)), 6);
    EXPECT_EQ(d.runs(), static_cast<std::size_t>(2 * k * (k - 1) + 6));
    // Each column is balanced, the linear columns are orthogonal, every non-centre run sets
    // exactly two factors to ±1.
    EXPECT_NEAR(d.coded.colwise().sum().cwiseAbs().maxCoeff(), 0.0, 1e-12);
    const Eigen::MatrixXd xtx = d.coded.transpose() * d.coded;
    EXPECT_TRUE(xtx.isApprox(xtx.diagonal().asDiagonal().toDenseMatrix()));
    for (std::size_t i = 0; i < d.runs() - 6; ++i)
      EXPECT_EQ(d.coded.row(static_cast<Eigen::Index>(i)).cwiseAbs().sum(), 2.0);
  }
  EXPECT_THROW(box_behnken(letter_factors(6), 3), InputError);
  EXPECT_THROW(box_behnken(letter_factors(2), 3), InputError);
}

TEST(CentralComposite, RotatableAlphaAndEqualVarianceOnASphere) {
  for (int k : {2, 3, 4}) {
    const Design d =
        central_composite(letter_factors(static_cast<std::size_t>(k)), CcdKind::rotatable, 5);
    EXPECT_EQ(d.runs(), static_cast<std::size_t>((1 << k) + 2 * k + 5));
    const double alpha = std::pow(std::pow(2.0, k), 0.25);
    EXPECT_NEAR(d.coded.maxCoeff(), alpha, 1e-12);
    // Rotatable: x'(XᵀX)⁻¹x of the full quadratic is the same at every point of one radius.
    Dataset data;
    data.factor_names = {};
    for (int j = 0; j < k; ++j)
      data.factor_names.push_back(std::string(1, static_cast<char>('A' + j)));
    data.x = d.coded;
    Eigen::MatrixXd X(d.coded.rows(), 1 + 2 * k + k * (k - 1) / 2);
    auto row_of = [k](const Eigen::VectorXd& x) {
      Eigen::VectorXd r(1 + 2 * k + k * (k - 1) / 2);
      int c = 0;
      r(c++) = 1;
      for (int j = 0; j < k; ++j) r(c++) = x(j);
      for (int a = 0; a < k; ++a)
        for (int b = a + 1; b < k; ++b) r(c++) = x(a) * x(b);
      for (int j = 0; j < k; ++j) r(c++) = x(j) * x(j);
      return r;
    };
    for (Eigen::Index i = 0; i < d.coded.rows(); ++i)
      X.row(i) = row_of(d.coded.row(i).transpose()).transpose();
    const Eigen::MatrixXd inv = (X.transpose() * X).inverse();
    const double radius = 0.8;
    Eigen::VectorXd axis = Eigen::VectorXd::Zero(k),
                    diagonal = Eigen::VectorXd::Constant(k, radius / std::sqrt(k));
    axis(0) = radius;
    EXPECT_NEAR(row_of(axis).dot(inv * row_of(axis)), row_of(diagonal).dot(inv * row_of(diagonal)),
                1e-10)
        << k;
  }
}

TEST(CentralComposite, FaceCentredStaysInTheBox) {
  const Design d = central_composite(letter_factors(3), CcdKind::face_centred, 6);
  EXPECT_EQ(d.runs(), 20u);
  EXPECT_EQ(d.coded.cwiseAbs().maxCoeff(), 1.0);
  EXPECT_EQ(ccd_alpha(3, CcdKind::face_centred), 1.0);
  EXPECT_NEAR(ccd_alpha(3, CcdKind::rotatable), 1.681792830507429, 1e-12);
}

TEST(SteepestAscent, FixedStepsReproduceTable6) {
  // Table 6: G, A, E stepped up from their Table 3 low levels (the Plackett–Burman effects were
  // taken as positive) to their high levels in three equal steps.
  const std::vector<Factor> f = table03_factors("GAE");
  const std::vector<double> coef{4.14, 0.94, 1.06}, start{3.5, 0.35, 0.5};
  const std::vector<double> step{(10.5 - 3.5) / 3, (0.80 - 0.35) / 3, (0.80 - 0.50) / 3};
  const Design d = steepest_path_fixed_steps(f, coef, start, step, 4, true);
  const auto t = seed_table("table06_steepest_ascent.csv");
  const Eigen::MatrixXd a = d.actual();
  for (int i = 0; i < 4; ++i) {
    // The paper rounded G to one decimal (5.83 → 5.80, 8.17 → 8.20).
    EXPECT_NEAR(a(i, 0), t.rows[static_cast<std::size_t>(i)][1], 0.05);
    EXPECT_NEAR(a(i, 1), t.rows[static_cast<std::size_t>(i)][2], 1e-12);
    EXPECT_NEAR(a(i, 2), t.rows[static_cast<std::size_t>(i)][3], 1e-12);
  }
  // Descent goes the other way; a negative effect goes down on ascent.
  const Design down =
      steepest_path_fixed_steps(f, {4.14, -0.94, 1.06}, {10.5, 0.8, 0.8}, step, 3, false);
  EXPECT_NEAR(down.actual()(2, 0), 10.5 - 2 * step[0], 1e-12);
  EXPECT_NEAR(down.actual()(2, 1), 0.8 + 2 * step[1], 1e-12);
}

TEST(SteepestAscent, GradientPathFollowsTheCoefficients) {
  const Design d =
      steepest_path_gradient(letter_factors(3), {2.0, -1.0, 0.5}, {0, 0, 0}, 0.5, 5, true);
  // Largest effect moves 0.5 coded per step, the others in proportion b_j/|b_max|.
  EXPECT_NEAR(d.coded(4, 0), 2.0, 1e-12);
  EXPECT_NEAR(d.coded(4, 1), -1.0, 1e-12);
  EXPECT_NEAR(d.coded(4, 2), 0.5, 1e-12);
  // Each step is parallel to the gradient of the first-order model.
  const Eigen::Vector3d b(2.0, -1.0, 0.5);
  const Eigen::Vector3d s = (d.coded.row(1) - d.coded.row(0)).transpose();
  EXPECT_NEAR(s.normalized().dot(b.normalized()), 1.0, 1e-12);
  EXPECT_THROW(steepest_path_gradient(letter_factors(2), {0, 0}, {0, 0}, 0.5, 3, true), InputError);
}

TEST(RunOrder, SeededPermutationKeepsStandardOrder) {
  const Design base = box_behnken(letter_factors(3), 5);
  Design a = base, b = base, c = base;
  randomise_run_order(a, 42);
  randomise_run_order(b, 42);
  randomise_run_order(c, 43);
  EXPECT_EQ(a.standard_order, b.standard_order);
  EXPECT_NE(a.standard_order, c.standard_order);
  std::vector<int> sorted = a.standard_order;
  std::sort(sorted.begin(), sorted.end());
  for (int i = 0; i < 17; ++i) EXPECT_EQ(sorted[static_cast<std::size_t>(i)], i + 1);
  for (std::size_t i = 0; i < 17; ++i)
    EXPECT_EQ(a.coded.row(static_cast<Eigen::Index>(i)), base.coded.row(a.standard_order[i] - 1));
  EXPECT_NE(a.standard_order, base.standard_order);
}

TEST(MainEffects, Table4) {
  // Mean response at the high level minus at the low level, from Table 4's responses (checked
  // by hand: G: (41.82+40.11+40.68+39.67+37.25+44.69)/6 − (32.24+30.09+32.66+34.38+35.37+29.79)/6).
  const auto factors = table03_factors("ABCDEFG");
  const auto t = seed_table("table04_plackett_burman.csv");
  Eigen::MatrixXd coded(12, 7);
  Eigen::VectorXd y(12);
  for (int i = 0; i < 12; ++i) {
    for (int j = 0; j < 7; ++j)
      coded(i, j) = factors[static_cast<std::size_t>(j)].to_coded(
          t.rows[static_cast<std::size_t>(i)][static_cast<std::size_t>(j) + 1]);
    y(i) = t.rows[static_cast<std::size_t>(i)][8];
  }
  const auto e = main_effects(coded, y);
  const double expected[7] = {-1.881667, -1.311667, 0.265, 1.021667, -2.125, 0.645, 8.281667};
  for (int j = 0; j < 7; ++j)
    EXPECT_NEAR(e[static_cast<std::size_t>(j)], expected[j], 1e-6) << "ABCDEFG"[j];
}
