#include "opencl/grain_list.hpp"

#include <algorithm>
#include <cmath>

#include "dem/neighbour_grid.hpp"

namespace runout::opencl {

GrainBuffers::~GrainBuffers() {
  if (!c) return;
  for (cl_mem b : {S, H, mass, X0, walls, active, params})
    if (b) c->api->ReleaseMemObject(b);
}

void GrainBuffers::release(cl_mem& b) {
  if (b) c->api->ReleaseMemObject(b);
  b = nullptr;
}

GrainList::~GrainList() {
  if (!c) return;
  for (cl_kernel k : {nb_zero, nb_bin, nb_scan, nb_place, nb_count, nb_fill, nb_count_j, nb_place_j, nb_sort_j, nb_check})
    if (k) c->api->ReleaseKernel(k);
  for (cl_mem b : {F, WF, kind, grid, cell, c_count, c_start, sorted, np_of, nw_of, j_count, flags})
    if (b) c->api->ReleaseMemObject(b);
  for (List* l : {&L, &spare})
    for (cl_mem* b : l->all())
      if (*b) c->api->ReleaseMemObject(*b);
}

void GrainList::make_list() {
  nb_zero = kernel(*program, "nb_zero");
  nb_bin = kernel(*program, "nb_bin");
  nb_scan = kernel(*program, "nb_scan");
  nb_place = kernel(*program, "nb_place");
  nb_count = kernel(*program, "nb_count");
  nb_fill = kernel(*program, "nb_fill");
  nb_count_j = kernel(*program, "nb_count_j");
  nb_place_j = kernel(*program, "nb_place_j");
  nb_sort_j = kernel(*program, "nb_sort_j");
  nb_check = kernel(*program, "nb_check");
  const std::size_t N = std::size_t(std::max(1, n));
  for (List* l : {&L, &spare})
    for (cl_mem* b : {&l->i_start, &l->j_start, &l->w_start}) *b = buffer((N + 1) * sizeof(cl_int));
  for (cl_mem* b : {&cell, &sorted, &np_of, &nw_of, &j_count}) *b = buffer(N * sizeof(cl_int));
  flags = buffer(2 * sizeof(cl_int));
}

// The grid of the list's build, over the grains of s and the walls: cells of the largest
// pair's cutoff, grown as the host grows them when a few far grains would make it huge.
// A grain that leaves it later counts in its edge cells.
void GrainList::make_grid() {
  double rmax = 0, xmin = 1e300, ymin = 1e300, xmax = -1e300, ymax = -1e300;
  auto take = [&](double x, double y) {
    if (!std::isfinite(x) || !std::isfinite(y)) return;
    xmin = std::min(xmin, x);
    xmax = std::max(xmax, x);
    ymin = std::min(ymin, y);
    ymax = std::max(ymax, y);
  };
  for (int i = 0; i < n; ++i) {
    rmax = std::max(rmax, s.radius[std::size_t(i)]);
    take(s.x[std::size_t(i)], s.y[std::size_t(i)]);
  }
  for (const dem::Wall& w : model.walls) {
    take(w.ax_si, w.ay_si);
    take(w.bx_si, w.by_si);
  }
  if (xmin > xmax) xmin = xmax = ymin = ymax = 0;
  const dem::NeighbourGrid cells_of = dem::neighbour_grid(xmin, xmax, ymin, ymax, 2 * rmax + model.skin_si, n);
  gnx = int(cells_of.nx);
  gny = int(cells_of.ny);
  const double g[3] = {xmin, ymin, cells_of.h};
  if (!grid) grid = buffer(sizeof g);
  write(grid, g, sizeof g);
  const std::size_t cells = std::size_t(gnx) * std::size_t(gny);
  release(c_count);
  release(c_start);
  c_count = buffer((cells + 1) * sizeof(cl_int));
  c_start = buffer((cells + 1) * sizeof(cl_int));
}

// room in `l` for np pairs and nw wall candidates (what it holds is lost when it grows)
void GrainList::ensure(List& l, std::size_t np, std::size_t nw) {
  if (np > l.pair_cap || !l.pi) {
    l.pair_cap = std::max<std::size_t>(np, 2 * l.pair_cap);
    for (cl_mem* b : {&l.pi, &l.pj, &l.j_pairs}) {
      release(*b);
      *b = buffer(l.pair_cap * sizeof(cl_int));
    }
    for (cl_mem* b : {&l.cn, &l.xi, &l.roll}) {
      release(*b);
      *b = buffer(l.pair_cap * sizeof(double));
    }
  }
  if (nw > l.wall_cap || !l.wi) {
    l.wall_cap = std::max<std::size_t>(nw, 2 * l.wall_cap);
    for (cl_mem* b : {&l.wi, &l.ww}) {
      release(*b);
      *b = buffer(l.wall_cap * sizeof(cl_int));
    }
    for (cl_mem* b : {&l.wcn, &l.wxi, &l.wroll}) {
      release(*b);
      *b = buffer(l.wall_cap * sizeof(double));
    }
  }
  if (np > f_cap || !F) {
    f_cap = std::max<std::size_t>(np, 2 * f_cap);
    release(F);
    F = buffer(4 * f_cap * sizeof(double));
  }
  if (nw > wf_cap || !WF) {
    wf_cap = std::max<std::size_t>(nw, 2 * wf_cap);
    release(WF);
    release(kind);
    WF = buffer(3 * wf_cap * sizeof(double));
    kind = buffer(wf_cap);
  }
  l.np = np;
  l.nw = nw;
}

// the list of s.contacts onto the device, with each grain's share: its own pairs (a range,
// the list is sorted by i), the pairs where it is j (in pair order), its walls (a range)
void GrainList::upload_list() {
  const dem::ContactTable& t = s.contacts;
  const std::size_t np = t.pi.size(), nw = t.wi.size();
  ensure(L, np, nw);
  const std::size_t N = std::size_t(n);
  std::vector<cl_int> is(N + 1, 0), js(N + 1, 0), jp(np), ws(N + 1, 0);
  for (std::size_t p = 0; p < np; ++p) {
    ++is[std::size_t(t.pi[p]) + 1];
    ++js[std::size_t(t.pj[p]) + 1];
  }
  for (std::size_t q = 0; q < nw; ++q) ++ws[std::size_t(t.wi[q]) + 1];
  for (std::size_t k = 0; k < N; ++k) {
    is[k + 1] += is[k];
    js[k + 1] += js[k];
    ws[k + 1] += ws[k];
  }
  {
    std::vector<cl_int> fill(js.begin(), js.end() - 1);
    for (std::size_t p = 0; p < np; ++p) jp[std::size_t(fill[std::size_t(t.pj[p])]++)] = cl_int(p);
  }
  put(L.pi, t.pi);
  put(L.pj, t.pj);
  put(L.cn, t.cn);
  put(L.xi, t.xi);
  put(L.roll, t.roll);
  put(L.wi, t.wi);
  put(L.ww, t.ww);
  put(L.wcn, t.wcn);
  put(L.wxi, t.wxi);
  put(L.wroll, t.wroll);
  put(L.i_start, is);
  put(L.j_start, js);
  put(L.j_pairs, jp);
  put(L.w_start, ws);
  std::vector<double> x0(2 * N, 0.0);
  if (t.x0.size() == N && t.y0.size() == N) {
    std::copy(t.x0.begin(), t.x0.end(), x0.begin());
    std::copy(t.y0.begin(), t.y0.end(), x0.begin() + std::ptrdiff_t(N));
  }
  put(X0, x0);
  list_on_host = true;
}

// Build the list on the device from the positions now, as dem::step's rebuild would on
// the host: one wait, for the counts (and whether a position went non-finite: then no
// list is built and false comes back).
bool GrainList::rebuild() {
  const cl_int nn = n, cells = gnx * gny, nw_ = nwalls;
  queue_check();
  zero(c_count, cells);
  args(nb_bin, S, grid, gnx, gny, nn, cell, c_count);
  launch_1d(nb_bin, std::size_t(n), "clEnqueueNDRangeKernel(nb_bin)");
  scan(c_count, cells, c_start);
  zero(c_count, cells);
  args(nb_place, cell, c_start, nn, c_count, sorted);
  launch_1d(nb_place, std::size_t(n), "clEnqueueNDRangeKernel(nb_place)");
  args(nb_count, S, H, cell, c_start, sorted, gnx, gny, walls, active, nw_, params, nn, np_of, nw_of);
  launch_1d(nb_count, std::size_t(n), "clEnqueueNDRangeKernel(nb_count)");
  scan(np_of, nn, spare.i_start);
  scan(nw_of, nn, spare.w_start);
  cl_int counts[2] = {0, 0}, bad[2] = {0, 0};
  read_later(spare.i_start, &counts[0], sizeof(cl_int), std::size_t(n) * sizeof(cl_int));
  read_later(spare.w_start, &counts[1], sizeof(cl_int), std::size_t(n) * sizeof(cl_int));
  read_later(flags, bad, sizeof bad);
  finish();
  if (bad[1]) return false;
  const std::size_t np = std::size_t(counts[0]), nw = std::size_t(counts[1]);
  ensure(spare, np, nw);
  args(nb_fill, S, H, cell, c_start, sorted, gnx, gny, walls, active, nw_, params, mass, nn, spare.i_start,
       spare.w_start, L.i_start, L.pj, L.xi, L.roll, L.w_start, L.ww, L.wxi, L.wroll, spare.pi, spare.pj, spare.cn,
       spare.xi, spare.roll, spare.wi, spare.ww, spare.wcn, spare.wxi, spare.wroll);
  launch_1d(nb_fill, std::size_t(n), "clEnqueueNDRangeKernel(nb_fill)");
  // the pairs of each grain as the second one, in pair order
  const cl_int npi = cl_int(np);
  zero(j_count, nn);
  args(nb_count_j, spare.pj, npi, j_count);
  launch_1d(nb_count_j, np, "clEnqueueNDRangeKernel(nb_count_j)");
  scan(j_count, nn, spare.j_start);
  zero(j_count, nn);
  args(nb_place_j, spare.pj, spare.j_start, npi, j_count, spare.j_pairs);
  launch_1d(nb_place_j, np, "clEnqueueNDRangeKernel(nb_place_j)");
  args(nb_sort_j, spare.j_start, nn, spare.j_pairs);
  launch_1d(nb_sort_j, std::size_t(n), "clEnqueueNDRangeKernel(nb_sort_j)");
  copy(S, X0, 2 * std::size_t(n) * sizeof(double));
  std::swap(L, spare);
  list_on_host = false;
  s.contacts.valid = true;
  ++s.contacts.rebuilds;
  return true;
}
// has a grain moved half the skin since the list was built (as dem::step tests it): one wait
bool GrainList::stale() {
  queue_check();
  cl_int f[2] = {0, 0};
  read(flags, f, sizeof f);
  return f[0] != 0;
}
// flags: whether a grain sits half the skin from the list's build, whether one is not finite
void GrainList::queue_check() {
  const cl_int nn = n;
  zero(flags, 2);
  args(nb_check, S, X0, params, nn, flags);
  launch_1d(nb_check, std::size_t(n), "clEnqueueNDRangeKernel(nb_check)");
}

// the first m ints of b set to 0
void GrainList::zero(cl_mem b, cl_int m) {
  args(nb_zero, b, m);
  launch_1d(nb_zero, std::size_t(m), "clEnqueueNDRangeKernel(nb_zero)");
}
// out[k] = in[0] + .. + in[k - 1], k = 0 .. m (kernels/dem.cl's nb_scan, one work group)
void GrainList::scan(cl_mem in, cl_int m, cl_mem out) {
  args(nb_scan, in, m, out);
  launch_1d(nb_scan, kScanGroup, "clEnqueueNDRangeKernel(nb_scan)", kScanGroup);
}

}  // namespace runout::opencl
