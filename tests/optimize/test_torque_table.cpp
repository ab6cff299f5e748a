// The seed paper's optimisation on its own data (Table 11): the surrogate study must land in the
// paper's optimum region, n = 100 rpm, v = 0.05 m/s, M = 30 N·m, P = 0.314 kW.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>

#include "core/error.hpp"
#include "optimize/torque_table.hpp"

namespace {
using namespace auger::optimize;
const std::filesystem::path kTable =
    std::filesystem::path(AUGER_DATA_DIR) / "seed-paper/table11_torque_runs.csv";

TEST(TorqueTable, ReadsTheSeventeenRuns) {
  const TorqueRuns r = read_torque_runs(kTable);
  ASSERT_EQ(r.speed_rpm.size(), 17);
  EXPECT_DOUBLE_EQ(r.speed_rpm(0), 200.0);
  EXPECT_DOUBLE_EQ(r.feed_m_s(1), 0.03);
  EXPECT_DOUBLE_EQ(r.max_torque_nm(16), 50.7);
}

TEST(TorqueTable, FindsThePapersOptimumRegion) {
  const auto s = optimize_torque_table(kTable);
  ASSERT_EQ(s.at("ipopt_status"), "success") << s.dump(2);
  EXPECT_EQ(s.at("evaluations"), 17);
  const double n = s.at("optimum").at("speed_rpm"), v = s.at("optimum").at("feed_m_s");
  // The lowest tested speed: torque and speed both rise the power.
  EXPECT_NEAR(n, 100.0, 1.0) << s.dump(2);
  // The productivity limit (80 mm in 1.6 s) holds the feed at 0.05 m/s; the torque valley of the
  // data lies near 0.05 m/s too.
  EXPECT_NEAR(v, 0.05, 0.0025) << s.dump(2);
  EXPECT_NEAR(s.at("max_torque_nm").get<double>(), 30.0, 3.0);  // runs 10 and 15: 30.9, 30.0 N·m
  EXPECT_NEAR(s.at("power_paper_kw").get<double>(), 0.314, 0.03);
  // M omega and M n / 9550 are the same power (9550 ~ 60000 / 2 pi).
  EXPECT_NEAR(s.at("power_w").get<double>() / 1000.0, s.at("power_paper_kw").get<double>(), 1e-3);
  EXPECT_LE(s.at("constraints").at("time_per_hole_s").at("value").get<double>(), 1.6 + 1e-6);
  EXPECT_GE(s.at("surrogate").at("loo_rmse_quadratic_nm").get<double>(), 0.0);
}

TEST(TorqueTable, LooserProductivityLimitStaysAtTheTorqueValley) {
  // With 2 s per hole allowed (v >= 0.04 m/s) the feed is free to move to where the surrogate's
  // torque is lowest; it must not run to the slowest feed, where the data's torque rises again.
  TorqueTableOptions o;
  o.max_time_per_hole_s = 2.0;
  const auto s = optimize_torque_table(kTable, o);
  ASSERT_EQ(s.at("ipopt_status"), "success");
  const double v = s.at("optimum").at("feed_m_s");
  EXPECT_GT(v, 0.04);
  EXPECT_LT(v, 0.06);
}

TEST(TorqueTable, BadTableIsAnInputErrorNamingFileLineAndColumn) {
  const auto path = std::filesystem::temp_directory_path() / "auger_bad_torque.csv";
  std::ofstream(path) << "run,speed_rpm,feed_m_s,max_torque_nm\n1,200,abc,39.4\n";
  try {
    read_torque_runs(path);
    FAIL() << "expected InputError";
  } catch (const auger::InputError& e) {
    const std::string what = e.what();
    EXPECT_NE(what.find("auger_bad_torque.csv"), std::string::npos);
    EXPECT_NE(what.find("line 2"), std::string::npos);
    EXPECT_NE(what.find("feed_m_s"), std::string::npos);
  }
  std::ofstream(path) << "run,speed,feed_m_s,max_torque_nm\n";
  EXPECT_THROW(read_torque_runs(path), auger::InputError);
  std::filesystem::remove(path);
}

}  // namespace
