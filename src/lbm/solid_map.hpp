// The solid map of the moving discs: which disc covers each node (the owner of a covered
// node) and the node types that follow, kept up to date as the discs move, near their edges
// only. What the fluid does with it (its links, the refill of uncovered nodes) is FluidT's in
// fluid.cpp. Internal to the lbm module.
#pragma once
#include <cstdint>
#include <utility>
#include <vector>

#include "lbm/disc.hpp"
#include "lbm/geometry.hpp"
#include "lbm/memory.hpp"

namespace runout::lbm::detail {

class SolidMap {
 public:
  explicit SolidMap(Geometry& geo) : geo_(geo) {}

  // Move the discs from `old` to `discs`: each node's owner (the disc covering it, or -1)
  // and its type (Node::object while covered); the discs whose links must be found again
  // marked in `stale` (sized to the discs); the nodes no disc covers any more, with the disc
  // that left each, in `uncovered` for the caller to refill. The rows changed are left to
  // the caller's Geometry::refresh.
  void move(const std::vector<Disc>& old, const std::vector<Disc>& discs, int nt, std::vector<char>& stale,
            std::vector<std::pair<std::int64_t, std::int32_t>>& uncovered);

  // the owners, padded (empty until the first discs are placed)
  std::vector<std::int32_t, HugePages<std::int32_t>>& owners() { return owner_; }
  const std::vector<std::int32_t, HugePages<std::int32_t>>& owners() const { return owner_; }
  void ensure() {
    if (owner_.empty()) owner_.assign(std::size_t(geo_.padded_size()), -1);
  }
  // after the owners were restored from a checkpoint: every disc's edge is scanned again
  void forget_edges() { edge_.clear(); }
  // ask for the cache lines of the owners and the node types over the disc's box, as
  // finding its links reads them
  void prefetch_box(const Disc& d) const;

 private:
  // the lowest index of the discs that own a node within two hops of p and cover p, or -1
  std::int32_t covering_owner(std::int64_t p, const std::vector<Disc>& discs) const;
  // Where each disc was when its edge was last scanned, and the distance from that edge to
  // the nearest node in the band scanned (at most 1): while the disc stays closer than
  // that to where it was (and keeps its radius), no node can have crossed its edge, so
  // phases 1 and 2 of move skip it. Most grains barely move from one step to the next.
  struct Edge {
    double x = 0, y = 0, r = -1, margin = 0;
  };
  std::vector<Edge> edge_;
  std::vector<std::int32_t> scanned_;  // the discs move scans this time
  std::vector<double> band_;           // and for each, how far from its edge a node can have crossed it
  // true when a disc at d covers the nodes it covered at the scan that left e
  static bool unchanged(const Edge& e, const Disc& d) {
    const double move2 = (d.x - e.x) * (d.x - e.x) + (d.y - e.y) * (d.y - e.y), m = e.margin - 1e-9;
    return d.r == e.r && m > 0 && move2 < m * m;
  }
  // ask for the cache lines of the owners and the node types along the disc's edge
  void prefetch_ring(const Disc& d) const;
  // per thread: nodes given up (node, disc) and nodes claimed in move
  std::vector<std::vector<std::pair<std::int64_t, std::int32_t>>> gone_;
  std::vector<std::vector<std::int64_t>> claimed_;

  Geometry& geo_;
  std::vector<std::int32_t, HugePages<std::int32_t>> owner_;  // padded: the disc covering the node, or -1
};

}  // namespace runout::lbm::detail
