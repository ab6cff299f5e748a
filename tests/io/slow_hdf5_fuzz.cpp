// The HDF5 readers under many mutated files (slow; quick: test_hdf5_fuzz.cpp).
#include <gtest/gtest.h>

#include "tests/io/fuzz_hdf5.hpp"

TEST(Hdf5FuzzLong, FiveThousandMutatedLoadFiles) {
  EXPECT_GT(auger::fuzz::fuzz_loads_h5(5000, 20).refused, 500);
}
