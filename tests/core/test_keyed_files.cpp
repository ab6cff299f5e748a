// core/keyed_files.hpp: the run cache's file names are the FNV-1a hash of the key text (so caches
// made by earlier versions are found again), and a stored file is found by its key only.
#include <gtest/gtest.h>

#include <filesystem>

#include "core/files.hpp"
#include "core/keyed_files.hpp"

namespace auger {
namespace {

namespace fs = std::filesystem;

fs::path fresh_dir(const char* name) {
  const fs::path d = fs::temp_directory_path() / name;
  fs::remove_all(d);
  return d;
}

TEST(KeyedFiles, NamesAreTheHashOfTheKeyText) {
  // The project's FNV-1a basis (core/hash.hpp) for the empty text, and one step for "bed".
  EXPECT_EQ(key_hash_hex(""), "14650fb0739d0383");
  EXPECT_EQ(key_hash_hex("bed"), "d71cc551076dea12");
  const KeyedFiles files("/some/where", "dem_", ".csv");
  EXPECT_EQ(files.path("bed"), fs::path("/some/where/dem_d71cc551076dea12.csv"));
  EXPECT_NE(files.path("bed"), files.path("bed "));
}

TEST(KeyedFiles, FindsWhatWasStoredUnderTheSameKeyOnly) {
  const fs::path dir = fresh_dir("auger_test_keyed_files");
  const KeyedFiles files(dir / "runs", "bed_", ".csv");
  EXPECT_FALSE(files.find("a"));
  EXPECT_FALSE(fs::exists(dir / "runs"));  // nothing made before the first store
  const fs::path p = files.store("a", "x,y\n1,2\n");
  EXPECT_EQ(p, files.path("a"));
  ASSERT_TRUE(files.find("a"));
  EXPECT_EQ(*files.find("a"), p);
  EXPECT_EQ(read_file(p), "x,y\n1,2\n");
  EXPECT_FALSE(files.find("b"));
  // Another object on the same folder (a later run) finds it; nothing but the file is left.
  EXPECT_TRUE(KeyedFiles(dir / "runs", "bed_", ".csv").find("a"));
  EXPECT_FALSE(KeyedFiles(dir / "runs", "dem_", ".csv").find("a"));
  int entries = 0;
  for (const auto& e : fs::directory_iterator(dir / "runs")) entries += e.is_regular_file();
  EXPECT_EQ(entries, 1);
  fs::remove_all(dir);
}

TEST(KeyedFiles, DisabledFindsAndStoresNothing) {
  const KeyedFiles off;
  EXPECT_FALSE(off.enabled());
  EXPECT_TRUE(off.path("a").empty());
  EXPECT_FALSE(off.find("a"));
  EXPECT_TRUE(off.store("a", "text").empty());
}

}  // namespace
}  // namespace auger
