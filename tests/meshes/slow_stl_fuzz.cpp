// The STL reader under many random and mutated files (slow; quick: test_stl_fuzz.cpp).
#include <gtest/gtest.h>

#include "tests/meshes/fuzz_stl.hpp"

TEST(StlFuzzLong, TwentyThousandMutatedBinaryFiles) {
  EXPECT_GT(auger::fuzz::fuzz_stl(true, 20000, 13).refused, 2000);
}

TEST(StlFuzzLong, TwentyThousandMutatedAsciiFiles) {
  EXPECT_GT(auger::fuzz::fuzz_stl(false, 20000, 14).refused, 5000);
}
