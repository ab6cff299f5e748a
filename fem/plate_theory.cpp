#include "fem/plate_theory.hpp"

#include <cmath>

namespace auger::fem {

double AnnularPlate::flexural_rigidity() const {
  return youngs_modulus_pa * thickness_m * thickness_m * thickness_m /
         (12.0 * (1.0 - poisson_ratio * poisson_ratio));
}

AnnularPlate::Constants AnnularPlate::constants() const {
  const double D = flexural_rigidity();
  const double q = pressure_pa, a = r_outer_m, b = r_inner_m, nu = poisson_ratio;
  const double c4 = -q * a * a / (8.0 * D);
  // With ρ = r/a:  w'  = q r³/(16D) + C2/r + 2 C3 r + C4 (2 r ln ρ + r)
  //                w'' = 3 q r²/(16D) − C2/r² + 2 C3 + C4 (2 ln ρ + 3)
  // M_r(a) = 0  (ln ρ = 0 at r = a):
  //   [3qa²/(16D) − C2/a² + 2C3 + 3C4] + ν [qa²/(16D) + C2/a² + 2C3 + C4] = 0
  //   → C2 (ν − 1)/a² + C3 · 2(1 + ν) = −qa²(3 + ν)/(16D) − C4 (3 + ν)
  // w'(b) = 0:
  //   C2 / b + C3 · 2b = −q b³/(16D) − C4 (2 b ln(b/a) + b)
  const double a11 = (nu - 1.0) / (a * a), a12 = 2.0 * (1.0 + nu);
  const double r1 = -q * a * a * (3.0 + nu) / (16.0 * D) - c4 * (3.0 + nu);
  const double a21 = 1.0 / b, a22 = 2.0 * b;
  const double r2 = -q * b * b * b / (16.0 * D) - c4 * (2.0 * b * std::log(b / a) + b);
  const double det = a11 * a22 - a12 * a21;
  const double c2 = (r1 * a22 - a12 * r2) / det;
  const double c3 = (a11 * r2 - a21 * r1) / det;
  // w(b) = 0: C1 = −[q b⁴/(64D) + C2 ln(b/a) + C3 b² + C4 b² ln(b/a)]
  const double lb = std::log(b / a);
  const double c1 = -(q * b * b * b * b / (64.0 * D) + c2 * lb + c3 * b * b + c4 * b * b * lb);
  return {c1, c2, c3, c4};
}

double AnnularPlate::deflection_m(double r) const {
  const auto c = constants();
  const double D = flexural_rigidity(), lr = std::log(r / r_outer_m);
  return pressure_pa * r * r * r * r / (64.0 * D) + c.c1 + c.c2 * lr + c.c3 * r * r +
         c.c4 * r * r * lr;
}

double AnnularPlate::slope(double r) const {
  const auto c = constants();
  const double D = flexural_rigidity(), lr = std::log(r / r_outer_m);
  return pressure_pa * r * r * r / (16.0 * D) + c.c2 / r + 2.0 * c.c3 * r +
         c.c4 * (2.0 * r * lr + r);
}

double AnnularPlate::radial_moment_n(double r) const {
  const auto c = constants();
  const double D = flexural_rigidity(), lr = std::log(r / r_outer_m);
  const double w2 = 3.0 * pressure_pa * r * r / (16.0 * D) - c.c2 / (r * r) + 2.0 * c.c3 +
                    c.c4 * (2.0 * lr + 3.0);
  return -D * (w2 + poisson_ratio * slope(r) / r);
}

double AnnularPlate::max_radial_stress_pa() const {
  return 6.0 * std::abs(radial_moment_n(r_inner_m)) / (thickness_m * thickness_m);
}

double Cantilever::second_moment_m4() const {
  return width_m * thickness_m * thickness_m * thickness_m / 12.0;
}

double Cantilever::bending_deflection_m() const {
  return tip_force_n * length_m * length_m * length_m /
         (3.0 * youngs_modulus_pa * second_moment_m4());
}

double Cantilever::shear_deflection_m() const {
  constexpr double kShearCorrectionRectangle = 5.0 / 6.0;  // Timoshenko κ of a rectangle
  const double shear_modulus_pa = youngs_modulus_pa / (2.0 * (1.0 + poisson_ratio));
  return tip_force_n * length_m /
         (kShearCorrectionRectangle * shear_modulus_pa * width_m * thickness_m);
}

double Cantilever::surface_stress_pa(double x) const {
  return 6.0 * tip_force_n * (length_m - x) / (width_m * thickness_m * thickness_m);
}

}  // namespace auger::fem
