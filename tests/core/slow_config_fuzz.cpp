// The config readers under many random and mutated inputs (slow; quick: test_config_fuzz.cpp).
#include <gtest/gtest.h>

#include "tests/core/fuzz_config.hpp"

TEST(ConfigFuzzLong, TwentyThousandMutatedConfigFiles) {
  const auto c = auger::fuzz::fuzz_config_file(20000, 11);
  EXPECT_GT(c.refused, 5000);
}

TEST(ConfigFuzzLong, TwentyThousandMutatedSetLines) {
  const auto c = auger::fuzz::fuzz_config_sets(20000, 12);
  EXPECT_GT(c.refused, 5000);
}
