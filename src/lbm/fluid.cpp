#include "lbm/fluid.hpp"

#include <array>
#include <cmath>
#include <cstdlib>
#include <cstring>
#include <stdexcept>
#include <omp.h>
#include <unordered_set>
#include <algorithm>

#include "lbm/collision.hpp"
#include "lbm/lattice.hpp"

namespace runout::lbm {

Collision parse_collision(const std::string& name) {
  if (name == "bgk") return Collision::bgk;
  if (name == "trt") return Collision::trt;
  if (name == "mrt") return Collision::mrt;
  throw std::invalid_argument("unknown collision operator '" + name + "' (allowed: bgk, trt, mrt)");
}

namespace {

struct FreeDeleter {
  void operator()(void* p) const { std::free(p); }
};

// one sweep over the fluid segments; Odd selects the AA step
template <class T, bool Odd, class C>
void sweep(T* const* f, const std::array<std::int64_t, Q>& off, const std::vector<Segment>& segs, const C& col,
           int threads) {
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
  const std::int64_t nseg = static_cast<std::int64_t>(segs.size());
  const Segment* sg = segs.data();
#pragma omp parallel for schedule(static) num_threads(threads)
  for (std::int64_t s = 0; s < nseg; ++s) {
    // a private copy: its fields cannot alias the distributions, so they stay in registers
    const C c = col;
    const std::int64_t b = sg[s].begin, e = sg[s].end;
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
}

// density and momentum of the nine (shifted) populations get(0..8)
template <class Get>
inline void sum_moments(Get&& get, double& rho, double& jx, double& jy) {
  rho = 1;
  jx = jy = 0;
  for (int k = 0; k < Q; ++k) {
    const double g = get(k);
    rho += g;
    jx += g * cx[k];
    jy += g * cy[k];
  }
}

template <class T>
class FluidT final : public Fluid {
 public:
  FluidT(Geometry g, const FluidParams& p) : geo_(std::move(g)), p_(p) {
    if (!(p_.tau > 0.5)) throw std::invalid_argument("lbm: tau must be > 1/2");
    geo_.finalize();
    const std::int64_t n = geo_.padded_size();
    stride_ = (n + 15) / 16 * 16;
    void* mem = std::aligned_alloc(64, sizeof(T) * Q * stride_);
    if (!mem) throw std::bad_alloc();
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
      dispatch(odd);
      if (!psm_.empty()) psm_sweep(odd);
      boundary_pass(odd);
      ++steps_;
      if (hold_every_ > 0 && steps_ % hold_every_ == 0) correct_mass();
    }
  }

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
        sum_moments([&](int k) { return double(in_slot(k, i)); }, rho, jx, jy);
        const std::size_t o = std::size_t(x) + std::size_t(nx) * y;
        m.rho[o] = rho;
        m.ux[o] = (jx + 0.5 * p_.force_x) / rho;
        m.uy[o] = (jy + 0.5 * p_.force_y) / rho;
      }
  }

  void distributions(int x, int y, double* f) const override {
    const auto i = geo_.index(x, y);
    for (int k = 0; k < Q; ++k) f[k] = double(in_slot(k, i)) + w[k];
  }

  double total_mass() const override {
    double mass = 0;
    const auto& segs = geo_.segments();
    const std::int64_t nseg = static_cast<std::int64_t>(segs.size());
#pragma omp parallel for schedule(static) reduction(+ : mass) num_threads(p_.threads)
    for (std::int64_t s = 0; s < nseg; ++s)
      for (std::int64_t i = segs[s].begin; i < segs[s].end; ++i) {
        double rho = 1;
        for (int k = 0; k < Q; ++k) rho += in_slot(k, i);
        mass += rho;
      }
    for (const auto& n : psm_) {
      double rho = 1;
      for (int k = 0; k < Q; ++k) rho += in_slot(k, n.node);
      mass += rho;
    }
    return mass;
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
    std::uint64_t h = 1469598103934665603ull;
    for (const auto& s : geo_.segments())
      for (std::int64_t i = s.begin; i < s.end; ++i)
        for (int k = 0; k < Q; ++k) {
          const T v = in_slot(k, i);
          unsigned char b[sizeof(T)];
          std::memcpy(b, &v, sizeof(T));
          for (unsigned char c : b) h = (h ^ c) * 1099511628211ull;
        }
    return h;
  }

  void save(Archive& a, const std::string& pre) const override {
    a.put_view(pre + "f", static_cast<const T*>(mem_.get()), std::size_t(Q * stride_));
    std::vector<std::uint8_t> types(geo_.types().size());
    for (std::size_t p = 0; p < types.size(); ++p) types[p] = std::uint8_t(geo_.types()[p]);
    a.put(pre + "types", types);
    a.put(pre + "owner", owner_);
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
    const auto force = a.get<double>(pre + "force", 2);
    set_force(force[0], force[1]);
    if (p_.psm) {
      psm_.clear();
      set_discs_psm(discs);
    } else {
      owner_ = a.get<std::int32_t>(pre + "owner");
      if (!owner_.empty() && owner_.size() != std::size_t(geo_.padded_size()))
        throw io_error("checkpoint: entry '" + pre + "owner' does not fit the lattice");
      discs_ = std::move(discs);
      build_disc_links();
    }
    const auto fv = a.get<double>(pre + "disc_forces", 3 * discs_.size());
    disc_forces_.resize(discs_.size());
    for (std::size_t n = 0; n < discs_.size(); ++n) disc_forces_[n] = {fv[3 * n], fv[3 * n + 1], fv[3 * n + 2]};
  }

  // spread the mass deficit over the fluid nodes: g_k += w_k drho keeps the momentum
  void correct_mass() {
    const double deficit = mass_target_ - total_mass();
    const double drho = deficit / double(geo_.fluid_count());
    mass_corrected_ += deficit;
    const auto& segs = geo_.segments();
    const std::int64_t nseg = static_cast<std::int64_t>(segs.size());
#pragma omp parallel for schedule(static) num_threads(p_.threads)
    for (std::int64_t s = 0; s < nseg; ++s)
      for (std::int64_t i = segs[s].begin; i < segs[s].end; ++i)
        for (int k = 0; k < Q; ++k) in_slot(k, i) += T(w[k] * drho);
  }

  void set_discs(const std::vector<Disc>& discs) override {
    if (p_.psm) {
      set_discs_psm(discs);
      return;
    }
    if (owner_.empty()) owner_.assign(std::size_t(geo_.padded_size()), -1);
    std::vector<std::pair<std::int64_t, std::int32_t>> uncovered;
    // incremental when every disc is still there and moved less than a cell: only the nodes
    // near its edge can change; otherwise uncover everything and start over
    bool incremental = discs.size() == discs_.size();
    for (std::size_t n = 0; incremental && n < discs.size(); ++n)
      incremental = std::abs(discs[n].x - discs_[n].x) < 1.0 && std::abs(discs[n].y - discs_[n].y) < 1.0 &&
                    std::abs(discs[n].r - discs_[n].r) < 0.5;
    if (!incremental) {
      for (std::size_t n = 0; n < discs_.size(); ++n)
        for_box(discs_[n], 1, [&](std::int64_t p, double) {
          if (owner_[p] != std::int32_t(n)) return;
          owner_[p] = -1;
          geo_.set_covered(p, false);
          uncovered.emplace_back(p, std::int32_t(n));
        });
    }
    for (std::size_t n = 0; n < discs.size(); ++n) {
      const Disc& d = discs[n];
      const std::int32_t id = std::int32_t(n);
      // near the edge only (|dist - r| < 1.5), unless the disc is new
      const double lo = incremental ? std::max(0.0, d.r - 1.5) : 0.0, hi = d.r + 1.5;
      for_box(d, 1, [&](std::int64_t p, double dist2) {
        if (dist2 < lo * lo || dist2 > hi * hi) return;
        const bool inside = dist2 < d.r * d.r;
        if (owner_[p] == id && !inside) {
          owner_[p] = -1;
          geo_.set_covered(p, false);
          uncovered.emplace_back(p, id);
        } else if (inside && owner_[p] < 0 && geo_.type_at(p) == Node::fluid) {
          owner_[p] = id;
          geo_.set_covered(p, true);
        }
      });
    }
    geo_.refresh();
    discs_ = discs;
    refill(uncovered);
    build_disc_links();
  }

  const std::vector<DiscForce>& disc_forces() const override { return disc_forces_; }

  // PSM: the nodes each disc overlaps, with their weight B and the solid's velocity there
  void set_discs_psm(const std::vector<Disc>& discs) {
    for (const auto& n : psm_) geo_.set_partial(n.node, false);
    psm_.clear();
    if (owner_.empty()) owner_.assign(std::size_t(geo_.padded_size()), -1);
    const double tau = p_.tau;
    const std::int64_t stride = geo_.stride();
    for (std::size_t n = 0; n < discs.size(); ++n) {
      const Disc& d = discs[n];
      for_box(d, 1, [&](std::int64_t p, double dist2) {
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

  // call fn(padded index, squared distance to the centre) for the domain nodes of the disc's
  // bounding box grown by `margin` cells
  template <class Fn>
  void for_box(const Disc& d, int margin, Fn&& fn) const {
    const int nx = geo_.nx(), ny = geo_.ny();
    const int x0 = std::max(0, int(std::floor(d.x - d.r)) - margin), x1 = std::min(nx - 1, int(std::ceil(d.x + d.r)) + margin);
    const int y0 = std::max(0, int(std::floor(d.y - d.r)) - margin), y1 = std::min(ny - 1, int(std::ceil(d.y + d.r)) + margin);
    for (int y = y0; y <= y1; ++y) {
      const double ddy = y - d.y;
      for (int x = x0; x <= x1; ++x) {
        const double ddx = x - d.x;
        fn(geo_.index(x, y), ddx * ddx + ddy * ddy);
      }
    }
  }

  // links from fluid nodes into the discs, with the wall distance q along the link; each
  // thread builds (and the pass later walks) the links of a contiguous range of discs
  void build_disc_links() {
    const std::int64_t nd = static_cast<std::int64_t>(discs_.size());
    const int nt = std::max(1, std::min<int>(p_.threads, int(nd / 64) + 1));
    parts_.resize(std::size_t(nt));
#pragma omp parallel num_threads(nt)
    {
      const int t = omp_get_thread_num();
      LinkPart& part = parts_[std::size_t(t)];
      part.disc0 = nd * t / nt;
      const std::int64_t n1 = nd * (t + 1) / nt;
      part.links.clear();  // keeps its capacity: no allocation once the run has settled
      part.begin.clear();
      const std::int64_t stride = geo_.stride();
      for (std::int64_t n = part.disc0; n < n1; ++n) {
        part.begin.push_back(std::int64_t(part.links.size()));
        const Disc& d = discs_[n];
        const std::int32_t id = std::int32_t(n);
        const double hi = d.r + 1.5;
        for_box(d, 1, [&](std::int64_t p, double dist2) {
          if (dist2 > hi * hi || !geo_.is_fluid(p)) return;
          const double ddx = double(p % stride - 1) - d.x, ddy = double(p / stride - 1) - d.y;
          for (int i = 1; i < Q; ++i) {
            if (owner_[p + off_[i]] != id) continue;
            // first crossing of x + t c_i with the circle, t in (0, 1]
            const double a = cx[i] * cx[i] + cy[i] * cy[i], b = 2 * (ddx * cx[i] + ddy * cy[i]);
            const double c = ddx * ddx + ddy * ddy - d.r * d.r;
            const double disc = std::max(0.0, b * b - 4 * a * c);
            const double q = std::clamp((-b - std::sqrt(disc)) / (2 * a), 1e-6, 1.0);
            const double bx = ddx + q * cx[i], by = ddy + q * cy[i];
            DiscLink l;
            l.node = p;
            l.dir = std::uint8_t(i);
            l.has_second = geo_.is_fluid(p - off_[i]);
            l.q = float(q);
            l.uwx = float(d.ux - d.omega * by);
            l.uwy = float(d.uy + d.omega * bx);
            l.bx = float(bx);
            l.by = float(by);
            part.links.push_back(l);
          }
        });
      }
      part.begin.push_back(std::int64_t(part.links.size()));
    }
    disc_forces_.assign(discs_.size(), DiscForce{});
  }

  // nodes a disc has left: equilibrium at the disc's wall velocity plus the non-equilibrium
  // part of the fluid neighbour furthest from the disc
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
        for (int m = 0; m < Q; ++m) rho += in_slot(m, pn);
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
        sum_moments([&](int m) { return double(in_slot(m, nb)); }, r, jx, jy);
        for (int m = 0; m < Q; ++m) neq[m] = in_slot(m, nb) + w[m] - equilibrium(m, r, jx / r, jy / r);
      }
      for (int m = 0; m < Q; ++m) in_slot(m, p) = T(equilibrium(m, rho, ux, uy) - w[m] + neq[m]);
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
    if (odd) sweep<T, true>(f_.data(), off_, geo_.segments(), c, p_.threads);
    else sweep<T, false>(f_.data(), off_, geo_.segments(), c, p_.threads);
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

  // after the sweep of parity `odd`: fill what the next sweep reads across each link
  void boundary_pass(bool odd) {
    const auto& links = geo_.links();
    const std::int64_t nl = static_cast<std::int64_t>(links.size());
    // post-collision population k of node i, as the sweep just done left it
    const auto post = [&](int k, std::int64_t i) -> T { return odd ? f_[k][i + off_[k]] : f_[opp[k]][i]; };
#pragma omp parallel for schedule(static) num_threads(p_.threads) if (nl > 4096)
    for (std::int64_t l = 0; l < nl; ++l) {
      const Link& L = links[l];
      if (geo_.type_at(L.node) == Node::object) continue;  // covered by a disc for now
      const int i = L.dir, j = opp[i];
      const std::int64_t x = L.node;
      T value = T(0);
      switch (L.kind) {
        case Node::wall:
        case Node::object:  // not made by finalize (disc links are separate): bounce back
        case Node::partial:
          value = post(i, x);
          break;
        case Node::velocity: {
          // Ladd 1994: f_j = f*_i - 2 w_i rho (c_i . u_w) / c_s^2
          double rho = 1;
          for (int k = 0; k < Q; ++k) rho += post(k, x);
          value = T(post(i, x) - 6.0 * w[i] * rho * (cx[i] * L.ux + cy[i] * L.uy));
          break;
        }
        case Node::pressure: {
          // anti-bounce-back (Ginzburg, Verhaeghe & d'Humieres 2008):
          // f_j = -f*_i + 2 w_i rho_w [1 + (c_i.u)^2 / (2 c_s^4) - u^2 / (2 c_s^2)]
          double rho, jx, jy;
          sum_moments([&](int k) { return double(post(k, x)); }, rho, jx, jy);
          const double ux = jx / rho, uy = jy / rho, cu = cx[i] * ux + cy[i] * uy;
          const double feq2 = 2.0 * w[i] * L.rho * (1.0 + 4.5 * cu * cu - 1.5 * (ux * ux + uy * uy));
          value = T(-(double(post(i, x)) + w[i]) + feq2 - w[i]);
          break;
        }
        case Node::free_slip:
        case Node::fluid:  // periodic image
          value = post(L.src_dir, L.src);
          break;
      }
      // where the next sweep reads population j of node x
      if (odd) f_[j][x] = value;
      else f_[i][x + off_[i]] = value;
    }
    if (discs_.empty()) return;
    // disc by disc: its links in order, its force summed as it goes (the same whatever the
    // thread count, since a disc's links do not depend on how the discs are shared out)
    const int np = int(parts_.size());
#pragma omp parallel for schedule(static) num_threads(np)
    for (int t = 0; t < np; ++t) {
    const LinkPart& part = parts_[std::size_t(t)];
    const std::int64_t nd = static_cast<std::int64_t>(part.begin.size()) - 1;
    for (std::int64_t k = 0; k < nd; ++k) {
      double fx_sum = 0, fy_sum = 0, t_sum = 0;
      for (std::int64_t l = part.begin[k]; l < part.begin[k + 1]; ++l) {
        const DiscLink& L = part.links[l];
        const int i = L.dir, j = opp[i];
        const std::int64_t x = L.node;
        const double fi = post(i, x), q = L.q;
        // moving-wall term with the reference density (Ladd 1994)
        const double cu3 = 3.0 * w[i] * (cx[i] * L.uwx + cy[i] * L.uwy);
        // interpolated bounce-back (Bouzidi et al. 2001) with the moving-wall term
        double g;
        if (q >= 0.5) g = fi / (2 * q) + (2 * q - 1) / (2 * q) * double(post(j, x)) - cu3 / q;
        else if (L.has_second) g = 2 * q * fi + (1 - 2 * q) * double(post(i, x - off_[i])) - 2 * cu3;
        else g = fi - 2 * cu3;
        const T value = T(g);
        if (odd) f_[j][x] = value;
        else f_[i][x + off_[i]] = value;
        // momentum given to the disc: f_out (c_i - u_w) - f_in (c_j - u_w), on the shifted
        // populations: the rest state's 2 w_i c_i drops out, so a disc pressed against another
        // disc or a wall (where its surface has no links) feels the excess pressure only, not
        // the lattice's reference pressure rho_0 c_s^2 on its open side
        const double fo = fi, fin = double(value);
        const double fx = (fo + fin) * cx[i] - (fo - fin) * L.uwx;
        const double fy = (fo + fin) * cy[i] - (fo - fin) * L.uwy;
        fx_sum += fx;
        fy_sum += fy;
        t_sum += L.bx * fy - L.by * fx;
      }
      disc_forces_[part.disc0 + k] = {fx_sum, fy_sum, t_sum};
    }
    }
  }

  struct DiscLink {
    std::int64_t node;    // fluid node
    std::uint8_t dir;     // from the fluid node into the disc
    bool has_second;      // the node behind it (x - c_i) is fluid
    float q;              // wall distance along the link, in (0, 1]
    float uwx, uwy;       // wall velocity at the crossing point
    float bx, by;         // crossing point relative to the disc centre
  };
  std::vector<Disc> discs_;
  // the links of a contiguous range of discs, from disc0 on
  struct LinkPart {
    std::int64_t disc0 = 0;
    std::vector<DiscLink> links;      // grouped by disc
    std::vector<std::int64_t> begin;  // first link of each disc, and the end
  };
  std::vector<LinkPart> parts_;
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
  std::vector<std::int32_t> owner_;   // padded: index of the disc covering the node, or -1

  Geometry geo_;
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
