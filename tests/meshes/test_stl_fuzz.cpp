// The STL reader under a few hundred random and mutated binary and ASCII files (quick; the long
// run is slow_stl_fuzz.cpp): a valid mesh or an InputError naming the file, never a crash.
#include <gtest/gtest.h>

#include "tests/meshes/fuzz_stl.hpp"

TEST(StlFuzz, MutatedBinaryFilesAreMeshesOrInputErrors) {
  const auto c = auger::fuzz::fuzz_stl(true, 400, 3);
  EXPECT_GT(c.refused, 50);
}

TEST(StlFuzz, MutatedAsciiFilesAreMeshesOrInputErrors) {
  const auto c = auger::fuzz::fuzz_stl(false, 400, 4);
  EXPECT_GT(c.refused, 100);
}
