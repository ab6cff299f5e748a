// The measured-data folder reader under many mutated files (slow; quick: test_measured_fuzz.cpp).
#include <gtest/gtest.h>

#include "tests/gap/fuzz_measured.hpp"

TEST(MeasuredFuzzLong, TenThousandMutantsOfEachFile) {
  for (int which = 0; which < 3; ++which)
    EXPECT_GT(auger::fuzz::fuzz_measured(which, 10000, 17 + which).refused, 2000);
}
