#include "dem/clump.hpp"

#include <Eigen/Eigenvalues>
#include <cmath>

#include "core/error.hpp"

namespace auger::dem {
namespace {

bool spheres_overlap(const ClumpTemplate& t) {
  for (std::size_t a = 0; a < t.centres.size(); ++a)
    for (std::size_t b = a + 1; b < t.centres.size(); ++b)
      if ((t.centres[a] - t.centres[b]).norm() < t.radii[a] + t.radii[b]) return true;
  return false;
}

}  // namespace

ClumpMassProperties clump_mass_properties(const ClumpTemplate& t, int cells_per_axis) {
  if (t.centres.empty() || t.centres.size() != t.radii.size())
    throw InputError("clump template '" + t.name +
                     "': needs as many radii as centres (at least one)");
  ClumpMassProperties p;
  Eigen::Matrix3d second = Eigen::Matrix3d::Zero();  // ∫ r rᵀ dV about the template origin
  Vector3 first = Vector3::Zero();                   // ∫ r dV
  double volume = 0;
  if (!spheres_overlap(t)) {
    // Exact: a sphere of radius a at c has V = 4/3 π a³, ∫ r rᵀ = V (c cᵀ + a²/5 I).
    for (std::size_t s = 0; s < t.centres.size(); ++s) {
      const double a = t.radii[s];
      const double vs = sphere_volume_m3(a);
      volume += vs;
      first += vs * t.centres[s];
      second += vs * (t.centres[s] * t.centres[s].transpose() +
                      a * a / 5.0 * Eigen::Matrix3d::Identity());
    }
  } else {
    Vector3 lo = Vector3::Constant(1e300), hi = Vector3::Constant(-1e300);
    for (std::size_t s = 0; s < t.centres.size(); ++s) {
      lo = lo.cwiseMin(t.centres[s] - Vector3::Constant(t.radii[s]));
      hi = hi.cwiseMax(t.centres[s] + Vector3::Constant(t.radii[s]));
    }
    const Vector3 h = (hi - lo) / cells_per_axis;
    const double dv = h.x() * h.y() * h.z();
    for (int a = 0; a < cells_per_axis; ++a) {
      for (int b = 0; b < cells_per_axis; ++b) {
        for (int c = 0; c < cells_per_axis; ++c) {
          const Vector3 r = lo + Vector3((a + 0.5) * h.x(), (b + 0.5) * h.y(), (c + 0.5) * h.z());
          bool inside = false;
          for (std::size_t s = 0; s < t.centres.size() && !inside; ++s)
            inside = (r - t.centres[s]).squaredNorm() <= t.radii[s] * t.radii[s];
          if (!inside) continue;
          volume += dv;
          first += dv * r;
          second += dv * (r * r.transpose());
        }
      }
    }
  }
  p.volume_m3 = volume;
  p.com = first / volume;
  // Inertia about the COM: I = ∫ (|r|² 1 − r rᵀ) dV with r measured from the COM.
  const Eigen::Matrix3d central = second - volume * p.com * p.com.transpose();
  const Eigen::Matrix3d inertia = central.trace() * Eigen::Matrix3d::Identity() - central;
  Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> eig(inertia);
  p.principal_inertia = eig.eigenvalues();
  p.axes = eig.eigenvectors();
  if (p.axes.determinant() < 0) p.axes.col(2) *= -1.0;  // keep a right-handed body frame
  for (const auto& c : t.centres) p.body_offsets.push_back(p.axes.transpose() * (c - p.com));
  return p;
}

std::vector<ClumpTemplate> seed_paper_templates(double radius_m) {
  const double e = radius_m;  // centre spacing (edge)
  std::vector<ClumpTemplate> out;
  out.push_back({"single", {Vector3::Zero()}, {radius_m}});
  out.push_back({"double", {Vector3(-e / 2, 0, 0), Vector3(e / 2, 0, 0)}, {radius_m, radius_m}});
  const double h3 = e * std::sqrt(3.0) / 2.0;
  out.push_back({"triple",
                 {Vector3(-e / 2, 0, 0), Vector3(e / 2, 0, 0), Vector3(0, h3, 0)},
                 {radius_m, radius_m, radius_m}});
  const double ht = e * std::sqrt(2.0 / 3.0);
  out.push_back(
      {"quadruple",
       {Vector3(-e / 2, 0, 0), Vector3(e / 2, 0, 0), Vector3(0, h3, 0), Vector3(0, h3 / 3.0, ht)},
       {radius_m, radius_m, radius_m, radius_m}});
  return out;
}

namespace {
/// Rotate the body by angle θ about its own principal axis k (body frame): q ← q · R_k(θ), and
/// the body components of the (fixed) world momentum the opposite way, l ← R_k(−θ) l.
/// Written out for a rotation about a coordinate axis (the terms the general quaternion product
/// and the 3 × 3 matrix would add are exact zeros). One sine and cosine, of θ/2.
template <int k>
inline void principal_rotation(Eigen::Quaterniond& q, Vector3& l_body, const Vector3& inertia,
                               double dt) {
  if (inertia[k] <= 0) return;
  const double theta = dt * l_body[k] / inertia[k];
  constexpr int a = (k + 1) % 3, b = (k + 2) % 3;  // the other two axes, cyclic
  // q · (cos θ/2, sin θ/2 e_k)
  const double half = 0.5 * theta;
  double ch, sh;
  small_angle_sincos(half, sh, ch);
  const double qw = q.w();
  const double qv[3] = {q.x(), q.y(), q.z()};
  double out[3];
  out[k] = qw * sh + qv[k] * ch;
  out[a] = qv[a] * ch + qv[b] * sh;
  out[b] = qv[b] * ch - qv[a] * sh;
  q = Eigen::Quaterniond(qw * ch - qv[k] * sh, out[0], out[1], out[2]);
  // R_k(φ) with φ = −θ: the diagonal entry on the axis is (1 − cos φ) + cos φ, as Eigen's.
  // cos φ and sin φ from the half angle's (one sincos per rotation, not two):
  // cos θ = 1 − 2 sin²(θ/2), sin(−θ) = −2 sin(θ/2) cos(θ/2).
  const double c = 1.0 - 2.0 * sh * sh, s = -2.0 * sh * ch;
  const double la = l_body[a], lb = l_body[b];
  l_body[k] = ((1.0 - c) + c) * l_body[k];
  l_body[a] = c * la - s * lb;
  l_body[b] = s * la + c * lb;
}
}  // namespace

void rotate_free(Eigen::Quaterniond& q, const Vector3& angular_momentum_world,
                 const Vector3& inertia, double dt) {
  Vector3 l_body = q.conjugate() * angular_momentum_world;
  principal_rotation<0>(q, l_body, inertia, 0.5 * dt);
  principal_rotation<1>(q, l_body, inertia, 0.5 * dt);
  principal_rotation<2>(q, l_body, inertia, dt);
  principal_rotation<1>(q, l_body, inertia, 0.5 * dt);
  principal_rotation<0>(q, l_body, inertia, 0.5 * dt);
  q.normalize();
}

}  // namespace auger::dem
