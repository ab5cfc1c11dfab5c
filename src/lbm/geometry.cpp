#include "lbm/geometry.hpp"

#include <algorithm>
#include <stdexcept>
#include <string>

#include "lbm/lattice.hpp"

namespace runout::lbm {

Geometry::Geometry(int nx, int ny, bool periodic_x, bool periodic_y)
    : nx_(nx), ny_(ny), periodic_x_(periodic_x), periodic_y_(periodic_y) {
  if (nx < 1 || ny < 1) throw std::invalid_argument("lbm::Geometry: nx and ny must be >= 1");
  types_.assign(padded_size(), Node::fluid);
  // the ghost layer is a wall unless made otherwise
  for (int x = -1; x <= nx; ++x) types_[index(x, -1)] = types_[index(x, ny)] = Node::wall;
  for (int y = -1; y <= ny; ++y) types_[index(-1, y)] = types_[index(nx, y)] = Node::wall;
}

bool Geometry::ghost(std::int64_t p) const {
  const std::int64_t x = p % stride() - 1, y = p / stride() - 1;
  return x < 0 || y < 0 || x >= nx_ || y >= ny_;
}

void Geometry::wrap(int& x, int& y) const {
  if (periodic_x_) x = (x + nx_) % nx_;
  if (periodic_y_) y = (y + ny_) % ny_;
}

void Geometry::set(int x, int y, Node kind, const BoundaryValue& value) {
  if (x < -1 || y < -1 || x > nx_ || y > ny_)
    throw std::out_of_range("lbm::Geometry::set: node (" + std::to_string(x) + ", " + std::to_string(y) +
                            ") outside the padded domain");
  const auto p = index(x, y);
  if (kind == Node::fluid && ghost(p))
    throw std::invalid_argument("lbm::Geometry::set: ghost node (" + std::to_string(x) + ", " + std::to_string(y) +
                                ") cannot be fluid (make the domain periodic instead)");
  types_[p] = kind;
  if (kind == Node::fluid || kind == Node::wall) values_.erase(p);
  else values_[p] = value;
}

void Geometry::set_side(char side, Node kind, const BoundaryValue& value) {
  switch (side) {
    case 'W': for (int y = -1; y <= ny_; ++y) set(-1, y, kind, value); break;
    case 'E': for (int y = -1; y <= ny_; ++y) set(nx_, y, kind, value); break;
    case 'S': for (int x = -1; x <= nx_; ++x) set(x, -1, kind, value); break;
    case 'N': for (int x = -1; x <= nx_; ++x) set(x, ny_, kind, value); break;
    default: throw std::invalid_argument("lbm::Geometry::set_side: side must be W, E, S or N");
  }
}

const BoundaryValue* Geometry::value(int x, int y) const {
  auto it = values_.find(index(x, y));
  return it == values_.end() ? nullptr : &it->second;
}

namespace {
bool swept(Node n) { return n == Node::fluid || n == Node::object; }

// the runs of the nx nodes from padded index `first` on (one row) whose type `in` accepts
template <class In>
void runs(std::vector<Segment>& segs, const std::vector<Node>& types, std::int64_t first, int nx, In in) {
  segs.clear();
  std::int64_t run_begin = -1;
  for (int x = 0; x <= nx; ++x) {
    const bool inside = x < nx && in(types[std::size_t(first + x)]);
    if (inside && run_begin < 0) run_begin = first + x;
    if (!inside && run_begin >= 0) {
      segs.push_back({run_begin, first + x});
      run_begin = -1;
    }
  }
}
}  // namespace

void Geometry::fluid_runs() const {
  if (!fluid_dirty_) return;
  // rows are segmented independently of each other
#pragma omp parallel for schedule(static, 16) num_threads(threads_)
  for (int y = 0; y < ny_; ++y)
    if (dirty_rows_[std::size_t(y)] & kFluidRuns) {
      runs(row_segments_[std::size_t(y)], types_, index(0, y), nx_, [](Node n) { return n == Node::fluid; });
      dirty_rows_[std::size_t(y)] &= char(~kFluidRuns);
    }
  segments_.clear();
  fluid_count_ = 0;
  for (const auto& row : row_segments_)
    for (const auto& seg : row) {
      segments_.push_back(seg);
      fluid_count_ += seg.end - seg.begin;
    }
  fluid_dirty_ = false;
}

void Geometry::sweep_runs() {
  if (!sweep_dirty_) return;
#pragma omp parallel for schedule(static, 16) num_threads(threads_)
  for (int y = 0; y < ny_; ++y)
    if (dirty_rows_[std::size_t(y)] & kSweepRuns) {
      runs(row_sweep_segments_[std::size_t(y)], types_, index(0, y), nx_, swept);
      dirty_rows_[std::size_t(y)] &= char(~kSweepRuns);
    }
  sweep_segments_.clear();
  for (const auto& row : row_sweep_segments_) sweep_segments_.insert(sweep_segments_.end(), row.begin(), row.end());
  sweep_dirty_ = false;
}

void Geometry::retype(std::int64_t p, Node kind) {
  const bool sweep_changes = swept(types_[p]) != swept(kind);
  types_[p] = kind;
  const auto y = p / stride() - 1;
  // a disc covering or uncovering a node changes the row's fluid runs, not its sweep runs
  dirty_rows_[std::size_t(y)] |= sweep_changes ? kFluidRuns | kSweepRuns : kFluidRuns;
  fluid_dirty_ = true;
  sweep_dirty_ = sweep_dirty_ || sweep_changes;
}

void Geometry::set_covered(std::int64_t p, bool covered) { retype(p, covered ? Node::object : Node::fluid); }
void Geometry::set_partial(std::int64_t p, bool partial) { retype(p, partial ? Node::partial : Node::fluid); }

bool Geometry::restore_covered(const std::vector<Node>& types) {
  if (types.size() != types_.size()) return false;
  const auto movable = [](Node n) { return n == Node::fluid || n == Node::object || n == Node::partial; };
  for (std::size_t p = 0; p < types.size(); ++p)
    if (types[p] != types_[p] && !(movable(types[p]) && movable(types_[p]) && !ghost(std::int64_t(p)))) return false;
  for (std::size_t p = 0; p < types.size(); ++p)
    if (types[p] != types_[p]) retype(std::int64_t(p), types[p]);
  refresh();
  return true;
}

void Geometry::refresh(int threads) {
  threads_ = std::max(1, threads);
  sweep_runs();
}

void Geometry::finalize() {
  links_.clear();
  row_segments_.assign(ny_, {});
  row_sweep_segments_.assign(ny_, {});
  dirty_rows_.assign(ny_, kFluidRuns | kSweepRuns);
  fluid_dirty_ = sweep_dirty_ = true;
  const BoundaryValue none{};
  for (int y = 0; y < ny_; ++y) {
    for (int x = 0; x < nx_; ++x) {
      // covered nodes get their links too: they are used again once the node is uncovered
      const Node self = types_[index(x, y)];
      if (self != Node::fluid && self != Node::object) continue;
      for (int i = 1; i < Q; ++i) {
        int xn = x + cx[i], yn = y + cy[i];
        const int xr = xn, yr = yn;
        wrap(xn, yn);
        const bool wrapped = xn != xr || yn != yr;
        const bool inside = xn >= 0 && yn >= 0 && xn < nx_ && yn < ny_;
        const Node kind = types_[index(xn, yn)];
        if (inside && (kind == Node::fluid || kind == Node::object)) {
          if (kind == Node::object) continue;  // interpolated links, built with the discs
          if (wrapped)
            links_.push_back({index(x, y), std::uint8_t(i), Node::fluid, index(xn, yn), std::uint8_t(opp[i]), 0, 0, 1});
          continue;
        }
        const BoundaryValue* v = value(xn, yn);
        if (!v) v = &none;
        Link l{index(x, y), std::uint8_t(i), kind, index(x, y), std::uint8_t(i), v->ux, v->uy, v->rho};
        if (kind == Node::free_slip) {
          // specular reflection: the population arriving along -c_i left the node shifted
          // along the wall by the tangential part of c_i, with the normal part reversed
          int xs = x, ys = y, j = i;
          const int tx = v->normal_axis == 1 ? cx[i] : 0, ty = v->normal_axis == 0 ? cy[i] : 0;
          xs += tx;
          ys += ty;
          for (int k = 0; k < Q; ++k)
            if (cx[k] == (v->normal_axis == 1 ? -cx[i] : cx[i]) && cy[k] == (v->normal_axis == 0 ? -cy[i] : cy[i])) j = k;
          wrap(xs, ys);
          const bool src_ok = xs >= 0 && ys >= 0 && xs < nx_ && ys < ny_ && types_[index(xs, ys)] == Node::fluid;
          if (src_ok) {
            l.src = index(xs, ys);
            l.src_dir = std::uint8_t(j);
          } else {
            l.kind = Node::wall;  // corner: fall back to bounce-back
          }
        }
        links_.push_back(l);
      }
    }
  }
  fluid_runs();
  sweep_runs();
}

}  // namespace runout::lbm
