// The collide-stream sweep of the fluid and the work done right behind it (the discs' links),
// cut into one part per thread by measured cost. Internal to the lbm module (fluid.cpp).
#pragma once
#include <algorithm>
#include <array>
#include <cstdint>
#include <omp.h>
#include <vector>

#include "lbm/geometry.hpp"
#include "lbm/lattice.hpp"

namespace runout::lbm::detail {

// Work done right behind the sweep while the rows it needs are still in cache. An item (a
// disc, in the fluid) covers rows [lo, hi], and its rows up to y read what the sweep wrote in
// rows lo - 1 .. y + 1. Part t of the sweep (rows [row[t], row[t + 1])) does its own items in
// bands of `band` rows: rows up to y once it has swept row y + 1 and y ends a band or the
// item (a disc's ~100 links then go through a vectorized loop ~25 at a time, not ~7, while
// the rows they read are a few rows old, in L2 even in double precision; a whole disc at
// once reads rows ~17 rows old, 2.4 MB in double, and was slower). The items that need rows
// of two parts (`shared`) are done once the whole sweep is, in the same bands (a disc's
// force is summed in the same order whichever part does it).
struct Behind {
  static constexpr int band = 4;
  struct Item {
    int lo, hi;
    std::int32_t id;
    double work;  // in units of its own kind (a disc: its expected number of links)
  };
  std::vector<std::size_t> seg;        // first segment of each part, and the end
  std::vector<int> row;                // first row of each part, and ny
  std::vector<std::vector<Item>> own;  // per part, by first row
  std::vector<Item> shared;
  std::vector<double> nodes, items;    // per row: swept nodes, item work
  std::vector<std::size_t> start;      // counting sort of the items by first row
  std::vector<Item> by_row;
  // per part while sweeping: the next row to do, the next item to start, the items under way
  std::vector<int> next_row;
  std::vector<std::size_t> next_item, next_prefetch;
  std::vector<std::vector<Item>> active;
  // per part: its swept nodes, its item work, and the seconds the last sweep spent on it
  std::vector<double> part_nodes, part_items, seconds;
  // the cost of a unit of item work in node updates, learnt from the measured times
  double item_cost = 2.5;

  // Cut the rows into nt parts of about equal cost: a row costs its swept nodes plus
  // item_cost times the work of the items over it (rows through the column hold most of the
  // links, so equal row counts would give one thread far more to do than the other). Then give each item to the part that holds its rows. The
  // cut only decides which thread does what: the results do not depend on it.
  void plan(const Geometry& geo, int nt, const std::vector<Item>& list) {
    learn();
    const std::size_t n = std::size_t(nt);
    const int ny = geo.ny();
    const auto& sg = geo.sweep_segments();
    nodes.assign(std::size_t(ny), 0.0);
    for (const Segment& s : sg) nodes[std::size_t(s.begin / geo.stride() - 1)] += double(s.end - s.begin);
    // (an item's work spread evenly over its rows, as differences summed up)
    items.assign(std::size_t(ny) + 1, 0.0);
    for (const Item& it : list) {
      const double per_row = it.work / double(it.hi - it.lo + 1);
      items[std::size_t(it.lo)] += per_row;
      items[std::size_t(it.hi) + 1] -= per_row;
    }
    for (int y = 1; y <= ny; ++y) items[std::size_t(y)] += items[std::size_t(y) - 1];
    double total = 0;
    for (int y = 0; y < ny; ++y) total += nodes[std::size_t(y)] + item_cost * items[std::size_t(y)];
    row.assign(n + 1, ny);
    row[0] = 0;
    part_nodes.assign(n, 0.0);
    part_items.assign(n, 0.0);
    double sum = 0;
    std::size_t t = 1;
    for (int y = 0; y < ny; ++y) {
      while (t < n && sum >= total * double(t) / double(n)) row[t++] = y;
      sum += nodes[std::size_t(y)] + item_cost * items[std::size_t(y)];
      part_nodes[t - 1] += nodes[std::size_t(y)];
      part_items[t - 1] += items[std::size_t(y)];
    }
    seg.resize(n + 1);
    for (std::size_t k = 0; k <= n; ++k) {
      const std::int64_t first = geo.index(-1, row[k]);  // the row's ghost node: before its segments
      seg[k] = k == n ? sg.size()
                      : std::size_t(std::lower_bound(sg.begin(), sg.end(), first,
                                                     [](const Segment& s, std::int64_t v) { return s.begin < v; }) - sg.begin());
    }
    own.resize(n);
    active.resize(n);
    next_row.assign(row.begin(), row.end() - 1);
    next_item.assign(n, 0);
    next_prefetch.assign(n, 0);
    seconds.assign(n, 0.0);
    for (auto& o : own) o.clear();
    for (auto& a : active) a.clear();
    shared.clear();
    // each part's items by first row (a counting sort: the discs move a little every step,
    // so their order changes every step), the same order for any cut
    start.assign(std::size_t(ny) + 1, 0);
    for (const Item& it : list) ++start[std::size_t(it.lo) + 1];
    for (int y = 1; y <= ny; ++y) start[std::size_t(y)] += start[std::size_t(y) - 1];
    by_row.resize(list.size());
    for (const Item& it : list) by_row[start[std::size_t(it.lo)]++] = it;
    for (const Item& it : by_row) add(it);
  }
  // Fit seconds = a nodes + b items over the parts of the last sweep (least squares) and
  // move item_cost a fifth of the way to b / a; nothing when the fit is ill-posed (one part,
  // no items, a thread preempted into a negative cost).
  void learn() {
    const std::size_t n = seconds.size();
    if (n < 2 || part_nodes.size() != n) return;
    double nn = 0, ni = 0, ii = 0, nt = 0, it = 0;
    for (std::size_t p = 0; p < n; ++p) {
      nn += part_nodes[p] * part_nodes[p];
      ni += part_nodes[p] * part_items[p];
      ii += part_items[p] * part_items[p];
      nt += part_nodes[p] * seconds[p];
      it += part_items[p] * seconds[p];
    }
    const double det = nn * ii - ni * ni;
    if (!(det > 1e-6 * nn * ii)) return;
    const double a = (nt * ii - it * ni) / det, b = (nn * it - ni * nt) / det;
    if (!(a > 0 && b > 0)) return;
    item_cost = std::clamp(0.8 * item_cost + 0.2 * (b / a), 0.25, 100.0);
  }
  // an item goes to the part whose rows hold rows lo - 1 .. hi + 1 (inside the domain)
  void add(const Item& it) {
    for (std::size_t t = 0; t < own.size(); ++t)
      if (it.lo - 1 >= row[t] - (t == 0) && it.hi + 1 < row[t + 1] + (t + 1 == own.size())) {
        own[t].push_back(it);
        return;
      }
    shared.push_back(it);
  }
  // part t has swept every row below y: do its items' rows up to y - 2 that end a band
  // (after(id, last row))
  template <class Fn>
  void reach(std::size_t t, int y, const Fn& fn) {
    int& r = next_row[t];
    if (r > y - 2) return;
    const auto& o = own[t];
    auto& a = active[t];
    std::size_t& k = next_item[t];
    for (; r <= y - 2; ++r) {
      for (std::size_t& q = next_prefetch[t]; q < o.size() && o[q].lo <= r + 3; ++q) fn.prefetch_item(o[q].id);
      while (k < o.size() && o[k].lo <= r) a.push_back(o[k++]);
      std::size_t keep = 0;
      for (std::size_t m = 0; m < a.size(); ++m) {
        const bool last = a[m].hi <= r;
        if (last || (r - a[m].lo + 1) % band == 0) fn(a[m].id, r);
        if (!last) a[keep++] = a[m];
      }
      a.resize(keep);
    }
  }
};

// one sweep over the sweep segments (Odd selects the AA step), each part of `behind` by one
// thread, with the part's items done behind it (after(id, up to row)); add[k] is added to
// population k of every node as it is read (a mass correction; zeros otherwise)
template <class T, bool Odd, class C, class After>
void sweep(T* const* f, const std::array<std::int64_t, Q>& off, const Geometry& geo, const C& col,
           const std::array<T, Q>& add, int threads, Behind& behind, const After& after) {
  T* const f0 = f[0];
  T* const f1 = f[1];
  T* const f2 = f[2];
  T* const f3 = f[3];
  T* const f4 = f[4];
  T* const f5 = f[5];
  T* const f6 = f[6];
  T* const f7 = f[7];
  T* const f8 = f[8];
  const std::int64_t o1 = off[1], o2 = off[2], o3 = off[3], o4 = off[4], o5 = off[5], o6 = off[6], o7 = off[7],
                     o8 = off[8];
  const Segment* sg = geo.sweep_segments().data();
  const std::int64_t stride = geo.stride();
  const int parts = int(behind.own.size());
#pragma omp parallel num_threads(threads)
  {
  // each part a contiguous run of rows holding its share of the nodes (one part a thread,
  // unless the team is smaller than asked for)
  for (int t = omp_get_thread_num(); t < parts; t += omp_get_num_threads()) {
  const double start = omp_get_wtime();
  const std::size_t s1 = behind.seg[std::size_t(t) + 1];
  for (std::size_t s = behind.seg[std::size_t(t)]; s < s1; ++s) {
    const std::int64_t b = sg[s].begin, e = sg[s].end;
    behind.reach(std::size_t(t), int(b / stride - 1), after);
    // a private copy: its fields cannot alias the distributions, so they stay in registers
    const C c = col;
    const std::array<T, Q> a = add;
#pragma GCC ivdep
    for (std::int64_t i = b; i < e; ++i) {
      T g[Q];
      if constexpr (Odd) {
        // pull from the neighbours' slots of the opposite direction
        g[0] = f0[i];
        g[1] = f3[i - o1];
        g[2] = f4[i - o2];
        g[3] = f1[i - o3];
        g[4] = f2[i - o4];
        g[5] = f7[i - o5];
        g[6] = f8[i - o6];
        g[7] = f5[i - o7];
        g[8] = f6[i - o8];
      } else {
        g[0] = f0[i];
        g[1] = f1[i];
        g[2] = f2[i];
        g[3] = f3[i];
        g[4] = f4[i];
        g[5] = f5[i];
        g[6] = f6[i];
        g[7] = f7[i];
        g[8] = f8[i];
      }
#pragma GCC unroll 9
      for (int k = 0; k < Q; ++k) g[k] += a[std::size_t(k)];
      c(g);
      if constexpr (Odd) {
        // push into the neighbours' slots of the same direction
        f0[i] = g[0];
        f1[i + o1] = g[1];
        f2[i + o2] = g[2];
        f3[i + o3] = g[3];
        f4[i + o4] = g[4];
        f5[i + o5] = g[5];
        f6[i + o6] = g[6];
        f7[i + o7] = g[7];
        f8[i + o8] = g[8];
      } else {
        // write back locally, swapped
        f0[i] = g[0];
        f3[i] = g[1];
        f4[i] = g[2];
        f1[i] = g[3];
        f2[i] = g[4];
        f7[i] = g[5];
        f8[i] = g[6];
        f5[i] = g[7];
        f6[i] = g[8];
      }
    }
  }
  behind.reach(std::size_t(t), behind.row[std::size_t(t) + 1] + 1, after);
  behind.seconds[std::size_t(t)] = omp_get_wtime() - start;
  }
  if (!behind.shared.empty()) {
#pragma omp barrier
    const std::int64_t ns = std::int64_t(behind.shared.size());
#pragma omp for schedule(dynamic, 8)
    for (std::int64_t k = 0; k < ns; ++k) {
      const Behind::Item& it = behind.shared[std::size_t(k)];
      for (int r = it.lo; r <= it.hi; ++r)
        if (r == it.hi || (r - it.lo + 1) % behind.band == 0) after(it.id, r);
    }
  }
  }
}

}  // namespace runout::lbm::detail
