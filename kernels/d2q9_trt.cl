// D2Q9 TRT collide-and-stream on a fully periodic lattice, on shifted populations
// g_i = f_i - w_i, two lattices: each node collides what it holds (the populations that
// arrived at it, as the CPU solver's state holds them) and pushes each to its neighbour. The arithmetic is that of the CPU collider (src/lbm/collision.hpp,
// Collider<T, Op::trt, false, false>) in the same order, with no contraction into fused
// multiply-adds, so both give the same bits. REAL is float or double (-DREAL=...).
#pragma OPENCL FP_CONTRACT OFF
#ifdef REAL_IS_DOUBLE
#pragma OPENCL EXTENSION cl_khr_fp64 : enable
#endif

// directions: 0 rest, 1 +x, 2 +y, 3 -x, 4 -y, 5 (+1,+1), 6 (-1,+1), 7 (-1,-1), 8 (+1,-1);
// population k of node (x, y) is g[k * n + x + nx * y]
__constant int CX[9] = {0, 1, 0, -1, 0, 1, -1, -1, 1};
__constant int CY[9] = {0, 0, 1, 0, -1, 1, 1, -1, -1};

__kernel void trt_periodic(__global const REAL* src, __global REAL* dst, const int nx, const int ny,
                           const REAL omega_p, const REAL omega_m) {
  const int x = get_global_id(0), y = get_global_id(1);
  if (x >= nx || y >= ny) return;  // the launch is rounded up to whole work groups
  const long n = (long)nx * ny;
  REAL g[9];
  for (int k = 0; k < 9; ++k) g[k] = src[k * n + x + (long)nx * y];
  const REAL drho = ((g[0] + g[1]) + (g[2] + g[3])) + ((g[4] + g[5]) + (g[6] + g[7])) + g[8];
  const REAL rho = (REAL)1 + drho;
  const REAL jx = (g[1] - g[3]) + (g[5] - g[7]) + (g[8] - g[6]);
  const REAL jy = (g[2] - g[4]) + (g[5] - g[7]) + (g[6] - g[8]);
  const REAL inv_rho = (REAL)1 / rho;
  const REAL ux = jx * inv_rho, uy = jy * inv_rho;
  const REAL w0 = (REAL)4 / (REAL)9, w1 = (REAL)1 / (REAL)9, w2 = (REAL)1 / (REAL)36;
  const REAL uu15 = (REAL)1.5 * (ux * ux + uy * uy);
  const REAL cu[4] = {ux, uy, ux + uy, uy - ux};
  const REAL wp[4] = {w1, w1, w2, w2};
  const int a[4] = {1, 2, 5, 6}, b[4] = {3, 4, 7, 8};
  const REAL eq0 = w0 * (drho - rho * uu15);
  g[0] -= omega_p * (g[0] - eq0);
  for (int p = 0; p < 4; ++p) {
    const REAL eqp = wp[p] * (drho + rho * ((REAL)4.5 * cu[p] * cu[p] - uu15));
    const REAL eqm = wp[p] * rho * (REAL)3 * cu[p];
    const REAL gp = (REAL)0.5 * (g[a[p]] + g[b[p]]) - eqp;
    const REAL gm = (REAL)0.5 * (g[a[p]] - g[b[p]]) - eqm;
    g[a[p]] -= omega_p * gp + omega_m * gm;
    g[b[p]] -= omega_p * gp - omega_m * gm;
  }
  for (int k = 0; k < 9; ++k) {
    int xd = x + CX[k], yd = y + CY[k];
    xd = xd < 0 ? xd + nx : (xd >= nx ? xd - nx : xd);
    yd = yd < 0 ? yd + ny : (yd >= ny ? yd - ny : yd);
    dst[k * n + xd + (long)nx * yd] = g[k];
  }
}
