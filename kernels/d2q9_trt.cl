// D2Q9 TRT collide-and-stream on shifted populations g_i = f_i - w_i, two lattices: each
// fluid node collides what it holds (the populations that arrived at it, as the CPU solver's
// state holds them) and pushes each to its neighbour; a population pushed into a wall comes
// back to its node reversed (halfway bounce-back; from a moving wall with Ladd's momentum
// term, f_opp = f*_k - 2 w_k rho (c_k . u_w) / c_s^2, rho of the node's post-collision
// populations, in double as the CPU does it), one pushed into a free-slip wall is reflected
// specularly onto the node beside it along the wall (bounced back where that node is not
// fluid, at a corner), one pushed across a periodic side enters on the far side. The arithmetic is that of the CPU collider
// (src/lbm/collision.hpp, Collider<T, Op::trt, false, Force>) in the same order, with no
// contraction into fused multiply-adds, so both give the same bits. REAL is float or double
// (-DREAL=...).
#pragma OPENCL FP_CONTRACT OFF
// doubles: the storage (REAL_IS_DOUBLE), or the moving walls' momentum term whatever REAL is
#if defined(REAL_IS_DOUBLE) || defined(MOVING_WALLS)
#pragma OPENCL EXTENSION cl_khr_fp64 : enable
#endif

// directions: 0 rest, 1 +x, 2 +y, 3 -x, 4 -y, 5 (+1,+1), 6 (-1,+1), 7 (-1,-1), 8 (+1,-1);
// population k of node (x, y) is g[k * nx * ny + x + nx * y]
__constant int CX[9] = {0, 1, 0, -1, 0, 1, -1, -1, 1};
__constant int CY[9] = {0, 0, 1, 0, -1, 1, 1, -1, -1};
__constant int OPP[9] = {0, 3, 4, 1, 2, 7, 8, 5, 6};

#ifdef MOVING_WALLS
__constant double W[9] = {4.0 / 9, 1.0 / 9, 1.0 / 9, 1.0 / 9, 1.0 / 9, 1.0 / 36, 1.0 / 36, 1.0 / 36, 1.0 / 36};
#endif

// types: (nx + 2) x (ny + 2) padded nodes (the ghost layer included): 0 fluid, 1 wall at
// rest, 2 moving wall with the velocity u[2 p], u[2 p + 1] (wall_u holds doubles and is read
// only with MOVING_WALLS), 3 free slip with its normal along y, 4 free slip with its normal
// along x; periodic: bit 0 along x, bit 1 along y; has_force: the body force (fx, fy) is on
__kernel void trt_step(__global const REAL* src, __global REAL* dst, __global const uchar* types,
                       __global const uchar* wall_u, const int nx, const int ny, const int periodic,
                       const REAL omega_p, const REAL omega_m, const int has_force, const REAL fx, const REAL fy) {
  const int x = get_global_id(0), y = get_global_id(1);
  if (x >= nx || y >= ny) return;  // the launch is rounded up to whole work groups
  const int sx = nx + 2;
  if (types[(y + 1) * sx + x + 1] != 0) return;
  const long n = (long)nx * ny;
  REAL g[9];
  for (int k = 0; k < 9; ++k) g[k] = src[k * n + x + (long)nx * y];
  const REAL drho = ((g[0] + g[1]) + (g[2] + g[3])) + ((g[4] + g[5]) + (g[6] + g[7])) + g[8];
  const REAL rho = (REAL)1 + drho;
  const REAL jx = (g[1] - g[3]) + (g[5] - g[7]) + (g[8] - g[6]);
  const REAL jy = (g[2] - g[4]) + (g[5] - g[7]) + (g[6] - g[8]);
  const REAL inv_rho = (REAL)1 / rho;
  REAL ux = jx * inv_rho, uy = jy * inv_rho;
  if (has_force) {
    ux += (REAL)0.5 * fx * inv_rho;
    uy += (REAL)0.5 * fy * inv_rho;
  }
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
  if (has_force) {
    // Guo's source, symmetric part relaxed with (1 - w+/2), antisymmetric with (1 - w-/2)
    const REAL kp = (REAL)1 - (REAL)0.5 * omega_p, km = (REAL)1 - (REAL)0.5 * omega_m;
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
  for (int k = 0; k < 9; ++k) {
    int xd = x + CX[k], yd = y + CY[k];
    if (periodic & 1) xd = xd < 0 ? xd + nx : (xd >= nx ? xd - nx : xd);
    if (periodic & 2) yd = yd < 0 ? yd + ny : (yd >= ny ? yd - ny : yd);
    const int pd = (yd + 1) * sx + xd + 1;
    const uchar t = types[pd];
    if (t == 0) {
      dst[k * n + xd + (long)nx * yd] = g[k];
    } else if (t == 1) {
      dst[OPP[k] * n + x + (long)nx * y] = g[k];  // bounce back
    } else if (t >= 3) {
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
      if (xr >= 0 && yr >= 0 && xr < nx && yr < ny && types[(yr + 1) * sx + xr + 1] == 0)
        dst[kr * n + xr + (long)nx * yr] = g[k];
      else
        dst[OPP[k] * n + x + (long)nx * y] = g[k];  // a corner: bounce back, as the CPU does
    }
#ifdef MOVING_WALLS
    else {
      __global const double* u = (__global const double*)wall_u;
      double r = 1;
      for (int q = 0; q < 9; ++q) r += (double)g[q];
      dst[OPP[k] * n + x + (long)nx * y] =
          (REAL)((double)g[k] - 6.0 * W[k] * r * ((double)CX[k] * u[2 * pd] + (double)CY[k] * u[2 * pd + 1]));
    }
#endif
  }
}
