#pragma once
// What the bond tests share (test_bond_engine.cpp, test_bond_healing.cpp): a stiff, strong bond
// material for pairs of 2 mm spheres and engine settings without gravity.
#include "dem/bond.hpp"
#include "dem/simulation.hpp"

namespace auger::dem::test_support {

inline constexpr double kBondTestRadius = 0.002;

/// Bonds as stiff as the contacts of a G = 100 MPa soil, λ̄ = 0.5, σ̄c 1 MPa, τ̄c 1.5 MPa, elastic.
inline BondParameters stiff_bond_params() {
  BondParameters p;
  p.normal_stiffness_pa_m = 5.0e10;
  p.shear_stiffness_pa_m = 2.0e10;
  p.radius_multiplier = 0.5;
  p.tensile_strength_pa = 1.0e6;
  p.shear_strength_pa = 1.5e6;
  return p;
}

/// Step dt, no gravity, a skin of 0.2 R for 2 mm spheres.
inline SimulationSettings no_gravity(double dt) {
  SimulationSettings s;
  s.time_step_s = dt;
  s.gravity_m_s2 = Vector3::Zero();
  s.skin_m = 0.2 * kBondTestRadius;
  return s;
}

}  // namespace auger::dem::test_support
