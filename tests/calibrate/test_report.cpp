// The summary JSON keeps the keys CLI.md fixes; the text table has the Design-Expert rows.
#include <gtest/gtest.h>

#include "calibrate/report.hpp"
#include "support_tables.hpp"

using namespace auger::calibrate;
using auger::calibrate::testing::seed_dataset;

TEST(Report, FixedSummaryKeysAndDesignExpertRows) {
  const Dataset d = seed_dataset("table07_box_behnken.csv", {"G", "A", "E"}, "repose_angle_deg");
  const Analysis a = analyze(d, ModelKind::quadratic, ranges_from_data(d));
  const nlohmann::json j = analysis_json(a);
  for (const char* k : {"terms", "model", "residual", "lack_of_fit", "pure_error", "r2", "r2_adj",
                        "r2_pred", "cv_pct", "adeq_precision"})
    EXPECT_TRUE(j.contains(k)) << k;
  ASSERT_EQ(j["terms"].size(), 9u);
  for (const auto& t : j["terms"])
    for (const char* k : {"name", "coef_coded", "coef_actual", "ss", "df", "f", "p"})
      EXPECT_TRUE(t.contains(k)) << k;
  for (const char* k : {"ss", "df", "f", "p"}) EXPECT_TRUE(j["lack_of_fit"].contains(k)) << k;
  EXPECT_TRUE(j["pure_error"]["f"].is_null());  // pure error has no F test
  EXPECT_DOUBLE_EQ(j["r2"].get<double>(), a.r2);
  const std::string text = analysis_text(a);
  for (const char* row :
       {"Model", "Residual", "Lack of Fit", "Pure Error", "Cor Total", "Adeq Precision",
        "Predicted R²", "not significant", "Final equation in terms of actual factors"})
    EXPECT_NE(text.find(row), std::string::npos) << row;
}

TEST(Report, TwoWayJsonHasEffectListsAndCells) {
  const Dataset d =
      seed_dataset("table11_torque_runs.csv", {"speed_rpm", "feed_m_s"}, "max_torque_nm");
  const nlohmann::json j = analysis_json(analyze(d, ModelKind::two_way, {}));
  EXPECT_EQ(j["terms"][0]["coef_coded"].size(), 3u);  // four speed levels: three effects
  EXPECT_TRUE(j["terms"][0]["coef_actual"].is_null());
  EXPECT_TRUE(j["lack_of_fit"].is_null());
  EXPECT_TRUE(j["r2_pred"].is_null());
  EXPECT_EQ(j["cells"].size(), 12u);
}

TEST(Report, DesignCsvColumns) {
  const std::string csv =
      design_csv(box_behnken({{"G", 3.5, 8.2}, {"A", 0.35, 0.65}, {"E", 0.5, 0.7}}, 1));
  EXPECT_EQ(csv.substr(0, csv.find('\n')), "run,std_order,G,A,E,G_coded,A_coded,E_coded");
  EXPECT_NE(csv.find("\n1,1,3.5,0.35,0.6,-1,-1,0\n"), std::string::npos) << csv;
}
