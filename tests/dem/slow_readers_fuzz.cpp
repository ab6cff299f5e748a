// The bed CSV and checkpoint readers under many mutated files (slow; quick: test_readers_fuzz.cpp).
#include <gtest/gtest.h>

#include "tests/dem/fuzz_readers.hpp"

TEST(ReadersFuzzLong, FiveThousandMutatedBedCsvFiles) {
  EXPECT_GT(auger::fuzz::fuzz_bed_csv(5000, 15).refused, 1500);
}

TEST(ReadersFuzzLong, FiveThousandMutatedCheckpoints) {
  EXPECT_GT(auger::fuzz::fuzz_checkpoint(5000, 16).refused, 4500);
}
