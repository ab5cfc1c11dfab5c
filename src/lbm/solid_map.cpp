#include "lbm/solid_map.hpp"

#include <algorithm>
#include <atomic>
#include <cmath>
#include <omp.h>

#include "lbm/lattice.hpp"
#include "lbm/rings.hpp"

namespace runout::lbm::detail {

void SolidMap::move(const std::vector<Disc>& old, const std::vector<Disc>& discs, int nt, std::vector<char>& stale,
                    std::vector<std::pair<std::int64_t, std::int32_t>>& uncovered) {
  ensure();
  // incremental when every disc is still there and moved less than a cell along each axis:
  // only the nodes near its edge can change; otherwise start over
  bool incremental = discs.size() == old.size();
  for (std::size_t n = 0; incremental && n < discs.size(); ++n)
    incremental = std::abs(discs[n].x - old[n].x) < 1.0 && std::abs(discs[n].y - old[n].y) < 1.0 &&
                  std::abs(discs[n].r - old[n].r) < 0.5;
  // Three phases, the first two in parallel over the discs. The result does not depend on
  // the thread count: a disc writes only the nodes it owns in phase 1, and a node two discs
  // claim in phase 2 goes to the lower index.
  // (no edges known after a restore: every disc is scanned once)
  if (!incremental || edge_.size() != discs.size()) edge_.assign(discs.size(), Edge{});
  // the discs whose edge may have crossed a node since their last scan (all of them when
  // starting over); most grains barely move from one step to the next
  scanned_.clear();
  for (std::size_t n = 0; n < discs.size(); ++n)
    if (!incremental || !unchanged(edge_[n], discs[n])) scanned_.push_back(std::int32_t(n));
  const std::int64_t ns = std::int64_t(scanned_.size());
  band_.resize(scanned_.size());
  gone_.resize(std::size_t(nt));
  claimed_.resize(std::size_t(nt));
  const auto owner = [this](std::int64_t p) { return std::atomic_ref<std::int32_t>(owner_[std::size_t(p)]); };
  const std::int64_t n_old = std::int64_t(old.size());
#pragma omp parallel num_threads(nt)
  {
    auto& gone = gone_[std::size_t(omp_get_thread_num())];
    auto& claimed = claimed_[std::size_t(omp_get_thread_num())];
    gone.clear();
    claimed.clear();
    const auto give_up = [&](std::int64_t p, std::int32_t id) {
      if (owner(p).load(std::memory_order_relaxed) != id) return;
      owner(p).store(-1, std::memory_order_relaxed);
      gone.emplace_back(p, id);
    };
    // 1. each disc gives up the nodes it owns and no longer covers (all of them when
    //    starting over). The solid map is large and was last touched a step ago: the
    //    rings of the discs two places ahead in the list are fetched meanwhile.
    if (!incremental) {
#pragma omp for schedule(static, 32)
      for (std::int64_t n = 0; n < n_old; ++n)
        detail::for_box(geo_, old[std::size_t(n)], 1, [&](std::int64_t p, double) { give_up(p, std::int32_t(n)); });
    } else {
#pragma omp for schedule(static, 8)
      for (std::int64_t k = 0; k < ns; ++k) {
        if (k + 2 < ns) prefetch_ring(discs[std::size_t(scanned_[std::size_t(k + 2)])]);
        const std::int32_t id = scanned_[std::size_t(k)];
        const Disc& d = discs[std::size_t(id)];
        // a node's distance to the centre has changed by at most the distance the disc
        // moved since its last scan, so only the nodes within that of the edge can have
        // crossed it (the coupling keeps a grain under half a cell a step and the margin
        // is under one cell, so this is mostly a small fraction of a cell)
        const Edge& e = edge_[std::size_t(id)];
        const double move = e.r == d.r ? std::hypot(d.x - e.x, d.y - e.y) : 1.5;
        const double w = move + 1e-6, hi = d.r + w;
        band_[std::size_t(k)] = w;
        double margin = std::min(1.0, w);  // no node lies closer to the edge outside the band
        detail::for_ring(geo_, d, d.r, hi, [&](std::int64_t p, double dist2) {
          if (dist2 < d.r * d.r || dist2 > hi * hi) return;
          give_up(p, id);
          margin = std::min(margin, std::sqrt(dist2) - d.r);
        });
        edge_[std::size_t(id)] = {d.x, d.y, d.r, margin};
      }
    }
    // 2. each disc claims the free nodes it now covers (all of them when new); a claim is
    //    marked -2 - id until phase 3, and a lower index takes over a higher one's claim
#pragma omp for schedule(static, 8)  // as phase 1: a thread finds its discs' rings in its cache
    for (std::int64_t k = 0; k < ns; ++k) {
      if (incremental && k + 2 < ns) prefetch_ring(discs[std::size_t(scanned_[std::size_t(k + 2)])]);
      const std::int32_t id = scanned_[std::size_t(k)], mark = -2 - id;
      const Disc& d = discs[std::size_t(id)];
      const double lo = incremental ? std::max(0.0, d.r - band_[std::size_t(k)]) : 0.0;
      double margin = incremental ? edge_[std::size_t(id)].margin : 0.0;
      detail::for_ring(geo_, d, lo, d.r, [&](std::int64_t p, double dist2) {
        if (dist2 < lo * lo || dist2 >= d.r * d.r) return;
        margin = std::min(margin, d.r - std::sqrt(dist2));
        const Node type = geo_.type_at(p);
        if (type != Node::fluid && type != Node::object) return;  // walls stay walls
        std::int32_t cur = owner(p).load(std::memory_order_relaxed);
        while ((cur == -1 || cur < mark) && !owner(p).compare_exchange_weak(cur, mark, std::memory_order_relaxed)) {
        }
        if (cur == -1 || cur < mark) claimed.push_back(p);
      });
      edge_[std::size_t(id)] = {d.x, d.y, d.r, margin};
    }
  }
  // 3. the node types follow the owners; nodes given up and not claimed again are refilled.
  //    The links of a disc that gave up or claimed a node, or that owns a neighbour of a
  //    node that changed type, are found again by the next sweep.
  if (incremental) stale.resize(discs.size(), 1);
  else stale.assign(discs.size(), 1);
  // (a node's type also decides whether the links of the node in front of it, two cells
  // from the disc, have a second node)
  const std::int64_t stride = geo_.stride();
  const auto retyped = [&](std::int64_t p) {
    const int x = int(p % stride) - 1, y = int(p / stride) - 1;
    for (int i = 1; i < Q; ++i)
      for (int hop = 1; hop <= 2; ++hop) {
        const int xn = x + hop * cx[i], yn = y + hop * cy[i];
        if (xn < -1 || yn < -1 || xn > geo_.nx() || yn > geo_.ny()) continue;
        const std::int32_t o = owner_[std::size_t(geo_.index(xn, yn))];
        if (o >= 0 && std::size_t(o) < stale.size()) stale[std::size_t(o)] = 1;
      }
  };
  for (const auto& claimed : claimed_)
    for (const std::int64_t p : claimed) {
      std::int32_t& o = owner_[std::size_t(p)];
      if (o > -2) continue;  // done already (two claims of the same node)
      o = -2 - o;
      stale[std::size_t(o)] = 1;
      if (geo_.type_at(p) != Node::object) {
        geo_.set_covered(p, true);
        retyped(p);
      }
    }
  // A node one disc gave up may lie where it overlapped another: that one takes it (the
  // lowest index of those covering it). Its scan looked only near its own edge, or not at
  // all if it stood still; an overlap is less than 1.5 cells deep, so the node two cells
  // further into the other disc is that disc's, and the owners within two hops name it.
  // (all found before any is taken, so the outcome does not depend on the order)
  std::vector<std::pair<std::int64_t, std::int32_t>> taken;
  uncovered.clear();
  for (const auto& gone : gone_)
    for (const auto& [p, id] : gone) {
      if (std::size_t(id) < stale.size()) stale[std::size_t(id)] = 1;
      if (owner_[std::size_t(p)] != -1) continue;
      const std::int32_t other = covering_owner(p, discs);
      if (other >= 0) taken.emplace_back(p, other);
      else uncovered.emplace_back(p, id);
    }
  for (const auto& [p, other] : taken) {
    owner_[std::size_t(p)] = other;
    stale[std::size_t(other)] = 1;
  }
  for (const auto& [p, id] : uncovered) {
    geo_.set_covered(p, false);
    retyped(p);
  }
}

std::int32_t SolidMap::covering_owner(std::int64_t p, const std::vector<Disc>& discs) const {
  const std::int64_t stride = geo_.stride();
  const int x = int(p % stride) - 1, y = int(p / stride) - 1;
  std::int32_t best = -1;
  for (int i = 1; i < Q; ++i)
    for (int hop = 1; hop <= 2; ++hop) {
      const int xn = x + hop * cx[i], yn = y + hop * cy[i];
      if (xn < -1 || yn < -1 || xn > geo_.nx() || yn > geo_.ny()) continue;
      const std::int32_t o = owner_[std::size_t(geo_.index(xn, yn))];
      if (o < 0 || std::size_t(o) >= discs.size() || (best >= 0 && o >= best)) continue;
      const Disc& d = discs[std::size_t(o)];
      if ((x - d.x) * (x - d.x) + (y - d.y) * (y - d.y) < d.r * d.r) best = o;
    }
  return best;
}

void SolidMap::prefetch_ring(const Disc& d) const {
  const double hi = d.r + 1.5;
  const auto [y0, y1] = detail::ring_rows(geo_, d, hi);
  const int nx = geo_.nx();
  for (int y = y0; y <= y1; ++y) {
    const double rest = hi * hi - (y - d.y) * (y - d.y);
    if (rest < 0) continue;
    const double wo = std::sqrt(rest);
    const std::int64_t row = geo_.index(0, y);
    for (const int x : {std::max(0, int(d.x - wo)), std::min(nx - 1, int(d.x + wo))}) {
      __builtin_prefetch(owner_.data() + row + x);
      __builtin_prefetch(geo_.types().data() + row + x);
    }
  }
}

void SolidMap::prefetch_box(const Disc& d) const {
  const double hi = d.r + 2.5;
  const auto [y0, y1] = detail::ring_rows(geo_, d, hi);
  const int x0 = std::max(0, int(d.x - hi)), x1 = std::min(geo_.nx() - 1, int(d.x + hi));
  for (int y = y0; y <= y1; ++y) {
    const std::int64_t row = geo_.index(0, y);
    for (int x = x0; x <= x1 + 15; x += 16) __builtin_prefetch(owner_.data() + row + std::min(x, x1));
    __builtin_prefetch(geo_.types().data() + row + x0);
    __builtin_prefetch(geo_.types().data() + row + x1);
  }
}

}  // namespace runout::lbm::detail
