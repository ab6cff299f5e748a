#pragma once
// `auger verify` cases of the DEM (PHYSICS.md): the contact-law cases (dem/verification_laws)
// plus the closed-form cases that run through the engine itself.
#include "core/verify.hpp"

namespace auger::dem {

/// Engine cases: sphere–wall and sphere–sphere impacts through Simulation (Hertz duration and
/// restitution within 1 %), a free clump over 10⁵ steps (angular momentum and kinetic energy
/// within 1e-6), a sphere sliding over a flat mesh of many triangles against one plane, the
/// neighbour list against brute force; then contact_law_verification(). A few seconds.
VerifyCases verification_cases(int threads);

}  // namespace auger::dem
