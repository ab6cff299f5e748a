// The config readers under a few hundred random and mutated inputs (quick; the long run is
// slow_config_fuzz.cpp): each input is accepted as a valid config or refused with an InputError.
#include <gtest/gtest.h>

#include "tests/core/fuzz_config.hpp"

TEST(ConfigFuzz, MutatedConfigFilesAreValidConfigsOrInputErrors) {
  const auto c = auger::fuzz::fuzz_config_file(400, 1);
  EXPECT_GT(c.refused, 100);
  EXPECT_GE(c.accepted, 1);  // the unmutated input at least
}

TEST(ConfigFuzz, MutatedSetLinesAreValidConfigsOrInputErrors) {
  const auto c = auger::fuzz::fuzz_config_sets(400, 2);
  EXPECT_GT(c.refused, 100);
  EXPECT_GE(c.accepted, 1);
}
