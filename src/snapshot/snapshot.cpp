#include "snapshot/snapshot.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>

#include "core/constants.hpp"
#include "core/error.hpp"
#include "snapshot/channels.hpp"

#include <sys/resource.h>
#include <sys/syscall.h>
#include <unistd.h>

namespace runout::snapshot {

void background_priority() {
  const auto tid = static_cast<id_t>(::syscall(SYS_gettid));
  const int now = ::getpriority(PRIO_PROCESS, tid);
  (void)::setpriority(PRIO_PROCESS, tid, std::min(19, now + 10));
}

void Grains::resize(std::size_t n) {
  for (auto* v : {&x, &y, &r, &vx, &vy, &angle, &omega, &fx_hydro, &fy_hydro, &fy_bed}) v->resize(n);
  layer.resize(n);
}

double Snapshot::runout_normalized() const {
  return length_initial > 0.0 ? (runout - length_initial) / length_initial : 0.0;
}

void check(const Snapshot& s) {
  const std::size_t n = s.grains.size();
  const auto& g = s.grains;
  for (const auto* v : {&g.y, &g.r, &g.vx, &g.vy, &g.angle, &g.omega})
    if (v->size() != n) throw Error(Exit::check_failed, "snapshot: grain arrays of different sizes");
  if (g.layer.size() != n) throw Error(Exit::check_failed, "snapshot: grain layer array size differs");
  for (const auto* v : {&g.fx_hydro, &g.fy_hydro, &g.fy_bed})
    if (!v->empty() && v->size() != n) throw Error(Exit::check_failed, "snapshot: a grain force array is neither empty nor of size n");
  const auto& f = s.field;
  if (f.nx < 0 || f.ny < 0) throw Error(Exit::check_failed, "snapshot: negative field grid size");
  if (f.nodes() > 0 && !(f.dx > 0.0 && f.dy > 0.0))
    throw Error(Exit::check_failed, "snapshot: field grid spacing must be positive");
  for (const auto* v : {&f.vorticity, &f.pressure, &f.pore_pressure, &f.speed, &f.solid, &f.ux, &f.uy})
    if (!v->empty() && v->size() != f.nodes())
      throw Error(Exit::check_failed, "snapshot: a field array does not have nx*ny entries");
  if (!(s.domain.width() > 0.0 && s.domain.height() > 0.0))
    throw Error(Exit::check_failed, "snapshot: empty domain extent");
}

namespace {

// splitmix64: the same sequence on every platform (std distributions are not)
struct Rng {
  std::uint64_t s;
  std::uint64_t next() {
    std::uint64_t z = (s += 0x9e3779b97f4a7c15ull);
    z = (z ^ (z >> 30)) * 0xbf58476d1ce4e5b9ull;
    z = (z ^ (z >> 27)) * 0x94d049bb133111ebull;
    return z ^ (z >> 31);
  }
  double uniform() { return double(next() >> 11) * 0x1.0p-53; }
};

}  // namespace

Snapshot synthetic(const SyntheticSpec& spec) {
  Snapshot s;
  s.domain = {0.0, 0.0, spec.width, spec.height};
  s.length_initial = 0.3 * spec.width;
  s.height_initial = 0.2 * s.length_initial;
  const double lf = 0.6 * spec.width;        // front of the slumped deposit
  const double h0 = 0.45 * spec.height;      // deposit height at the back wall
  const double g = g_si;
  s.tau_c = std::sqrt(s.height_initial / g);
  s.t_tau = 2.5;
  s.t = s.t_tau * s.tau_c;
  s.runout = lf;
  s.step = 123456;
  s.slope_deg = 10.0;
  s.submerged = true;
  s.title = "synthetic collapse";

  // deposit surface h(x) = h0 (1 - (x/lf)^2): grains on a jittered hexagonal lattice below it
  const auto surface = [&](double x) { return x < lf ? h0 * (1.0 - (x / lf) * (x / lf)) : 0.0; };
  const double area = 2.0 / 3.0 * lf * h0;
  Rng rng{spec.seed};
  auto& gr = s.grains;
  double spacing = std::sqrt(area / (double(std::max<std::size_t>(spec.grains, 1)) * std::sqrt(3.0) / 2.0));
  std::vector<std::pair<double, double>> pts;
  for (int attempt = 0; attempt < 200; ++attempt) {
    pts.clear();
    const double row = spacing * std::sqrt(3.0) / 2.0;
    for (int j = 0; pts.size() < spec.grains; ++j) {
      const double y = 0.5 * spacing + j * row;
      if (y > h0) break;
      for (int i = 0; pts.size() < spec.grains; ++i) {
        const double x = 0.5 * spacing + (j % 2 ? 0.5 * spacing : 0.0) + i * spacing;
        if (x >= lf) break;
        if (y <= surface(x)) pts.emplace_back(x, y);
      }
    }
    if (pts.size() >= spec.grains) break;
    spacing *= 0.98;
  }
  gr.resize(pts.size());
  const int layers = 8;
  for (std::size_t k = 0; k < pts.size(); ++k) {
    const auto [x, y] = pts[k];
    const double rr = spacing * (0.36 + 0.12 * rng.uniform());
    gr.x[k] = x + 0.04 * spacing * (rng.uniform() - 0.5);
    gr.y[k] = y + 0.04 * spacing * (rng.uniform() - 0.5);
    gr.r[k] = rr;
    const double frac = std::clamp(y / std::max(surface(x), 0.5 * spacing), 0.0, 0.999);
    gr.layer[k] = std::uint16_t(frac * layers);
    gr.vx[k] = 0.4 * (x / lf) * (y / h0);
    gr.vy[k] = -0.05 * (x / lf);
    gr.angle[k] = 2.0 * std::numbers::pi * rng.uniform();
    gr.omega[k] = -gr.vx[k] / rr;
  }

  // two counter-rotating Gaussian eddies of stream function psi = A exp(-rho^2 / sigma^2)
  // above the deposit, plus a pressure bump in the column
  auto& f = s.field;
  f.nx = spec.nx;
  f.ny = spec.ny;
  f.dx = spec.width / spec.nx;
  f.dy = spec.height / spec.ny;
  f.x0 = 0.5 * f.dx;
  f.y0 = 0.5 * f.dy;
  const std::size_t nodes = f.nodes();
  for (auto* v : {&f.vorticity, &f.pressure, &f.pore_pressure, &f.speed, &f.solid, &f.ux, &f.uy}) v->assign(nodes, 0.0f);
  const double sigma = 0.08 * spec.height;
  const double amp = 0.02 * sigma;  // m^2/s: peak |omega| = 4 A / sigma^2
  const struct { double x, y, a; } eddies[2] = {{0.70 * spec.width, 0.70 * spec.height, amp},
                                               {0.85 * spec.width, 0.70 * spec.height, -amp}};
  for (int j = 0; j < f.ny; ++j)
    for (int i = 0; i < f.nx; ++i) {
      const double x = f.x0 + i * f.dx, y = f.y0 + j * f.dy;
      double u = 0.0, v = 0.0, w = 0.0;
      for (const auto& e : eddies) {
        const double ddx = x - e.x, ddy = y - e.y, rho2 = (ddx * ddx + ddy * ddy) / (sigma * sigma);
        const double psi = e.a * std::exp(-rho2);
        u += -2.0 * ddy / (sigma * sigma) * psi;  // d psi / dy
        v += 2.0 * ddx / (sigma * sigma) * psi;   // -d psi / dx
        w += -psi * (4.0 * rho2 - 4.0) / (sigma * sigma);  // -laplacian psi
      }
      const std::size_t k = std::size_t(i) + std::size_t(f.nx) * std::size_t(j);
      const double h = surface(x);
      const double px = (x - 0.3 * lf) / (0.3 * lf), py = y / (h0 + 1e-30);
      f.vorticity[k] = float(w);
      f.ux[k] = float(u);
      f.uy[k] = float(v);
      f.speed[k] = float(std::hypot(u, v));
      f.pressure[k] = float(0.4 * std::exp(-px * px - py * py) - 0.1 * std::exp(-((x - lf) * (x - lf)) / (0.01 * lf * lf)));
      f.pore_pressure[k] = float(-0.2 * std::exp(-px * px - py * py));
      f.solid[k] = float(y < h ? 0.84 : 0.0);
    }
  return s;
}

}  // namespace runout::snapshot
