// Neighbour search: Verlet list with a skin from a uniform cell grid, grains counting-sorted
// by cell (O(N)); contact history carried across rebuilds.
#include <algorithm>
#include <cmath>
#include <omp.h>
#include <vector>

#include "dem/detail.hpp"
#include "dem/neighbour_grid.hpp"

namespace runout::dem::detail {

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
  const NeighbourGrid grid = neighbour_grid(xmin, xmax, ymin, ymax, 2 * rmax + skin, n);
  const double h = grid.h;
  const long nx = grid.nx, ny = grid.ny;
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

void ensure_list(const Model& model, State& s) {
  if (s.scratch.size() != std::size_t(3) * size(s) * model.threads) s.scratch.assign(std::size_t(3) * size(s) * model.threads, 0.0);
  if (s.wall_active.size() != model.walls.size()) s.wall_active.assign(model.walls.size(), 1);
  if (needs_rebuild(model, s)) {
    rebuild(model, s);
    s.forces_current = false;
  }
}

}  // namespace runout::dem::detail

namespace runout::dem {

NeighbourGrid neighbour_grid(double xmin, double xmax, double ymin, double ymax, double cutoff, long n) {
  NeighbourGrid g{cutoff, 1, 1};
  for (;;) {
    g.nx = long((xmax - xmin) / g.h) + 1;
    g.ny = long((ymax - ymin) / g.h) + 1;
    if (g.nx * g.ny <= 4L * n + 1024) return g;
    g.h *= 1.5;
  }
}

}  // namespace runout::dem
