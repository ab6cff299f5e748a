#pragma once
// One closed-form verification case as `auger verify` prints it (PHYSICS.md).
#include <cmath>
#include <string>
#include <vector>

namespace auger {

struct VerifyCase {
  std::string name;      // "hertz_contact_time_sphere_sphere"
  double expected = 0;   // closed-form value
  double got = 0;        // simulated value
  double tolerance = 0;  // relative tolerance that decides `pass`
  std::string unit;      // "s", "N", "" ...
  double rel_error() const {
    const double scale = std::abs(expected) > 0 ? std::abs(expected) : 1.0;
    return std::abs(got - expected) / scale;
  }
  bool pass() const { return std::isfinite(got) && rel_error() <= tolerance; }
};

using VerifyCases = std::vector<VerifyCase>;

}  // namespace auger
