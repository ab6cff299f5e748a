#include "support_io.hpp"

#include <unistd.h>

#include <algorithm>

namespace auger::io::testing {
namespace fs = std::filesystem;

void ScratchDir::SetUp() {
  const auto* info = ::testing::UnitTest::GetInstance()->current_test_info();
  dir = fs::temp_directory_path() / (std::string("auger_io_") + info->test_suite_name() + "_" +
                                     info->name() + "_" + std::to_string(::getpid()));
  fs::remove_all(dir);
  fs::create_directories(dir);
}

void ScratchDir::TearDown() {
  std::error_code ec;
  fs::remove_all(dir, ec);
}

std::vector<std::string> file_names(const fs::path& folder) {
  std::vector<std::string> names;
  for (const auto& e : fs::directory_iterator(folder))
    names.push_back(e.path().filename().string());
  std::sort(names.begin(), names.end());
  return names;
}

}  // namespace auger::io::testing
