// Measured data in the CSV forms of CLI.md, and the seed paper's Table 11 through the scalars path.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>

#include "core/error.hpp"
#include "gap/measured.hpp"

using namespace auger::gap;
namespace fs = std::filesystem;

namespace {

fs::path fresh_dir(const std::string& name) {
  const fs::path d =
      fs::temp_directory_path() / ("auger_gap_test_" + name + "_" + std::to_string(::getpid()));
  fs::remove_all(d);
  fs::create_directories(d);
  return d;
}

void write(const fs::path& p, const std::string& text) { std::ofstream(p) << text; }

std::string input_error(const std::function<void()>& f) {
  try {
    f();
  } catch (const auger::InputError& e) {
    return e.what();
  }
  return "";
}

}  // namespace

TEST(Measured, SeedPaperTable11LoadsAsScalars) {
  const fs::path table = fs::path(AUGER_SOURCE_DIR) / "data/seed-paper/table11_torque_runs.csv";
  const MeasuredData d = read_scalars_csv(table);
  ASSERT_EQ(d.cases.size(), 17u);
  EXPECT_FALSE(d.time_series());
  EXPECT_EQ(d.cases[0].conditions.name, "run1");
  EXPECT_DOUBLE_EQ(d.cases[0].conditions.speed_rpm, 200.0);
  EXPECT_DOUBLE_EQ(d.cases[0].conditions.feed_m_s, 0.05);
  const FeatureKey peak{Signal::torque, Phase::all, Statistic::peak};
  EXPECT_DOUBLE_EQ(d.cases[0].scalars.at(peak), 39.4);
  EXPECT_DOUBLE_EQ(d.cases[16].scalars.at(peak), 50.7);
  EXPECT_DOUBLE_EQ(d.cases[9].conditions.speed_rpm, 100.0);
  // The same table as DIR/scalars.csv with a `case` column.
  const fs::path dir = fresh_dir("scalars");
  write(dir / "scalars.csv",
        "case,speed_rpm,feed_m_s,max_torque_nm,moisture_pct\nA,100,0.05,30.9,16.8\nB,400,0.05,94.5,"
        "16.8\n");
  const MeasuredData s = read_measured(dir);
  ASSERT_EQ(s.cases.size(), 2u);
  EXPECT_EQ(s.cases[1].conditions.name, "B");
  EXPECT_DOUBLE_EQ(s.cases[1].conditions.extra.at("moisture_pct"), 16.8);  // a further condition
  fs::remove_all(dir);
}

TEST(Measured, FolderWithTimeSeries) {
  const fs::path dir = fresh_dir("series");
  write(dir / "conditions.csv", "case,speed_rpm,feed_m_s\nc1,200,0.05\nc2,300,0.03\n");
  write(dir / "c1.csv", "t_s,depth_m,torque_nm,fy_n\n0,-0.01,1,0\n0.1,0,2,10\n0.2,0.01,3,20\n");
  write(dir / "c2.csv", "t_s,depth_m,torque_nm\n0,-0.01,1\n0.1,0,2\n");
  const MeasuredData d = read_measured(dir);
  ASSERT_EQ(d.cases.size(), 2u);
  EXPECT_TRUE(d.time_series());
  EXPECT_EQ(d.cases[0].signals->fy_n.size(), 3u);
  EXPECT_TRUE(d.cases[1].signals->fy_n.empty());  // a missing signal is empty
  EXPECT_DOUBLE_EQ(d.cases[1].conditions.speed_rpm, 300.0);
  fs::remove_all(dir);
}

TEST(Measured, BadInputNamesFileAndColumn) {
  const fs::path dir = fresh_dir("bad");
  write(dir / "conditions.csv", "case,speed_rpm,feed_m_s\nc1,200,0.05\n");
  std::string m = input_error([&] { read_measured(dir); });
  EXPECT_NE(m.find("conditions.csv: case 'c1' has no time series"), std::string::npos) << m;
  write(dir / "conditions.csv", "case,speed_rpm,feed_m_s\nc1,-200,0.05\n");
  m = input_error([&] { read_measured(dir); });
  EXPECT_NE(m.find("'speed_rpm' = -200"), std::string::npos) << m;
  write(dir / "conditions.csv", "case,speed_rpm\nc1,200\n");
  m = input_error([&] { read_measured(dir); });
  EXPECT_NE(m.find("feed_m_s"), std::string::npos) << m;
  write(dir / "conditions.csv", "case,speed_rpm,feed_m_s\nc1,200,0.05\n");
  write(dir / "c1.csv", "t_s,depth_m\n0,0\n1,0\n");
  m = input_error([&] { read_measured(dir); });
  EXPECT_NE(m.find("c1.csv: no signal column"), std::string::npos) << m;
  fs::remove_all(dir);
  m = input_error([&] { read_measured(dir); });
  EXPECT_NE(m.find("not a folder"), std::string::npos) << m;
  const fs::path d2 = fresh_dir("noresp");
  write(d2 / "scalars.csv", "case,speed_rpm,feed_m_s\nA,100,0.05\n");
  m = input_error([&] { read_measured(d2); });
  EXPECT_NE(m.find("no response column"), std::string::npos) << m;
  fs::remove_all(d2);
}
