#include "lbm/fluid.hpp"

#include <array>
#include <cmath>
#include <cstring>
#include <stdexcept>
#include <omp.h>
#include <unordered_set>
#include <algorithm>

#include "core/hash.hpp"
#include "lbm/boundary.hpp"
#include "lbm/collision.hpp"
#include "lbm/disc_links.hpp"
#include "lbm/lattice.hpp"
#include "lbm/links.hpp"
#include "lbm/memory.hpp"
#include "lbm/rings.hpp"
#include "lbm/solid_map.hpp"
#include "lbm/sweep.hpp"

namespace runout::lbm {

Collision parse_collision(const std::string& name) {
  if (name == "bgk") return Collision::bgk;
  if (name == "trt") return Collision::trt;
  if (name == "mrt") return Collision::mrt;
  throw std::invalid_argument("unknown collision operator '" + name + "' (allowed: bgk, trt, mrt)");
}

namespace {

using detail::Behind;
using detail::sweep;

struct FreeDeleter {
  void operator()(void* p) const { std::free(p); }
};


template <class T>
class FluidT final : public Fluid {
 public:
  FluidT(Geometry g, const FluidParams& p) : geo_(std::move(g)), p_(p) {
    if (!(p_.tau > 0.5)) throw std::invalid_argument("lbm: tau must be > 1/2");
    geo_.finalize();
    const std::int64_t n = geo_.padded_size();
    stride_ = (n + 15) / 16 * 16;
    void* mem = detail::huge_page_alloc(sizeof(T) * Q * stride_);
    mem_.reset(mem);
    for (int k = 0; k < Q; ++k) f_[k] = static_cast<T*>(mem) + k * stride_;
    for (int k = 0; k < Q; ++k) off_[k] = cx[k] + std::int64_t(cy[k]) * geo_.stride();
    // first touch with the sweep's thread layout, then the rest state (g = 0)
    const std::int64_t total = Q * stride_;
    T* base = static_cast<T*>(mem);
#pragma omp parallel for schedule(static) num_threads(p_.threads)
    for (std::int64_t i = 0; i < total; ++i) base[i] = T(0);
  }

  void step(long n) override {
    for (long s = 0; s < n; ++s) {
      const bool odd = (steps_ & 1) != 0;
      plan_behind();
      dispatch(odd);
      if (!psm_.empty()) psm_sweep(odd);
      boundary_pass(odd);
      ++steps_;
      if (steps_ % kResetCovered == 0) reset_covered();
      if (hold_every_ > 0 && steps_ % hold_every_ == 0) correct_mass();
      if (!sponge_nodes_.empty()) sponge();
    }
  }

  void set_sponge(const std::function<double(int, int)>& sigma) override {
    sponge_nodes_.clear();
    sponge_sigma_.clear();
    if (!sigma) return;
    for (int y = 0; y < geo_.ny(); ++y)
      for (int x = 0; x < geo_.nx(); ++x) {
        const double s = sigma(x, y);
        if (s > 0) {
          sponge_nodes_.push_back(geo_.index(x, y));
          sponge_sigma_.push_back(std::min(1.0, s));
        }
      }
  }

  // the absorbing layer's pass between steps (set_sponge): on the populations as the coming
  // sweep reads them, the pending mass correction included
  void sponge() {
    const std::int64_t n = static_cast<std::int64_t>(sponge_nodes_.size());
#pragma omp parallel for schedule(static) num_threads(p_.threads)
    for (std::int64_t q = 0; q < n; ++q) {
      const std::int64_t i = sponge_nodes_[std::size_t(q)];
      if (!geo_.is_fluid(i)) continue;  // covered by a grain now
      double f[Q], rho = 0, jx = 0, jy = 0;
      for (int k = 0; k < Q; ++k) {
        f[k] = double(corrected(k, i)) + w[k];
        rho += f[k];
        jx += cx[k] * f[k];
        jy += cy[k] * f[k];
      }
      const double ux = jx / rho, uy = jy / rho, s = sponge_sigma_[std::size_t(q)];
      for (int k = 0; k < Q; ++k) {
        const double d = equilibrium(k, rho, ux, uy) - equilibrium(k, 1.0, ux, uy);
        in_slot(k, i) = T(f[k] - s * d - w[k] - double(add_[std::size_t(k)]));
      }
    }
  }
  std::vector<std::int64_t> sponge_nodes_;  // padded indices of the absorbing layer's nodes
  std::vector<double> sponge_sigma_;        // and their relaxation fractions

  void hold_mass(int every) override {
    hold_every_ = every;
    mass_target_ = total_mass();
  }
  double mass_corrected() const override { return mass_corrected_; }
  long steps() const override { return steps_; }
  const Geometry& geometry() const override { return geo_; }
  const FluidParams& params() const override { return p_; }
  void set_force(double fx, double fy) override {
    p_.force_x = fx;
    p_.force_y = fy;
  }

  void init_equilibrium(const InitFn& init) override {
    add_.fill(T(0));  // a correction planned for the state this replaces
    for (int y = 0; y < geo_.ny(); ++y)
      for (int x = 0; x < geo_.nx(); ++x) {
        const auto i = geo_.index(x, y);
        if (!geo_.is_fluid(i)) continue;
        double rho = 1, ux = 0, uy = 0;
        init(x, y, rho, ux, uy);
        for (int k = 0; k < Q; ++k) in_slot(k, i) = T(equilibrium(k, rho, ux, uy) - w[k]);
      }
  }

  void moments(Moments& m) const override {
    const int nx = geo_.nx(), ny = geo_.ny();
    m.nx = nx;
    m.ny = ny;
    m.rho.assign(std::size_t(nx) * ny, 1.0);
    m.ux.assign(std::size_t(nx) * ny, 0.0);
    m.uy.assign(std::size_t(nx) * ny, 0.0);
#pragma omp parallel for schedule(static) num_threads(p_.threads)
    for (int y = 0; y < ny; ++y)
      for (int x = 0; x < nx; ++x) {
        const auto i = geo_.index(x, y);
        if (!geo_.is_fluid(i) && geo_.type_at(i) != Node::partial) continue;
        double rho, jx, jy;
        // (the planned correction is for the fluid nodes; PSM's partial nodes have none)
        const bool fluid = geo_.is_fluid(i);
        sum_moments([&](int k) { return double(fluid ? corrected(k, i) : in_slot(k, i)); }, rho, jx, jy);
        const std::size_t o = std::size_t(x) + std::size_t(nx) * y;
        m.rho[o] = rho;
        m.ux[o] = (jx + 0.5 * p_.force_x) / rho;
        m.uy[o] = (jy + 0.5 * p_.force_y) / rho;
      }
  }

  void distributions(int x, int y, double* f) const override {
    const auto i = geo_.index(x, y);
    for (int k = 0; k < Q; ++k) f[k] = double(corrected(k, i)) + w[k];
  }

  double total_mass() const override {
    const auto [mass, count] = fluid_mass();
    // a correction the next sweep will add
    double pending = 0;
    for (int k = 0; k < Q; ++k) pending += double(add_[std::size_t(k)]) * double(count);
    return mass + pending;
  }

  // The mass of the fluid nodes and their number. Summed over the sweep's runs (a few long
  // ones a row, where the fluid runs through a packed column are hundreds of short ones, and
  // need no re-segmenting after the discs moved), covered nodes left out by their type; in
  // blocks of a fixed number of runs, the blocks then in order: the same sum whatever the
  // thread count (an OpenMP reduction adds the threads' parts in the order they finish).
  std::pair<double, std::int64_t> fluid_mass() const {
    const T* src[Q];
    std::int64_t shift[Q];
    in_arrays(src, shift);
    const T *const g0 = src[0] - shift[0], *const g1 = src[1] - shift[1], *const g2 = src[2] - shift[2],
                   *const g3 = src[3] - shift[3], *const g4 = src[4] - shift[4], *const g5 = src[5] - shift[5],
                   *const g6 = src[6] - shift[6], *const g7 = src[7] - shift[7], *const g8 = src[8] - shift[8];
    const Node* type = geo_.types().data();
    const auto& segs = geo_.sweep_segments();
    constexpr std::int64_t kRuns = 64;
    const std::int64_t nseg = static_cast<std::int64_t>(segs.size()), nblock = (nseg + kRuns - 1) / kRuns;
    std::vector<double> part(std::size_t(nblock), 0.0);
    std::vector<std::int64_t> count(std::size_t(nblock), 0);
#pragma omp parallel for schedule(static) num_threads(p_.threads)
    for (std::int64_t b = 0; b < nblock; ++b) {
      double sum = 0;
      std::int64_t n = 0;
      for (std::int64_t s = b * kRuns; s < std::min(nseg, (b + 1) * kRuns); ++s) {
        double m = 0;
        std::int64_t c = 0;
#pragma omp simd reduction(+ : m, c)
        for (std::int64_t i = segs[s].begin; i < segs[s].end; ++i) {
          const double rho = 1.0 + ((double(g0[i]) + double(g1[i])) + (double(g2[i]) + double(g3[i]))) +
                             ((double(g4[i]) + double(g5[i])) + (double(g6[i]) + double(g7[i]))) + double(g8[i]);
          const bool fluid = type[i] == Node::fluid;
          m += fluid ? rho : 0.0;  // (a covered node holds no population, maybe no finite one)
          c += fluid ? 1 : 0;
        }
        sum += m;
        n += c;
      }
      part[std::size_t(b)] = sum;
      count[std::size_t(b)] = n;
    }
    double mass = 0;
    std::int64_t fluid = 0;
    for (std::size_t b = 0; b < part.size(); ++b) {
      mass += part[b];
      fluid += count[b];
    }
    for (const auto& n : psm_) {
      double rho = 1;
      for (int k = 0; k < Q; ++k) rho += in_slot(k, n.node);
      mass += rho;
    }
    return {mass, fluid};
  }

  bool finite() const override {
    bool ok = true;
    const auto& segs = geo_.segments();
    const std::int64_t nseg = static_cast<std::int64_t>(segs.size());
#pragma omp parallel for schedule(static) reduction(&& : ok) num_threads(p_.threads)
    for (std::int64_t s = 0; s < nseg; ++s)
      for (std::int64_t i = segs[s].begin; i < segs[s].end; ++i)
        for (int k = 0; k < Q; ++k) ok = ok && std::isfinite(double(f_[k][i]));
    return ok;
  }

  std::size_t storage_bytes() const override { return sizeof(T) * Q * stride_; }

  std::uint64_t hash() const override {
    Fnv1a f;
    for (const auto& s : geo_.segments())
      for (std::int64_t i = s.begin; i < s.end; ++i)
        for (int k = 0; k < Q; ++k) f.value(corrected(k, i));
    return f.h;
  }

  void save(Archive& a, const std::string& pre) const override {
    a.put_view(pre + "f", static_cast<const T*>(mem_.get()), std::size_t(Q * stride_));
    std::vector<std::uint8_t> types(geo_.types().size());
    for (std::size_t p = 0; p < types.size(); ++p) types[p] = std::uint8_t(geo_.types()[p]);
    a.put(pre + "types", types);
    a.put(pre + "owner", std::vector<std::int32_t>(solid_.owners().begin(), solid_.owners().end()));
    std::vector<double> discs;
    discs.reserve(6 * discs_.size());
    for (const Disc& d : discs_) discs.insert(discs.end(), {d.x, d.y, d.r, d.ux, d.uy, d.omega});
    a.put(pre + "discs", discs);
    std::vector<double> forces;
    for (const DiscForce& f : disc_forces_) forces.insert(forces.end(), {f.fx, f.fy, f.torque});
    a.put(pre + "disc_forces", forces);
    a.put_int(pre + "steps", steps_);
    a.put_int(pre + "hold_every", hold_every_);
    a.put(pre + "mass_target", mass_target_);
    a.put(pre + "mass_corrected", mass_corrected_);
    a.put(pre + "mass_pending", std::vector<double>(add_.begin(), add_.end()));  // the next sweep adds it
    a.put(pre + "force", std::vector<double>{p_.force_x, p_.force_y});
    a.put_int(pre + "precision_bytes", std::int64_t(sizeof(T)));
  }

  void load(const Archive& a, const std::string& pre) override {
    if (a.get_int(pre + "precision_bytes") != std::int64_t(sizeof(T)))
      throw io_error("checkpoint: the fluid was saved with another fluid.precision");
    const auto types8 = a.get<std::uint8_t>(pre + "types", geo_.types().size());
    std::vector<Node> types(types8.size());
    for (std::size_t p = 0; p < types.size(); ++p) {
      types[p] = Node(types8[p]);
      // PSM marks its nodes again from the discs below
      if (p_.psm && types[p] == Node::partial) types[p] = Node::fluid;
    }
    if (!geo_.restore_covered(types)) throw io_error("checkpoint: the saved fluid has another geometry");
    const auto dv = a.get<double>(pre + "discs");
    if (dv.size() % 6) throw io_error("checkpoint: entry '" + pre + "discs' is malformed");
    std::vector<Disc> discs(dv.size() / 6);
    for (std::size_t n = 0; n < discs.size(); ++n)
      discs[n] = {dv[6 * n], dv[6 * n + 1], dv[6 * n + 2], dv[6 * n + 3], dv[6 * n + 4], dv[6 * n + 5]};
    a.get_into(pre + "f", static_cast<T*>(mem_.get()), std::size_t(Q * stride_));
    steps_ = long(a.get_int(pre + "steps"));
    hold_every_ = int(a.get_int(pre + "hold_every"));
    mass_target_ = a.get_double(pre + "mass_target");
    mass_corrected_ = a.get_double(pre + "mass_corrected");
    add_.fill(T(0));
    if (a.has(pre + "mass_pending")) {  // (checkpoints before it was kept have none pending)
      const auto pending = a.get<double>(pre + "mass_pending", Q);
      for (int k = 0; k < Q; ++k) add_[std::size_t(k)] = T(pending[std::size_t(k)]);
    }
    const auto force = a.get<double>(pre + "force", 2);
    set_force(force[0], force[1]);
    if (p_.psm) {
      psm_.clear();
      set_discs_psm(discs);
    } else {
      const auto owner = a.get<std::int32_t>(pre + "owner");
      auto& owners = solid_.owners();
      owners.assign(owner.begin(), owner.end());
      if (!owners.empty() && owners.size() != std::size_t(geo_.padded_size()))
        throw io_error("checkpoint: entry '" + pre + "owner' does not fit the lattice");
      discs_ = std::move(discs);
      dl_.stale.assign(discs_.size(), 1);  // the links are found again from the restored map
      solid_.forget_edges();               // and the edges scanned again
    }
    const auto fv = a.get<double>(pre + "disc_forces", 3 * discs_.size());
    disc_forces_.resize(discs_.size());
    for (std::size_t n = 0; n < discs_.size(); ++n) disc_forces_[n] = {fv[3 * n], fv[3 * n + 1], fv[3 * n + 2]};
  }

  // The nodes a disc covers are swept with the fluid (one run per row through a packed
  // column, see Geometry::sweep_segments) and keep whatever the collision makes of what they
  // read; no fluid node reads it: a covered node writes only slots that covered nodes read or
  // that the disc's links overwrite behind the sweep. Every kResetCovered steps they are put
  // back at rest, so that nothing there grows without bound or decays into subnormal
  // numbers (slow arithmetic). (Masking them in the sweep's loop instead would put a byte
  // load in it, and GCC sizes a loop's vectors by its narrowest type: 32 doubles a vector and
  // spilled registers; docs/perf-history.md, "LBM kernel vectorization".)
  static constexpr long kResetCovered = 64;
  void reset_covered() { fill_covered(0.0); }
  void fill_covered(double value) override {
    const T v = T(value);
    const auto& segs = geo_.sweep_segments();
    const std::int64_t nseg = static_cast<std::int64_t>(segs.size());
#pragma omp parallel for schedule(static) num_threads(p_.threads)
    for (std::int64_t s = 0; s < nseg; ++s)
      for (std::int64_t i = segs[s].begin; i < segs[s].end; ++i)
        if (geo_.type_at(i) == Node::object)
          for (int k = 0; k < Q; ++k) in_slot(k, i) = v;
  }

  // spread the mass deficit over the fluid nodes: g_k += w_k drho keeps the momentum. The
  // next sweep adds it as it reads each node (a separate pass would read and write the
  // whole lattice once more). Until then what reads the distributions adds it as it reads
  // (corrected(); the mass sum adds it in total), the refill of uncovered nodes leaves it
  // out of what it writes, and a checkpoint keeps it; the state itself does not change.
  void correct_mass() {
    const auto [mass, count] = fluid_mass();  // (no correction is pending: the sweep added it)
    const double deficit = mass_target_ - mass;
    const double drho = deficit / double(count);
    mass_corrected_ += deficit;
    for (int k = 0; k < Q; ++k) add_[std::size_t(k)] = T(w[k] * drho);
  }
  // the planned correction, added to the fluid nodes now (the pass the sweep saves; PSM,
  // whose pass over its nodes reads and writes populations between steps)
  void settle() {
    if (std::all_of(add_.begin(), add_.end(), [](T v) { return v == T(0); })) return;
    T* dst[Q];
    std::int64_t shift[Q];
    in_arrays(dst, shift);
    const auto& segs = geo_.segments();
    const std::int64_t nseg = static_cast<std::int64_t>(segs.size());
#pragma omp parallel for schedule(static) num_threads(p_.threads)
    for (std::int64_t s = 0; s < nseg; ++s)
      for (int k = 0; k < Q; ++k) {
        T* const a = dst[k];
        const std::int64_t sh = shift[k];
        const T add = add_[std::size_t(k)];
#pragma omp simd
        for (std::int64_t i = segs[s].begin; i < segs[s].end; ++i) a[i - sh] += add;
      }
    add_.fill(T(0));
  }
  std::array<T, Q> add_{};  // the correction the next sweep adds to what it reads (zeros: none)

  void set_discs(const std::vector<Disc>& discs) override {
    if (p_.psm) {
      set_discs_psm(discs);
      return;
    }
    if (geo_.ny() > 0xffff)  // a link keeps its row in 16 bits (LinkRef)
      throw std::invalid_argument("lbm: moving discs need a lattice of at most 65535 rows (ny = " +
                                  std::to_string(geo_.ny()) + ")");
    if (Q * stride_ > std::int64_t(INT32_MAX))  // the links address the nine arrays with 32-bit indices
      throw std::invalid_argument("lbm: moving discs need a lattice of at most " + std::to_string(INT32_MAX / Q) +
                                  " nodes with its ghost layer (has " + std::to_string(stride_) + ")");
    // the solid map follows the discs (SolidMap); the nodes they left are refilled
    const int nt = std::max(1, p_.threads);
    std::vector<std::pair<std::int64_t, std::int32_t>> uncovered;
    solid_.move(discs_, discs, nt, dl_.stale, uncovered);
    geo_.refresh(nt);
    discs_ = discs;
    refill(uncovered);
    disc_forces_.assign(discs_.size(), DiscForce{});
  }
  const std::vector<DiscForce>& disc_forces() const override { return disc_forces_; }

  // PSM: the nodes each disc overlaps, with their weight B and the solid's velocity there
  void set_discs_psm(const std::vector<Disc>& discs) {
    settle();  // PSM's nodes read and write populations here
    for (const auto& n : psm_) geo_.set_partial(n.node, false);
    psm_.clear();
    solid_.ensure();
    const double tau = p_.tau;
    const std::int64_t stride = geo_.stride();
    for (std::size_t n = 0; n < discs.size(); ++n) {
      const Disc& d = discs[n];
      detail::for_box(geo_, d, 1, [&](std::int64_t p, double dist2) {
        // solid fraction of the cell: linear in the distance across the edge
        const double eps = std::clamp(d.r + 0.5 - std::sqrt(dist2), 0.0, 1.0);
        if (eps <= 0 || geo_.type_at(p) != Node::fluid) return;  // walls, or another disc's node
        geo_.set_partial(p, true);
        const double rx = double(p % stride - 1) - d.x, ry = double(p / stride - 1) - d.y;
        PsmNode m;
        m.node = p;
        m.disc = std::int32_t(n);
        m.b = eps * (tau - 0.5) / ((1 - eps) + (tau - 0.5));  // Noble & Torczynski's weight
        m.usx = d.ux - d.omega * ry;
        m.usy = d.uy + d.omega * rx;
        m.rx = rx;
        m.ry = ry;
        psm_.push_back(m);
      });
    }
    geo_.refresh();
    discs_ = discs;
    psm_force_.resize(psm_.size());
    disc_forces_.assign(discs_.size(), DiscForce{});
  }

  // collide and stream the PSM nodes (the sweep skipped them): f* = f + (1 - B) O_fluid + B O_s,
  // O_s,i = [f_opp(i) - f_eq,opp(i)(rho, u)] - [f_i - f_eq,i(rho, u_s)]; the disc receives
  // -sum B O_s,i c_i (TRT for O_fluid whatever fluid.collision)
  void psm_sweep(bool odd) {
    const double wp = 1.0 / p_.tau, wm = 1.0 / (0.5 + p_.magic / (p_.tau - 0.5));
    const std::int64_t nn = static_cast<std::int64_t>(psm_.size());
#pragma omp parallel for schedule(static) num_threads(p_.threads) if (nn > 4096)
    for (std::int64_t m = 0; m < nn; ++m) {
      const PsmNode& N = psm_[m];
      const std::int64_t i = N.node;
      double g[Q], out[Q];
      for (int k = 0; k < Q; ++k) g[k] = odd ? f_[opp[k]][i - off_[k]] : f_[k][i];
      double rho, jx, jy;
      sum_moments([&](int k) { return g[k]; }, rho, jx, jy);
      const double ux = jx / rho, uy = jy / rho;
      double eq[Q], eqs[Q];
      for (int k = 0; k < Q; ++k) {
        eq[k] = equilibrium(k, rho, ux, uy) - w[k];
        eqs[k] = equilibrium(k, rho, N.usx, N.usy) - w[k];
      }
      double fx = 0, fy = 0;
      for (int k = 0; k < Q; ++k) {
        const int o = opp[k];
        const double fluid = -wp * (0.5 * (g[k] + g[o]) - 0.5 * (eq[k] + eq[o])) - wm * (0.5 * (g[k] - g[o]) - 0.5 * (eq[k] - eq[o]));
        const double solid = (g[o] - eq[o]) - (g[k] - eqs[k]);
        out[k] = g[k] + (1 - N.b) * fluid + N.b * solid;
        fx -= N.b * solid * cx[k];
        fy -= N.b * solid * cy[k];
      }
      for (int k = 0; k < Q; ++k) {
        const T v = T(out[k]);
        if (odd) f_[k][i + off_[k]] = v;
        else f_[opp[k]][i] = v;
      }
      psm_force_[m] = {fx, fy, N.rx * fy - N.ry * fx};
    }
    // per disc, in node order (deterministic whatever the thread count)
    for (auto& f : disc_forces_) f = DiscForce{};
    for (std::size_t m = 0; m < psm_.size(); ++m) {
      auto& f = disc_forces_[std::size_t(psm_[m].disc)];
      f.fx += psm_force_[m][0];
      f.fy += psm_force_[m][1];
      f.torque += psm_force_[m][2];
    }
  }

 private:
  // where the next sweep reads population k of node i
  T& in_slot(int k, std::int64_t i) const {
    return (steps_ & 1) ? f_[opp[k]][i - off_[k]] : f_[k][i];
  }
  // in_slot(k, i) is a[k][i - shift[k]]: the arrays and shifts of the coming sweep's inputs
  template <class P>
  void in_arrays(P* a, std::int64_t* shift) const {
    const bool odd = (steps_ & 1) != 0;
    for (int k = 0; k < Q; ++k) {
      a[k] = odd ? f_[opp[k]] : f_[k];
      shift[k] = odd ? off_[k] : 0;
    }
  }

  // what the sweep does behind itself: a disc's links, and a look ahead at what a disc about
  // to start will read that the sweep does not bring in
  template <bool Odd>
  struct DiscRows {
    FluidT* f;
    detail::Lattice<T> L;
    explicit DiscRows(FluidT* fluid)
        : f(fluid),
          L{fluid->f_[0], std::int32_t(fluid->geo_.stride()), std::int32_t(fluid->stride_), &fluid->geo_,
            fluid->solid_.owners().data(), fluid->off_.data(), fluid->discs_.data(), fluid->disc_forces_.data()} {}
    // n >= 0: disc n; n < 0: group -1 - n of the domain's boundary links
    void operator()(std::int32_t n, int upto) const {
      if (n < 0) f->domain_.group(-1 - n, Odd, f->f_.data(), f->off_, f->geo_);
      else f->dl_.template up<Odd>(L, std::size_t(n), upto);
    }
    // going down, in region t (a group is done whole, at its first row)
    void down(std::size_t t, std::int32_t n, int y, bool last) const {
      if (n < 0) {
        if (last) f->domain_.group(-1 - n, Odd, f->f_.data(), f->off_, f->geo_);
      } else {
        f->dl_.template down<Odd>(L, t, std::size_t(n), y, last);
      }
    }
    // a disc about to start: its links, and when it finds them again the rows of the solid
    // map and node types they come from (the sweep does not touch those)
    void prefetch_item(std::int32_t n) const {
      if (n < 0) return f->domain_.prefetch(-1 - n, f->geo_);
      f->dl_.prefetch(std::size_t(n), 0);
      if (f->dl_.find[std::size_t(n)]) f->solid_.prefetch_box(f->discs_[std::size_t(n)]);
    }
    void prefetch_item_down(std::int32_t n) const {
      if (n < 0) return f->domain_.prefetch(-1 - n, f->geo_);
      if (f->dl_.find[std::size_t(n)]) f->solid_.prefetch_box(f->discs_[std::size_t(n)]);
      else f->dl_.prefetch_all(std::size_t(n));
    }
  };

  // population k of node i with the pending mass correction, as the next sweep will read it
  T corrected(int k, std::int64_t i) const { return T(in_slot(k, i) + add_[std::size_t(k)]); }
  // Nodes a disc has left: equilibrium at the disc's wall velocity and the mean density of
  // their fluid neighbours, plus the non-equilibrium part of the fluid neighbour furthest from
  // the disc, regularized: only its viscous stress Pi^neq is carried over,
  // f^neq_i = w_i / (2 c_s^4) (c_i c_i - c_s^2 I) : Pi^neq (Latt & Chopard, Math. Comput.
  // Simul. 72 (2006) 165). Near tau = 1/2 the neighbour's full non-equilibrium part is
  // mostly its ghost modes, which TRT barely damps there (the even ones flip sign each step
  // at omega+ ~ 2): copied into every node a moving disc uncovers, they pile up in front of
  // its trailing edge until the fluid blows up (a disc moving at 0.05 lattice units through
  // still fluid at tau = 0.504 did within ~1000 steps, where the same disc held fixed in the
  // same flow did not; MovingDiscsNearTauOneHalf.StayQuiet).
  void refill(const std::vector<std::pair<std::int64_t, std::int32_t>>& old) {
    if (old.empty()) return;
    std::unordered_set<std::int64_t> uncovered;
    for (const auto& [p, o] : old)
      if (geo_.is_fluid(p)) uncovered.insert(p);
    for (const auto& [p, o] : old) {
      if (!geo_.is_fluid(p)) continue;
      if (std::size_t(o) >= discs_.size()) continue;  // that disc is gone: keep rest values
      const Disc& d = discs_[std::size_t(o)];
      const double x = double(p % geo_.stride() - 1), y = double(p / geo_.stride() - 1);
      const double ux = d.ux - d.omega * (y - d.y), uy = d.uy + d.omega * (x - d.x);
      double rho_sum = 0, best = -1e300;
      int count = 0;
      std::int64_t nb = -1;
      for (int k = 1; k < Q; ++k) {
        const std::int64_t pn = p + off_[k];
        if (!geo_.is_fluid(pn) || uncovered.count(pn)) continue;
        double rho = 1;
        for (int m = 0; m < Q; ++m) rho += corrected(m, pn);
        rho_sum += rho;
        ++count;
        const double dot = (cx[k] * (x - d.x) + cy[k] * (y - d.y)) / std::sqrt(double(cx[k] * cx[k] + cy[k] * cy[k]));
        if (dot > best) {
          best = dot;
          nb = pn;
        }
      }
      const double rho = count ? rho_sum / count : 1.0;
      double neq[Q] = {0};
      if (nb >= 0) {
        double r, jx, jy;
        sum_moments([&](int m) { return double(corrected(m, nb)); }, r, jx, jy);
        double pxx = 0, pyy = 0, pxy = 0;  // Pi^neq of the neighbour
        for (int m = 0; m < Q; ++m) {
          const double f = corrected(m, nb) + w[m] - equilibrium(m, r, jx / r, jy / r);
          pxx += f * cx[m] * cx[m];
          pyy += f * cy[m] * cy[m];
          pxy += f * cx[m] * cy[m];
        }
        for (int m = 0; m < Q; ++m)
          neq[m] = 4.5 * w[m] * ((cx[m] * cx[m] - cs2) * pxx + (cy[m] * cy[m] - cs2) * pyy + 2.0 * cx[m] * cy[m] * pxy);
      }
      // (less the correction the next sweep will add to it)
      for (int m = 0; m < Q; ++m)
        in_slot(m, p) = T(T(equilibrium(m, rho, ux, uy) - w[m] + neq[m]) - add_[std::size_t(m)]);
    }
  }

  template <Op O, bool Les, bool Force>
  void run(bool odd) {
    Collider<T, O, Les, Force> c{};
    const double tau = p_.tau;
    c.omega_p = T(1.0 / tau);
    c.omega_m = O == Op::bgk ? c.omega_p : T(1.0 / (0.5 + p_.magic / (tau - 0.5)));
    c.tau0 = T(tau);
    c.magic = T(p_.magic);
    c.les_c = T(18.0 * std::sqrt(2.0) * p_.smagorinsky * p_.smagorinsky);
    c.s_e = T(p_.mrt_s_e);
    c.s_eps = T(p_.mrt_s_eps);
    c.fx = T(p_.force_x);
    c.fy = T(p_.force_y);
    if (odd) sweep<T, true>(f_.data(), off_, geo_, c, add_, p_.threads, behind_, DiscRows<true>{this});
    else sweep<T, false>(f_.data(), off_, geo_, c, add_, p_.threads, behind_, DiscRows<false>{this});
    add_.fill(T(0));
  }

  template <Op O>
  void run_op(bool odd) {
    const bool les = p_.smagorinsky > 0, force = p_.force_x != 0 || p_.force_y != 0;
    if (les) force ? run<O, true, true>(odd) : run<O, true, false>(odd);
    else force ? run<O, false, true>(odd) : run<O, false, false>(odd);
  }

  void dispatch(bool odd) {
    switch (p_.collision) {
      case Collision::bgk: run_op<Op::bgk>(odd); break;
      case Collision::trt: run_op<Op::trt>(odd); break;
      case Collision::mrt: run_op<Op::mrt>(odd); break;
    }
  }

  // after the sweep of parity `odd`: the boundary links the sweep has not done
  void boundary_pass(bool odd) { domain_.late_pass(odd, f_.data(), off_, geo_, p_.threads); }
  detail::DomainLinks domain_;  // the domain's boundary links, grouped for the sweep

  // The discs' links are done by the sweep, right behind it (DiscLinks, Behind): disc by
  // disc, each disc's links in a fixed order by one thread, so the forces are the same
  // whatever the thread count. No two links write the same value, and none writes one that
  // the sweep or another link reads: each writes the slot its node reads from the disc next
  // step, a slot only the covered node would touch.
  void plan_behind() {
    items_.clear();
    if (!p_.psm) {  // PSM has no links; its sweep gives the forces
      disc_forces_.assign(discs_.size(), DiscForce{});
      dl_.begin(discs_.size(), p_.keep_links);
      for (std::size_t n = 0; n < discs_.size(); ++n) {
        const auto [y0, y1] = detail::ring_rows(geo_, discs_[n], discs_[n].r + 1.5);
        dl_.first_row[n] = y0;
        // a disc of radius r has about 18 r links (measured)
        items_.push_back({y0, y1, std::int32_t(n), 18.0 * discs_[n].r});
      }
    }
    if (!domain_.made_for(geo_)) domain_.make(geo_, p_.psm);
    for (int g = 0; g < domain_.groups(); ++g)
      if (domain_.size(g) > 0) {
        const int lo = g * Behind::band, hi = std::min(lo + Behind::band, geo_.ny()) - 1;
        items_.push_back({lo, hi, -1 - std::int32_t(g), double(domain_.size(g))});
      }
    behind_.plan(geo_, std::max(1, p_.threads), items_);
    dl_.regions(behind_.own.size());
  }
  std::vector<Behind::Item> items_;
  detail::DiscLinks<T> dl_;  // the discs' links, kept from step to step

  std::vector<Disc> discs_;
  Behind behind_;
  struct PsmNode {
    std::int64_t node;
    std::int32_t disc;
    double b;           // weight of the solid collision
    double usx, usy;    // solid velocity at the node
    double rx, ry;      // node relative to the disc centre
  };
  std::vector<PsmNode> psm_;                       // grouped by disc
  std::vector<std::array<double, 3>> psm_force_;   // force and torque from each node
  std::vector<DiscForce> disc_forces_;

  Geometry geo_;
  detail::SolidMap solid_{geo_};  // which disc covers each node
  FluidParams p_;
  std::int64_t stride_ = 0;
  std::unique_ptr<void, FreeDeleter> mem_;
  std::array<T*, Q> f_{};
  std::array<std::int64_t, Q> off_{};
  long steps_ = 0;
  int hold_every_ = 0;
  double mass_target_ = 0;
  double mass_corrected_ = 0;
};

}  // namespace

std::unique_ptr<Fluid> make_fluid(Geometry geometry, const FluidParams& params) {
  if (params.single_precision) return std::make_unique<FluidT<float>>(std::move(geometry), params);
  return std::make_unique<FluidT<double>>(std::move(geometry), params);
}

}  // namespace runout::lbm
