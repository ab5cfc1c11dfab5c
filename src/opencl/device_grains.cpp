#include "opencl/device_grains.hpp"

#include <algorithm>
#include <array>
#include <climits>
#include <cmath>
#include <numbers>

#include "core/error.hpp"
#include "opencl/assets.hpp"
#include "opencl/grain_list.hpp"

namespace runout::opencl {
namespace {

constexpr int kParams = 12;       // kernels/dem.cl: D_KN .. D_SKIN
constexpr double kBandSpeed = 20.0;  // dem::detail::kBandSpeed: the dashpot onset's band, m/s

}  // namespace

struct DeviceGrains::Impl : GrainList {
  bool host_current = true;  // s holds the device's positions, velocities, forces and history
  bool motion_current = true;  // s holds its positions, velocities and forces (external ones too)
  Read reads = Read::state;    // what a call's own read brings (DeviceGrains::reads)
  cl_kernel pairs = nullptr, walls_k = nullptr, forces = nullptr, verlet = nullptr, now = nullptr;
  cl_kernel take_forces = nullptr;  // dem_take_forces
  // what a coupled step needs (coupling::DeviceLink): the largest displacement over a call,
  // the grains as a fluid's discs, a ring of their recent steps
  cl_kernel max_move = nullptr, discs_k = nullptr, record_k = nullptr;
  cl_mem P = nullptr, move = nullptr, ring = nullptr;  // positions at the call's start, the result, the ring
  double move2 = 0;        // the last call's largest squared displacement (Read::clock)
  bool move_read = false;  // move2 is this call's
  int ring_slots = 0;
  cl_mem prev = nullptr;     // the fluid's forces of the previous step (external_from)
  bool have_prev = false;
  bool ext_on_device = false;  // the external forces are made here (external_from): read back with the state
  // per grain besides GrainBuffers': G fx, fy, torque (3 a grain); M 1/m, 1/I; the external
  // forces (3 a grain); moved[0] the first step of a run whose drift took a grain half the skin
  cl_mem G = nullptr, M = nullptr, ext = nullptr, moved = nullptr;

  ~Impl() {
    if (!c) return;
    if (!staged.empty()) c->api->Finish(c->queue);  // (the staged uploads read memory about to go)
    for (cl_kernel k : {pairs, walls_k, forces, verlet, now, take_forces, max_move, discs_k, record_k})
      if (k) c->api->ReleaseKernel(k);
    for (cl_mem b : {G, M, ext, moved, prev, P, move, ring})
      if (b) c->api->ReleaseMemObject(b);
    for (cl_mem b : keep)
      if (b) c->api->ReleaseMemObject(b);
  }

  // the step's constants (kernels/dem.cl's D_*), as the host's contact kernel and Reducer
  // compute them
  void upload_params() {
    const dem::Material& mat = model.material;
    const double buoy = model.fluid_density_si > 0 ? 1.0 - model.fluid_density_si / mat.density_si : 1.0;
    const double D[kParams] = {mat.kn_si,
                               model.kt_si,
                               mat.mu,
                               mat.mu_roll,
                               1.5 * mat.density_si * std::numbers::pi,
                               mat.rolling_damping,
                               0.5 * kBandSpeed * model.dt_si,
                               model.gx_si * buoy,
                               model.gy_si * buoy,
                               0.25 * model.skin_si * model.skin_si,
                               model.zeta,
                               model.skin_si};
    write(params, D, sizeof D);
  }

  // the grains' state from s onto the device (all of it: dynamic, constant, the list)
  void upload_all() {
    std::vector<double> st(6 * std::size_t(n)), g(3 * std::size_t(n)), m2(2 * std::size_t(n));
    for (int i = 0; i < n; ++i) {
      const std::size_t k = std::size_t(i), N = std::size_t(n);
      st[k] = s.x[k];
      st[N + k] = s.y[k];
      st[2 * N + k] = s.vx[k];
      st[3 * N + k] = s.vy[k];
      st[4 * N + k] = s.omega[k];
      st[5 * N + k] = s.angle[k];
      g[3 * k] = s.fx[k];
      g[3 * k + 1] = s.fy[k];
      g[3 * k + 2] = s.torque[k];
      m2[k] = s.inv_mass[k];
      m2[N + k] = s.inv_inertia[k];
    }
    if (s.vpred.size() != 8 * std::size_t(n)) s.vpred.assign(8 * std::size_t(n), 0.0);
    for (int i = 0; i < n; ++i) s.vpred[8 * std::size_t(i) + 5] = s.radius[std::size_t(i)];
    write(S, st.data(), st.size() * sizeof(double));
    write(G, g.data(), g.size() * sizeof(double));
    write(M, m2.data(), m2.size() * sizeof(double));
    write(mass, s.mass.data(), s.mass.size() * sizeof(double));
    write(H, s.vpred.data(), s.vpred.size() * sizeof(double));
    upload_external();
    std::vector<double> w(4 * std::size_t(std::max(1, nwalls)), 0.0);
    for (int k = 0; k < nwalls; ++k) {
      const dem::Wall& wl = model.walls[std::size_t(k)];
      w[4 * std::size_t(k)] = wl.ax_si;
      w[4 * std::size_t(k) + 1] = wl.ay_si;
      w[4 * std::size_t(k) + 2] = wl.bx_si;
      w[4 * std::size_t(k) + 3] = wl.by_si;
    }
    write(walls, w.data(), w.size() * sizeof(double));
    upload_active();
    make_grid();
    // (a list not valid still carries its history into the next build, as on the host)
    upload_list();
  }
  void upload_external() {
    std::vector<double> e(3 * std::size_t(n), 0.0);
    if (s.external)
      for (std::size_t k = 0; k < std::size_t(n); ++k) {
        e[3 * k] = s.fx_ext[k];
        e[3 * k + 1] = s.fy_ext[k];
        e[3 * k + 2] = s.torque_ext[k];
      }
    put(ext, e);
  }
  void upload_active() {
    std::vector<unsigned char> a(std::size_t(std::max(1, nwalls)), 0);
    for (int k = 0; k < nwalls; ++k) a[std::size_t(k)] = s.wall_active[std::size_t(k)] ? 1 : 0;
    put(active, a);
  }

  // the largest squared displacement since P into `move` (queued)
  void queue_max_move() {
    const cl_int nn = n;
    args(max_move, S, P, nn, move);
    launch_1d(max_move, kScanGroup, "clEnqueueNDRangeKernel(dem_max_move)", kScanGroup);
  }
  // everything that changes while stepping back into s: the reads queued (into the
  // buffers of `got`, the history and H straight into s), then taken once they are done.
  // A list built on the device since the last read comes too. With motion_only the
  // positions, velocities and forces only.
  struct Got {
    std::vector<double> st, g, x0, e;
  };
  void queue_download(Got& got, bool motion_only = false) {
    const std::size_t N = std::size_t(n);
    got.st.resize(6 * N);
    got.g.resize(3 * N);
    read_later(S, got.st.data(), got.st.size() * sizeof(double));
    read_later(G, got.g.data(), got.g.size() * sizeof(double));
    read_later(H, s.vpred.data(), s.vpred.size() * sizeof(double));
    if (ext_on_device) {
      got.e.resize(3 * N);
      read_later(ext, got.e.data(), got.e.size() * sizeof(double));
    }
    if (motion_only) return;
    dem::ContactTable& t = s.contacts;
    if (!list_on_host) {
      for (auto* v : {&t.pi, &t.pj}) v->resize(L.np);
      for (auto* v : {&t.cn, &t.xi, &t.roll}) v->resize(L.np);
      for (auto* v : {&t.wi, &t.ww}) v->resize(L.nw);
      for (auto* v : {&t.wcn, &t.wxi, &t.wroll}) v->resize(L.nw);
      got.x0.resize(2 * N);
      read_later(L.pi, t.pi.data(), L.np * sizeof(cl_int));
      read_later(L.pj, t.pj.data(), L.np * sizeof(cl_int));
      read_later(L.cn, t.cn.data(), L.np * sizeof(double));
      read_later(L.wi, t.wi.data(), L.nw * sizeof(cl_int));
      read_later(L.ww, t.ww.data(), L.nw * sizeof(cl_int));
      read_later(L.wcn, t.wcn.data(), L.nw * sizeof(double));
      read_later(X0, got.x0.data(), got.x0.size() * sizeof(double));
    }
    if (t.valid) {
      read_later(L.xi, t.xi.data(), t.xi.size() * sizeof(double));
      read_later(L.roll, t.roll.data(), t.roll.size() * sizeof(double));
      read_later(L.wxi, t.wxi.data(), t.wxi.size() * sizeof(double));
      read_later(L.wroll, t.wroll.data(), t.wroll.size() * sizeof(double));
    }
  }
  void take_download(const Got& got, bool motion_only = false) {
    const std::size_t N = std::size_t(n);
    for (std::size_t k = 0; k < N; ++k) {
      s.x[k] = got.st[k];
      s.y[k] = got.st[N + k];
      s.vx[k] = got.st[2 * N + k];
      s.vy[k] = got.st[3 * N + k];
      s.omega[k] = got.st[4 * N + k];
      s.angle[k] = got.st[5 * N + k];
      s.fx[k] = got.g[3 * k];
      s.fy[k] = got.g[3 * k + 1];
      s.torque[k] = got.g[3 * k + 2];
    }
    if (!got.e.empty()) {
      s.fx_ext.resize(N);
      s.fy_ext.resize(N);
      s.torque_ext.resize(N);
      for (std::size_t k = 0; k < N; ++k) {
        s.fx_ext[k] = got.e[3 * k];
        s.fy_ext[k] = got.e[3 * k + 1];
        s.torque_ext[k] = got.e[3 * k + 2];
      }
      s.external = true;
    }
    if (!got.x0.empty()) {
      s.contacts.x0.assign(got.x0.begin(), got.x0.begin() + std::ptrdiff_t(N));
      s.contacts.y0.assign(got.x0.begin() + std::ptrdiff_t(N), got.x0.end());
      list_on_host = true;
    }
    motion_current = true;
    host_current = !motion_only;
  }
  void download() {
    if (host_current) return;
    Got got;
    queue_download(got);
    finish();
    take_download(got);
  }
  void download_motion() {
    if (motion_current) return;
    Got got;
    queue_download(got, true);
    finish();
    take_download(got, true);
  }

  // the contact forces of H into F and WF; dt: the time the springs advance by
  void contacts(double dt) {
    const cl_int np = cl_int(L.np), nw = cl_int(L.nw);
    if (np > 0) {
      args(pairs, H, L.pi, L.pj, L.cn, L.xi, L.roll, params, dt, np, F);
      launch_1d(pairs, std::size_t(np), "clEnqueueNDRangeKernel(dem_pairs)");
    }
    if (nw > 0) {
      args(walls_k, H, L.wi, L.ww, L.wcn, L.wxi, L.wroll, walls, active, params, dt, nw, WF, kind);
      launch_1d(walls_k, std::size_t(nw), "clEnqueueNDRangeKernel(dem_walls)");
    }
  }

  // a pass of step `k` of a run of passes (moved[0] takes the first k whose drift took a grain
  // half the skin from the list's build)
  void pass(double dt, bool kick2, bool drift, bool use_ext, long k = 0) {
    const cl_int k2 = kick2, dr = drift, ue = use_ext, nn = n, kk = cl_int(k);
    args(verlet, L.i_start, L.j_start, L.j_pairs, L.w_start, F, WF, kind, mass, M, ext, S, G, H, X0, moved, params, dt,
         k2, dr, ue, nn, kk);
    launch_1d(verlet, std::size_t(n), "clEnqueueNDRangeKernel(dem_verlet)");
  }
  static constexpr cl_int kNone = INT_MAX;  // moved[0]: no grain has left half the skin
  void reset_moved() { stage(moved, &kNone, sizeof kNone); }

  // the steps a call takes ahead of the flag at most (speculate)
  static constexpr long kAhead = 32;
  cl_mem keep[7] = {};  // the copy speculate() starts from: S, G, H, xi, roll, wxi, wroll
  std::size_t keep_bytes[7] = {};
  std::array<cl_mem*, 7> kept_of() { return {&S, &G, &H, &L.xi, &L.roll, &L.wxi, &L.wroll}; }
  std::size_t bytes_of(int k) const {
    const std::size_t N = std::size_t(n), np = L.np, nw = L.nw;
    const std::size_t count[7] = {6 * N, 3 * N, 8 * N, np, np, nw, nw};
    return count[k] * sizeof(double);
  }
  // copy (to_keep) or restore what the steps change
  void keep_state(bool to_keep) {
    const auto live = kept_of();
    for (int k = 0; k < 7; ++k) {
      const std::size_t b = bytes_of(k);
      if (to_keep && b > keep_bytes[k]) {
        release(keep[k]);
        keep_bytes[k] = std::max(b, 2 * keep_bytes[k]);
        keep[k] = buffer(keep_bytes[k]);
      }
      if (to_keep) copy(*live[std::size_t(k)], keep[k], b);
      else copy(keep[k], *live[std::size_t(k)], b);
    }
  }
  // Up to nsteps steps ahead of the flag, from a copy of what they change, then one read of
  // it (and of the state when `last`): the steps done. When a grain left half the skin at
  // the drift of step k0 on the way, the copy is put back, the steps up to k0 go again, the
  // list is rebuilt there (a wait) and the call ends after step k0; the same arithmetic as
  // step by step. `finite` false: a position went non-finite (nothing rebuilt).
  long speculate(long nsteps, double dt, bool use_ext, bool last, bool& finite) {
    keep_state(true);
    for (long k = 0; k <= nsteps; ++k) {
      pass(dt, k > 0, k < nsteps, use_ext && k > 0, k);
      if (k < nsteps) contacts(dt);
    }
    cl_int first = kNone;
    Got got;
    read_later(moved, &first, sizeof first);
    const bool clock = reads == Read::clock;
    if (last && !clock) queue_download(got, reads == Read::motion);
    if (last && clock) {
      queue_max_move();
      read_later(move, &move2, sizeof move2);
    }
    finish();
    if (first == kNone) {
      if (last && !clock) take_download(got, reads == Read::motion);
      if (last && clock) move_read = true;
      return nsteps;
    }
    const long k0 = first;
    keep_state(false);
    reset_moved();
    for (long k = 0; k <= k0; ++k) {
      pass(dt, k > 0, true, use_ext && k > 0, k);
      if (k < k0) contacts(dt);
    }
    reset_moved();
    finite = rebuild();
    if (!finite) return k0;
    contacts(dt);
    pass(dt, true, false, use_ext);
    return k0 + 1;
  }

  // dem::step's step_plain on one thread: the forces of the state as it is when they are
  // not current, then nsteps Verlet steps with a rebuild wherever a grain left half the skin
  void step_plain(long nsteps) {
    if (nsteps <= 0 || n == 0) {
      if (n == 0) {
        for (long k = 0; k < nsteps; ++k) {
          s.t_si += model.dt_si;
          ++s.step;
        }
      }
      return;
    }
    host_current = false;
    motion_current = false;
    const double dt = model.dt_si;
    const bool use_ext = s.external;
    const cl_int nn = n;
    if (!s.forces_current) {
      // (the positions the list was built from, and whether it is stale, are the device's)
      if (!s.contacts.valid || stale()) rebuild();
      args(now, S, H, nn);
      launch_1d(now, std::size_t(n), "clEnqueueNDRangeKernel(dem_now)");
      contacts(0.0);
      const cl_int ue = use_ext;
      args(forces, L.i_start, L.j_start, L.j_pairs, L.w_start, F, WF, kind, mass, ext, ue, params, nn, G);
      launch_1d(forces, std::size_t(n), "clEnqueueNDRangeKernel(dem_forces)");
    }
    bool finite = true;
    long done = 0;
    // The steps go ahead of the flag in runs of up to kAhead (a fluid step's substeps in one),
    // each from a copy of what it changes, the flag read once at its end; where a rebuild was
    // due on the way the run goes again up to it (speculate): the same arithmetic as step by
    // step, a wait a run and one more a rebuild.
    while (done < nsteps && finite) {
      const long chunk = std::min(kAhead, nsteps - done);
      const long went = speculate(chunk, dt, use_ext, done + chunk == nsteps, finite);
      done += went;
    }
    for (long k = 0; k < done; ++k) {
      s.t_si += dt;
      ++s.step;
    }
    s.forces_current = finite;
    if (!finite) {
      download();
      throw unstable_error("dem: a grain position became non-finite at t = " + fmt(s.t_si) +
                           " s; the time step is too large for the contact stiffness (raise grains.steps_per_contact)");
    }
  }
};

DeviceGrains::DeviceGrains(const DeviceContext& ctx, const dem::Model& model, const dem::State& state)
    : impl_(std::make_unique<Impl>()) {
  Impl& m = *impl_;
  m.c = &ctx.impl();
  if (!ctx.device().doubles)
    throw config_error("OpenCL device " + ctx.device().name + " has no doubles, which the grains need; allowed: a device with "
                       "cl_khr_fp64, or the grains on the host");
  m.model = model;
  m.s = state;
  m.n = int(dem::size(state));
  m.nwalls = int(model.walls.size());
  if (m.s.wall_active.size() != model.walls.size()) m.s.wall_active.assign(model.walls.size(), 1);
  std::string options;
  if (model.material.mu_roll > 0) options += "-DROLL";
  m.program = std::make_unique<Program>(ctx, std::string(asset("kernels/dem.cl")), options, "kernels/dem.cl");
  m.pairs = m.kernel(*m.program, "dem_pairs");
  m.walls_k = m.kernel(*m.program, "dem_walls");
  m.forces = m.kernel(*m.program, "dem_forces");
  m.verlet = m.kernel(*m.program, "dem_verlet");
  m.now = m.kernel(*m.program, "dem_now");
  m.take_forces = m.kernel(*m.program, "dem_take_forces");
  m.max_move = m.kernel(*m.program, "dem_max_move");
  m.discs_k = m.kernel(*m.program, "dem_discs");
  m.record_k = m.kernel(*m.program, "dem_record");
  const std::size_t N = std::size_t(std::max(1, m.n));
  m.S = m.buffer(6 * N * sizeof(double));
  m.G = m.buffer(3 * N * sizeof(double));
  m.H = m.buffer(8 * N * sizeof(double));
  m.M = m.buffer(2 * N * sizeof(double));
  m.mass = m.buffer(N * sizeof(double));
  m.ext = m.buffer(3 * N * sizeof(double));
  m.X0 = m.buffer(2 * N * sizeof(double));
  m.make_list();
  m.prev = m.buffer(3 * N * sizeof(double));
  m.P = m.buffer(2 * N * sizeof(double));
  m.move = m.buffer(sizeof(double));
  m.moved = m.buffer(sizeof(cl_int), &Impl::kNone);
  m.walls = m.buffer(4 * std::size_t(std::max(1, m.nwalls)) * sizeof(double));
  m.active = m.buffer(std::size_t(std::max(1, m.nwalls)));
  m.params = m.buffer(kParams * sizeof(double));
  m.upload_params();
  m.upload_all();
  m.finish();
}

DeviceGrains::~DeviceGrains() = default;

void DeviceGrains::step(long nsteps) {
  Impl& m = *impl_;
  dem::State& s = m.s;
  const bool watch = m.reads == Read::clock;
  if (watch) {
    m.copy(m.S, m.P, 2 * std::size_t(m.n) * sizeof(double));
    m.move_read = false;
    m.move2 = 0;
  }
  // dem::step: the steps up to each timed wall removal, then the wall switched off
  while (nsteps > 0) {
    long chunk = nsteps;
    for (std::size_t w = 0; w < m.model.walls.size(); ++w) {
      if (!s.wall_active[w] || !std::isfinite(m.model.walls[w].remove_at_si)) continue;
      const double wait = m.model.walls[w].remove_at_si - s.t_si;
      const long k = wait <= 0 ? 0 : long(std::ceil(wait / m.model.dt_si - 1e-9));
      chunk = std::min(chunk, k);
    }
    if (chunk == 0) {
      for (std::size_t w = 0; w < m.model.walls.size(); ++w)
        if (s.wall_active[w] && m.model.walls[w].remove_at_si <= s.t_si + 1e-9 * m.model.dt_si) {
          s.wall_active[w] = 0;
          s.contacts.valid = false;
          s.forces_current = false;
        }
      m.upload_active();
      continue;
    }
    m.step_plain(chunk);
    nsteps -= chunk;
  }
  if (watch && m.n > 0 && !m.move_read) {  // (a rebuild at the call's last step: read on its own)
    m.queue_max_move();
    m.read(m.move, &m.move2, sizeof m.move2);
    m.move_read = true;
  }
}

void DeviceGrains::set_wall_active(const std::string& name, bool active) {
  Impl& m = *impl_;
  dem::set_wall_active(m.model, m.s, name, active);
  m.upload_active();
}

void DeviceGrains::set_external(const std::vector<double>& fx, const std::vector<double>& fy,
                                const std::vector<double>& torque) {
  Impl& m = *impl_;
  const std::size_t N = std::size_t(m.n);
  if (fx.size() != N || fy.size() != N || torque.size() != N)
    throw config_error("OpenCL grains: set_external() needs a force and a torque for every grain");
  m.s.fx_ext = fx;
  m.s.fy_ext = fy;
  m.s.torque_ext = torque;
  m.s.external = true;
  m.ext_on_device = false;
  m.upload_external();
}

void DeviceGrains::external_from(void* forces, double fs, double ts) {
  Impl& m = *impl_;
  if (m.n == 0) return;
  const cl_mem f = static_cast<cl_mem>(forces);
  const cl_int first = m.have_prev ? 0 : 1, nn = m.n;
  m.args(m.take_forces, f, m.prev, fs, ts, first, nn, m.ext);
  m.launch_1d(m.take_forces, std::size_t(m.n), "clEnqueueNDRangeKernel(dem_take_forces)");
  m.have_prev = true;
  m.ext_on_device = true;
  m.s.external = true;
}

std::vector<double> DeviceGrains::previous_forces() {
  Impl& m = *impl_;
  if (!m.have_prev) return {};
  std::vector<double> f(3 * std::size_t(m.n));
  m.read(m.prev, f.data(), f.size() * sizeof(double));
  return f;
}

void DeviceGrains::set_previous_forces(const std::vector<double>& f) {
  Impl& m = *impl_;
  if (f.empty()) {
    m.have_prev = false;
    return;
  }
  if (f.size() != 3 * std::size_t(m.n)) throw config_error("OpenCL grains: set_previous_forces() needs 3 values a grain");
  m.put(m.prev, f);
  m.have_prev = true;
}

void DeviceGrains::set_state(const dem::State& state) {
  Impl& m = *impl_;
  if (int(dem::size(state)) != m.n) throw config_error("OpenCL grains: set_state() needs the same grains");
  m.s = state;
  if (m.s.wall_active.size() != m.model.walls.size()) m.s.wall_active.assign(m.model.walls.size(), 1);
  m.upload_all();
  m.host_current = true;
  m.motion_current = true;
}

void DeviceGrains::reads(Read r) { impl_->reads = r; }

double DeviceGrains::max_move2() const { return impl_->move2; }

void DeviceGrains::clock_into(dem::State& out) const {
  const dem::State& s = impl_->s;
  out.wall_active = s.wall_active;
  out.t_si = s.t_si;
  out.step = s.step;
  out.forces_current = s.forces_current;
  out.external = s.external;
}

void DeviceGrains::discs_into(void* discs, const coupling::DiscScale& k) {
  Impl& m = *impl_;
  if (m.n == 0) return;
  const cl_int nn = m.n;
  const cl_mem d = static_cast<cl_mem>(discs);
  m.args(m.discs_k, m.S, m.H, k.origin_x, k.origin_y, k.dx, k.hydro_radius, k.velocity, k.dt, nn, d);
  m.launch_1d(m.discs_k, std::size_t(m.n), "clEnqueueNDRangeKernel(dem_discs)");
}

void DeviceGrains::record(int slot, int slots, double buoy) {
  Impl& m = *impl_;
  if (m.n == 0) return;
  if (slot < 0 || slot >= slots) throw config_error("OpenCL grains: record() needs a slot of the ring");
  if (slots != m.ring_slots) {
    m.release(m.ring);
    m.ring = m.buffer(std::size_t(slots) * 10 * std::size_t(m.n) * sizeof(double));
    m.ring_slots = slots;
  }
  const cl_int nn = m.n, sl = slot;
  m.args(m.record_k, m.S, m.G, m.ext, m.mass, m.model.gx_si, m.model.gy_si, buoy, nn, sl, m.ring);
  m.launch_1d(m.record_k, std::size_t(m.n), "clEnqueueNDRangeKernel(dem_record)");
}

std::vector<double> DeviceGrains::ring() const {
  const Impl& m = *impl_;
  std::vector<double> r(std::size_t(m.ring_slots) * 10 * std::size_t(m.n));
  if (m.ring) m.read(m.ring, r.data(), r.size() * sizeof(double));
  return r;
}

void DeviceGrains::positions_before(std::vector<double>& x, std::vector<double>& y) const {
  const Impl& m = *impl_;
  const std::size_t N = std::size_t(m.n);
  std::vector<double> p(2 * N);
  m.read(m.P, p.data(), p.size() * sizeof(double));
  x.assign(p.begin(), p.begin() + std::ptrdiff_t(N));
  y.assign(p.begin() + std::ptrdiff_t(N), p.end());
}

void DeviceGrains::motion_into(dem::State& out) {
  Impl& m = *impl_;
  m.download_motion();
  const dem::State& s = m.s;
  out.x = s.x;
  out.y = s.y;
  out.vx = s.vx;
  out.vy = s.vy;
  out.omega = s.omega;
  out.angle = s.angle;
  out.fx = s.fx;
  out.fy = s.fy;
  out.torque = s.torque;
  out.fx_ext = s.fx_ext;
  out.fy_ext = s.fy_ext;
  out.torque_ext = s.torque_ext;
  out.external = s.external;
  out.wall_active = s.wall_active;
  out.t_si = s.t_si;
  out.step = s.step;
  out.forces_current = s.forces_current;
}

const dem::State& DeviceGrains::state() {
  impl_->download();
  return impl_->s;
}

std::size_t DeviceGrains::size() const { return std::size_t(impl_->n); }

long DeviceGrains::host_syncs() const { return impl_->syncs; }

}  // namespace runout::opencl
