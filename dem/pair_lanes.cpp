// The contact law over structure-of-arrays lanes (dem/pair_lanes.hpp). Each pass is a loop the
// compiler vectorises (`omp simd`); branches of the scalar law are computed on both sides and
// selected, so a lane does exactly the scalar law's operations. Built with -fno-math-errno and
// -fno-trapping-math (dem/CMakeLists.txt): sqrt becomes the vector instruction and the unused
// side of a select may divide by zero unseen; neither changes a result. No -ffast-math, no FMA
// (the AVX2 clone enables AVX2 only), so the rounding is the scalar law's.
#include "dem/pair_lanes.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>

#include "dem/clump.hpp"
#include "dem/contact.hpp"
#include "dem/contact_jkr.hpp"

namespace auger::dem {

namespace {

#define AUGER_LANE(name) double* __restrict name = b[k##name]

/// A history vector h (ξ or θ_r) rotated into the tangent plane of n keeping its length, then
/// the increment added: MindlinTangential's and the sds law's first step, as selects (h = 0 is
/// left alone, as is a projection of length 0).
[[gnu::always_inline]] inline void rotate_and_integrate(double hx, double hy, double hz, double nx,
                                                        double ny, double nz, double ix, double iy,
                                                        double iz, double& ox, double& oy,
                                                        double& oz) {
  const double len2 = hx * hx + hy * hy + hz * hz;
  const double hn = hx * nx + hy * ny + hz * nz;
  const double px = hx - hn * nx, py = hy - hn * ny, pz = hz - hn * nz;
  const double new2 = px * px + py * py + pz * pz;
  const double sc = std::sqrt(len2 / new2);
  const bool keep = new2 > 0;
  const double qx = keep ? px * sc : px, qy = keep ? py * sc : py, qz = keep ? pz * sc : pz;
  const bool rot = len2 > 0;
  ox = (rot ? qx : hx) + ix;
  oy = (rot ? qy : hy) + iy;
  oz = (rot ? qz : hz) + iz;
}

/// Geometry and relative velocity of every entry (the pair loop's ContactGeometry).
[[gnu::always_inline]] inline void lanes_geometry(ContactLanes& b, int n) {
  AUGER_LANE(Dx);
  AUGER_LANE(Dy);
  AUGER_LANE(Dz);
  AUGER_LANE(R2);
  AUGER_LANE(Ri);
  AUGER_LANE(Rj);
  AUGER_LANE(Mi);
  AUGER_LANE(Mj);
  AUGER_LANE(Vix);
  AUGER_LANE(Viy);
  AUGER_LANE(Viz);
  AUGER_LANE(Vjx);
  AUGER_LANE(Vjy);
  AUGER_LANE(Vjz);
  AUGER_LANE(Wix);
  AUGER_LANE(Wiy);
  AUGER_LANE(Wiz);
  AUGER_LANE(Wjx);
  AUGER_LANE(Wjy);
  AUGER_LANE(Wjz);
  AUGER_LANE(Nx);
  AUGER_LANE(Ny);
  AUGER_LANE(Nz);
  AUGER_LANE(Ov);
  AUGER_LANE(Rs);
  AUGER_LANE(InvR);
  AUGER_LANE(Ms);
  AUGER_LANE(Li);
  AUGER_LANE(Lj);
  AUGER_LANE(Vrx);
  AUGER_LANE(Vry);
  AUGER_LANE(Vrz);
#pragma omp simd
  for (int e = 0; e < n; ++e) {
    const double dist = std::sqrt(R2[e]);
    const double inv = 1.0 / dist;
    const double nx = Dx[e] * inv, ny = Dy[e] * inv, nz = Dz[e] * inv;
    const double ri = Ri[e], rj = Rj[e];
    const double rsum = ri + rj;
    const double ov = rsum - dist;
    const double rs = ri * rj / rsum;
    const double li = ri - 0.5 * ov, lj = rj - 0.5 * ov;
    const double aix = -li * nx, aiy = -li * ny, aiz = -li * nz;
    const double ajx = lj * nx, ajy = lj * ny, ajz = lj * nz;
    const double wix = Wix[e], wiy = Wiy[e], wiz = Wiz[e];
    const double wjx = Wjx[e], wjy = Wjy[e], wjz = Wjz[e];
    Vrx[e] = (Vix[e] + (wiy * aiz - wiz * aiy)) - (Vjx[e] + (wjy * ajz - wjz * ajy));
    Vry[e] = (Viy[e] + (wiz * aix - wix * aiz)) - (Vjy[e] + (wjz * ajx - wjx * ajz));
    Vrz[e] = (Viz[e] + (wix * aiy - wiy * aix)) - (Vjz[e] + (wjx * ajy - wjy * ajx));
    Nx[e] = nx;
    Ny[e] = ny;
    Nz[e] = nz;
    Ov[e] = ov;
    Rs[e] = rs;
    InvR[e] = 1.0 / rs;
    Ms[e] = Mi[e] * Mj[e] / (Mi[e] + Mj[e]);
    Li[e] = li;
    Lj[e] = lj;
  }
}

/// JkrNormal: the touching state, the break test and the contact radius by the Newton steps of
/// jkr_contact_radius_from_c (a lane that needs the cube-root start does it in scalar first; one
/// that meets the turning-point branch is redone by the scalar solver).
[[gnu::always_inline]] inline void lanes_jkr_normal(ContactLanes& b, int n,
                                                    const PairConstants& pc) {
  AUGER_LANE(Ov);
  AUGER_LANE(Rs);
  AUGER_LANE(InvR);
  AUGER_LANE(Ha);
  AUGER_LANE(Ht);
  AUGER_LANE(S);
  AUGER_LANE(Done);
  AUGER_LANE(Fallback);
  AUGER_LANE(State);
  AUGER_LANE(El);
  AUGER_LANE(Limit);
  AUGER_LANE(Act);
  const double c = pc.jkr_c, kb = pc.jkr_break_cube;
  double starts = 0;
#pragma omp simd reduction(+ : starts)
  for (int e = 0; e < n; ++e) {
    const double d = Ov[e], rs = Rs[e];
    const double ha = Ha[e];
    const bool fresh = !(Ht[e] != 0.0);
    const bool approach = fresh & !(d >= 0);  // no force until the surfaces touch
    const bool broken = !fresh & (d < 0) & (d * d * d < kb * rs);  // pulled beyond δ_c
    const bool newton = !approach & !broken;
    const double cr = broken | (fresh & newton) ? 0.0 : ha;
    Ha[e] = cr;
    Ht[e] = approach | broken ? 0.0 : 1.0;
    State[e] = newton ? 0.0 : 1.0;
    const double root = std::sqrt(cr);
    const double s = cr > 0 ? root : 0.0;
    const bool start = newton & !jkr_right_of_turning(s, c, rs);
    S[e] = s;
    Done[e] = newton & !start ? 0.0 : 1.0;
    Fallback[e] = start ? 1.0 : 0.0;
    starts += start ? 1.0 : 0.0;
  }
  if (starts > 0) {
    // The solver's upper-bound start (a cube root): scalar, then the lane joins the Newton pass.
    for (int e = 0; e < n; ++e) {
      if (Fallback[e] == 0.0) continue;
      S[e] = jkr_newton_upper_start(Ov[e], c, Rs[e]);
      Fallback[e] = 0.0;
      Done[e] = 0.0;
    }
  }
  constexpr double kRelStepTolerance = 1e-8;  // as jkr_contact_radius_from_c
  constexpr int kMaxNewtonIterations = 60;
  double fallbacks = 0;
  for (int it = 0; it < kMaxNewtonIterations; ++it) {
    double left = 0;
#pragma omp simd reduction(+ : left)
    for (int e = 0; e < n; ++e) {
      const bool done = Done[e] != 0.0;
      const double fb = Fallback[e];
      const double s = S[e], d = Ov[e], ir = InvR[e];
      const double sn = jkr_newton_step(s, d, c, ir);
      const bool turn = !jkr_right_of_turning(sn, c, Rs[e]);
      const double step = std::abs(sn - s);
      const bool conv = step <= kRelStepTolerance * sn;
      S[e] = done ? s : sn;
      Fallback[e] = !done & turn ? 1.0 : fb;
      const bool now_done = done | turn | conv;
      Done[e] = now_done ? 1.0 : 0.0;
      left += now_done ? 0.0 : 1.0;
    }
    if (left == 0) break;
  }
#pragma omp simd reduction(+ : fallbacks)
  for (int e = 0; e < n; ++e) {
    S[e] = S[e] * S[e];  // a = s²
    fallbacks += Fallback[e] != 0.0 ? 1.0 : 0.0;
  }
  if (fallbacks > 0) {
    for (int e = 0; e < n; ++e)
      if (Fallback[e] != 0.0) S[e] = jkr_contact_radius_from_c(Ov[e], c, Rs[e], Ha[e]);
  }
  const double e_star = pc.e_star_pa;
  const double pulloff_per_r = 3.0 * std::numbers::pi * pc.gamma_j_m2;
#pragma omp simd
  for (int e = 0; e < n; ++e) {
    const bool active = State[e] == 0.0;
    const double a = S[e], rs = Rs[e], ha = Ha[e];
    const double el = e_star * a * (4.0 / 3.0 * a * a / rs - 4.0 * c * std::sqrt(a));
    const double pull = pulloff_per_r * rs;
    Ha[e] = active ? a : ha;
    El[e] = el;
    Limit[e] = std::abs(el + 2.0 * pull);
    Act[e] = active ? 1.0 : 0.0;
  }
}

/// HertzNormal.
[[gnu::always_inline]] inline void lanes_hertz_normal(ContactLanes& b, int n,
                                                      const PairConstants& pc) {
  AUGER_LANE(Ov);
  AUGER_LANE(Rs);
  AUGER_LANE(Ht);
  AUGER_LANE(S);
  AUGER_LANE(El);
  AUGER_LANE(Limit);
  AUGER_LANE(Act);
  const double e_star = pc.e_star_pa;
#pragma omp simd
  for (int e = 0; e < n; ++e) {
    const double d = Ov[e];
    const bool active = d > 0;
    const double a = std::sqrt(Rs[e] * d);
    const double el = 4.0 / 3.0 * e_star * a * d;
    Ht[e] = active ? 1.0 : 0.0;
    S[e] = a;
    El[e] = el;
    Limit[e] = std::abs(el + 2.0 * 0.0);
    Act[e] = active ? 1.0 : 0.0;
  }
}

/// After the Mindlin or sds vector pass: lanes flagged 2 (the spring beyond the cap, kSp..) get
/// the spring put on the limit kCap, and the history (the three fields from `hist`) with it;
/// lanes flagged 1 (spring + damper beyond it) get that sum (the three fields from `out`) put on
/// the limit. As MindlinTangential and the sds law do, in the same operations.
static_assert(kFty == kFtx + 1 && kFtz == kFtx + 2 && kHxy == kHxx + 1 && kHxz == kHxx + 2 &&
                  kTby == kTbx + 1 && kTbz == kTbx + 2 && kHry == kHrx + 1 && kHrz == kHrx + 2,
              "rescale_flagged takes the x field of three consecutive ones");
inline void rescale_flagged(ContactLanes& b, int n, int out, int hist) {
  const double *sx = b[kSpx], *sy = b[kSpy], *sz = b[kSpz], *cap = b[kCap], *flag = b[kFlag];
  double *ox = b[out], *oy = b[out + 1], *oz = b[out + 2];
  double *hx = b[hist], *hy = b[hist + 1], *hz = b[hist + 2];
  for (int e = 0; e < n; ++e) {
    if (flag[e] == 2.0) {
      const double spring2 = sx[e] * sx[e] + sy[e] * sy[e] + sz[e] * sz[e];
      const double scale = cap[e] / std::sqrt(spring2);
      ox[e] = sx[e] * scale;
      oy[e] = sy[e] * scale;
      oz[e] = sz[e] * scale;
      hx[e] = hx[e] * scale;
      hy[e] = hy[e] * scale;
      hz[e] = hz[e] * scale;
    } else if (flag[e] == 1.0) {
      const double f2 = ox[e] * ox[e] + oy[e] * oy[e] + oz[e] * oz[e];
      const double sf = cap[e] / std::sqrt(f2);
      ox[e] = ox[e] * sf;
      oy[e] = oy[e] * sf;
      oz[e] = oz[e] * sf;
    }
  }
}

/// evaluate() after the normal piece: damping, the Mindlin spring with its cap, the force and
/// the lever torques.
[[gnu::always_inline]] inline void lanes_tangential(ContactLanes& b, int n, const PairConstants& pc,
                                                    double dt) {
  AUGER_LANE(Nx);
  AUGER_LANE(Ny);
  AUGER_LANE(Nz);
  AUGER_LANE(Ms);
  AUGER_LANE(Li);
  AUGER_LANE(Lj);
  AUGER_LANE(Vrx);
  AUGER_LANE(Vry);
  AUGER_LANE(Vrz);
  AUGER_LANE(S);
  AUGER_LANE(El);
  AUGER_LANE(Limit);
  AUGER_LANE(Fn);
  AUGER_LANE(Ftx);
  AUGER_LANE(Fty);
  AUGER_LANE(Ftz);
  AUGER_LANE(Spx);
  AUGER_LANE(Spy);
  AUGER_LANE(Spz);
  AUGER_LANE(Cap);
  AUGER_LANE(Flag);
  AUGER_LANE(Act);
  AUGER_LANE(Hxx);
  AUGER_LANE(Hxy);
  AUGER_LANE(Hxz);
  AUGER_LANE(Hrx);
  AUGER_LANE(Hry);
  AUGER_LANE(Hrz);
  AUGER_LANE(Fx);
  AUGER_LANE(Fy);
  AUGER_LANE(Fz);
  AUGER_LANE(Tax);
  AUGER_LANE(Tay);
  AUGER_LANE(Taz);
  AUGER_LANE(Tbx);
  AUGER_LANE(Tby);
  AUGER_LANE(Tbz);
  AUGER_LANE(Tjx);
  AUGER_LANE(Tjy);
  AUGER_LANE(Tjz);
  const double e_star = pc.e_star_pa, g_star = pc.g_star_pa, mu_s = pc.mu_s;
  const double df = pc.damping_factor, tdr = pc.tangential_damping_ratio;
  const bool spring_only = pc.cap_spring_only;
  double flagged = 0;
#pragma omp simd reduction(+ : flagged)
  for (int e = 0; e < n; ++e) {
    const bool active = Act[e] != 0.0;
    const double nx = Nx[e], ny = Ny[e], nz = Nz[e];
    const double a = S[e], el = El[e], limit = Limit[e];
    // ContactKinematics
    const double vrx = Vrx[e], vry = Vry[e], vrz = Vrz[e];
    const double vn = vrx * nx + vry * ny + vrz * nz;
    const double vtx = vrx - vn * nx, vty = vry - vn * ny, vtz = vrz - vn * nz;
    const double c_n = df * std::sqrt(2.0 * e_star * a * Ms[e]);
    const double fn = el - c_n * vn;
    const double c_t = c_n * tdr;
    // MindlinTangential: rotate ξ into the tangent plane keeping its length, integrate.
    const double hx = Hxx[e], hy = Hxy[e], hz = Hxz[e];
    const double hrx = Hrx[e], hry = Hry[e], hrz = Hrz[e];
    double x0, x1, x2;
    rotate_and_integrate(hx, hy, hz, nx, ny, nz, vtx * dt, vty * dt, vtz * dt, x0, x1, x2);
    const double s_t = 8.0 * g_star * a;
    const double spx = -s_t * x0, spy = -s_t * x1, spz = -s_t * x2;
    const double cap = mu_s * limit;
    const double spring2 = spx * spx + spy * spy + spz * spz;
    const bool slide = spring2 > cap * cap;
    const double f0 = spx - c_t * vtx, f1 = spy - c_t * vty, f2 = spz - c_t * vtz;
    const double ff = f0 * f0 + f1 * f1 + f2 * f2;
    const bool capped = !spring_only & (ff > cap * cap);
    // The spring within the cap (most contacts): F_t = spring − c_t v_t. Sliding and capped
    // lanes are rescaled after this pass (a square root and a division each, for few lanes).
    Ftx[e] = f0;
    Fty[e] = f1;
    Ftz[e] = f2;
    Spx[e] = spx;
    Spy[e] = spy;
    Spz[e] = spz;
    Cap[e] = cap;
    Fn[e] = fn;
    Flag[e] = active ? (slide ? 2.0 : (capped ? 1.0 : 0.0)) : 0.0;
    flagged += active & (slide | capped) ? 1.0 : 0.0;
    Hxx[e] = active ? x0 : 0.0;
    Hxy[e] = active ? x1 : 0.0;
    Hxz[e] = active ? x2 : 0.0;
    Hrx[e] = active ? hrx : 0.0;
    Hry[e] = active ? hry : 0.0;
    Hrz[e] = active ? hrz : 0.0;
  }
  if (flagged > 0) rescale_flagged(b, n, kFtx, kHxx);  // sliding or capped
#pragma omp simd
  for (int e = 0; e < n; ++e) {
    const double nx = Nx[e], ny = Ny[e], nz = Nz[e], fn = Fn[e];
    const double fx = fn * nx + Ftx[e], fy = fn * ny + Fty[e], fz = fn * nz + Ftz[e];
    Fx[e] = fx;
    Fy[e] = fy;
    Fz[e] = fz;
    const double li = Li[e], lj = Lj[e];
    const double aix = -li * nx, aiy = -li * ny, aiz = -li * nz;
    const double ajx = lj * nx, ajy = lj * ny, ajz = lj * nz;
    Tax[e] = aiy * fz - aiz * fy;
    Tay[e] = aiz * fx - aix * fz;
    Taz[e] = aix * fy - aiy * fx;
    const double mx = -fx, my = -fy, mz = -fz;
    Tjx[e] = ajy * mz - ajz * my;
    Tjy[e] = ajz * mx - ajx * mz;
    Tjz[e] = ajx * my - ajy * mx;
    Tbx[e] = 0.0;
    Tby[e] = 0.0;
    Tbz[e] = 0.0;
  }
}

/// rolling_torques(), sds, for a pair (not a wall).
[[gnu::always_inline]] inline void lanes_rolling_sds(ContactLanes& b, int n,
                                                     const PairConstants& pc, double dt) {
  AUGER_LANE(Nx);
  AUGER_LANE(Ny);
  AUGER_LANE(Nz);
  AUGER_LANE(Rs);
  AUGER_LANE(Li);
  AUGER_LANE(Lj);
  AUGER_LANE(S);
  AUGER_LANE(Limit);
  AUGER_LANE(Act);
  AUGER_LANE(Mi);
  AUGER_LANE(Mj);
  AUGER_LANE(Wix);
  AUGER_LANE(Wiy);
  AUGER_LANE(Wiz);
  AUGER_LANE(Wjx);
  AUGER_LANE(Wjy);
  AUGER_LANE(Wjz);
  AUGER_LANE(Xix);
  AUGER_LANE(Xiy);
  AUGER_LANE(Xiz);
  AUGER_LANE(Cli);
  AUGER_LANE(Cix);
  AUGER_LANE(Ciy);
  AUGER_LANE(Ciz);
  AUGER_LANE(Clj);
  AUGER_LANE(Cjx);
  AUGER_LANE(Cjy);
  AUGER_LANE(Cjz);
  AUGER_LANE(InvIi);
  AUGER_LANE(InvIj);
  AUGER_LANE(Hrx);
  AUGER_LANE(Hry);
  AUGER_LANE(Hrz);
  AUGER_LANE(Spx);
  AUGER_LANE(Spy);
  AUGER_LANE(Spz);
  AUGER_LANE(Cap);
  AUGER_LANE(Flag);
  AUGER_LANE(Tbx);
  AUGER_LANE(Tby);
  AUGER_LANE(Tbz);
  AUGER_LANE(Tjx);
  AUGER_LANE(Tjy);
  AUGER_LANE(Tjz);
  const double e_star = pc.e_star_pa, mu_r = pc.mu_r;
  double flagged = 0;
#pragma omp simd reduction(+ : flagged)
  for (int e = 0; e < n; ++e) {
    const bool active = Act[e] != 0.0;
    const double nx = Nx[e], ny = Ny[e], nz = Nz[e];
    const double li = Li[e], lj = Lj[e], rs = Rs[e];
    // Levers to the bodies' centres of mass: c = x_i + a_i for a clump member.
    const double cx = Xix[e] + -li * nx, cy = Xiy[e] + -li * ny, cz = Xiz[e] + -li * nz;
    const double dix = cx - Cix[e], diy = cy - Ciy[e], diz = cz - Ciz[e];
    const double djx = cx - Cjx[e], djy = cy - Cjy[e], djz = cz - Cjz[e];
    const double di = std::sqrt(dix * dix + diy * diy + diz * diz);
    const double dj = std::sqrt(djx * djx + djy * djy + djz * djz);
    const double lever_i = Cli[e] != 0.0 ? di : li;
    const double lever_j = Clj[e] != 0.0 ? dj : lj;
    // ω_⊥ = (ω_i − ω_j) less its normal part
    double wx = Wix[e] - Wjx[e], wy = Wiy[e] - Wjy[e], wz = Wiz[e] - Wjz[e];
    const double wn = wx * nx + wy * ny + wz * nz;
    wx = wx - wn * nx;
    wy = wy - wn * ny;
    wz = wz - wn * nz;
    // θ_r rotated into the tangent plane keeping its length, then integrated
    const double hx = Hrx[e], hy = Hry[e], hz = Hrz[e];
    double r0, r1, r2;
    rotate_and_integrate(hx, hy, hz, nx, ny, nz, wx * dt, wy * dt, wz * dt, r0, r1, r2);
    const double a = S[e];
    const double k_r = kRollingStiffnessFactor * 2.0 * e_star * a * mu_r * mu_r * rs * rs;
    const double cap = mu_r * Limit[e] * rs;
    const double spx = -k_r * r0, spy = -k_r * r1, spz = -k_r * r2;
    const double spring2 = spx * spx + spy * spy + spz * spz;
    const bool plastic = spring2 > cap * cap;
    const double ii = InvIi[e], ij = InvIj[e];
    const double inv_i = ii / (1.0 + ii * Mi[e] * lever_i * lever_i);
    const double inv_j = ij / (1.0 + ij * Mj[e] * lever_j * lever_j);
    const double c_r = kRollingDampingRatio * 2.0 * std::sqrt(k_r / (inv_i + inv_j));
    const double m0 = spx - c_r * wx, m1 = spy - c_r * wy, m2 = spz - c_r * wz;
    const double mm = m0 * m0 + m1 * m1 + m2 * m2;
    const bool capped = mm > cap * cap;
    // Elastic and within the cap (most contacts): M = spring − c_r ω_⊥; plastic and capped
    // lanes are rescaled after this pass.
    Tbx[e] = m0;
    Tby[e] = m1;
    Tbz[e] = m2;
    Spx[e] = spx;
    Spy[e] = spy;
    Spz[e] = spz;
    Cap[e] = cap;
    Flag[e] = active ? (plastic ? 2.0 : (capped ? 1.0 : 0.0)) : 0.0;
    flagged += active & (plastic | capped) ? 1.0 : 0.0;
    Hrx[e] = active ? r0 : 0.0;
    Hry[e] = active ? r1 : 0.0;
    Hrz[e] = active ? r2 : 0.0;
  }
  if (flagged > 0) rescale_flagged(b, n, kTbx, kHrx);  // plastic or capped
#pragma omp simd
  for (int e = 0; e < n; ++e) {
    const double tjx = Tjx[e], tjy = Tjy[e], tjz = Tjz[e];
    Tjx[e] = tjx + -Tbx[e];
    Tjy[e] = tjy + -Tby[e];
    Tjz[e] = tjz + -Tbz[e];
  }
}

#undef AUGER_LANE

}  // namespace

[[gnu::target_clones("avx512f", "avx2", "default")]] void evaluate_contact_lanes(
    ContactLanes& b, int n, const PairConstants& pc, double dt_s) {
  if (n <= 0) return;
  lanes_geometry(b, n);
  if (pc.jkr)
    lanes_jkr_normal(b, n, pc);
  else
    lanes_hertz_normal(b, n, pc);
  lanes_tangential(b, n, pc, dt_s);
  if (pc.mu_r > 0) lanes_rolling_sds(b, n, pc, dt_s);
}

}  // namespace auger::dem

// ------------------------------------------------------------------ clump rotation in lanes
namespace auger::dem {
namespace {

constexpr int kRotLanes = 8;

/// principal_rotation<k> of dem/clump.cpp for the lanes [0, n): q ← q · R_k(θ), l ← R_k(−θ) l,
/// θ = dt l_k / I_k (nothing where I_k ≤ 0). The half angle's sine and cosine by the Taylor
/// polynomials of small_angle_sincos, libm in scalar for a lane beyond |θ/2| = 0.1.
template <int k>
[[gnu::always_inline]] inline void rotation_lanes(double* qw, double* qv[3], double* l[3],
                                                  const double* inertia_k, int n, double dt) {
  constexpr int a = (k + 1) % 3, b = (k + 2) % 3;
  double sh[kRotLanes], ch[kRotLanes], big[kRotLanes];
  double any_big = 0;
#pragma omp simd reduction(+ : any_big)
  for (int e = 0; e < n; ++e) {
    const double theta = dt * l[k][e] / inertia_k[e];
    const double x = 0.5 * theta;
    const double ax = std::abs(x);
    const double x2 = x * x;
    double s1, c1, s2, c2;
    sincos_taylor_small(x, x2, s1, c1);
    sincos_taylor_mid(x, x2, s2, c2);
    const bool small = ax <= 0.02;
    sh[e] = small ? s1 : s2;
    ch[e] = small ? c1 : c2;
    const bool libm = !(ax <= 0.1);
    big[e] = libm ? x : 0.0;
    any_big += libm ? 1.0 : 0.0;
  }
  if (any_big > 0) {
    for (int e = 0; e < n; ++e) {
      if (big[e] == 0.0) continue;
      sh[e] = std::sin(big[e]);
      ch[e] = std::cos(big[e]);
    }
  }
#pragma omp simd
  for (int e = 0; e < n; ++e) {
    const bool apply = !(inertia_k[e] <= 0);
    const double s = sh[e], c = ch[e];
    const double w = qw[e], vk = qv[k][e], va = qv[a][e], vb = qv[b][e];
    const double ok = w * s + vk * c;
    const double oa = va * c + vb * s;
    const double ob = vb * c - va * s;
    const double ow = w * c - vk * s;
    const double cc = 1.0 - 2.0 * s * s, ss = -2.0 * s * c;
    const double lk = l[k][e], la = l[a][e], lb = l[b][e];
    qw[e] = apply ? ow : w;
    qv[k][e] = apply ? ok : vk;
    qv[a][e] = apply ? oa : va;
    qv[b][e] = apply ? ob : vb;
    l[k][e] = apply ? ((1.0 - cc) + cc) * lk : lk;
    l[a][e] = apply ? cc * la - ss * lb : la;
    l[b][e] = apply ? ss * la + cc * lb : lb;
  }
}

/// rotate_free of dem/clump.cpp for at most kRotLanes clumps.
[[gnu::always_inline]] inline void rotate_free_batch(Eigen::Quaterniond* q, const Vector3* l_world,
                                                     const Vector3* inertia, int n, double dt) {
  double qw[kRotLanes], qx[kRotLanes], qy[kRotLanes], qz[kRotLanes];
  double lx[kRotLanes], ly[kRotLanes], lz[kRotLanes];
  double ix[kRotLanes], iy[kRotLanes], iz[kRotLanes];
  double wx[kRotLanes], wy[kRotLanes], wz[kRotLanes];
  for (int e = 0; e < n; ++e) {
    qw[e] = q[e].w();
    qx[e] = q[e].x();
    qy[e] = q[e].y();
    qz[e] = q[e].z();
    wx[e] = l_world[e].x();
    wy[e] = l_world[e].y();
    wz[e] = l_world[e].z();
    ix[e] = inertia[e].x();
    iy[e] = inertia[e].y();
    iz[e] = inertia[e].z();
  }
#pragma omp simd
  for (int e = 0; e < n; ++e) {
    // l_body = conj(q) · l_world (Eigen's _transformVector: uv = u × v, uv += uv,
    // v + w uv + u × uv with u = −(x, y, z)).
    const double ux = -qx[e], uy = -qy[e], uz = -qz[e], w = qw[e];
    const double vx = wx[e], vy = wy[e], vz = wz[e];
    double uvx = uy * vz - uz * vy, uvy = uz * vx - ux * vz, uvz = ux * vy - uy * vx;
    uvx = uvx + uvx;
    uvy = uvy + uvy;
    uvz = uvz + uvz;
    lx[e] = (vx + w * uvx) + (uy * uvz - uz * uvy);
    ly[e] = (vy + w * uvy) + (uz * uvx - ux * uvz);
    lz[e] = (vz + w * uvz) + (ux * uvy - uy * uvx);
  }
  double* qv[3] = {qx, qy, qz};
  double* l[3] = {lx, ly, lz};
  rotation_lanes<0>(qw, qv, l, ix, n, 0.5 * dt);
  rotation_lanes<1>(qw, qv, l, iy, n, 0.5 * dt);
  rotation_lanes<2>(qw, qv, l, iz, n, dt);
  rotation_lanes<1>(qw, qv, l, iy, n, 0.5 * dt);
  rotation_lanes<0>(qw, qv, l, ix, n, 0.5 * dt);
#pragma omp simd
  for (int e = 0; e < n; ++e) {
    // Eigen's normalize() of the coefficients (x, y, z, w): the squared norm as its SSE
    // reduction sums it, (x² + z²) + (y² + w²), then each divided by the root if it is > 0.
    const double x = qx[e], y = qy[e], z = qz[e], w = qw[e];
    const double sq = (x * x + z * z) + (y * y + w * w);
    const double r = std::sqrt(sq);
    const bool ok = sq > 0;
    qx[e] = ok ? x / r : x;
    qy[e] = ok ? y / r : y;
    qz[e] = ok ? z / r : z;
    qw[e] = ok ? w / r : w;
  }
  for (int e = 0; e < n; ++e) q[e] = Eigen::Quaterniond(qw[e], qx[e], qy[e], qz[e]);
}

/// Eigen's _transformVector of the lanes: v ← v + w uv + u × uv with uv = 2 (u × v) (for
/// conj(q) pass u = −q.vec()).
[[gnu::always_inline]] inline void rotate_lanes(const double* ux, const double* uy,
                                                const double* uz, const double* w, double* vx,
                                                double* vy, double* vz, int n, double sign) {
#pragma omp simd
  for (int e = 0; e < n; ++e) {
    const double qx = sign * ux[e], qy = sign * uy[e], qz = sign * uz[e], qw = w[e];
    const double x = vx[e], y = vy[e], z = vz[e];
    double uvx = qy * z - qz * y, uvy = qz * x - qx * z, uvz = qx * y - qy * x;
    uvx = uvx + uvx;
    uvy = uvy + uvy;
    uvz = uvz + uvz;
    vx[e] = (x + qw * uvx) + (qy * uvz - qz * uvy);
    vy[e] = (y + qw * uvy) + (qz * uvx - qx * uvz);
    vz[e] = (z + qw * uvz) + (qx * uvy - qy * uvx);
  }
}

/// ClumpArrays::omega for at most kRotLanes clumps.
[[gnu::always_inline]] inline void omega_batch(const Eigen::Quaterniond* q, const Vector3* l_world,
                                               const Vector3* inertia, int n, Vector3* out) {
  double qw[kRotLanes], qx[kRotLanes], qy[kRotLanes], qz[kRotLanes];
  double vx[kRotLanes], vy[kRotLanes], vz[kRotLanes];
  for (int e = 0; e < n; ++e) {
    qw[e] = q[e].w();
    qx[e] = q[e].x();
    qy[e] = q[e].y();
    qz[e] = q[e].z();
    vx[e] = l_world[e].x();
    vy[e] = l_world[e].y();
    vz[e] = l_world[e].z();
  }
  rotate_lanes(qx, qy, qz, qw, vx, vy, vz, n, -1.0);  // the body frame: conj(q) · L
  for (int e = 0; e < n; ++e) {
    vx[e] = vx[e] / inertia[e].x();
    vy[e] = vy[e] / inertia[e].y();
    vz[e] = vz[e] / inertia[e].z();
  }
  rotate_lanes(qx, qy, qz, qw, vx, vy, vz, n, 1.0);  // back to the world: q · (L_body ⊘ I)
  for (int e = 0; e < n; ++e) out[e] = Vector3(vx[e], vy[e], vz[e]);
}

}  // namespace

[[gnu::target_clones("avx512f", "avx2", "default")]] void omega_lanes(const Eigen::Quaterniond* q,
                                                                      const Vector3* l_world,
                                                                      const Vector3* inertia, int n,
                                                                      Vector3* w) {
  for (int c = 0; c < n; c += kRotLanes)
    omega_batch(q + c, l_world + c, inertia + c, std::min(kRotLanes, n - c), w + c);
}

[[gnu::target_clones("avx512f", "avx2", "default")]] void rotate_free_lanes(Eigen::Quaterniond* q,
                                                                            const Vector3* l_world,
                                                                            const Vector3* inertia,
                                                                            int n, double dt_s) {
  for (int c = 0; c < n; c += kRotLanes)
    rotate_free_batch(q + c, l_world + c, inertia + c, std::min(kRotLanes, n - c), dt_s);
}

}  // namespace auger::dem
