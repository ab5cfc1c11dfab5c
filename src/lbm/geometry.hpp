// Node types of a D2Q9 domain and the boundary links they create.
//
// The domain has nx x ny nodes; around it lies one layer of ghost nodes (x = -1, x = nx,
// y = -1, y = ny). Every node that is not fluid, inside the domain or in the ghost layer, is a
// boundary of some kind; a link from a fluid node to such a node gets its missing population
// from the rule of that kind. Periodic directions make the ghost layer an image of the far side.
#pragma once
#include <cstdint>
#include <unordered_map>
#include <vector>

namespace runout::lbm {

enum class Node : std::uint8_t {
  fluid = 0,
  wall = 1,       // halfway bounce-back, wall at rest
  velocity = 2,   // halfway bounce-back of a wall moving at a given velocity (also an inlet)
  pressure = 3,   // anti-bounce-back at a given density (open outlet)
  free_slip = 4,  // specular reflection at a flat wall
  object = 5,     // covered by a disc (Fluid::set_discs); its links come with the discs
  partial = 6,    // fluid partly covered by a disc (PSM): collided apart, streams like fluid
};

// What a link needs to know about the node it points into.
struct BoundaryValue {
  double ux = 0, uy = 0;  // wall or inflow velocity (velocity nodes)
  double rho = 1;         // density (pressure nodes)
  int normal_axis = 1;    // free slip: 0 = wall normal along x, 1 = along y
};

// A fluid node whose neighbour along direction `dir` is a boundary node.
struct Link {
  std::int64_t node;  // padded index of the fluid node
  std::uint8_t dir;   // direction from the fluid node into the boundary
  Node kind;          // rule that gives the missing population opp(dir)
  std::int64_t src;   // free slip / periodic: padded index of the node the population comes from
  std::uint8_t src_dir;  // free slip / periodic: direction of that population
  double ux, uy, rho;    // velocity / pressure values
};

// A run of consecutive fluid nodes in one row: padded indices [begin, end).
struct Segment {
  std::int64_t begin, end;
};

class Geometry {
 public:
  Geometry(int nx, int ny, bool periodic_x = false, bool periodic_y = false);

  int nx() const { return nx_; }
  int ny() const { return ny_; }
  int stride() const { return nx_ + 2; }  // padded row length
  std::int64_t padded_size() const { return std::int64_t(nx_ + 2) * (ny_ + 2); }
  bool periodic_x() const { return periodic_x_; }
  bool periodic_y() const { return periodic_y_; }
  // padded index of node (x, y); x in [-1, nx], y in [-1, ny]
  std::int64_t index(int x, int y) const { return std::int64_t(y + 1) * stride() + (x + 1); }

  Node type(int x, int y) const { return types_[index(x, y)]; }
  // mark a node (inside the domain or on the ghost layer)
  void set(int x, int y, Node kind, const BoundaryValue& value = {});
  // mark every node of a ghost side: 'W', 'E', 'S', 'N' (corners included)
  void set_side(char side, Node kind, const BoundaryValue& value = {});
  const BoundaryValue* value(int x, int y) const;

  // rebuild links and segments after changes to the node types
  void finalize();
  // cover (object) or uncover (fluid) a node inside the domain without rebuilding: the row
  // is re-segmented by the next refresh(); links of covered nodes are skipped while covered
  void set_covered(std::int64_t padded, bool covered);
  // the same for a partially covered node (Node::partial) and back to fluid
  void set_partial(std::int64_t padded, bool partial);
  // re-segment the rows touched by set_covered (on up to `threads` OpenMP threads): the
  // sweep runs now, the fluid runs when next asked for (segments(), fluid_count()), which
  // the solver does only to sum or check the fluid, not every step
  void refresh(int threads = 1);
  // every node type, padded (a checkpoint saves it)
  const std::vector<Node>& types() const { return types_; }
  // put back node types saved from a geometry built the same way; only what set_covered and
  // set_partial change (fluid, object, partial) may differ; false (nothing changed) otherwise
  bool restore_covered(const std::vector<Node>& types);
  Node type_at(std::int64_t padded) const { return types_[padded]; }
  const std::vector<Link>& links() const { return links_; }
  const std::vector<Segment>& segments() const {
    fluid_runs();
    return segments_;
  }
  // runs of consecutive fluid or covered (object) nodes in one row, all rows in order: what
  // the collide-stream sweep runs over. Sweeping a disc's covered nodes with the fluid keeps
  // the rows through a packed column a few long runs instead of hundreds of short ones
  // (what the sweep leaves there no fluid node reads: FluidT::reset_covered in fluid.cpp).
  const std::vector<Segment>& sweep_segments() const { return sweep_segments_; }
  std::int64_t fluid_count() const {
    fluid_runs();
    return fluid_count_;
  }
  // ghost nodes are never fluid (set() refuses it), so the type alone tells
  bool is_fluid(std::int64_t padded) const { return types_[padded] == Node::fluid; }

 private:
  bool ghost(std::int64_t padded) const;
  // resolve periodic images: the node that (x, y) stands for
  void wrap(int& x, int& y) const;

  int nx_, ny_;
  bool periodic_x_, periodic_y_;
  std::vector<Node> types_;  // padded
  std::unordered_map<std::int64_t, BoundaryValue> values_;
  std::vector<Link> links_;
  // the fluid runs are found when asked for (const accessors, hence mutable; the solver asks
  // outside its parallel regions)
  mutable std::vector<Segment> segments_;                   // all rows, in order
  mutable std::vector<std::vector<Segment>> row_segments_;  // per row
  mutable std::int64_t fluid_count_ = 0;
  mutable bool fluid_dirty_ = false;
  std::vector<Segment> sweep_segments_;
  std::vector<std::vector<Segment>> row_sweep_segments_;
  mutable std::vector<char> dirty_rows_;  // per row: which runs must be found again
  static constexpr char kFluidRuns = 1, kSweepRuns = 2;
  bool sweep_dirty_ = false;
  int threads_ = 1;  // as the last refresh() (>= 1)
  void fluid_runs() const;
  void sweep_runs();
  void retype(std::int64_t padded, Node kind);  // and mark its row
};

}  // namespace runout::lbm
