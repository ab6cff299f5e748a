// Materials from the config and the time-step rules (PHYSICS.md "Materials and pair
// quantities", "Time step").
#include <gtest/gtest.h>

#include <cmath>
#include <numbers>
#include <string>

#include "core/config.hpp"
#include "core/error.hpp"
#include "dem/materials.hpp"
#include "dem/time_step.hpp"

namespace auger::dem {
namespace {

TEST(Materials, DefaultsAreTheSeedPaperValues) {
  const Config cfg = Config::defaults();
  const Material soil = read_material(cfg, "soil");
  EXPECT_EQ(soil.name, "soil");
  EXPECT_DOUBLE_EQ(soil.shear_modulus_pa, 1.0e6);  // Table 2
  EXPECT_DOUBLE_EQ(soil.poisson_ratio, 0.35);
  EXPECT_DOUBLE_EQ(soil.density_kg_m3, 1570);
  const Material steel = read_material(cfg, "steel");
  EXPECT_DOUBLE_EQ(steel.shear_modulus_pa, 7.94e10);
  EXPECT_DOUBLE_EQ(steel.poisson_ratio, 0.30);
  EXPECT_DOUBLE_EQ(steel.density_kg_m3, 7850);
  const PairProperties ss = read_pair(cfg, "soil_soil");  // Table 10
  EXPECT_DOUBLE_EQ(ss.restitution, 0.65);
  EXPECT_DOUBLE_EQ(ss.static_friction, 0.36);
  EXPECT_DOUBLE_EQ(ss.rolling_friction, 0.2);
  EXPECT_DOUBLE_EQ(ss.surface_energy_j_m2, 5.85);
  const PairProperties st = read_pair(cfg, "soil_steel");
  EXPECT_DOUBLE_EQ(st.restitution, 0.2);
  EXPECT_DOUBLE_EQ(st.static_friction, 0.5);
  EXPECT_DOUBLE_EQ(st.rolling_friction, 0.05);
  EXPECT_DOUBLE_EQ(st.surface_energy_j_m2, 0.0);
}

std::string input_error_of(const std::string& toml, bool pair) {
  try {
    const Config cfg = Config::from_string(toml, "user.toml");
    if (pair) {
      read_pair(cfg, "soil_soil");
    } else {
      read_material(cfg, "soil");
    }
  } catch (const InputError& e) {
    return e.what();
  }
  return "";
}

TEST(Materials, OutOfRangeValuesAreRefusedNamingFileAndKey) {
  std::string m = input_error_of("[materials.soil]\nshear_modulus_pa = -1.0\n", false);
  EXPECT_NE(m.find("user.toml"), std::string::npos) << m;
  EXPECT_NE(m.find("materials.soil.shear_modulus_pa"), std::string::npos) << m;
  m = input_error_of("[materials.soil]\npoisson_ratio = 0.6\n", false);
  EXPECT_NE(m.find("materials.soil.poisson_ratio"), std::string::npos) << m;
  m = input_error_of("[pairs.soil_soil]\nrestitution = 0.0\n", true);
  EXPECT_NE(m.find("pairs.soil_soil.restitution"), std::string::npos) << m;
  EXPECT_NE(m.find("(0, 1]"), std::string::npos) << m;
  m = input_error_of("[pairs.soil_soil]\nrestitution = 1.5\n", true);
  EXPECT_NE(m.find("pairs.soil_soil.restitution"), std::string::npos) << m;
  m = input_error_of("[pairs.soil_soil]\nstatic_friction = -0.1\n", true);
  EXPECT_NE(m.find("pairs.soil_soil.static_friction"), std::string::npos) << m;
  m = input_error_of("[pairs.soil_soil]\nsurface_energy_j_m2 = -2.0\n", true);
  EXPECT_NE(m.find("pairs.soil_soil.surface_energy_j_m2"), std::string::npos) << m;
  EXPECT_EQ(input_error_of("[pairs.soil_soil]\nrestitution = 1.0\n", true), "");
  // a material name that is not a [materials.*] section: the message lists the known ones
  try {
    read_material(Config::defaults(), "clay");
    FAIL() << "expected InputError";
  } catch (const InputError& e) {
    m = e.what();
    EXPECT_NE(m.find("materials.clay"), std::string::npos) << m;
    EXPECT_NE(m.find("soil, steel"), std::string::npos) << m;
  }
  EXPECT_THROW(read_pair(Config::defaults(), "soil_clay"), InputError);
}

TEST(TimeStep, RayleighStepOfTheSeedPaperSoil) {
  // PHYSICS.md: 4 mm soil spheres, T_R = 0.533 ms
  const double tr = rayleigh_step_s(0.004, 1570, 1.0e6, 0.35);
  EXPECT_NEAR(tr * 1e3, 0.533, 5e-4);
  EXPECT_NEAR(tr, std::numbers::pi * 0.004 * std::sqrt(1570 / 1.0e6) / (0.1631 * 0.35 + 0.8766),
              1e-15);
}

TEST(TimeStep, HertzContactTimeConstantAndPaperValue) {
  EXPECT_NEAR(hertz_contact_time_constant(), 2.87, 2e-3);
  // PHYSICS.md: two 4 mm soil spheres at 0.5 m/s, 1.29 ms
  const double m = 1570 * 4.0 / 3.0 * std::numbers::pi * std::pow(0.004, 3);
  const double e_star = 2.7e6 / (2 * (1 - 0.35 * 0.35));
  EXPECT_NEAR(hertz_contact_time_s(m / 2, 0.002, e_star, 0.5) * 1e3, 1.29, 0.005);
  // t ∝ v^(−1/5)
  EXPECT_NEAR(hertz_contact_time_s(m / 2, 0.002, e_star, 2.0) /
                  hertz_contact_time_s(m / 2, 0.002, e_star, 0.5),
              std::pow(4.0, -0.2), 1e-12);
}

TEST(TimeStep, PaperStepDrawsTheWarning) {
  const double tr = rayleigh_step_s(0.004, 1570, 1.0e6, 0.35);
  const double m = 1570 * 4.0 / 3.0 * std::numbers::pi * std::pow(0.004, 3);
  const double e_star = 2.7e6 / (2 * (1 - 0.35 * 0.35));
  const double tc = hertz_contact_time_s(m / 2, 0.002, e_star, 2.0);  // about 1.0 ms
  const TimeStepCheck c = check_time_step(0.25 * tr, tr, tc);
  EXPECT_NEAR(c.fraction, 0.25, 1e-12);
  EXPECT_GT(c.steps_per_contact, 5);
  EXPECT_LT(c.steps_per_contact, 10);
  EXPECT_FALSE(c.warning.empty());
  // a finer step: no warning
  EXPECT_TRUE(check_time_step(0.05 * tr, tr, tc).warning.empty());
}

TEST(TimeStep, TooLargeStepsAreRefusedNamingBothNumbers) {
  const double tr = 5.33e-4;
  try {
    check_time_step(2.4e-4, tr, 1.0, "dem.time_step_fraction");  // 0.45 T_R
    FAIL() << "expected InputError";
  } catch (const InputError& e) {
    const std::string m = e.what();
    EXPECT_NE(m.find("dem.time_step_fraction"), std::string::npos) << m;
    EXPECT_NE(m.find("0.00024 s"), std::string::npos) << m;  // the step
    EXPECT_NE(m.find("0.000533"), std::string::npos) << m;   // T_R
  }
  EXPECT_NO_THROW(check_time_step(0.4 * tr, tr, 1.0));
  // fewer than 5 steps per contact
  EXPECT_THROW(check_time_step(1e-4, tr, 4.9e-4), InputError);
  EXPECT_NO_THROW(check_time_step(1e-4, tr, 5.1e-4));
  EXPECT_THROW(check_time_step(0.0, tr, 1.0), InputError);
}

}  // namespace
}  // namespace auger::dem
