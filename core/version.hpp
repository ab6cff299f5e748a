#pragma once
#include <string_view>
namespace auger {
/// Program version and `git describe` of the build; stored in every result file.
std::string_view version();
}  // namespace auger
