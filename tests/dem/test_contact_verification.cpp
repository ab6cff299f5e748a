// The `auger verify` cases of the contact laws all pass (they are closed forms; see
// dem/verification_laws.cpp).
#include <gtest/gtest.h>

#include "dem/verification_laws.hpp"

namespace auger::dem {
namespace {

TEST(ContactLawVerification, AllCasesPass) {
  const VerifyCases cases = contact_law_verification();
  EXPECT_GE(cases.size(), 20u);
  for (const auto& c : cases) {
    EXPECT_TRUE(c.pass()) << c.name << ": expected " << c.expected << " got " << c.got << " rel "
                          << c.rel_error() << " tol " << c.tolerance;
  }
}

TEST(ContactLawVerification, SimulatedImpactMatchesTheTestLoop) {
  // The verification's relative-coordinate integrator against the closed form at another speed.
  const Material soil{"soil", 1.0e6, 0.35, 1570}, steel{"steel", 7.94e10, 0.3, 7850};
  const NormalImpactResult o =
      simulate_normal_impact(soil, steel, {0.5, 0.5, 0, 0}, true, 0.003, 1.5, 800);
  EXPECT_NEAR(o.restitution, 0.5, 0.005);
  EXPECT_GT(o.contact_time_s, 0);
}

}  // namespace
}  // namespace auger::dem
