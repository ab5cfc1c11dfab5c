// D2Q9 collide-and-stream on shifted populations g_i = f_i - w_i, two lattices: each fluid
// node collides what it holds (the populations that arrived at it, as the CPU solver's state
// holds them) and pushes each to its neighbour. A population pushed into a wall comes back
// to its node reversed (halfway bounce-back; from a moving wall with Ladd's momentum term,
// f_opp = f*_k - 2 w_k rho (c_k . u_w) / c_s^2, rho of the node's post-collision
// populations, in double as the CPU does it), one pushed into a free-slip wall is reflected
// specularly onto the node beside it along the wall (bounced back where that node is not
// fluid, at a corner), one pushed into an open boundary comes back by anti-bounce-back, one
// pushed across a periodic side enters on the far side. With
// DISCS, a node a disc covers (owner[p] >= 0) is skipped, and a population pushed into one
// lands in that node's slot with the node's own opposite population beside it, unchanged,
// in the slot the disc's link will overwrite (discs.cl, disc_links).
//
// The arithmetic is that of the CPU collider (src/lbm/collision.hpp) in the same order, with
// no contraction into fused multiply-adds, so both give the same bits. Compile-time choices:
// REAL float or double; OP_BGK, OP_TRT or OP_MRT; LES (Smagorinsky); MOVING_WALLS;
// PRESSURE_NODES; DISCS; SPONGE (an absorbing layer: sigma holds each node's fraction, 0
// outside it, and a node with one collides as the CPU's Collider::layered does).
#pragma OPENCL FP_CONTRACT OFF
// doubles: the storage (REAL_IS_DOUBLE), or the moving walls' momentum term whatever REAL is
#if defined(REAL_IS_DOUBLE) || defined(MOVING_WALLS) || defined(PRESSURE_NODES)
#pragma OPENCL EXTENSION cl_khr_fp64 : enable
#endif

// directions: 0 rest, 1 +x, 2 +y, 3 -x, 4 -y, 5 (+1,+1), 6 (-1,+1), 7 (-1,-1), 8 (+1,-1);
// population k of node (x, y) is g[k * nx * ny + x + nx * y]
__constant int CX[9] = {0, 1, 0, -1, 0, 1, -1, -1, 1};
__constant int CY[9] = {0, 0, 1, 0, -1, 1, 1, -1, -1};
__constant int OPP[9] = {0, 3, 4, 1, 2, 7, 8, 5, 6};

#if defined(MOVING_WALLS) || defined(PRESSURE_NODES)
__constant double W[9] = {4.0 / 9, 1.0 / 9, 1.0 / 9, 1.0 / 9, 1.0 / 9, 1.0 / 36, 1.0 / 36, 1.0 / 36, 1.0 / 36};
#endif

// the collision's parameters, in this order (as the CPU's Collider takes them)
enum { P_OMEGA_P, P_OMEGA_M, P_TAU0, P_MAGIC, P_LES_C, P_S_E, P_S_EPS, P_FX, P_FY, P_ADD };

#ifdef LES
// local (omega+, omega-) from the non-equilibrium momentum flux (Hou et al. 1996)
void les_rates(const REAL* neq, REAL rho, __constant const REAL* P, REAL* op, REAL* om) {
  const REAL pxx = neq[1] + neq[3] + neq[5] + neq[6] + neq[7] + neq[8];
  const REAL pyy = neq[2] + neq[4] + neq[5] + neq[6] + neq[7] + neq[8];
  const REAL pxy = neq[5] - neq[6] + neq[7] - neq[8];
  const REAL norm = sqrt(pxx * pxx + pyy * pyy + (REAL)2 * pxy * pxy);
  const REAL tau0 = P[P_TAU0];
  const REAL tau = (REAL)0.5 * (tau0 + sqrt(tau0 * tau0 + P[P_LES_C] * norm / rho));
  *op = (REAL)1 / tau;
#ifdef OP_BGK
  *om = *op;
#else
  *om = (REAL)1 / ((REAL)0.5 + P[P_MAGIC] / (tau - (REAL)0.5));
#endif
}
#endif

#ifndef OP_MRT
// BGK and TRT (BGK: omega- = omega+)
void collide(REAL* g, REAL drho, REAL rho, REAL ux, REAL uy, __constant const REAL* P, int has_force, REAL rho_les) {
  const REAL w0 = (REAL)4 / (REAL)9, w1 = (REAL)1 / (REAL)9, w2 = (REAL)1 / (REAL)36;
  const REAL uu15 = (REAL)1.5 * (ux * ux + uy * uy);
  const REAL cu[4] = {ux, uy, ux + uy, uy - ux};
  const REAL wp[4] = {w1, w1, w2, w2};
  const int a[4] = {1, 2, 5, 6}, b[4] = {3, 4, 7, 8};
  REAL eqp[4], eqm[4];
  for (int p = 0; p < 4; ++p) {
    eqp[p] = wp[p] * (drho + rho * ((REAL)4.5 * cu[p] * cu[p] - uu15));
    eqm[p] = wp[p] * rho * (REAL)3 * cu[p];
  }
  const REAL eq0 = w0 * (drho - rho * uu15);
  REAL op = P[P_OMEGA_P], om = P[P_OMEGA_M];
#ifdef LES
  REAL neq[9];
  neq[0] = g[0] - eq0;
  for (int p = 0; p < 4; ++p) {
    neq[a[p]] = g[a[p]] - (eqp[p] + eqm[p]);
    neq[b[p]] = g[b[p]] - (eqp[p] - eqm[p]);
  }
  les_rates(neq, rho_les, P, &op, &om);
#endif
  g[0] -= op * (g[0] - eq0);
  for (int p = 0; p < 4; ++p) {
    const REAL gp = (REAL)0.5 * (g[a[p]] + g[b[p]]) - eqp[p];
    const REAL gm = (REAL)0.5 * (g[a[p]] - g[b[p]]) - eqm[p];
    g[a[p]] -= op * gp + om * gm;
    g[b[p]] -= op * gp - om * gm;
  }
  if (has_force) {
    // Guo's source, symmetric part relaxed with (1 - w+/2), antisymmetric with (1 - w-/2)
    const REAL fx = P[P_FX], fy = P[P_FY];
    const REAL kp = (REAL)1 - (REAL)0.5 * op, km = (REAL)1 - (REAL)0.5 * om;
    const REAL uf3 = (REAL)3 * (ux * fx + uy * fy);
    const REAL cf[4] = {fx, fy, fx + fy, fy - fx};
    g[0] += kp * w0 * (-uf3);
    for (int p = 0; p < 4; ++p) {
      const REAL sp = wp[p] * ((REAL)9 * cu[p] * cf[p] - uf3);
      const REAL sm = wp[p] * (REAL)3 * cf[p];
      g[a[p]] += kp * sp + km * sm;
      g[b[p]] += kp * sp - km * sm;
    }
  }
}
#else
// MRT (Lallemand & Luo 2000), moments (rho, e, eps, jx, qx, jy, qy, pxx, pxy)
void collide(REAL* g, REAL drho, REAL rho, REAL ux, REAL uy, __constant const REAL* P, int has_force, REAL rho_les) {
  const REAL w0 = (REAL)4 / (REAL)9, w1 = (REAL)1 / (REAL)9, w2 = (REAL)1 / (REAL)36;
  const REAL uu = ux * ux + uy * uy;
  REAL n[9];
  {
    const REAL uu15 = (REAL)1.5 * uu;
    n[0] = g[0] - w0 * (drho - rho * uu15);
    for (int i = 1; i < 9; ++i) {
      const REAL c = (REAL)CX[i] * ux + (REAL)CY[i] * uy;
      const REAL wi = i < 5 ? w1 : w2;
      n[i] = g[i] - wi * (drho + rho * ((REAL)3 * c + (REAL)4.5 * c * c - uu15));
    }
  }
  const REAL axis = n[1] + n[2] + n[3] + n[4], diag = n[5] + n[6] + n[7] + n[8];
  REAL m[9];
  m[0] = n[0] + axis + diag;
  m[1] = (REAL)-4 * n[0] - axis + (REAL)2 * diag;
  m[2] = (REAL)4 * n[0] - (REAL)2 * axis + diag;
  const REAL dxd = n[5] - n[6] - n[7] + n[8], dyd = n[5] + n[6] - n[7] - n[8];
  m[3] = n[1] - n[3] + dxd;
  m[4] = (REAL)-2 * (n[1] - n[3]) + dxd;
  m[5] = n[2] - n[4] + dyd;
  m[6] = (REAL)-2 * (n[2] - n[4]) + dyd;
  m[7] = n[1] - n[2] + n[3] - n[4];
  m[8] = n[5] - n[6] + n[7] - n[8];
  REAL snu = P[P_OMEGA_P], sq = P[P_OMEGA_M];
#ifdef LES
  les_rates(n, rho_les, P, &snu, &sq);
#endif
  const REAL s_e = P[P_S_E], s_eps = P[P_S_EPS];
  REAL r[9];
  r[0] = (REAL)0;
  r[1] = -s_e * m[1];
  r[2] = -s_eps * m[2];
  r[3] = (REAL)0;
  r[4] = -sq * m[4];
  r[5] = (REAL)0;
  r[6] = -sq * m[6];
  r[7] = -snu * m[7];
  r[8] = -snu * m[8];
  if (has_force) {
    const REAL fx = P[P_FX], fy = P[P_FY];
    const REAL uf = ux * fx + uy * fy;
    r[1] += ((REAL)1 - (REAL)0.5 * s_e) * (REAL)6 * uf;
    r[2] += ((REAL)1 - (REAL)0.5 * s_eps) * (REAL)-6 * uf;
    r[3] += fx;
    r[4] += ((REAL)1 - (REAL)0.5 * sq) * (-fx);
    r[5] += fy;
    r[6] += ((REAL)1 - (REAL)0.5 * sq) * (-fy);
    r[7] += ((REAL)1 - (REAL)0.5 * snu) * (REAL)2 * (ux * fx - uy * fy);
    r[8] += ((REAL)1 - (REAL)0.5 * snu) * (ux * fy + uy * fx);
  }
  const REAL a0 = r[0] / (REAL)9, a1 = r[1] / (REAL)36, a2 = r[2] / (REAL)36, a3 = r[3] / (REAL)6, a4 = r[4] / (REAL)12,
             a5 = r[5] / (REAL)6, a6 = r[6] / (REAL)12, a7 = r[7] / (REAL)4, a8 = r[8] / (REAL)4;
  g[0] += a0 - (REAL)4 * a1 + (REAL)4 * a2;
  const REAL ax = a0 - a1 - (REAL)2 * a2;
  g[1] += ax + a3 - (REAL)2 * a4 + a7;
  g[2] += ax + a5 - (REAL)2 * a6 - a7;
  g[3] += ax - a3 + (REAL)2 * a4 + a7;
  g[4] += ax - a5 + (REAL)2 * a6 - a7;
  const REAL dg = a0 + (REAL)2 * a1 + a2;
  g[5] += dg + a3 + a4 + a5 + a6 + a8;
  g[6] += dg - a3 - a4 + a5 + a6 - a8;
  g[7] += dg - a3 - a4 - a5 - a6 + a8;
  g[8] += dg + a3 + a4 - a5 - a6 - a8;
}
#endif

// types: (nx + 2) x (ny + 2) padded nodes (the ghost layer included): 0 fluid, 1 wall at
// rest, 2 moving wall with the velocity u[2 p], u[2 p + 1] (wall_u holds doubles and is read
// only with MOVING_WALLS), 3 free slip with its normal along y, 4 free slip with its normal
// along x, 5 open boundary at the density wall_u[2 p] (read only with PRESSURE_NODES);
// owner: the disc covering each padded node or -1 (read only with DISCS); P: the
// parameters above, P[P_ADD + k] the mass correction added to population k as it is read
// (zeros: none); periodic: bit 0 along x, bit 1 along y; sigma: the absorbing layer's
// fraction of each node, nx x ny (read only with SPONGE)
__kernel void d2q9_step(__global const REAL* src, __global REAL* dst, __global const uchar* types,
                        __global const uchar* wall_u, __global const int* owner, __constant const REAL* P,
                        const int nx, const int ny, const int periodic, __global const REAL* sigma) {
  const int x = get_global_id(0), y = get_global_id(1);
  if (x >= nx || y >= ny) return;  // the launch is rounded up to whole work groups
  const int sx = nx + 2;
  const int pc = (y + 1) * sx + x + 1;
  if (types[pc] != 0) return;
#ifdef DISCS
  if (owner[pc] >= 0) return;
#endif
  const long n = (long)nx * ny;
  const long i0 = x + (long)nx * y;
  REAL g[9];
  for (int k = 0; k < 9; ++k) g[k] = src[k * n + i0] + P[P_ADD + k];
  const REAL drho = ((g[0] + g[1]) + (g[2] + g[3])) + ((g[4] + g[5]) + (g[6] + g[7])) + g[8];
  const REAL rho = (REAL)1 + drho;
  const REAL jx = (g[1] - g[3]) + (g[5] - g[7]) + (g[8] - g[6]);
  const REAL jy = (g[2] - g[4]) + (g[5] - g[7]) + (g[6] - g[8]);
  const REAL inv_rho = (REAL)1 / rho;
  REAL ux = jx * inv_rho, uy = jy * inv_rho;
  const int has_force = P[P_FX] != (REAL)0 || P[P_FY] != (REAL)0;
  if (has_force) {
    ux += (REAL)0.5 * P[P_FX] * inv_rho;
    uy += (REAL)0.5 * P[P_FY] * inv_rho;
  }
#ifdef SPONGE
  // the layer: what the node read relaxed towards density 1 at its velocity by s, then
  // collided (the CPU's Collider::layered, in its order)
  const REAL s = sigma[i0];
  const REAL sd = s * drho;
  const REAL rho_les = s != (REAL)0 ? rho - sd : rho;
#else
  const REAL rho_les = rho;
#endif
  collide(g, drho, rho, ux, uy, P, has_force, rho_les);
#ifdef SPONGE
  if (s != (REAL)0) {
    const REAL w0 = (REAL)4 / (REAL)9, w1 = (REAL)1 / (REAL)9, w2 = (REAL)1 / (REAL)36;
    const REAL uu15 = (REAL)1.5 * (ux * ux + uy * uy);
    const REAL cu[4] = {ux, uy, ux + uy, uy - ux};
    const REAL wp[4] = {w1, w1, w2, w2};
    const int a[4] = {1, 2, 5, 6}, b[4] = {3, 4, 7, 8};
    g[0] -= sd * (w0 * ((REAL)1 - uu15));
    for (int p = 0; p < 4; ++p) {
      const REAL bs = wp[p] * ((REAL)1 + ((REAL)4.5 * cu[p] * cu[p] - uu15));
      const REAL ba = wp[p] * ((REAL)3 * cu[p]);
      g[a[p]] -= sd * (bs + ba);
      g[b[p]] -= sd * (bs - ba);
    }
  }
#endif
  for (int k = 0; k < 9; ++k) {
    int xd = x + CX[k], yd = y + CY[k];
    if (periodic & 1) xd = xd < 0 ? xd + nx : (xd >= nx ? xd - nx : xd);
    if (periodic & 2) yd = yd < 0 ? yd + ny : (yd >= ny ? yd - ny : yd);
    const int pd = (yd + 1) * sx + xd + 1;
    const uchar t = types[pd];
    if (t == 0) {
      dst[k * n + xd + (long)nx * yd] = g[k];
#ifdef DISCS
      // into a disc: the node's opposite population beside it for the link
      if (owner[pd] >= 0) dst[OPP[k] * n + i0] = g[OPP[k]];
#endif
    } else if (t == 1) {
      dst[OPP[k] * n + i0] = g[k];  // bounce back
    } else if (t == 3 || t == 4) {
      // the reflected population: the normal part of c_k reversed, onto the node one step
      // along the wall
      int xr = x, yr = y, kr = 0;
      if (t == 3) xr += CX[k];
      else yr += CY[k];
      if (periodic & 1) xr = xr < 0 ? xr + nx : (xr >= nx ? xr - nx : xr);
      if (periodic & 2) yr = yr < 0 ? yr + ny : (yr >= ny ? yr - ny : yr);
      const int rx = t == 3 ? CX[k] : -CX[k], ry = t == 3 ? -CY[k] : CY[k];
      for (int q = 0; q < 9; ++q)
        if (CX[q] == rx && CY[q] == ry) kr = q;
      const int pr = (yr + 1) * sx + xr + 1;
      bool fluid = xr >= 0 && yr >= 0 && xr < nx && yr < ny && types[pr] == 0;
#ifdef DISCS
      fluid = fluid && owner[pr] < 0;
#endif
      if (fluid)
        dst[kr * n + xr + (long)nx * yr] = g[k];
      else
        dst[OPP[k] * n + i0] = g[k];  // a corner: bounce back, as the CPU does
    }
#ifdef MOVING_WALLS
    else if (t == 2) {
      __global const double* u = (__global const double*)wall_u;
      double r = 1;
      for (int q = 0; q < 9; ++q) r += (double)g[q];
      dst[OPP[k] * n + i0] =
          (REAL)((double)g[k] - 6.0 * W[k] * r * ((double)CX[k] * u[2 * pd] + (double)CY[k] * u[2 * pd + 1]));
    }
#endif
#ifdef PRESSURE_NODES
    else if (t == 5) {
      // anti-bounce-back at density rho_w = wall_u[2 pd] (Ginzburg, Verhaeghe & d'Humieres
      // 2008): f_opp = -f*_k + 2 w_k rho_w [1 + (c_k.u)^2 / (2 c_s^4) - u^2 / (2 c_s^2)], u of
      // the node's post-collision populations, in double as the CPU does it
      __global const double* u = (__global const double*)wall_u;
      double r = 1, jx = 0, jy = 0;
      for (int q = 0; q < 9; ++q) {
        const double v = (double)g[q];
        r += v;
        jx += v * (double)CX[q];
        jy += v * (double)CY[q];
      }
      const double ux = jx / r, uy = jy / r, cu = (double)CX[k] * ux + (double)CY[k] * uy;
      const double feq2 = 2.0 * W[k] * u[2 * pd] * (1.0 + 4.5 * cu * cu - 1.5 * (ux * ux + uy * uy));
      dst[OPP[k] * n + i0] = (REAL)(-((double)g[k] + W[k]) + feq2 - W[k]);
    }
#endif
  }
}
