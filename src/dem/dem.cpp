#include "dem/dem.hpp"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <numbers>
#include <omp.h>

#include "core/error.hpp"

namespace runout::dem {

double damping_ratio(double e) {
  const double l = std::log(e);
  return -l / std::sqrt(std::numbers::pi * std::numbers::pi + l * l);
}

double contact_time(const Material& m, double m_eff_si) {
  const double w0 = std::sqrt(m.kn_si / m_eff_si);
  const double z = damping_ratio(m.restitution);
  return std::numbers::pi / (w0 * std::sqrt(1.0 - z * z));
}

double disc_mass(double density_si, double r_si) { return density_si * std::numbers::pi * r_si * r_si; }

double time_step(const Material& m, double r_min_si, int steps_per_contact) {
  const double mass = disc_mass(m.density_si, r_min_si);
  return contact_time(m, 0.5 * mass) / steps_per_contact;
}

std::pair<double, double> gravity(double g_si, double slope_deg) {
  const double b = slope_deg * std::numbers::pi / 180.0;
  return {g_si * std::sin(b), -g_si * std::cos(b)};
}

Model make_model(Material material, std::vector<Wall> walls, double gx_si, double gy_si, double dt_si,
                 double skin_si, int threads) {
  Model m;
  m.material = material;
  m.walls = std::move(walls);
  m.gx_si = gx_si;
  m.gy_si = gy_si;
  m.dt_si = dt_si;
  m.skin_si = skin_si;
  m.threads = std::max(1, threads);
  m.zeta = damping_ratio(material.restitution);
  m.kt_si = material.kt_ratio * material.kn_si;
  return m;
}

State make_state(const Model& model, const std::vector<double>& x, const std::vector<double>& y,
                 const std::vector<double>& r) {
  State s;
  const std::size_t n = x.size();
  s.x = x;
  s.y = y;
  s.radius = r;
  s.vx.assign(n, 0.0);
  s.vy.assign(n, 0.0);
  s.angle.assign(n, 0.0);
  s.omega.assign(n, 0.0);
  s.fx.assign(n, 0.0);
  s.fy.assign(n, 0.0);
  s.torque.assign(n, 0.0);
  s.fx_ext.assign(n, 0.0);
  s.fy_ext.assign(n, 0.0);
  s.torque_ext.assign(n, 0.0);
  s.mass.resize(n);
  s.inertia.resize(n);
  for (std::size_t i = 0; i < n; ++i) {
    s.mass[i] = disc_mass(model.material.density_si, r[i]);
    s.inertia[i] = 0.5 * s.mass[i] * r[i] * r[i];
  }
  s.inv_mass.resize(n);
  s.inv_inertia.resize(n);
  for (std::size_t i = 0; i < n; ++i) {
    s.inv_mass[i] = 1.0 / s.mass[i];
    s.inv_inertia[i] = 1.0 / s.inertia[i];
  }
  s.wall_active.assign(model.walls.size(), 1);
  return s;
}

void set_wall_active(const Model& model, State& s, const std::string& name, bool active) {
  bool found = false;
  for (std::size_t w = 0; w < model.walls.size(); ++w)
    if (model.walls[w].name == name) {
      s.wall_active[w] = active ? 1 : 0;
      found = true;
      s.contacts.valid = false;  // the wall candidates hold active walls only
    }
  if (!found) throw Error(Exit::check_failed, "dem: no wall named '" + name + "'");
  s.forces_current = false;
}

namespace {

// relative normal speed up to which the dashpot onset correction is complete, m/s
constexpr double kBandSpeed = 20.0;

// closest point of segment w to (px, py)
inline void closest_on_wall(const Wall& w, double px, double py, double& cx, double& cy) {
  const double ex = w.bx_si - w.ax_si, ey = w.by_si - w.ay_si;
  const double l2 = ex * ex + ey * ey;
  double t = l2 > 0 ? ((px - w.ax_si) * ex + (py - w.ay_si) * ey) / l2 : 0.0;
  t = std::clamp(t, 0.0, 1.0);
  cx = w.ax_si + t * ex;
  cy = w.ay_si + t * ey;
}

// build the Verlet list from a cell grid with the grains counting-sorted by cell; carries the
// contact history of pairs present before and after
void rebuild(const Model& model, State& s) {
  const int n = int(size(s));
  ContactTable& c = s.contacts;
  const double skin = model.skin_si;
  double rmax = 0, xmin = 1e300, ymin = 1e300, xmax = -1e300, ymax = -1e300;
  for (int i = 0; i < n; ++i) {
    rmax = std::max(rmax, s.radius[i]);
    xmin = std::min(xmin, s.x[i]);
    xmax = std::max(xmax, s.x[i]);
    ymin = std::min(ymin, s.y[i]);
    ymax = std::max(ymax, s.y[i]);
  }
  // cell size: the largest pair cutoff; grow it if a few far grains would make the grid huge
  double h = 2 * rmax + skin;
  long nx = 1, ny = 1;
  for (;;) {
    nx = long((xmax - xmin) / h) + 1;
    ny = long((ymax - ymin) / h) + 1;
    if (nx * ny <= 4L * n + 1024) break;
    h *= 1.5;
  }
  // counting sort of the grains by cell
  std::vector<int> cell(n), start(nx * ny + 1, 0), sorted(n);
  for (int i = 0; i < n; ++i) {
    const long cx = long((s.x[i] - xmin) / h), cy = long((s.y[i] - ymin) / h);
    cell[i] = int(cy * nx + cx);
    ++start[cell[i] + 1];
  }
  for (long k = 0; k < nx * ny; ++k) start[k + 1] += start[k];
  {
    std::vector<int> fill(start.begin(), start.end() - 1);
    for (int i = 0; i < n; ++i) sorted[fill[cell[i]]++] = i;
  }
  const Material& mat = model.material;
  const double zeta = model.zeta;
  // candidate pairs per thread over contiguous ranges of i, concatenated in order
  const int T = model.threads;
  std::vector<std::vector<int>> lpi(T), lpj(T);
#pragma omp parallel num_threads(T)
  {
    const int t = omp_get_thread_num();
    const int nt = omp_get_num_threads();
    const int lo = int(long(n) * t / nt), hi = int(long(n) * (t + 1) / nt);
    std::vector<int> js;
    for (int i = lo; i < hi; ++i) {
      const long cx = cell[i] % nx, cy = cell[i] / nx;
      js.clear();
      for (long yy = std::max(0L, cy - 1); yy <= std::min(ny - 1, cy + 1); ++yy)
        for (long xx = std::max(0L, cx - 1); xx <= std::min(nx - 1, cx + 1); ++xx) {
          const long k = yy * nx + xx;
          for (int q = start[k]; q < start[k + 1]; ++q) {
            const int j = sorted[q];
            if (j <= i) continue;
            const double dx = s.x[j] - s.x[i], dy = s.y[j] - s.y[i];
            const double cut = s.radius[i] + s.radius[j] + skin;
            if (dx * dx + dy * dy < cut * cut) js.push_back(j);
          }
        }
      std::sort(js.begin(), js.end());
      for (int j : js) {
        lpi[t].push_back(i);
        lpj[t].push_back(j);
      }
    }
  }
  std::vector<int> npi, npj;
  for (int t = 0; t < T; ++t) {
    npi.insert(npi.end(), lpi[t].begin(), lpi[t].end());
    npj.insert(npj.end(), lpj[t].begin(), lpj[t].end());
  }
  const std::size_t np = npi.size();
  std::vector<double> ncn(np), nxi(np, 0.0), nroll(np, 0.0);
  // carry the history: both lists sorted by (i, j)
  std::size_t q = 0;
  for (std::size_t p = 0; p < np; ++p) {
    const int i = npi[p], j = npj[p];
    const double mi = s.mass[i], mj = s.mass[j];
    ncn[p] = 2.0 * zeta * std::sqrt(mi * mj / (mi + mj) * mat.kn_si);
    while (q < c.pi.size() && (c.pi[q] < i || (c.pi[q] == i && c.pj[q] < j))) ++q;
    if (q < c.pi.size() && c.pi[q] == i && c.pj[q] == j) {
      nxi[p] = c.xi[q];
      nroll[p] = c.roll[q];
    }
  }
  c.pi.swap(npi);
  c.pj.swap(npj);
  c.cn.swap(ncn);
  c.xi.swap(nxi);
  c.roll.swap(nroll);
  // grain-wall candidates
  std::vector<int> nwi, nww;
  std::vector<double> nwcn, nwxi, nwroll;
  std::size_t qw = 0;
  for (int i = 0; i < n; ++i) {
    for (int w = 0; w < int(model.walls.size()); ++w) {
      if (!s.wall_active[w]) continue;
      double cx, cy;
      closest_on_wall(model.walls[w], s.x[i], s.y[i], cx, cy);
      const double dx = cx - s.x[i], dy = cy - s.y[i];
      const double cut = s.radius[i] + skin;
      if (dx * dx + dy * dy >= cut * cut) continue;
      nwi.push_back(i);
      nww.push_back(w);
      nwcn.push_back(2.0 * zeta * std::sqrt(s.mass[i] * mat.kn_si));
      while (qw < c.wi.size() && (c.wi[qw] < i || (c.wi[qw] == i && c.ww[qw] < w))) ++qw;
      const bool kept = qw < c.wi.size() && c.wi[qw] == i && c.ww[qw] == w;
      nwxi.push_back(kept ? c.wxi[qw] : 0.0);
      nwroll.push_back(kept ? c.wroll[qw] : 0.0);
    }
  }
  c.wi.swap(nwi);
  c.ww.swap(nww);
  c.wcn.swap(nwcn);
  c.wxi.swap(nwxi);
  c.wroll.swap(nwroll);
  c.x0 = s.x;
  c.y0 = s.y;
  c.valid = true;
  ++c.rebuilds;
}

// The dashpot force jumps to c_n v_n when a contact starts and from -c_n v_n to zero when it
// ends; a force evaluation stands for the kick interval [t - dt/2, t + dt/2], so the dashpot
// is weighted by the share of that interval the contact is active, from the linearly
// extrapolated overlap delta + v_n s. This removes the O(dt) impulse error of the jump
// (about 2 zeta w0 dt of the collision impulse: +-15 % on e = 0.26 at t_c/40, depending on the
// phase of the first touch) and leaves the law unchanged everywhere else.
inline double onset_share(double delta, double vn, double dt) {
  const double avn = std::abs(vn) * dt;
  if (delta >= 0.5 * avn) return 1.0;
  if (avn <= 0.0) return 0.0;
  return std::clamp(0.5 + delta / avn, 0.0, 1.0);
}

// the share of the dashpot of a pair that does not overlap yet (or no longer), within half a
// step of touching; returns the normal force on i along -n (only the dashpot acts)
inline double gap_dashpot(double gap_delta, double vn, double cn, double dt) {
  return cn * vn * onset_share(gap_delta, vn, dt);
}

// the contact law for one contact; n points from grain i to the other body, delta > 0 is the
// overlap, (vn, vt) the relative velocity of i with respect to the other body at the contact
// (vn > 0 approaching), w_rel the relative angular velocity; updates the tangential and
// rolling springs and returns the force on i along n (negative: repulsion) and along t
struct ContactForce {
  double fn;   // repulsive normal force magnitude, N/m
  double ft;   // tangential force on i along t = (-n_y, n_x), N/m
  double mr;   // rolling resistance torque on i, N m/m
};

inline ContactForce contact_law(double delta, double vn, double vt, double w_rel, double cn, double kn, double kt,
                                double mu, double dt, double& xi, bool rolling, double mu_r, double r_eff,
                                double& roll) {
  ContactForce f;
  // normal: spring + dashpot (Cundall & Strack 1979; Luding 2008)
  f.fn = kn * delta + cn * vn * onset_share(delta, vn, dt);
  const double fn_pos = f.fn > 0 ? f.fn : 0.0;
  // tangential: history spring capped at the Coulomb limit (Cundall & Strack 1979)
  const double x = xi + vt * dt;
  const double ft = -kt * x;
  const double fmax = mu * fn_pos;
  const double ftc = std::min(std::max(ft, -fmax), fmax);
  xi = ftc == ft ? x : -ftc / kt;  // sliding: the spring keeps the Coulomb limit
  f.ft = ftc;
  f.mr = 0.0;
  // rolling: elastic-plastic spring (Ai et al. 2011)
  if (rolling) {
    const double kr = 2.25 * kn * mu_r * mu_r * r_eff * r_eff;
    double a = roll + w_rel * dt;
    double m = -kr * a;
    const double mmax = mu_r * r_eff * fn_pos;
    if (std::abs(m) > mmax) {
      m = std::copysign(mmax, m);
      a = kr > 0 ? -m / kr : 0.0;
    }
    roll = a;
    f.mr = m;
  }
  return f;
}

// Pair forces of pairs [b0, b0 + m) into fx/fy (force on i) and ti/tj (torques on i and j),
// branch-free so that the loop vectorizes (gathers of the packed grain data, masks for
// touching / within the dashpot band / far). The arithmetic is that of contact_law and
// gap_dashpot operation for operation (no contraction: -ffp-contract=off), so the result is
// the scalar kernel's bit for bit; far pairs give exact zeros. Also resets / advances the
// tangential and rolling springs of the pairs.
template <bool ROLL>
inline void pair_block(const double* __restrict H, const int* __restrict pi, const int* __restrict pj,
                       const double* __restrict cn, double* __restrict xi, double* __restrict roll, long b0, int m,
                       double kn, double kt, double mu, double mu_r, double dt, double band, double* __restrict bfx,
                       double* __restrict bfy, double* __restrict bti, double* __restrict btj) {
  const double kr0 = 2.25 * kn * mu_r * mu_r;
#pragma omp simd
  for (int q = 0; q < m; ++q) {
    const long p = b0 + q;
    const int i = pi[p], j = pj[p];
    const double xi_ = H[8 * i + 0], yi = H[8 * i + 1], vxi = H[8 * i + 2], vyi = H[8 * i + 3], wi = H[8 * i + 4],
                 ri = H[8 * i + 5];
    const double xj = H[8 * j + 0], yj = H[8 * j + 1], vxj = H[8 * j + 2], vyj = H[8 * j + 3], wj = H[8 * j + 4],
                 rj = H[8 * j + 5];
    const double dx = xj - xi_, dy = yj - yi;
    const double d2 = dx * dx + dy * dy;
    const double rs = ri + rj;
    const bool touch = d2 < rs * rs;
    const double rb = rs + band;
    const bool near = d2 < rb * rb;
    // touching: inv = 1/sqrt(d2), d = d2 inv, n = dx inv; in the band: d = sqrt(d2), n = dx / d
    const double sq = std::sqrt(d2);
    const double inv = 1.0 / sq;
    const double d = touch ? d2 * inv : sq;
    const double nx = touch ? dx * inv : dx / sq, ny = touch ? dy * inv : dy / sq;
    const double rvx = vxi - vxj, rvy = vyi - vyj;
    const double vn = rvx * nx + rvy * ny;
    const double delta = rs - d;
    // onset_share(delta, vn, dt)
    const double avn = std::abs(vn) * dt;
    const double sh0 = 0.5 + delta / avn;
    const double shc = sh0 < 0.0 ? 0.0 : (sh0 > 1.0 ? 1.0 : sh0);
    const double share = delta >= 0.5 * avn ? 1.0 : (avn <= 0.0 ? 0.0 : shc);
    const double dash = cn[p] * vn * share;
    const double fn_t = kn * delta + dash;
    const double fn = touch ? fn_t : (near ? dash : 0.0);
    // tangential history spring, capped (touching only)
    const double fn_pos = fn_t > 0 ? fn_t : 0.0;
    const double vt = -rvx * ny + rvy * nx + (wi * ri + wj * rj);
    const double x = xi[p] + vt * dt;
    const double ft0 = -kt * x;
    const double fmax = mu * fn_pos;
    const double ftc = std::min(std::max(ft0, -fmax), fmax);
    const double xn = ftc == ft0 ? x : -ftc / kt;
    xi[p] = touch ? xn : 0.0;
    const double ft = touch ? ftc : 0.0;
    double mr = 0.0;
    if constexpr (ROLL) {
      const double r_eff = ri * rj / rs;
      const double kr = kr0 * r_eff * r_eff;
      const double a = roll[p] + (wi - wj) * dt;
      const double mm = -kr * a;
      const double mmax = mu_r * r_eff * fn_pos;
      const bool cap = std::abs(mm) > mmax;
      const double mc = cap ? std::copysign(mmax, mm) : mm;
      const double ac = cap ? (kr > 0 ? -mc / kr : 0.0) : a;
      roll[p] = touch ? ac : 0.0;
      mr = touch ? mc : 0.0;
    } else {
      roll[p] = touch ? roll[p] : 0.0;  // as the scalar kernel: reset when apart, untouched else
    }
    bfx[q] = -fn * nx - ft * ny;
    bfy[q] = -fn * ny + ft * nx;
    bti[q] = ri * ft + mr;
    btj[q] = rj * ft - mr;
  }
}

// forces of all contacts into the per-thread accumulators; called inside a parallel region
// dt: the time the springs advance by (0 re-evaluates the forces of the current state)
template <bool ROLL>
void pair_forces(const Model& model, State& s, double* acc, int n, double dt) {
  const ContactTable& c = s.contacts;
  const Material& mat = model.material;
  const double kn = mat.kn_si, kt = model.kt_si, mu = mat.mu, mu_r = mat.mu_roll;
  const double band = 0.5 * kBandSpeed * model.dt_si;  // gap within which a dashpot share may act
  double* __restrict ax = acc;
  double* __restrict ay = acc + n;
  double* __restrict at = acc + 2 * n;
  const double* __restrict H = s.vpred.data();
  const int* pi = c.pi.data();
  const int* pj = c.pj.data();
  const double* cn = c.cn.data();
  double* xi = s.contacts.xi.data();
  double* roll = s.contacts.roll.data();
  const long np = long(c.pi.size());
  // this thread's contiguous share of the pairs; the pairs are sorted by i, so the forces on
  // i are summed in registers and stored once per grain
  const int tid = omp_get_thread_num(), nth = omp_get_num_threads();
  const long lo = np * tid / nth, hi = np * (tid + 1) / nth;
  constexpr int B = 256;
  alignas(64) double bfx[B], bfy[B], bti[B], btj[B];
  int cur = -1;
  double sx = 0, sy = 0, st = 0;  // running sums of the forces on cur
  for (long b0 = lo; b0 < hi; b0 += B) {
    const int m = int(std::min<long>(B, hi - b0));
    pair_block<ROLL>(H, pi, pj, cn, xi, roll, b0, m, kn, kt, mu, mu_r, dt, band, bfx, bfy, bti, btj);
    for (int q = 0; q < m; ++q) {
      const int i = pi[b0 + q], j = pj[b0 + q];
      if (i != cur) {
        if (cur >= 0) {
          ax[cur] += sx;
          ay[cur] += sy;
          at[cur] += st;
        }
        cur = i;
        sx = sy = st = 0;
      }
      sx += bfx[q];
      sy += bfy[q];
      st += bti[q];
      ax[j] -= bfx[q];
      ay[j] -= bfy[q];
      at[j] += btj[q];
    }
  }
  if (cur >= 0) {
    ax[cur] += sx;
    ay[cur] += sy;
    at[cur] += st;
  }
}

void accumulate_contacts(const Model& model, State& s, double* acc, int n, double dt) {
  const ContactTable& c = s.contacts;
  const Material& mat = model.material;
  const double kn = mat.kn_si, kt = model.kt_si, mu = mat.mu, mu_r = mat.mu_roll;
  const bool rolling = mu_r > 0;
  const double band = 0.5 * kBandSpeed * model.dt_si;  // gap within which a dashpot share may act
  double* __restrict ax = acc;
  double* __restrict ay = acc + n;
  double* __restrict at = acc + 2 * n;
  const double* __restrict H = s.vpred.data();
  if (rolling) pair_forces<true>(model, s, acc, n, dt);
  else pair_forces<false>(model, s, acc, n, dt);
  const long nw = long(c.wi.size());
  const int* wi = c.wi.data();
  const int* ww = c.ww.data();
  double* wxi = s.contacts.wxi.data();
  double* wroll = s.contacts.wroll.data();
#pragma omp for schedule(static) nowait
  for (long p = 0; p < nw; ++p) {
    const int i = wi[p];
    const Wall& wall = model.walls[ww[p]];
    if (!s.wall_active[ww[p]]) {
      wxi[p] = 0.0;
      wroll[p] = 0.0;
      continue;
    }
    double cx, cy;
    closest_on_wall(wall, H[8 * i + 0], H[8 * i + 1], cx, cy);
    const double dx = cx - H[8 * i + 0], dy = cy - H[8 * i + 1];
    const double d2 = dx * dx + dy * dy;
    if (d2 == 0.0) continue;
    if (d2 >= H[8 * i + 5] * H[8 * i + 5]) {
      wxi[p] = 0.0;
      wroll[p] = 0.0;
      const double rb = H[8 * i + 5] + band;
      if (d2 >= rb * rb) continue;
      const double d = std::sqrt(d2);
      const double nx = dx / d, ny = dy / d;
      const double fn = gap_dashpot(H[8 * i + 5] - d, H[8 * i + 2] * nx + H[8 * i + 3] * ny, c.wcn[p], dt);
      ax[i] -= fn * nx;
      ay[i] -= fn * ny;
      continue;
    }
    const double d = std::sqrt(d2);
    const double nx = dx / d, ny = dy / d;
    const double vn = H[8 * i + 2] * nx + H[8 * i + 3] * ny;
    const double vt = -H[8 * i + 2] * ny + H[8 * i + 3] * nx + H[8 * i + 4] * H[8 * i + 5];
    const ContactForce f = contact_law(H[8 * i + 5] - d, vn, vt, H[8 * i + 4], c.wcn[p], kn, kt, mu, dt, wxi[p], rolling, mu_r,
                                       H[8 * i + 5], wroll[p]);
    ax[i] += -f.fn * nx - f.ft * ny;
    ay[i] += -f.fn * ny + f.ft * nx;
    at[i] += H[8 * i + 5] * f.ft + f.mr;
  }
}

// reduce the per-thread accumulators of grain i in thread order (deterministic) and add
// gravity (the submerged weight when buoyant) and the external force
struct Reducer {
  const double* base;
  int n, nt;
  double gx, gy;
  inline void operator()(const State& s, int i, double& fx, double& fy, double& tq) const {
    fx = s.mass[i] * gx + (s.external ? s.fx_ext[i] : 0.0);
    fy = s.mass[i] * gy + (s.external ? s.fy_ext[i] : 0.0);
    tq = s.external ? s.torque_ext[i] : 0.0;
    for (int k = 0; k < nt; ++k) {
      const double* a = base + std::size_t(3) * n * k;
      fx += a[i];
      fy += a[n + i];
      tq += a[2 * n + i];
    }
  }
};

Reducer make_reducer(const Model& model, const State& s, int nt) {
  const double buoy = model.fluid_density_si > 0 ? 1.0 - model.fluid_density_si / model.material.density_si : 1.0;
  return Reducer{s.scratch.data(), int(size(s)), nt, model.gx_si * buoy, model.gy_si * buoy};
}

// contact forces of the current positions into this thread's accumulator; ends with a barrier.
// The accumulators are zero outside the contact phase: whoever reduces them (the Verlet pass,
// the first force evaluation) zeroes them (s.scratch is allocated zeroed).
void contact_phase(const Model& model, State& s, double dt) {
  const int n = int(size(s));
  double* acc = s.scratch.data() + std::size_t(3) * n * omp_get_thread_num();
  accumulate_contacts(model, s, acc, n, dt);
#pragma omp barrier
}

// does any grain sit further than half the skin from where the list was built
bool needs_rebuild(const Model& model, const State& s) {
  if (!s.contacts.valid) return true;
  const int n = int(size(s));
  const double lim = 0.25 * model.skin_si * model.skin_si;
  int bad = 0;
  for (int i = 0; i < n; ++i) {
    const double dx = s.x[i] - s.contacts.x0[i], dy = s.y[i] - s.contacts.y0[i];
    bad |= (dx * dx + dy * dy > lim);
  }
  return bad != 0;
}

}  // namespace

// One pass of velocity Verlet over grains [lo, hi): with KICK2 the forces of the new
// positions are reduced from the thread accumulators and the second half kick of the previous
// step applied; with DRIFT the first half kick and the drift of the next step follow, and the
// velocities the dashpots will see are predicted. Returns 1 when a grain left half the skin
// (or became non-finite).
template <bool KICK2, bool DRIFT, bool EXT>
int integrate(State& s, const Reducer& reduce, int lo, int hi, double dt, double lim) {
  const double h = 0.5 * dt;
  const int n = int(size(s));
  double* __restrict x = s.x.data();
  double* __restrict y = s.y.data();
  double* __restrict vx = s.vx.data();
  double* __restrict vy = s.vy.data();
  double* __restrict w = s.omega.data();
  double* __restrict th = s.angle.data();
  double* __restrict fx = s.fx.data();
  double* __restrict fy = s.fy.data();
  double* __restrict tq = s.torque.data();
  double* __restrict H = s.vpred.data();
  const double* __restrict x0 = s.contacts.x0.data();
  const double* __restrict y0 = s.contacts.y0.data();
  const double* __restrict im = s.inv_mass.data();
  const double* __restrict iI = s.inv_inertia.data();
  const double* __restrict m = s.mass.data();
  const double* __restrict ex = s.fx_ext.data();
  const double* __restrict ey = s.fy_ext.data();
  const double* __restrict et = s.torque_ext.data();
  double* __restrict a0 = s.scratch.data();
  int moved = 0;
#pragma omp simd reduction(| : moved)
  for (int i = lo; i < hi; ++i) {
    if constexpr (KICK2) {
      // thread order: deterministic for a given thread count
      double gx = m[i] * reduce.gx, gy = m[i] * reduce.gy, gt = 0.0;
      if constexpr (EXT) {
        gx += ex[i];
        gy += ey[i];
        gt += et[i];
      }
      for (int k = 0; k < reduce.nt; ++k) {
        double* a = a0 + std::size_t(3) * n * k;
        gx += a[i];
        gy += a[n + i];
        gt += a[2 * n + i];
        a[i] = a[n + i] = a[2 * n + i] = 0.0;  // ready for the next force evaluation
      }
      fx[i] = gx;
      fy[i] = gy;
      tq[i] = gt;
      vx[i] += h * gx * im[i];
      vy[i] += h * gy * im[i];
      w[i] += h * gt * iI[i];
    }
    if constexpr (DRIFT) {
      const double ax = fx[i] * im[i], ay = fy[i] * im[i], aw = tq[i] * iI[i];
      const double ux = vx[i] + h * ax, uy = vy[i] + h * ay, uw = w[i] + h * aw;
      vx[i] = ux;
      vy[i] = uy;
      w[i] = uw;
      // the dashpots see the velocity predicted at the end of the step, v(t) + dt a(t)
      const double nx = x[i] + dt * ux, ny = y[i] + dt * uy;
      H[8 * i] = nx;
      H[8 * i + 1] = ny;
      H[8 * i + 2] = ux + h * ax;
      H[8 * i + 3] = uy + h * ay;
      H[8 * i + 4] = uw + h * aw;
      x[i] = nx;
      y[i] = ny;
      th[i] += dt * uw;
      const double dx = nx - x0[i], dy = ny - y0[i];
      moved |= !(dx * dx + dy * dy <= lim);  // also catches NaN
    }
  }
  return moved;
}

namespace {
void step_plain(const Model& model, State& s, long nsteps);
}

void step(const Model& model, State& s, long nsteps) {
  if (s.wall_active.size() != model.walls.size()) s.wall_active.assign(model.walls.size(), 1);
  while (nsteps > 0) {
    // steps until the next timed wall removal
    long chunk = nsteps;
    for (std::size_t w = 0; w < model.walls.size(); ++w) {
      if (!s.wall_active[w] || !std::isfinite(model.walls[w].remove_at_si)) continue;
      const double wait = model.walls[w].remove_at_si - s.t_si;
      const long k = wait <= 0 ? 0 : long(std::ceil(wait / model.dt_si - 1e-9));
      chunk = std::min(chunk, k);
    }
    if (chunk == 0) {
      for (std::size_t w = 0; w < model.walls.size(); ++w)
        if (s.wall_active[w] && model.walls[w].remove_at_si <= s.t_si + 1e-9 * model.dt_si) {
          s.wall_active[w] = 0;
          s.contacts.valid = false;
          s.forces_current = false;
        }
      continue;
    }
    step_plain(model, s, chunk);
    nsteps -= chunk;
  }
}

namespace {
void step_plain(const Model& model, State& s, long nsteps) {
  const int n = int(size(s));
  const int T = model.threads;
  if (s.scratch.size() != std::size_t(3) * n * T) s.scratch.assign(std::size_t(3) * n * T, 0.0);
  if (s.vpred.size() != std::size_t(8) * n) s.vpred.assign(std::size_t(8) * n, 0.0);
  if (s.wall_active.size() != model.walls.size()) s.wall_active.assign(model.walls.size(), 1);
  if (nsteps <= 0) return;
  const double dt = model.dt_si;
  const bool ext = s.external;
  const double lim = 0.25 * model.skin_si * model.skin_si;
  bool finite = true;
  long done = 0;
  int moved[2] = {0, 0};  // any grain beyond half the skin, by step parity (shared)
#pragma omp parallel num_threads(T)
  {
    const int nt = omp_get_num_threads();
    const Reducer reduce = make_reducer(model, s, nt);
    // forces of the starting positions, once (velocities are full-step here)
    if (!s.forces_current) {
#pragma omp single
      {
        if (needs_rebuild(model, s)) rebuild(model, s);
        double* H = s.vpred.data();
        for (int i = 0; i < n; ++i) {
          H[8 * i] = s.x[i];
          H[8 * i + 1] = s.y[i];
          H[8 * i + 2] = s.vx[i];
          H[8 * i + 3] = s.vy[i];
          H[8 * i + 4] = s.omega[i];
          H[8 * i + 5] = s.radius[i];
        }
      }
      contact_phase(model, s, 0.0);  // forces of the present state: springs do not advance
#pragma omp for schedule(static)
      for (int i = 0; i < n; ++i) {
        reduce(s, i, s.fx[i], s.fy[i], s.torque[i]);
        for (int k = 0; k < nt; ++k) {
          double* a = s.scratch.data() + std::size_t(3) * n * k;
          a[i] = a[n + i] = a[2 * n + i] = 0.0;
        }
      }
    }
    // velocity Verlet; the second half kick of step k-1 and the first half kick and drift of
    // step k share one pass over the grains
    const int tid = omp_get_thread_num();
    const int lo = int(long(n) * tid / nt), hi = int(long(n) * (tid + 1) / nt);
    for (long k = 0; k <= nsteps; ++k) {
      const int par = int(k & 1);
      int local = 0;
      if (k == 0) local = integrate<false, true, false>(s, reduce, lo, hi, dt, lim);
      else if (k < nsteps)
        local = ext ? integrate<true, true, true>(s, reduce, lo, hi, dt, lim)
                    : integrate<true, true, false>(s, reduce, lo, hi, dt, lim);
      else if (ext) integrate<true, false, true>(s, reduce, lo, hi, dt, lim);
      else integrate<true, false, false>(s, reduce, lo, hi, dt, lim);
      if (local) {
#pragma omp atomic update
        moved[par] |= local;
      }
#pragma omp barrier
      if (k == nsteps) break;
      if (moved[par]) {
#pragma omp single
        {
          for (int i = 0; i < n && finite; ++i) finite = std::isfinite(s.x[i]) && std::isfinite(s.y[i]);
          if (finite) rebuild(model, s);
        }
      }
      if (!finite) break;
      // every thread has read moved[par]; the other parity is reset for the next step
      if (omp_get_thread_num() == 0) moved[1 - par] = 0;
      contact_phase(model, s, dt);
#pragma omp single nowait
      ++done;
    }
  }
  for (long k = 0; k < done; ++k) {
    s.t_si += dt;
    ++s.step;
  }
  s.forces_current = finite;
  if (!finite)
    throw unstable_error("dem: a grain position became non-finite at t = " + fmt(s.t_si) +
                         " s; the time step is too large for the contact stiffness (raise grains.steps_per_contact)");
}
}  // namespace

double kinetic_energy(const State& s) {
  double e = 0;
  for (std::size_t i = 0; i < size(s); ++i)
    e += 0.5 * s.mass[i] * (s.vx[i] * s.vx[i] + s.vy[i] * s.vy[i]) + 0.5 * s.inertia[i] * s.omega[i] * s.omega[i];
  return e;
}

namespace {
void ensure_list(const Model& model, State& s) {
  if (s.scratch.size() != std::size_t(3) * size(s) * model.threads) s.scratch.assign(std::size_t(3) * size(s) * model.threads, 0.0);
  if (s.wall_active.size() != model.walls.size()) s.wall_active.assign(model.walls.size(), 1);
  if (needs_rebuild(model, s)) {
    rebuild(model, s);
    s.forces_current = false;
  }
}
}  // namespace

double elastic_energy(const Model& model, State& s) {
  ensure_list(model, s);
  const ContactTable& c = s.contacts;
  const double kn = model.material.kn_si, kt = model.kt_si;
  double e = 0;
  for (std::size_t p = 0; p < c.pi.size(); ++p) {
    const int i = c.pi[p], j = c.pj[p];
    const double d = std::hypot(s.x[j] - s.x[i], s.y[j] - s.y[i]);
    const double delta = s.radius[i] + s.radius[j] - d;
    if (delta > 0) e += 0.5 * kn * delta * delta + 0.5 * kt * c.xi[p] * c.xi[p];
  }
  for (std::size_t p = 0; p < c.wi.size(); ++p) {
    const int i = c.wi[p];
    if (!s.wall_active[c.ww[p]]) continue;
    double cx, cy;
    closest_on_wall(model.walls[c.ww[p]], s.x[i], s.y[i], cx, cy);
    const double delta = s.radius[i] - std::hypot(cx - s.x[i], cy - s.y[i]);
    if (delta > 0) e += 0.5 * kn * delta * delta + 0.5 * kt * c.wxi[p] * c.wxi[p];
  }
  return e;
}

std::vector<std::pair<int, int>> contact_pairs(const Model& model, State& s, double gap_si) {
  ensure_list(model, s);
  const double gap = std::clamp(gap_si, 0.0, model.skin_si);
  const ContactTable& c = s.contacts;
  std::vector<std::pair<int, int>> out;
  for (std::size_t p = 0; p < c.pi.size(); ++p) {
    const int i = c.pi[p], j = c.pj[p];
    const double dx = s.x[j] - s.x[i], dy = s.y[j] - s.y[i];
    const double rs = s.radius[i] + s.radius[j] + gap;
    if (dx * dx + dy * dy < rs * rs) out.emplace_back(i, j);
  }
  return out;
}

std::vector<int> wall_contact_counts(const Model& model, State& s) {
  ensure_list(model, s);
  const ContactTable& c = s.contacts;
  std::vector<int> out(size(s), 0);
  for (std::size_t p = 0; p < c.wi.size(); ++p) {
    const int i = c.wi[p];
    if (!s.wall_active[c.ww[p]]) continue;
    double cx, cy;
    closest_on_wall(model.walls[c.ww[p]], s.x[i], s.y[i], cx, cy);
    if (std::hypot(cx - s.x[i], cy - s.y[i]) < s.radius[i]) ++out[i];
  }
  return out;
}

std::uint64_t state_hash(const State& s) {
  std::uint64_t h = 1469598103934665603ull;
  auto mix = [&](const void* p, std::size_t bytes) {
    const auto* b = static_cast<const unsigned char*>(p);
    for (std::size_t k = 0; k < bytes; ++k) {
      h ^= b[k];
      h *= 1099511628211ull;
    }
  };
  for (const auto* v : {&s.x, &s.y, &s.vx, &s.vy, &s.angle, &s.omega}) mix(v->data(), v->size() * sizeof(double));
  mix(&s.t_si, sizeof s.t_si);
  return h;
}

std::string hash_hex(std::uint64_t h) {
  char buf[17];
  static const char* d = "0123456789abcdef";
  for (int k = 15; k >= 0; --k) {
    buf[k] = d[h & 15];
    h >>= 4;
  }
  buf[16] = 0;
  return buf;
}


std::vector<double> wall_normal_forces(const Model& model, const State& s, const std::string& wall) {
  std::vector<double> out(size(s), 0.0);
  const double kn = model.material.kn_si;
  for (std::size_t w = 0; w < model.walls.size(); ++w) {
    if (model.walls[w].name != wall) continue;
    if (w < s.wall_active.size() && !s.wall_active[w]) continue;
    // every grain against the segment: spring and dashpot of the contact law (the dashpot on
    // the current velocity, without the onset share)
    for (std::size_t i = 0; i < size(s); ++i) {
      double cx, cy;
      closest_on_wall(model.walls[w], s.x[i], s.y[i], cx, cy);
      const double dx = cx - s.x[i], dy = cy - s.y[i];
      const double d = std::sqrt(dx * dx + dy * dy);
      if (d >= s.radius[i] || d == 0.0) continue;
      const double vn = (s.vx[i] * dx + s.vy[i] * dy) / d;
      const double cn = 2.0 * model.zeta * std::sqrt(s.mass[i] * kn);
      out[i] += kn * (s.radius[i] - d) + cn * vn;
    }
  }
  return out;
}

}  // namespace runout::dem
