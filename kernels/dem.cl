// The grains on the device: the contact law of grain pairs and grain-wall contacts and the
// velocity Verlet pass of src/dem (contacts.cpp, integrate.cpp), operation for operation in
// double (no contraction), each grain summing its contacts in the order the host's single
// thread adds them: the pairs where it is the second grain in pair order, then the sum of its
// own pairs (from +0, in order), then its walls. So a step is dem::step's on one thread to
// the bit. The neighbour list is built here too (nb_*, at the end), the same as the host's.
//
// H: the grains as the contacts read them, 8 doubles a grain: x, y, the velocity predicted at
// the step's end (vx, vy, omega), r, 2 spare. ROLL: rolling resistance (mu_r > 0).
#pragma OPENCL FP_CONTRACT OFF
#pragma OPENCL EXTENSION cl_khr_fp64 : enable

// the material and step (DeviceGrains::Impl::upload_params)
#define D_KN 0
#define D_KT 1
#define D_MU 2
#define D_MU_R 3
#define D_IR0 4    // the rolling inertia factor: I + m r^2 = ir0 r^4
#define D_ETA_R 5
#define D_BAND 6   // the gap within which a dashpot share may act, m
#define D_GX 7     // gravity on a grain of unit mass (buoyant when submerged), m/s^2
#define D_GY 8
#define D_LIM 9    // (half the skin)^2: a grain further than this from the list's build: rebuild
#define D_ZETA 10  // the normal damping ratio (a pair's dashpot: 2 zeta sqrt(m* k_n))
#define D_SKIN 11  // the Verlet skin, m

// std::min, std::max, std::clamp as the host has them (the first argument on ties)
inline double smin(double a, double b) { return b < a ? b : a; }
inline double smax(double a, double b) { return a < b ? b : a; }
inline double sclamp(double v, double lo, double hi) { return v < lo ? lo : (hi < v ? hi : v); }

// dem::detail::onset_share
inline double onset_share(double delta, double vn, double dt) {
  const double avn = fabs(vn) * dt;
  if (delta >= 0.5 * avn) return 1.0;
  if (avn <= 0.0) return 0.0;
  return sclamp(0.5 + delta / avn, 0.0, 1.0);
}

// the closest point (cx, cy) of wall w (walls: ax, ay, bx, by of each) to (px, py)
// (dem::detail::closest_on_wall)
inline void closest_on_wall(__global const double* walls, int w, double px, double py, double* cx, double* cy) {
  const double ax = walls[4 * w], ay = walls[4 * w + 1], bx = walls[4 * w + 2], by = walls[4 * w + 3];
  const double ex = bx - ax, ey = by - ay;
  const double l2 = ex * ex + ey * ey;
  double t = l2 > 0 ? ((px - ax) * ex + (py - ay) * ey) / l2 : 0.0;
  t = sclamp(t, 0.0, 1.0);
  *cx = ax + t * ex;
  *cy = ay + t * ey;
}

// what a pair's law reads of its two grains (H), and how far apart they are
typedef struct {
  double vxi, vyi, wi, ri, vxj, vyj, wj, rj;
  double dx, dy, d2, rs;  // j's centre from i's, its square, the contact distance
  int touch, near;        // in contact; within the dashpot's band
} Pair;
inline Pair pair_at(__global const double* H, int i, int j, double band) {
  Pair q;
  q.vxi = H[8 * i + 2];
  q.vyi = H[8 * i + 3];
  q.wi = H[8 * i + 4];
  q.ri = H[8 * i + 5];
  q.vxj = H[8 * j + 2];
  q.vyj = H[8 * j + 3];
  q.wj = H[8 * j + 4];
  q.rj = H[8 * j + 5];
  q.dx = H[8 * j + 0] - H[8 * i + 0];
  q.dy = H[8 * j + 1] - H[8 * i + 1];
  q.d2 = q.dx * q.dx + q.dy * q.dy;
  q.rs = q.ri + q.rj;
  q.touch = q.d2 < q.rs * q.rs;
  const double rb = q.rs + band;
  q.near = q.d2 < rb * rb;
  return q;
}

// A pair's law as pair_block (contacts.cpp) has it, with rolling resistance when `roll_on`:
// the forces into F[4 p ..] (on i along x and y, the torques on i and j), the springs advanced
void pair_block(__global const double* H, int i, int j, long p, __global const double* cn, __global double* xi,
                __global double* roll, __constant const double* D, double dt, int roll_on, __global double* F) {
  const double kn = D[D_KN], kt = D[D_KT], mu = D[D_MU], mu_r = D[D_MU_R], ir0 = D[D_IR0], eta_r = D[D_ETA_R],
               band = D[D_BAND];
  const double kr0 = 2.25 * kn * mu_r * mu_r;
  const Pair q = pair_at(H, i, j, band);
  const double vxi = q.vxi, vyi = q.vyi, wi = q.wi, ri = q.ri, vxj = q.vxj, vyj = q.vyj, wj = q.wj, rj = q.rj;
  const double dx = q.dx, dy = q.dy, d2 = q.d2, rs = q.rs;
  const int touch = q.touch, near = q.near;
  const double sq = sqrt(d2);
  const double inv = 1.0 / sq;
  const double d = touch ? d2 * inv : sq;
  const double nx = touch ? dx * inv : dx / sq, ny = touch ? dy * inv : dy / sq;
  const double rvx = vxi - vxj, rvy = vyi - vyj;
  const double vn = rvx * nx + rvy * ny;
  const double delta = rs - d;
  const double avn = fabs(vn) * dt;
  const double sh0 = 0.5 + delta / avn;
  const double shc = sh0 < 0.0 ? 0.0 : (sh0 > 1.0 ? 1.0 : sh0);
  const double share = delta >= 0.5 * avn ? 1.0 : (avn <= 0.0 ? 0.0 : shc);
  const double dash = cn[p] * vn * share;
  const double fn_t = kn * delta + dash;
  const double fn_any = touch ? fn_t : (near ? dash : 0.0);
  const double fn = fn_any > 0 ? fn_any : 0.0;
  const double fn_pos = fn_t > 0 ? fn_t : 0.0;
  const double vt = -rvx * ny + rvy * nx + (wi * ri + wj * rj);
  const double x = xi[p] + vt * dt;
  const double ft0 = -kt * x;
  const double fmax = mu * fn_pos;
  const double ftc = smin(smax(ft0, -fmax), fmax);
  const double xn = ftc == ft0 ? x : -ftc / kt;
  xi[p] = touch ? xn : 0.0;
  const double ft = touch ? ftc : 0.0;
  double mr = 0.0;
  if (roll_on) {
    const double r_eff = ri * rj / rs;
    const double kr = kr0 * r_eff * r_eff;
    const double a = roll[p] + (wi - wj) * dt;
    const double mm = -kr * a;
    const double mmax = mu_r * r_eff * fn_pos;
    const int cap = fabs(mm) > mmax;
    const double mc = cap ? copysign(mmax, mm) : mm;
    const double ac = cap ? (kr > 0 ? -mc / kr : 0.0) : a;
    const double ri2 = ri * ri, rj2 = rj * rj;
    const double iri = ir0 * ri2 * ri2, irj = ir0 * rj2 * rj2;
    const double i_r = iri * irj / (iri + irj);
    const double cr = eta_r * 2.0 * sqrt(i_r * kr);
    roll[p] = touch ? ac : 0.0;
    mr = touch ? (cap ? mc : mc - cr * (wi - wj)) : 0.0;
  } else {
    roll[p] = touch ? roll[p] : 0.0;
  }
  F[4 * p + 0] = -fn * nx - ft * ny;
  F[4 * p + 1] = -fn * ny + ft * nx;
  F[4 * p + 2] = ri * ft + mr;
  F[4 * p + 3] = rj * ft - mr;
}

// Every candidate pair's forces: without rolling resistance the host's common path
// (pair_common: pairs in touch past the dashpot's onset, and far pairs) and pair_block for
// the rest (in the dashpot band or within half a step of touching); with it pair_block.
// dt: the time the springs advance by (0: the forces of the state as it is).
__kernel void dem_pairs(__global const double* H, __global const int* pi, __global const int* pj,
                        __global const double* cn, __global double* xi, __global double* roll,
                        __constant const double* D, const double dt, const int np, __global double* F) {
  const int p = get_global_id(0);
  if (p >= np) return;
  const int i = pi[p], j = pj[p];
#ifdef ROLL
  pair_block(H, i, j, p, cn, xi, roll, D, dt, 1, F);
#else
  const double kn = D[D_KN], kt = D[D_KT], mu = D[D_MU], band = D[D_BAND];
  const Pair q = pair_at(H, i, j, band);
  const double vxi = q.vxi, vyi = q.vyi, wi = q.wi, ri = q.ri, vxj = q.vxj, vyj = q.vyj, wj = q.wj, rj = q.rj;
  const double dx = q.dx, dy = q.dy, d2 = q.d2, rs = q.rs;
  const int touch = q.touch, near = q.near;
  const double sq = sqrt(d2);
  const double inv = 1.0 / sq;
  const double d = d2 * inv;
  const double nx = dx * inv, ny = dy * inv;
  const double rvx = vxi - vxj, rvy = vyi - vyj;
  const double vn = rvx * nx + rvy * ny;
  const double delta = rs - d;
  const double avn = fabs(vn) * dt;
  const int full = delta >= 0.5 * avn;
  if ((touch && !full) || (!touch && near)) {
    pair_block(H, i, j, p, cn, xi, roll, D, dt, 0, F);
    return;
  }
  const double dash = cn[p] * vn;
  const double fn_t = kn * delta + dash;
  const double fn = touch && fn_t > 0 ? fn_t : 0.0;
  const double fn_pos = fn_t > 0 ? fn_t : 0.0;
  const double vt = -rvx * ny + rvy * nx + (wi * ri + wj * rj);
  const double x = xi[p] + vt * dt;
  const double ft0 = -kt * x;
  const double fmax = mu * fn_pos;
  const double ftc = smin(smax(ft0, -fmax), fmax);
  const int slide = touch && !(ftc == ft0);
  xi[p] = touch ? (slide ? -ftc / kt : x) : 0.0;
  const double ft = touch ? ftc : 0.0;
  roll[p] = touch ? roll[p] : 0.0;
  F[4 * p + 0] = -fn * nx - ft * ny;
  F[4 * p + 1] = -fn * ny + ft * nx;
  F[4 * p + 2] = ri * ft;
  F[4 * p + 3] = rj * ft;
#endif
}

// Every grain-wall candidate (accumulate_contacts' wall loop): its force into WF[3 p ..] and
// how it adds (kind[p]: 0 nothing, 1 the gap's dashpot subtracted along x and y, 2 the
// contact's force and torque added). walls: ax, ay, bx, by of each wall.
__kernel void dem_walls(__global const double* H, __global const int* wi, __global const int* ww,
                        __global const double* wcn, __global double* wxi, __global double* wroll,
                        __global const double* walls, __global const uchar* active, __constant const double* D,
                        const double dt, const int nw, __global double* WF, __global uchar* kind) {
  const int p = get_global_id(0);
  if (p >= nw) return;
  const int i = wi[p], w = ww[p];
  kind[p] = 0;
  if (!active[w]) {
    wxi[p] = 0.0;
    wroll[p] = 0.0;
    return;
  }
  const double px = H[8 * i + 0], py = H[8 * i + 1];
  double cx, cy;
  closest_on_wall(walls, w, px, py, &cx, &cy);
  const double dx = cx - px, dy = cy - py;
  const double d2 = dx * dx + dy * dy;
  if (d2 == 0.0) return;
  const double r = H[8 * i + 5];
  if (d2 >= r * r) {
    wxi[p] = 0.0;
    wroll[p] = 0.0;
    const double rb = r + D[D_BAND];
    if (d2 >= rb * rb) return;
    const double d = sqrt(d2);
    const double nx = dx / d, ny = dy / d;
    const double vn = H[8 * i + 2] * nx + H[8 * i + 3] * ny;
    const double f = wcn[p] * vn * onset_share(r - d, vn, dt);  // gap_dashpot
    const double fn = f > 0 ? f : 0.0;
    WF[3 * p + 0] = fn * nx;
    WF[3 * p + 1] = fn * ny;
    kind[p] = 1;
    return;
  }
  const double d = sqrt(d2);
  const double nx = dx / d, ny = dy / d;
  const double vn = H[8 * i + 2] * nx + H[8 * i + 3] * ny;
  const double vt = -H[8 * i + 2] * ny + H[8 * i + 3] * nx + H[8 * i + 4] * H[8 * i + 5];
  const double w_rel = H[8 * i + 4];
  // dem::detail::contact_law, the wall's side: r_eff = r, i_r = ir0 r^4
  const double kn = D[D_KN], kt = D[D_KT], mu = D[D_MU], mu_r = D[D_MU_R], eta_r = D[D_ETA_R];
  const double delta = r - d;
  const double fn_raw = kn * delta + wcn[p] * vn * onset_share(delta, vn, dt);
  const double fn_pos = fn_raw > 0 ? fn_raw : 0.0;
  const double x = wxi[p] + vt * dt;
  const double ft = -kt * x;
  const double fmax = mu * fn_pos;
  const double ftc = smin(smax(ft, -fmax), fmax);
  wxi[p] = ftc == ft ? x : -ftc / kt;
  double mr = 0.0;
#ifdef ROLL
  {
    const double i_r = D[D_IR0] * r * r * r * r;
    const double kr = 2.25 * kn * mu_r * mu_r * r * r;
    double a = wroll[p] + w_rel * dt;
    double m = -kr * a;
    const double mmax = mu_r * r * fn_pos;
    const int cap = fabs(m) > mmax;
    if (cap) {
      m = copysign(mmax, m);
      a = kr > 0 ? -m / kr : 0.0;
    }
    const double cr = eta_r * 2.0 * sqrt(i_r * kr);
    wroll[p] = a;
    mr = cap ? m : m - cr * w_rel;
  }
#endif
  WF[3 * p + 0] = -fn_pos * nx - ftc * ny;
  WF[3 * p + 1] = -fn_pos * ny + ftc * nx;
  WF[3 * p + 2] = H[8 * i + 5] * ftc + mr;
  kind[p] = 2;
}

// The contact forces on grain i, summed as the host's single thread does (see the top)
inline void contact_sum(int i, __global const int* i_start, __global const int* j_start,
                        __global const int* j_pairs, __global const int* w_start, __global const double* F,
                        __global const double* WF, __global const uchar* kind, double* ax, double* ay, double* at) {
  double x = 0.0, y = 0.0, t = 0.0;
  for (int q = j_start[i]; q < j_start[i + 1]; ++q) {
    const long p = j_pairs[q];
    x -= F[4 * p + 0];
    y -= F[4 * p + 1];
    t += F[4 * p + 3];
  }
  if (i_start[i] < i_start[i + 1]) {
    double sx = 0.0, sy = 0.0, st = 0.0;
    for (long p = i_start[i]; p < i_start[i + 1]; ++p) {
      sx += F[4 * p + 0];
      sy += F[4 * p + 1];
      st += F[4 * p + 2];
    }
    x += sx;
    y += sy;
    t += st;
  }
  for (int q = w_start[i]; q < w_start[i + 1]; ++q) {
    if (kind[q] == 1) {
      x -= WF[3 * q + 0];
      y -= WF[3 * q + 1];
    } else if (kind[q] == 2) {
      x += WF[3 * q + 0];
      y += WF[3 * q + 1];
      t += WF[3 * q + 2];
    }
  }
  *ax = x;
  *ay = y;
  *at = t;
}

// The forces of the state as it is (the first evaluation of a step() call whose forces are
// not current): the Reducer of integrate.cpp, kept in G (fx, fy, torque; 3 n)
__kernel void dem_forces(__global const int* i_start, __global const int* j_start, __global const int* j_pairs,
                         __global const int* w_start, __global const double* F, __global const double* WF,
                         __global const uchar* kind, __global const double* mass, __global const double* ext,
                         const int use_ext, __constant const double* D, const int n, __global double* G) {
  const int i = get_global_id(0);
  if (i >= n) return;
  double ax, ay, at;
  contact_sum(i, i_start, j_start, j_pairs, w_start, F, WF, kind, &ax, &ay, &at);
  double fx = mass[i] * D[D_GX] + (use_ext ? ext[3 * i] : 0.0);
  double fy = mass[i] * D[D_GY] + (use_ext ? ext[3 * i + 1] : 0.0);
  double tq = use_ext ? ext[3 * i + 2] : 0.0;
  fx += ax;
  fy += ay;
  tq += at;
  G[3 * i] = fx;
  G[3 * i + 1] = fy;
  G[3 * i + 2] = tq;
}

// One velocity Verlet pass (integrate.cpp's integrate<1, KICK2, DRIFT, EXT>): with kick2 the
// contact forces just evaluated are summed and the second half kick applied (and, without
// drift, kept in G); with drift the first half kick and the drift of the next step, H
// predicted; moved[0] = the least step_no of the passes whose drift took a grain half the skin
// from the list's build (or made it non-finite).
// S: x, y, vx, vy, omega, angle (6 n, by field); M: inverse mass, inverse inertia (2 n);
// X0: the positions at the list's build (2 n).
__kernel void dem_verlet(__global const int* i_start, __global const int* j_start, __global const int* j_pairs,
                         __global const int* w_start, __global const double* F, __global const double* WF,
                         __global const uchar* kind, __global const double* mass, __global const double* M,
                         __global const double* ext, __global double* S, __global double* G, __global double* H,
                         __global const double* X0, __global int* moved, __constant const double* D, const double dt,
                         const int kick2, const int drift, const int use_ext, const int n, const int step_no) {
  const int i = get_global_id(0);
  if (i >= n) return;
  const double h = 0.5 * dt;
  __global double* x = S;
  __global double* y = S + n;
  __global double* vx = S + 2 * n;
  __global double* vy = S + 3 * n;
  __global double* w = S + 4 * n;
  __global double* th = S + 5 * n;
  const double im = M[i], iI = M[n + i];
  double f0, f1, f2;
  if (kick2) {
    double ax, ay, at;
    contact_sum(i, i_start, j_start, j_pairs, w_start, F, WF, kind, &ax, &ay, &at);
    double gx = mass[i] * D[D_GX], gy = mass[i] * D[D_GY], gt = 0.0;
    if (use_ext) {
      gx += ext[3 * i];
      gy += ext[3 * i + 1];
      gt += ext[3 * i + 2];
    }
    gx += ax;
    gy += ay;
    gt += at;
    if (!drift) {
      G[3 * i] = gx;
      G[3 * i + 1] = gy;
      G[3 * i + 2] = gt;
    }
    vx[i] += h * gx * im;
    vy[i] += h * gy * im;
    w[i] += h * gt * iI;
    f0 = gx;
    f1 = gy;
    f2 = gt;
  } else {
    f0 = G[3 * i];
    f1 = G[3 * i + 1];
    f2 = G[3 * i + 2];
  }
  if (drift) {
    const double ax = f0 * im, ay = f1 * im, aw = f2 * iI;
    const double ux = vx[i] + h * ax, uy = vy[i] + h * ay, uw = w[i] + h * aw;
    vx[i] = ux;
    vy[i] = uy;
    w[i] = uw;
    const double nx = x[i] + dt * ux, ny = y[i] + dt * uy;
    H[8 * i] = nx;
    H[8 * i + 1] = ny;
    H[8 * i + 2] = ux + h * ax;
    H[8 * i + 3] = uy + h * ay;
    H[8 * i + 4] = uw + h * aw;
    x[i] = nx;
    y[i] = ny;
    th[i] += dt * uw;
    const double dx = nx - X0[i], dy = ny - X0[n + i];
    if (!(dx * dx + dy * dy <= D[D_LIM])) atomic_min(&moved[0], step_no);
  }
}

// H from the state as it is (x, y, vx, vy, omega; r stays): the forces of the present state
__kernel void dem_now(__global const double* S, __global double* H, const int n) {
  const int i = get_global_id(0);
  if (i >= n) return;
  H[8 * i] = S[i];
  H[8 * i + 1] = S[n + i];
  H[8 * i + 2] = S[2 * n + i];
  H[8 * i + 3] = S[3 * n + i];
  H[8 * i + 4] = S[4 * n + i];
}

// ---- The neighbour list, built on the device (dem::detail::rebuild, neighbours.cpp) ----
// The same list as the host's to the entry: every pair i < j with |x_j - x_i| < r_i + r_j +
// skin, sorted by (i, j); every grain-wall candidate of an active wall within r_i + skin,
// sorted by (grain, wall); the dashpots computed as the host does; the tangential and
// rolling history of a pair or wall contact in both the old and the new list carried. The
// candidates come from a uniform grid fixed at the start (cells at least the largest pair's
// cutoff, grains outside it in its edge cells): which cell a grain falls in changes how fast
// its neighbours are found, never which they are.

// what a kernel argument `grid` holds: its origin and cell size, m
#define G_X0 0
#define G_Y0 1
#define G_H 2

__kernel void nb_zero(__global int* a, const int m) {
  const int k = get_global_id(0);
  if (k < m) a[k] = 0;
}

// the cell of a coordinate, clamped into 0 .. cells - 1 (non-finite: cell 0)
inline int nb_axis(double v, double v0, double h, int cells) {
  const double f = (v - v0) / h;
  if (!(f >= 0.0)) return 0;
  if (f >= (double)(cells - 1)) return cells - 1;
  return (int)f;
}

// each grain's cell, and the grains of each cell counted
__kernel void nb_bin(__global const double* S, __constant const double* grid, const int gnx, const int gny,
                     const int n, __global int* cell, __global int* count) {
  const int i = get_global_id(0);
  if (i >= n) return;
  const int cx = nb_axis(S[i], grid[G_X0], grid[G_H], gnx), cy = nb_axis(S[n + i], grid[G_Y0], grid[G_H], gny);
  const int c = cy * gnx + cx;
  cell[i] = c;
  atomic_inc(&count[c]);
}

// out[k] = in[0] + .. + in[k - 1] for k = 0 .. m (one work group of SCAN_WG items)
#define SCAN_WG 256
__kernel void nb_scan(__global const int* in, const int m, __global int* out) {
  __local int part[SCAN_WG];
  const int t = get_local_id(0);
  const int lo = (int)((long)m * t / SCAN_WG), hi = (int)((long)m * (t + 1) / SCAN_WG);
  int s = 0;
  for (int k = lo; k < hi; ++k) s += in[k];
  part[t] = s;
  barrier(CLK_LOCAL_MEM_FENCE);
  if (t == 0) {
    int acc = 0;
    for (int k = 0; k < SCAN_WG; ++k) {
      const int v = part[k];
      part[k] = acc;
      acc += v;
    }
    out[m] = acc;
  }
  barrier(CLK_LOCAL_MEM_FENCE);
  int acc = part[t];
  for (int k = lo; k < hi; ++k) {
    const int v = in[k];
    out[k] = acc;
    acc += v;
  }
}

// each cell's grains (in no particular order) at sorted[start[c] ..]; fill starts at zero
__kernel void nb_place(__global const int* cell, __global const int* start, const int n, __global int* fill,
                       __global int* sorted) {
  const int i = get_global_id(0);
  if (i >= n) return;
  const int c = cell[i];
  sorted[start[c] + atomic_inc(&fill[c])] = i;
}

// the candidates j > i of grain i, each passed to `use` (a macro body), in cell order
#define NB_CANDIDATES(use)                                                                        \
  {                                                                                               \
    const int c = cell[i], cx = c % gnx, cy = c / gnx;                                            \
    const double xi_ = S[i], yi_ = S[n + i], ri_ = H[8 * i + 5];                                  \
    for (int yy = max(0, cy - 1); yy <= min(gny - 1, cy + 1); ++yy)                               \
      for (int xx = max(0, cx - 1); xx <= min(gnx - 1, cx + 1); ++xx) {                           \
        const int k = yy * gnx + xx;                                                              \
        for (int q = start[k]; q < start[k + 1]; ++q) {                                           \
          const int j = sorted[q];                                                                \
          if (j <= i) continue;                                                                   \
          const double dx = S[j] - xi_, dy = S[n + j] - yi_;                                      \
          const double cut = ri_ + H[8 * j + 5] + skin;                                           \
          if (dx * dx + dy * dy < cut * cut) use;                                                 \
        }                                                                                         \
      }                                                                                           \
  }

// is wall w a candidate of grain i (active, its closest point within r + skin)
inline int nb_wall_near(__global const double* walls, __global const uchar* active, int w, double px, double py,
                        double r, double skin) {
  if (!active[w]) return 0;
  double cx, cy;
  closest_on_wall(walls, w, px, py, &cx, &cy);
  const double dx = cx - px, dy = cy - py;
  const double cut = r + skin;
  return !(dx * dx + dy * dy >= cut * cut);
}

// how many pairs and wall candidates each grain has as the first of the pair
__kernel void nb_count(__global const double* S, __global const double* H, __global const int* cell,
                       __global const int* start, __global const int* sorted, const int gnx, const int gny,
                       __global const double* walls, __global const uchar* active, const int nwalls,
                       __constant const double* D, const int n, __global int* np_of, __global int* nw_of) {
  const int i = get_global_id(0);
  if (i >= n) return;
  const double skin = D[D_SKIN];
  int count = 0;
  NB_CANDIDATES(++count)
  np_of[i] = count;
  int w_count = 0;
  for (int w = 0; w < nwalls; ++w) w_count += nb_wall_near(walls, active, w, S[i], S[n + i], H[8 * i + 5], skin);
  nw_of[i] = w_count;
}

// grain i's pairs at i_start[i] .. sorted by j, their dashpots, the history of those the old
// list had (o_*); its wall candidates at w_start[i] .., likewise
__kernel void nb_fill(__global const double* S, __global const double* H, __global const int* cell,
                      __global const int* start, __global const int* sorted, const int gnx, const int gny,
                      __global const double* walls, __global const uchar* active, const int nwalls,
                      __constant const double* D, __global const double* mass, const int n,
                      __global const int* i_start, __global const int* w_start, __global const int* o_i_start,
                      __global const int* o_pj, __global const double* o_xi, __global const double* o_roll,
                      __global const int* o_w_start, __global const int* o_ww, __global const double* o_wxi,
                      __global const double* o_wroll, __global int* pi, __global int* pj, __global double* cn,
                      __global double* xi, __global double* roll, __global int* wi, __global int* ww,
                      __global double* wcn, __global double* wxi, __global double* wroll) {
  const int i = get_global_id(0);
  if (i >= n) return;
  const double skin = D[D_SKIN], zeta = D[D_ZETA], kn = D[D_KN];
  const int lo = i_start[i], hi = i_start[i + 1];
  int at = lo;
  NB_CANDIDATES(pj[at++] = j)
  for (int p = lo + 1; p < hi; ++p) {  // insertion sort by j
    const int v = pj[p];
    int q = p;
    for (; q > lo && pj[q - 1] > v; --q) pj[q] = pj[q - 1];
    pj[q] = v;
  }
  const double mi = mass[i];
  int o = o_i_start[i];
  const int o_hi = o_i_start[i + 1];
  for (int p = lo; p < hi; ++p) {
    const int j = pj[p];
    const double mj = mass[j];
    pi[p] = i;
    cn[p] = 2.0 * zeta * sqrt(mi * mj / (mi + mj) * kn);
    while (o < o_hi && o_pj[o] < j) ++o;
    const int kept = o < o_hi && o_pj[o] == j;
    xi[p] = kept ? o_xi[o] : 0.0;
    roll[p] = kept ? o_roll[o] : 0.0;
  }
  int q = w_start[i];
  int ow = o_w_start[i];
  const int ow_hi = o_w_start[i + 1];
  for (int w = 0; w < nwalls; ++w) {
    if (!nb_wall_near(walls, active, w, S[i], S[n + i], H[8 * i + 5], skin)) continue;
    wi[q] = i;
    ww[q] = w;
    wcn[q] = 2.0 * zeta * sqrt(mi * kn);
    while (ow < ow_hi && o_ww[ow] < w) ++ow;
    const int kept = ow < ow_hi && o_ww[ow] == w;
    wxi[q] = kept ? o_wxi[ow] : 0.0;
    wroll[q] = kept ? o_wroll[ow] : 0.0;
    ++q;
  }
}

// the pairs of each grain as the second one: counted, then placed, then put in pair order
__kernel void nb_count_j(__global const int* pj, const int np, __global int* count) {
  const int p = get_global_id(0);
  if (p < np) atomic_inc(&count[pj[p]]);
}
__kernel void nb_place_j(__global const int* pj, __global const int* j_start, const int np, __global int* fill,
                         __global int* j_pairs) {
  const int p = get_global_id(0);
  if (p < np) j_pairs[j_start[pj[p]] + atomic_inc(&fill[pj[p]])] = p;
}
__kernel void nb_sort_j(__global const int* j_start, const int n, __global int* j_pairs) {
  const int i = get_global_id(0);
  if (i >= n) return;
  const int lo = j_start[i], hi = j_start[i + 1];
  for (int p = lo + 1; p < hi; ++p) {
    const int v = j_pairs[p];
    int q = p;
    for (; q > lo && j_pairs[q - 1] > v; --q) j_pairs[q] = j_pairs[q - 1];
    j_pairs[q] = v;
  }
}

// flag[0] = 1 when a grain sits further than half the skin from where the list was built
// (dem::detail::needs_rebuild); flag[1] = 1 when a grain's position is not finite
__kernel void nb_check(__global const double* S, __global const double* X0, __constant const double* D, const int n,
                       __global int* flag) {
  const int i = get_global_id(0);
  if (i >= n) return;
  const double dx = S[i] - X0[i], dy = S[n + i] - X0[n + i];
  if (dx * dx + dy * dy > D[D_LIM]) flag[0] = 1;
  if (!isfinite(S[i]) || !isfinite(S[n + i])) flag[1] = 1;
}

// The hydrodynamic forces of a fluid on the same device as the grains' external forces
// (coupling::Coupled::take_forces): ext = 0.5 (f + f_prev) times fs (forces) or ts
// (torques), then f_prev = f; on the first step f_prev = f. f: the fluid's discs' forces, 3
// doubles a grain, lattice units.
__kernel void dem_take_forces(__global const double* f, __global double* prev, const double fs, const double ts,
                              const int first, const int n, __global double* ext) {
  const int i = get_global_id(0);
  if (i >= n) return;
  for (int c = 0; c < 3; ++c) {
    const double a = f[3 * i + c];
    const double b = first ? a : prev[3 * i + c];
    ext[3 * i + c] = 0.5 * (a + b) * (c == 2 ? ts : fs);
    prev[3 * i + c] = a;
  }
}

// ---- what a coupled step needs of the grains on the device (coupling::DeviceLink) ----

// The largest squared displacement of a grain from P (x then y, n each) to now, as
// coupling::Coupled::step takes it on the host (a NaN is passed over), into out[0]; one work
// group of SCAN_WG items (a maximum is the same in any order).
__kernel __attribute__((reqd_work_group_size(SCAN_WG, 1, 1))) void dem_max_move(__global const double* S,
                                                                                __global const double* P, const int n,
                                                                                __global double* out) {
  __local double part[SCAN_WG];
  const int t = get_local_id(0);
  double m = 0.0;
  for (int i = t; i < n; i += SCAN_WG) {
    const double dx = S[i] - P[i], dy = S[n + i] - P[n + i];
    m = smax(m, dx * dx + dy * dy);
  }
  part[t] = m;
  barrier(CLK_LOCAL_MEM_FENCE);
  for (int w = SCAN_WG / 2; w > 0; w /= 2) {
    if (t < w) part[t] = smax(part[t], part[t + w]);
    barrier(CLK_LOCAL_MEM_FENCE);
  }
  if (t == 0) out[0] = part[0];
}

// The grains as the discs of a fluid on the same device (coupling::Coupled::place_discs):
// 6 doubles a disc, the centre in lattice units (x - ox) / dx - 0.5, the radius the fluid
// sees hr r / dx, the velocity v / vs, the rotation omega dt.
__kernel void dem_discs(__global const double* S, __global const double* H, const double ox, const double oy,
                        const double dx, const double hr, const double vs, const double dt, const int n,
                        __global double* discs) {
  const int i = get_global_id(0);
  if (i >= n) return;
  discs[6 * i] = (S[i] - ox) / dx - 0.5;
  discs[6 * i + 1] = (S[n + i] - oy) / dx - 0.5;
  discs[6 * i + 2] = hr * H[8 * i + 5] / dx;
  discs[6 * i + 3] = S[2 * n + i] / vs;
  discs[6 * i + 4] = S[3 * n + i] / vs;
  discs[6 * i + 5] = S[4 * n + i] * dt;
}

// One step of every grain into slot `slot` of a ring of steps, 10 doubles a grain
// (coupling::Coupled::record): x, y, vx, vy, the external force, the contact force (the last
// substep's total less the weight and the external force), the weight m g buoy.
__kernel void dem_record(__global const double* S, __global const double* G, __global const double* ext,
                         __global const double* mass, const double gx, const double gy, const double buoy,
                         const int n, const int slot, __global double* ring) {
  const int i = get_global_id(0);
  if (i >= n) return;
  const double wx = mass[i] * gx * buoy, wy = mass[i] * gy * buoy;
  __global double* r = ring + ((long)slot * n + i) * 10;
  r[0] = S[i];
  r[1] = S[n + i];
  r[2] = S[2 * n + i];
  r[3] = S[3 * n + i];
  r[4] = ext[3 * i];
  r[5] = ext[3 * i + 1];
  r[6] = G[3 * i] - wx - ext[3 * i];
  r[7] = G[3 * i + 1] - wy - ext[3 * i + 1];
  r[8] = wx;
  r[9] = wy;
}
