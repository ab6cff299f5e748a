// The measured-data folder reader under a few hundred mutated files each (quick; the long run is
// slow_measured_fuzz.cpp): usable data or an InputError naming the file, never a crash.
#include <gtest/gtest.h>

#include "tests/gap/fuzz_measured.hpp"

TEST(MeasuredFuzz, MutatedConditionsTablesAreDataOrInputErrors) {
  EXPECT_GT(auger::fuzz::fuzz_measured(0, 300, 7).refused, 100);
}

TEST(MeasuredFuzz, MutatedSeriesFilesAreDataOrInputErrors) {
  EXPECT_GT(auger::fuzz::fuzz_measured(1, 300, 8).refused, 100);
}

TEST(MeasuredFuzz, MutatedScalarsTablesAreDataOrInputErrors) {
  EXPECT_GT(auger::fuzz::fuzz_measured(2, 300, 9).refused, 100);
}

TEST(MeasuredFuzz, ACaseNameCannotPointOutsideTheFolder) {
  const auto dir = auger::fuzz::fuzz_dir("measured_case_name");
  std::filesystem::create_directories(dir / "inner");
  auger::fuzz::write_bytes(dir / "c1.csv", "t_s,depth_m,torque_nm\n0,-0.01,1\n0.1,0,2\n");
  auger::fuzz::write_bytes(dir / "inner" / "conditions.csv",
                           "case,speed_rpm,feed_m_s\n../c1,200,0.05\n");
  try {
    (void)auger::gap::read_measured(dir / "inner");
    ADD_FAILURE() << "a case named ../c1 read the file beside the folder";
  } catch (const auger::InputError& e) {
    EXPECT_NE(std::string(e.what()).find("'../c1': expected a case name without '/'"),
              std::string::npos)
        << e.what();
  }
}
