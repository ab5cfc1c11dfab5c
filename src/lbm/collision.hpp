// Collision operators for D2Q9 on shifted distributions g_i = f_i - w_i (the rest state is
// zero, which keeps round-off small near tau = 1/2 and in single precision; Lehmann,
// "Esoteric pull and esoteric push", 2022, and FluidX3D's "DDF shifting").
//
//  - BGK: Bhatnagar, Gross & Krook 1954; Qian, d'Humieres & Lallemand 1992.
//  - TRT: Ginzburg, Verhaeghe & d'Humieres, Commun. Comput. Phys. 3 (2008) 427; the magic
//    parameter Lambda = (1/w+ - 1/2)(1/w- - 1/2) = 3/16 puts halfway bounce-back walls exactly
//    midway for Poiseuille flow.
//  - MRT: Lallemand & Luo, Phys. Rev. E 61 (2000) 6546, moments (rho, e, eps, jx, qx, jy, qy,
//    pxx, pxy); s_q is tied to s_nu by the same magic parameter.
//  - Body force: Guo, Zheng & Shi, Phys. Rev. E 65 (2002) 046308; split into its symmetric and
//    antisymmetric parts for TRT (Ginzburg 2008), taken to moment space for MRT (Guo & Zheng,
//    2008).
//  - Smagorinsky LES: Hou, Sterling, Chen & Doolen 1996; the local relaxation time from the
//    non-equilibrium momentum flux, tau_eff = (tau + sqrt(tau^2 + 18 sqrt(2) C^2 |Pi_neq| / rho)) / 2.
#pragma once
#include <cmath>

namespace runout::lbm {

enum class Op { bgk, trt, mrt };

template <class T, Op O, bool Les, bool Force>
struct Collider {
  T omega_p;       // rate of the symmetric part (1/tau): sets the shear viscosity
  T omega_m;       // rate of the antisymmetric part (TRT) / of q (MRT)
  T tau0;          // molecular relaxation time (LES)
  T magic;         // Lambda (LES: keeps it constant as tau varies)
  T les_c;         // 18 sqrt(2) C_s^2 (LES)
  T s_e, s_eps;    // MRT rates of energy and energy square
  T fx, fy;        // uniform body force density

  [[gnu::always_inline]] inline void operator()(T* g) const { collide<false>(g, T(0)); }

  // The collision of a node of an absorbing layer with fraction s: as if the populations it
  // read were first relaxed towards density 1 at their own velocity, g_i -= s (rho - 1) w_i
  // b_i(u), b_i = 1 + 3 c_i.u + 4.5 (c_i.u)^2 - 1.5 u^2, then collided. That relaxation keeps
  // u (with a body force, Guo's u, which it also keeps) and the non-equilibrium parts (f_eq
  // is linear in rho at fixed u) and takes rho to rho - s (rho - 1); the collision of the
  // relaxed populations is therefore this node's own collision, LES rates taken at the
  // relaxed density, less the same s (rho - 1) w_i b_i(u): one set of moments, one division,
  // where relaxing first and colliding after needs two (the layer then cost a node 1.7
  // times a plain one; docs/perf-history.md).
  [[gnu::always_inline]] inline void layered(T* g, T s) const { collide<true>(g, s); }

  template <bool Layer>
  [[gnu::always_inline]] inline void collide(T* g, T s) const {
    // moments (the shift drops out of the momentum since sum w c = 0)
    const T drho = ((g[0] + g[1]) + (g[2] + g[3])) + ((g[4] + g[5]) + (g[6] + g[7])) + g[8];
    const T rho = T(1) + drho;
    const T jx = (g[1] - g[3]) + (g[5] - g[7]) + (g[8] - g[6]);
    const T jy = (g[2] - g[4]) + (g[5] - g[7]) + (g[6] - g[8]);
    const T inv_rho = T(1) / rho;
    T ux = jx * inv_rho, uy = jy * inv_rho;
    if constexpr (Force) {
      ux += T(0.5) * fx * inv_rho;
      uy += T(0.5) * fy * inv_rho;
    }
    // the layer's share of the density deviation, and the density the LES rates see
    const T sd = Layer ? s * drho : T(0);
    const T rho_les = Layer ? rho - sd : rho;
    if constexpr (O == Op::mrt) {
      mrt(g, drho, rho, ux, uy, rho_les);
    } else {
      two_relaxation(g, drho, rho, ux, uy, rho_les);
    }
    if constexpr (Layer) {
      constexpr T w0 = T(4) / T(9), w1 = T(1) / T(9), w2 = T(1) / T(36);
      const T uu15 = T(1.5) * (ux * ux + uy * uy);
      const T cu[4] = {ux, uy, ux + uy, uy - ux};
      const T wp[4] = {w1, w1, w2, w2};
      const int a[4] = {1, 2, 5, 6}, b[4] = {3, 4, 7, 8};
      g[0] -= sd * (w0 * (T(1) - uu15));
#pragma GCC unroll 4
      for (int p = 0; p < 4; ++p) {
        const T bs = wp[p] * (T(1) + (T(4.5) * cu[p] * cu[p] - uu15));
        const T ba = wp[p] * (T(3) * cu[p]);
        g[a[p]] -= sd * (bs + ba);
        g[b[p]] -= sd * (bs - ba);
      }
    }
  }

  // local (omega+, omega-) for LES, from the non-equilibrium momentum flux
  [[gnu::always_inline]] inline void les_rates(const T* neq, T rho, T& op, T& om) const {
    const T pxx = neq[1] + neq[3] + neq[5] + neq[6] + neq[7] + neq[8];
    const T pyy = neq[2] + neq[4] + neq[5] + neq[6] + neq[7] + neq[8];
    const T pxy = neq[5] - neq[6] + neq[7] - neq[8];
    const T norm = std::sqrt(pxx * pxx + pyy * pyy + T(2) * pxy * pxy);
    const T tau = T(0.5) * (tau0 + std::sqrt(tau0 * tau0 + les_c * norm / rho));
    op = T(1) / tau;
    om = (O == Op::bgk) ? op : T(1) / (T(0.5) + magic / (tau - T(0.5)));
  }

  [[gnu::always_inline]] inline void two_relaxation(T* g, T drho, T rho, T ux, T uy, T rho_les) const {
    constexpr T w0 = T(4) / T(9), w1 = T(1) / T(9), w2 = T(1) / T(36);
    const T uu15 = T(1.5) * (ux * ux + uy * uy);
    // symmetric and antisymmetric equilibrium parts per direction pair (i, opp i)
    // pairs: (1,3) c=(1,0); (2,4) c=(0,1); (5,7) c=(1,1); (6,8) c=(-1,1)
    const T cu[4] = {ux, uy, ux + uy, uy - ux};
    const T wp[4] = {w1, w1, w2, w2};
    T eqp[4], eqm[4];
#pragma GCC unroll 4
    for (int p = 0; p < 4; ++p) {
      eqp[p] = wp[p] * (drho + rho * (T(4.5) * cu[p] * cu[p] - uu15));
      eqm[p] = wp[p] * rho * T(3) * cu[p];
    }
    const T eq0 = w0 * (drho - rho * uu15);
    const int a[4] = {1, 2, 5, 6}, b[4] = {3, 4, 7, 8};
    T op = omega_p, om = omega_m;
    if constexpr (Les) {
      T neq[9];
      neq[0] = g[0] - eq0;
  #pragma GCC unroll 4
    for (int p = 0; p < 4; ++p) {
        neq[a[p]] = g[a[p]] - (eqp[p] + eqm[p]);
        neq[b[p]] = g[b[p]] - (eqp[p] - eqm[p]);
      }
      les_rates(neq, rho_les, op, om);
    }
    g[0] -= op * (g[0] - eq0);
#pragma GCC unroll 4
    for (int p = 0; p < 4; ++p) {
      const T gp = T(0.5) * (g[a[p]] + g[b[p]]) - eqp[p];
      const T gm = T(0.5) * (g[a[p]] - g[b[p]]) - eqm[p];
      g[a[p]] -= op * gp + om * gm;
      g[b[p]] -= op * gp - om * gm;
    }
    if constexpr (Force) {
      // Guo's source S_i = w_i [3 (c_i - u).F + 9 (c_i.u)(c_i.F)], symmetric part relaxed
      // with (1 - w+/2), antisymmetric with (1 - w-/2)
      const T kp = T(1) - T(0.5) * op, km = T(1) - T(0.5) * om;
      const T uf3 = T(3) * (ux * fx + uy * fy);
      const T cf[4] = {fx, fy, fx + fy, fy - fx};
      g[0] += kp * w0 * (-uf3);
  #pragma GCC unroll 4
    for (int p = 0; p < 4; ++p) {
        const T sp = wp[p] * (T(9) * cu[p] * cf[p] - uf3);
        const T sm = wp[p] * T(3) * cf[p];
        g[a[p]] += kp * sp + km * sm;
        g[b[p]] += kp * sp - km * sm;
      }
    }
  }

  [[gnu::always_inline]] inline void mrt(T* g, T drho, T rho, T ux, T uy, T rho_les) const {
    // non-equilibrium moments m - m_eq (the shift cancels in g - g_eq)
    constexpr T w0 = T(4) / T(9), w1 = T(1) / T(9), w2 = T(1) / T(36);
    const T uu = ux * ux + uy * uy;
    T n[9];
    {
      const T uu15 = T(1.5) * uu;
      n[0] = g[0] - w0 * (drho - rho * uu15);
      const int dx[9] = {0, 1, 0, -1, 0, 1, -1, -1, 1}, dy[9] = {0, 0, 1, 0, -1, 1, 1, -1, -1};
#pragma GCC unroll 8
      for (int i = 1; i < 9; ++i) {
        const T c = dx[i] * ux + dy[i] * uy;
        const T wi = i < 5 ? w1 : w2;
        n[i] = g[i] - wi * (drho + rho * (T(3) * c + T(4.5) * c * c - uu15));
      }
    }
    // m = M n  (rows: rho, e, eps, jx, qx, jy, qy, pxx, pxy)
    const T axis = n[1] + n[2] + n[3] + n[4], diag = n[5] + n[6] + n[7] + n[8];
    T m[9];
    m[0] = n[0] + axis + diag;
    m[1] = T(-4) * n[0] - axis + T(2) * diag;
    m[2] = T(4) * n[0] - T(2) * axis + diag;
    const T dxd = n[5] - n[6] - n[7] + n[8], dyd = n[5] + n[6] - n[7] - n[8];
    m[3] = n[1] - n[3] + dxd;
    m[4] = T(-2) * (n[1] - n[3]) + dxd;
    m[5] = n[2] - n[4] + dyd;
    m[6] = T(-2) * (n[2] - n[4]) + dyd;
    m[7] = n[1] - n[2] + n[3] - n[4];
    m[8] = n[5] - n[6] + n[7] - n[8];
    T snu = omega_p, sq = omega_m;
    if constexpr (Les) les_rates(n, rho_les, snu, sq);
    // change of each moment: -s (m - m_eq); rho, jx, jy are conserved (s = 0)
    T r[9];
    r[0] = T(0);
    r[1] = -s_e * m[1];
    r[2] = -s_eps * m[2];
    r[3] = T(0);
    r[4] = -sq * m[4];
    r[5] = T(0);
    r[6] = -sq * m[6];
    r[7] = -snu * m[7];
    r[8] = -snu * m[8];
    if constexpr (Force) {
      // (I - S/2) M S_guo
      const T uf = ux * fx + uy * fy;
      r[1] += (T(1) - T(0.5) * s_e) * T(6) * uf;
      r[2] += (T(1) - T(0.5) * s_eps) * T(-6) * uf;
      r[3] += fx;
      r[4] += (T(1) - T(0.5) * sq) * (-fx);
      r[5] += fy;
      r[6] += (T(1) - T(0.5) * sq) * (-fy);
      r[7] += (T(1) - T(0.5) * snu) * T(2) * (ux * fx - uy * fy);
      r[8] += (T(1) - T(0.5) * snu) * (ux * fy + uy * fx);
    }
    // g += M^-1 r, with M^-1 = M^T diag(1/9, 1/36, 1/36, 1/6, 1/12, 1/6, 1/12, 1/4, 1/4)
    const T a0 = r[0] / T(9), a1 = r[1] / T(36), a2 = r[2] / T(36), a3 = r[3] / T(6), a4 = r[4] / T(12),
            a5 = r[5] / T(6), a6 = r[6] / T(12), a7 = r[7] / T(4), a8 = r[8] / T(4);
    g[0] += a0 - T(4) * a1 + T(4) * a2;
    const T ax = a0 - a1 - T(2) * a2;
    g[1] += ax + a3 - T(2) * a4 + a7;
    g[2] += ax + a5 - T(2) * a6 - a7;
    g[3] += ax - a3 + T(2) * a4 + a7;
    g[4] += ax - a5 + T(2) * a6 - a7;
    const T dg = a0 + T(2) * a1 + a2;
    g[5] += dg + a3 + a4 + a5 + a6 + a8;
    g[6] += dg - a3 - a4 + a5 + a6 - a8;
    g[7] += dg - a3 - a4 - a5 - a6 + a8;
    g[8] += dg + a3 + a4 - a5 - a6 - a8;
  }
};

}  // namespace runout::lbm
