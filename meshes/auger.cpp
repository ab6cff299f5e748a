// The parametric auger mesh (see auger.hpp for the frame and meshes/README.md for the defaults).
//
// Construction, all on one set of column angles a_k (a regular grid refined by the chord
// tolerance and the edge length, plus the flight's end angle and its mirror image):
//  - flight: upper and lower faces z = Z(θ) ± w(r, θ) on an (r, θ) grid, the outer band at r_o,
//    radial end faces at θ = 0 and θ = Θ; no face at the root, where it is welded to the shaft;
//  - shaft: the polygonal prism r = r_s between the tip and the top, cut along the helical band
//    the flight root occupies: each planar strip between two columns is split into regions
//    between consecutive band crossings, and each region (a convex quadrilateral with extra
//    vertices on its vertical sides) is triangulated by zipping its two side chains;
//  - top disc, and the tip (cone, fishtail or flat) on the same columns.
// All pieces are emitted as a triangle soup, welded, and refined to max_edge_m (conforming
// bisection), carrying each triangle's part tag along.
#include "meshes/auger.hpp"

#include <fmt/format.h>

#include <Eigen/Dense>
#include <algorithm>
#include <cmath>
#include <filesystem>
#include <map>
#include <numbers>

#include "core/config.hpp"
#include "core/error.hpp"

namespace auger::meshes {

namespace {
constexpr double kPi = std::numbers::pi;
constexpr double kTwoPi = 2 * std::numbers::pi;
constexpr int kMinColumnsPerTurn = 8;
// Fishtail: the V notch between the two prongs reaches this fraction of the tip length.
constexpr double kFishtailNotchFraction = 0.5;
// Simpson intervals over the flight angle for the variable-pitch flight volume (smooth integrand).
constexpr int kVolumeSimpsonIntervals = 2000;
// Angles closer than this are one column.
constexpr double kSameAngle_rad = 1e-9;
// A column closer to the flight's end angle than this fraction of the step is avoided.
constexpr double kSliverFraction = 0.1;

// ∫ sqrt(r² + c²) dr antiderivative.
double sqrt_r2_c2_integral(double r, double c) {
  const double s = std::sqrt(r * r + c * c);
  if (c == 0) return 0.5 * r * r;
  return 0.5 * (r * s + c * c * std::log(r + s));
}

struct Soup {
  TriMesh mesh;
  std::vector<int> part;
  void tri(const Eigen::Vector3d& a, const Eigen::Vector3d& b, const Eigen::Vector3d& c,
           AugerPart p) {
    const int n = static_cast<int>(mesh.vertices.size());
    mesh.vertices.push_back(a);
    mesh.vertices.push_back(b);
    mesh.vertices.push_back(c);
    mesh.triangles.push_back({n, n + 1, n + 2});
    part.push_back(p);
  }
  // Quad a-b-c-d counter-clockwise seen from outside, split along a–c.
  void quad(const Eigen::Vector3d& a, const Eigen::Vector3d& b, const Eigen::Vector3d& c,
            const Eigen::Vector3d& d, AugerPart p) {
    tri(a, b, c, p);
    tri(a, c, d, p);
  }
};

int at_least_one(double x) { return std::max(1, static_cast<int>(std::ceil(x - 1e-9))); }

class AugerBuilder {
 public:
  explicit AugerBuilder(const AugerGeometry& g) : g_(g), h_(g.helicoid()) {
    r_s_ = g.shaft_radius_m();
    r_o_ = g.outer_radius_m();
    theta_end_ = h_.theta_end();
    choose_columns();
    choose_radii();
    flight_samples();
  }

  AugerMesh build() {
    flight();
    shaft();
    top_disc();
    tip();
    AugerMesh out;
    out.mesh = std::move(soup_.mesh);
    out.mesh.name = "auger";
    const double size = shaft_top_z() + r_o_;
    const auto kept = weld_tracked(out.mesh, 1e-9 * size);
    std::vector<int> part(kept.size());
    for (std::size_t t = 0; t < kept.size(); ++t) part[t] = soup_.part[kept[t]];
    const auto parent = refine_tracked(out.mesh, g_.max_edge_m);
    out.part.resize(parent.size());
    for (std::size_t t = 0; t < parent.size(); ++t) out.part[t] = part[parent[t]];
    return out;
  }

 private:
  // ---- discretisation
  void choose_columns() {
    // Sagitta of a chord over angle Δ at radius r_o: r_o (1 − cos(Δ/2)) ≤ chord tolerance.
    double dtheta = 2 * std::acos(std::max(-1.0, 1 - g_.chord_tolerance_m / r_o_));
    // Arc length of the outer helix per column ≤ max edge.
    const double c_max = std::max(h_.dz_dtheta(0), h_.dz_dtheta(theta_end_));
    dtheta = std::min(dtheta, g_.max_edge_m / std::sqrt(r_o_ * r_o_ + c_max * c_max));
    // Chord error of the quadratic lead Z(θ) (variable pitch): Δ² |Z''| / 8 ≤ tolerance.
    const double z2 = std::abs(h_.dz_dtheta(theta_end_) - h_.dz_dtheta(0)) / theta_end_;
    if (z2 > 0) dtheta = std::min(dtheta, std::sqrt(8 * g_.chord_tolerance_m / z2));
    // A grid 2πj/n is symmetric under θ → −θ for any n (the fishtail needs mirror columns).
    const int n0 = std::max(kMinColumnsPerTurn, at_least_one(kTwoPi / dtheta));
    int n = n0;
    // The end angle a_end and its mirror −a_end join the grid. Columns beside them would leave
    // sliver strips. Column 0 (the flight start) cannot move, and −a_end comes close to a_end
    // when a_end is near π: in those two cases an end angle within the chord tolerance (the end
    // face moves by r_o·gap ≤ tolerance) is moved onto 0 or π. Otherwise take the first of a few
    // finer counts for which a_end is on a column or a tenth of a step clear of them.
    auto snap_if_close = [&](double target_rad) {
      const double a = std::fmod(theta_end_, kTwoPi), d = std::abs(a - target_rad);
      if (d < kSameAngle_rad || d >= kSliverFraction * kTwoPi / n0 ||
          d * r_o_ > g_.chord_tolerance_m)
        return false;
      theta_end_ += target_rad - a;
      return true;
    };
    if (snap_if_close(0.0) || snap_if_close(kTwoPi)) {
    } else if (snap_if_close(kPi)) {
      n = n0 + n0 % 2;  // π must be a column
    } else {
      auto gap_of = [&](int count) {
        const double step = kTwoPi / count, off = std::fmod(std::fmod(theta_end_, kTwoPi), step);
        return std::min(off, step - off);
      };
      constexpr int kCountsTried = 8;
      for (int m = n0; m <= n0 + kCountsTried; ++m)
        if (const double gap = gap_of(m);
            gap < kSameAngle_rad || gap >= kSliverFraction * kTwoPi / m) {
          n = m;
          break;
        }
    }
    h_.turns = theta_end_ / kTwoPi;
    const double a_end = std::fmod(theta_end_, kTwoPi);
    for (int j = 0; j < n; ++j) columns_.push_back(kTwoPi * j / n);
    for (double a : {a_end, std::fmod(kTwoPi - a_end, kTwoPi)}) columns_.push_back(a);
    std::sort(columns_.begin(), columns_.end());
    std::vector<double> unique;
    for (double a : columns_)
      if (unique.empty() || a - unique.back() > kSameAngle_rad) unique.push_back(a);
    if (unique.size() > 1 && kTwoPi - unique.back() < kSameAngle_rad) unique.pop_back();
    columns_ = unique;
  }

  void choose_radii() {
    // Cells of at most h × h with h = max_edge/√2; and the chord error of w(r) across a radial
    // step, Δr² |w''| / 8, within the tolerance (w'' is largest at the root).
    const double h = g_.max_edge_m / std::numbers::sqrt2;
    int n = at_least_one((r_o_ - r_s_) / h);
    const double c = std::max(h_.dz_dtheta(0), h_.dz_dtheta(theta_end_));
    const double r = r_s_, q = std::sqrt(1 + c * c / (r * r));
    const double w2 =
        0.5 * g_.blade_thickness_m *
        (3 * c * c / (r * r * r * r * q) - std::pow(c, 4) / (std::pow(r, 6) * q * q * q));
    if (w2 > 0)
      n = std::max(n, at_least_one((r_o_ - r_s_) / std::sqrt(8 * g_.chord_tolerance_m / w2)));
    for (int i = 0; i <= n; ++i) radii_.push_back(r_s_ + (r_o_ - r_s_) * i / n);
    radii_.back() = r_o_;
  }

  struct Sample {
    double theta;  // unwrapped flight angle
    int column;
  };

  void flight_samples() {
    const int turns = static_cast<int>(std::floor(theta_end_ / kTwoPi)) + 1;
    for (int m = 0; m <= turns; ++m)
      for (int k = 0; k < static_cast<int>(columns_.size()); ++k) {
        double theta = columns_[k] + kTwoPi * m;
        if (std::abs(theta - theta_end_) < 1e-7) theta = theta_end_;
        if (theta <= theta_end_) samples_.push_back({theta, k});
      }
  }

  // ---- points (computed one way only, so that coincident vertices are bit-identical or nearly)
  Eigen::Vector3d at(int column, double r, double z) const {
    return {r * std::cos(columns_[column]), r * std::sin(columns_[column]), z};
  }
  // The builder's own helicoid (its turns may be snapped onto a column): w(r, θ) of auger.hpp.
  double w(double r, double theta) const {
    const double c = h_.dz_dtheta(theta);
    return 0.5 * g_.blade_thickness_m * std::sqrt(1 + c * c / (r * r));
  }
  double shaft_top_z() const {
    return h_.z_mid(theta_end_) + w(r_s_, theta_end_) + g_.shaft_extension_m;
  }
  Eigen::Vector3d flight_point(const Sample& s, double r, int side) const {
    return at(s.column, r, h_.z_mid(s.theta) + side * w(r, s.theta));
  }
  int next_column(int k) const { return (k + 1) % static_cast<int>(columns_.size()); }

  // ---- pieces
  void flight() {
    const int nr = static_cast<int>(radii_.size()) - 1;
    for (std::size_t i = 0; i + 1 < samples_.size(); ++i) {
      const Sample &a = samples_[i], &b = samples_[i + 1];
      for (int j = 0; j < nr; ++j) {
        const double r0 = radii_[j], r1 = radii_[j + 1];
        // Upper face: (r, θ) counter-clockwise gives ∂r × ∂θ, which points up.
        soup_.quad(flight_point(a, r0, +1), flight_point(a, r1, +1), flight_point(b, r1, +1),
                   flight_point(b, r0, +1), kFlight);
        soup_.quad(flight_point(a, r0, -1), flight_point(b, r0, -1), flight_point(b, r1, -1),
                   flight_point(a, r1, -1), kFlight);
      }
      // Outer band at r_o: (θ, z) order gives e_θ × e_z = e_r, outward.
      soup_.quad(flight_point(a, r_o_, -1), flight_point(b, r_o_, -1), flight_point(b, r_o_, +1),
                 flight_point(a, r_o_, +1), kFlight);
    }
    // End faces: (r, z) order gives e_r × e_z = −e_θ, outward at the start.
    const Sample &s0 = samples_.front(), &s1 = samples_.back();
    for (int j = 0; j < nr; ++j) {
      const double r0 = radii_[j], r1 = radii_[j + 1];
      soup_.quad(flight_point(s0, r0, -1), flight_point(s0, r1, -1), flight_point(s0, r1, +1),
                 flight_point(s0, r0, +1), kFlight);
      soup_.quad(flight_point(s1, r0, -1), flight_point(s1, r0, +1), flight_point(s1, r1, +1),
                 flight_point(s1, r1, -1), kFlight);
    }
  }

  double vertical_step() const {
    // Strip width is the chord of the widest column gap at r_s; keep the diagonal ≤ max edge.
    double gap = 0;
    for (std::size_t k = 0; k < columns_.size(); ++k) {
      const double next = k + 1 < columns_.size() ? columns_[k + 1] : columns_[0] + kTwoPi;
      gap = std::max(gap, next - columns_[k]);
    }
    const double chord = 2 * r_s_ * std::sin(gap / 2);
    const double e = g_.max_edge_m;
    return e > chord * 1.1 ? std::sqrt(e * e - chord * chord) : e / std::numbers::sqrt2;
  }

  void shaft() {
    const int nc = static_cast<int>(columns_.size());
    const double z_bot = g_.tip_length_m, z_top = shaft_top_z();
    const double dz = vertical_step();
    // Per column: sorted heights; band intervals [z−, z+] are not subdivided (their edge is the
    // flight root or an end face's root edge).
    std::vector<std::vector<double>> zs(nc);
    std::vector<std::vector<std::pair<double, double>>> bands_at(nc);
    for (const Sample& s : samples_) {
      bands_at[s.column].push_back(
          {h_.z_mid(s.theta) - w(r_s_, s.theta), h_.z_mid(s.theta) + w(r_s_, s.theta)});
    }
    for (int k = 0; k < nc; ++k) {
      auto& b = bands_at[k];
      std::sort(b.begin(), b.end());
      std::vector<double> breaks{z_bot};
      for (auto [lo, hi] : b) {
        breaks.push_back(lo);
        breaks.push_back(hi);
      }
      breaks.push_back(z_top);
      // breaks alternate: gap, band, gap, band, ..., gap
      for (std::size_t i = 0; i + 1 < breaks.size(); ++i) {
        zs[k].push_back(breaks[i]);
        if (i % 2 == 0) {  // a shaft gap: subdivide
          const int n = at_least_one((breaks[i + 1] - breaks[i]) / dz);
          for (int q = 1; q < n; ++q)
            zs[k].push_back(breaks[i] + (breaks[i + 1] - breaks[i]) * q / n);
        }
      }
      zs[k].push_back(z_top);
    }
    // Bands crossing strip k → k+1: consecutive flight samples.
    std::vector<std::vector<std::array<double, 4>>> crossing(nc);  // zL−, zL+, zR−, zR+
    for (std::size_t i = 0; i + 1 < samples_.size(); ++i) {
      const Sample &a = samples_[i], &b = samples_[i + 1];
      crossing[a.column].push_back(
          {h_.z_mid(a.theta) - w(r_s_, a.theta), h_.z_mid(a.theta) + w(r_s_, a.theta),
           h_.z_mid(b.theta) - w(r_s_, b.theta), h_.z_mid(b.theta) + w(r_s_, b.theta)});
    }
    for (int k = 0; k < nc; ++k) {
      const int kr = next_column(k);
      auto& bands = crossing[k];
      std::sort(bands.begin(), bands.end());
      double lo_l = z_bot, lo_r = z_bot;
      for (std::size_t b = 0; b <= bands.size(); ++b) {
        const double hi_l = b < bands.size() ? bands[b][0] : z_top;
        const double hi_r = b < bands.size() ? bands[b][2] : z_top;
        zip_region(k, kr, lo_l, hi_l, lo_r, hi_r, zs, kShaft, r_s_);
        if (b < bands.size()) {
          lo_l = bands[b][1];
          lo_r = bands[b][3];
        }
      }
    }
    shaft_columns_ = zs;
  }

  // Triangulate the convex region between column kl (heights [lo_l, hi_l]) and kr
  // ([lo_r, hi_r]) by zipping its two side chains, lower next vertex first.
  void zip_region(int kl, int kr, double lo_l, double hi_l, double lo_r, double hi_r,
                  const std::vector<std::vector<double>>& zs, AugerPart p, double r) {
    auto chain = [&](int k, double lo, double hi) {
      std::vector<double> c;
      for (double z : zs[k])
        if (z >= lo && z <= hi) c.push_back(z);
      return c;
    };
    const std::vector<double> L = chain(kl, lo_l, hi_l), R = chain(kr, lo_r, hi_r);
    std::size_t i = 0, j = 0;
    while (i + 1 < L.size() || j + 1 < R.size()) {
      const bool advance_left = j + 1 >= R.size() || (i + 1 < L.size() && L[i + 1] <= R[j + 1]);
      if (advance_left) {
        soup_.tri(at(kl, r, L[i]), at(kr, r, R[j]), at(kl, r, L[i + 1]), p);
        ++i;
      } else {
        soup_.tri(at(kl, r, L[i]), at(kr, r, R[j]), at(kr, r, R[j + 1]), p);
        ++j;
      }
    }
  }

  // Closing disc at height z over the ring of radius r_s; `up` chooses the normal ±z.
  void disc(double z, bool up, AugerPart p) {
    const int nc = static_cast<int>(columns_.size());
    const int rings = at_least_one(r_s_ / (g_.max_edge_m / std::numbers::sqrt2));
    const Eigen::Vector3d centre(0, 0, z);
    for (int q = 0; q < rings; ++q) {
      const double ri = r_s_ * q / rings, ro = r_s_ * (q + 1) / rings;
      for (int k = 0; k < nc; ++k) {
        const int kn = next_column(k);
        // Counter-clockwise seen from +z: inner k → outer k → outer k+1 → inner k+1.
        if (q == 0) {
          if (up)
            soup_.tri(centre, at(k, ro, z), at(kn, ro, z), p);
          else
            soup_.tri(centre, at(kn, ro, z), at(k, ro, z), p);
        } else if (up) {
          soup_.quad(at(k, ri, z), at(k, ro, z), at(kn, ro, z), at(kn, ri, z), p);
        } else {
          soup_.quad(at(k, ri, z), at(kn, ri, z), at(kn, ro, z), at(k, ro, z), p);
        }
      }
    }
  }

  void top_disc() { disc(shaft_top_z(), true, kShaft); }

  // A surface of revolution-like tip on the columns: point(k, s) for s ∈ [0, 1] (s = 1 the ring
  // at the shaft's bottom), oriented like the shaft (column, then up).
  template <class Point>
  void tip_sheet(int rows, Point point) {
    const int nc = static_cast<int>(columns_.size());
    for (int q = 0; q < rows; ++q) {
      const double s0 = double(q) / rows, s1 = double(q + 1) / rows;
      for (int k = 0; k < nc; ++k) {
        const int kn = next_column(k);
        soup_.quad(point(k, s0), point(kn, s0), point(kn, s1), point(k, s1), kTip);
      }
    }
  }

  void tip() {
    const double L = g_.tip_length_m;
    const double dz = vertical_step();
    switch (g_.tip) {
      case TipShape::kCone: {
        // Cone from the apex (0, 0, 0) to the ring r_s at z = L; rows along the slant.
        const int rows = at_least_one(std::hypot(L, r_s_) / dz);
        const int nc = static_cast<int>(columns_.size());
        const Eigen::Vector3d apex(0, 0, 0);
        for (int k = 0; k < nc; ++k)
          soup_.tri(apex, at(next_column(k), r_s_ / rows, L / rows), at(k, r_s_ / rows, L / rows),
                    kTip);
        for (int q = 1; q < rows; ++q) {
          const double s0 = double(q) / rows, s1 = double(q + 1) / rows;
          for (int k = 0; k < nc; ++k) {
            const int kn = next_column(k);
            soup_.quad(at(k, r_s_ * s0, L * s0), at(kn, r_s_ * s0, L * s0),
                       at(kn, r_s_ * s1, L * s1), at(k, r_s_ * s1, L * s1), kTip);
          }
        }
        break;
      }
      case TipShape::kFishtail: {
        // A flattened, V-notched bit: at s = 0 the section collapses onto the x axis, whose
        // height zb(x) is the notch profile (prongs at x = ±r_s, z = 0; notch at x = 0).
        const double notch = kFishtailNotchFraction * L;
        auto zb = [&](double x) { return notch * (1 - std::abs(x) / r_s_); };
        const int rows = at_least_one(L / dz);
        tip_sheet(rows, [&](int k, double s) {
          const double x = r_s_ * std::cos(columns_[k]);
          const double y = r_s_ * std::sin(columns_[k]) * s;
          return Eigen::Vector3d(x, y, zb(x) + s * (L - zb(x)));
        });
        break;
      }
      case TipShape::kFlat: {
        const int rows = at_least_one(L / dz);
        tip_sheet(rows, [&](int k, double s) { return at(k, r_s_, s * L); });
        disc(0.0, false, kTip);
        break;
      }
    }
  }

  const AugerGeometry& g_;
  HelicoidParam h_;
  double r_s_, r_o_, theta_end_;
  std::vector<double> columns_, radii_;
  std::vector<Sample> samples_;
  std::vector<std::vector<double>> shaft_columns_;
  Soup soup_;
};

[[noreturn]] void fail_with(const Config& cfg, const std::string& key, const std::string& what) {
  cfg.fail(key, what);
}
}  // namespace

const char* to_string(TipShape tip) {
  switch (tip) {
    case TipShape::kCone:
      return "cone";
    case TipShape::kFishtail:
      return "fishtail";
    case TipShape::kFlat:
      return "flat";
  }
  return "?";
}

HelicoidParam AugerGeometry::helicoid() const {
  HelicoidParam h;
  h.r_inner_m = shaft_radius_m();
  h.r_outer_m = outer_radius_m();
  h.pitch_m = pitch_m;
  h.pitch_end_m = pitch_end_m;
  h.thickness_m = blade_thickness_m;
  h.turns = turns;
  // The flight's lowest point (its root at θ = 0) one blade thickness above the tip.
  const double c0 = pitch_m / kTwoPi;
  const double w0 =
      0.5 * blade_thickness_m * std::sqrt(1 + c0 * c0 / (shaft_radius_m() * shaft_radius_m()));
  h.z_start_m = tip_length_m + blade_thickness_m + w0;
  return h;
}

double AugerGeometry::half_axial_thickness_m(double r, double theta) const {
  const double c = helicoid().dz_dtheta(theta);
  return 0.5 * blade_thickness_m * std::sqrt(1 + c * c / (r * r));
}

double AugerGeometry::flight_top_z_m() const {
  const HelicoidParam h = helicoid();
  return h.z_mid(h.theta_end()) + half_axial_thickness_m(shaft_radius_m(), h.theta_end());
}

double AugerGeometry::flight_volume_m3() const {
  // V = ∫∫ 2 w(r, θ) r dr dθ = t ∫ dθ ∫ sqrt(r² + Z'(θ)²) dr (Cavalieri along z per (r, θ)).
  const HelicoidParam h = helicoid();
  const double r0 = shaft_radius_m(), r1 = outer_radius_m();
  auto f = [&](double theta) {
    const double c = h.dz_dtheta(theta);
    return sqrt_r2_c2_integral(r1, c) - sqrt_r2_c2_integral(r0, c);
  };
  const int n = kVolumeSimpsonIntervals;
  const double a = 0, b = h.theta_end(), step = (b - a) / n;
  double sum = f(a) + f(b);
  for (int i = 1; i < n; ++i) sum += (i % 2 ? 4 : 2) * f(a + i * step);
  return blade_thickness_m * sum * step / 3;
}

double AugerGeometry::exact_volume_m3() const {
  const double r = shaft_radius_m(), L = tip_length_m;
  const double shaft = kPi * r * r * (shaft_top_z_m() - L);
  double tip_volume = 0;
  switch (tip) {
    case TipShape::kCone:
      tip_volume = kPi * r * r * L / 3;
      break;
    case TipShape::kFlat:
      tip_volume = kPi * r * r * L;
      break;
    case TipShape::kFishtail: {
      // ∫ sqrt(r² − x²) (L − zb(x)) dx over [−r, r] with zb = D (1 − |x|/r):
      // = L π r²/2 − D (π r²/2 − 2 r²/3).
      const double D = kFishtailNotchFraction * L;
      tip_volume = L * kPi * r * r / 2 - D * (kPi * r * r / 2 - 2 * r * r / 3);
      break;
    }
  }
  return shaft + flight_volume_m3() + tip_volume;
}

TriMesh AugerMesh::part_mesh(AugerPart p) const {
  TriMesh m;
  m.name = mesh.name;
  m.vertices = mesh.vertices;
  for (std::size_t t = 0; t < mesh.size(); ++t)
    if (part[t] == p) m.triangles.push_back(mesh.triangles[t]);
  return m;
}

AugerGeometry read_auger(const Config& cfg) {
  AugerGeometry g;
  constexpr double kMaxSize_m = 2.0;  // beyond any hand-held or tractor auger
  g.outer_diameter_m = cfg.number("auger.outer_diameter_m", 1e-3, kMaxSize_m);
  g.shaft_diameter_m = cfg.number("auger.shaft_diameter_m", 1e-4, kMaxSize_m);
  if (!(g.shaft_diameter_m < g.outer_diameter_m))
    fail_with(cfg, "auger.shaft_diameter_m",
              fmt::format("less than auger.outer_diameter_m = {}", g.outer_diameter_m));
  g.pitch_m = cfg.number("auger.pitch_m", 1e-4, kMaxSize_m);
  g.pitch_end_m = cfg.number("auger.pitch_end_m", 0.0, kMaxSize_m);
  if (g.pitch_end_m > 0 && g.pitch_end_m < 1e-4)
    fail_with(cfg, "auger.pitch_end_m", "0 (constant pitch) or at least 1e-4 m");
  g.blade_thickness_m = cfg.number("auger.blade_thickness_m", 1e-5, kMaxSize_m);
  if (!(g.blade_thickness_m < g.outer_radius_m() - g.shaft_radius_m()))
    fail_with(cfg, "auger.blade_thickness_m",
              fmt::format("a thickness below the blade width {} m",
                          g.outer_radius_m() - g.shaft_radius_m()));
  g.turns = cfg.number("auger.turns", 0.1, 100.0);
  const std::string tip = cfg.choice("auger.tip", {"cone", "fishtail", "flat"});
  g.tip = tip == "cone"       ? TipShape::kCone
          : tip == "fishtail" ? TipShape::kFishtail
                              : TipShape::kFlat;
  g.tip_length_m = cfg.number("auger.tip_length_m", 1e-4, kMaxSize_m);
  g.chord_tolerance_m = cfg.number("auger.chord_tolerance_m", 1e-6, 0.1 * g.outer_diameter_m);
  g.max_edge_m = cfg.number("auger.max_edge_m", 1e-4, kMaxSize_m);
  g.shaft_extension_m = cfg.number("auger.shaft_extension_m", 1e-4, kMaxSize_m);
  // Successive turns must leave shaft between them: the axial root thickness 2 w(r_s, θ) stays
  // below the rise of one turn, Z(θ + 2π) − Z(θ), wherever a next turn exists.
  const HelicoidParam h = g.helicoid();
  constexpr int kChecks = 64;
  for (int i = 0; i <= kChecks; ++i) {
    const double theta = (h.theta_end() - kTwoPi) * i / kChecks;
    if (theta < 0) break;
    const double rise = h.z_mid(theta + kTwoPi) - h.z_mid(theta);
    const double root = g.half_axial_thickness_m(g.shaft_radius_m(), theta) +
                        g.half_axial_thickness_m(g.shaft_radius_m(), theta + kTwoPi);
    if (!(root < rise))
      fail_with(
          cfg, "auger.blade_thickness_m",
          fmt::format("a blade thin enough for the pitch: at the root the flight is {:.4g} m thick "
                      "along the axis, but a turn rises only {:.4g} m",
                      root, rise));
  }
  g.stl.file = cfg.string("auger.stl_file");
  if (!g.stl.file.empty()) {
    g.stl.scale = cfg.positive("auger.stl_scale");
    g.stl.origin = cfg.origin("auger.stl_file");
    g.stl.path = g.stl.file;
    if (g.stl.path.is_relative()) {
      const std::filesystem::path origin(g.stl.origin);
      std::error_code ec;
      if (std::filesystem::is_regular_file(origin, ec))
        g.stl.path = origin.parent_path() / g.stl.path;
    }
  }
  return g;
}

AugerMesh make_auger(const AugerGeometry& g) { return AugerBuilder(g).build(); }

TriMesh make_auger_mesh(const AugerGeometry& g) { return make_auger(g).mesh; }

AugerMesh load_auger_parts(const AugerGeometry& g) {
  if (g.stl.file.empty()) return make_auger(g);
  if (!std::filesystem::is_regular_file(g.stl.path))
    throw InputError(
        fmt::format("{}: auger.stl_file = \"{}\": expected an existing STL file (looked for {})",
                    g.stl.origin, g.stl.file, g.stl.path.string()));
  AugerMesh out;
  out.mesh = read_stl(g.stl.path, g.stl.scale);
  out.part.assign(out.mesh.size(), kFlight);
  return out;
}

AugerMesh load_auger_parts(const Config& cfg) { return load_auger_parts(read_auger(cfg)); }

TriMesh load_auger(const Config& cfg) { return load_auger_parts(cfg).mesh; }

}  // namespace auger::meshes
