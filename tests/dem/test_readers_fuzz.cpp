// The bed CSV and checkpoint readers under a few hundred random and mutated files (quick; the
// long run is slow_readers_fuzz.cpp): a bed that runs, or an InputError, never a crash.
#include <gtest/gtest.h>

#include "tests/dem/fuzz_readers.hpp"

TEST(ReadersFuzz, MutatedBedCsvFilesRunOrAreInputErrors) {
  const auto c = auger::fuzz::fuzz_bed_csv(300, 5);
  EXPECT_GT(c.refused, 100);
}

TEST(ReadersFuzz, MutatedCheckpointsAreRefusedWithInputErrors) {
  // The checkpoint carries a checksum: a changed file is refused (the driver fails the test
  // when one loads), the unchanged one loads and runs.
  const auto c = auger::fuzz::fuzz_checkpoint(300, 6);
  EXPECT_GE(c.accepted, 1);
  EXPECT_GT(c.refused, 250);
}
