#pragma once
// Helpers shared by the io tests: a fresh scratch folder per test, and the message of an
// expected exception.
#include <gtest/gtest.h>

#include <filesystem>
#include <functional>
#include <string>

namespace auger::io::testing {

/// A new empty folder under the system temp dir, removed when the test ends.
class ScratchDir : public ::testing::Test {
 protected:
  void SetUp() override;
  void TearDown() override;
  std::filesystem::path dir;
};

/// Files in `folder` (names only), sorted.
std::vector<std::string> file_names(const std::filesystem::path& folder);

/// what() of the exception of type E thrown by `f`, or "" when none (any other type fails).
template <typename E>
std::string message_of(const std::function<void()>& f) {
  try {
    f();
  } catch (const E& e) {
    return e.what();
  }
  return "";
}

}  // namespace auger::io::testing
