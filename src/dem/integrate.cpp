// Time integration: velocity Verlet over all grains, one OpenMP region per call of step().
#include <algorithm>
#include <cmath>
#include <cstring>
#include <omp.h>

#include "core/error.hpp"
#include "dem/detail.hpp"

namespace runout::dem {

using namespace detail;

namespace {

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

// One pass of velocity Verlet over grains [lo, hi): with KICK2 the forces of the new
// positions are reduced from the thread accumulators and the second half kick of the previous
// step applied; with DRIFT the first half kick and the drift of the next step follow, and the
// velocities the dashpots will see are predicted. Returns 1 when a grain left half the skin
// (or became non-finite). NT > 0: the thread count as a constant (so the reduction unrolls and
// the pass vectorizes), 0: reduce.nt. The total forces are stored only by the last pass (KICK2
// without DRIFT): in between, each pass uses the forces it has just reduced.
template <int NT, bool KICK2, bool DRIFT, bool EXT>
int integrate(State& s, const Reducer& reduce, int lo, int hi, double dt, double lim) {
  const int nt = NT > 0 ? NT : reduce.nt;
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
    double f[3];  // total force and torque on i
    if constexpr (KICK2) {
      // thread order: deterministic for a given thread count
      double gx = m[i] * reduce.gx, gy = m[i] * reduce.gy, gt = 0.0;
      if constexpr (EXT) {
        gx += ex[i];
        gy += ey[i];
        gt += et[i];
      }
      for (int k = 0; k < nt; ++k) {
        double* a = a0 + std::size_t(3) * n * k;
        gx += a[i];
        gy += a[n + i];
        gt += a[2 * n + i];
        a[i] = a[n + i] = a[2 * n + i] = 0.0;  // ready for the next force evaluation
      }
      if constexpr (!DRIFT) {
        fx[i] = gx;
        fy[i] = gy;
        tq[i] = gt;
      }
      vx[i] += h * gx * im[i];
      vy[i] += h * gy * im[i];
      w[i] += h * gt * iI[i];
      f[0] = gx;
      f[1] = gy;
      f[2] = gt;
    } else {
      f[0] = fx[i];
      f[1] = fy[i];
      f[2] = tq[i];
    }
    if constexpr (DRIFT) {
      const double ax = f[0] * im[i], ay = f[1] * im[i], aw = f[2] * iI[i];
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

// the pass of step k of nsteps (k = 0: first half kick and drift only; k = nsteps: second
// half kick only)
template <int NT>
int verlet_pass(State& s, const Reducer& reduce, int lo, int hi, double dt, double lim, long k, long nsteps, bool ext) {
  if (k == 0) return integrate<NT, false, true, false>(s, reduce, lo, hi, dt, lim);
  if (k < nsteps)
    return ext ? integrate<NT, true, true, true>(s, reduce, lo, hi, dt, lim)
               : integrate<NT, true, true, false>(s, reduce, lo, hi, dt, lim);
  return ext ? integrate<NT, true, false, true>(s, reduce, lo, hi, dt, lim)
             : integrate<NT, true, false, false>(s, reduce, lo, hi, dt, lim);
}

void step_plain(const Model& model, State& s, long nsteps);

}  // namespace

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
      if (nt == 1) local = verlet_pass<1>(s, reduce, lo, hi, dt, lim, k, nsteps, ext);
      else if (nt == 2) local = verlet_pass<2>(s, reduce, lo, hi, dt, lim, k, nsteps, ext);
      else local = verlet_pass<0>(s, reduce, lo, hi, dt, lim, k, nsteps, ext);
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

}  // namespace runout::dem
