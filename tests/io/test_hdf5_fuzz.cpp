// The HDF5 readers under a few hundred mutated drill_loads.h5-shaped files (quick; the long run
// is slow_hdf5_fuzz.cpp): the stored data or an InputError naming the file, never a crash.
#include <gtest/gtest.h>

#include "tests/io/fuzz_hdf5.hpp"

TEST(Hdf5Fuzz, MutatedLoadFilesAreReadOrInputErrors) {
  EXPECT_GT(auger::fuzz::fuzz_loads_h5(300, 10).refused, 50);
}
