#include "opencl/fluid_backend.hpp"

#include <cmath>
#include <string>
#include <vector>

#include "core/error.hpp"
#include "core/hash.hpp"
#include "lbm/lattice.hpp"
#include "opencl/lattice_fluid.hpp"

namespace runout::opencl {
namespace {

[[noreturn]] void not_yet(const std::string& what) {
  throw config_error("fluid.backend = \"opencl\": " + what +
                     " is not on the OpenCL device yet; allowed: fluid.backend = \"cpu\"");
}

LatticeSpec spec_of(const lbm::Geometry& g) {
  LatticeSpec s{g.nx(), g.ny(), g.periodic_x(), g.periodic_y(), {}, {}};
  s.types.reserve(g.types().size());
  for (std::size_t p = 0; p < g.types().size(); ++p) {
    const lbm::Node t = g.types()[p];
    const std::int64_t x = std::int64_t(p) % g.stride() - 1, y = std::int64_t(p) / g.stride() - 1;
    const bool ghost = x < 0 || y < 0 || x >= g.nx() || y >= g.ny();
    const bool periodic_image = ghost && ((x < 0 || x >= g.nx()) ? g.periodic_x() : g.periodic_y());
    if (t == lbm::Node::fluid || t == lbm::Node::wall || periodic_image) {
      s.types.push_back(t == lbm::Node::wall ? 1 : 0);
      continue;
    }
    if (t == lbm::Node::free_slip) {
      const lbm::BoundaryValue* v = g.value(int(x), int(y));
      s.types.push_back(v && v->normal_axis == 0 ? 4 : 3);
      continue;
    }
    if (t == lbm::Node::velocity) {
      const lbm::BoundaryValue* v = g.value(int(x), int(y));
      if (s.wall_u.empty()) s.wall_u.assign(2 * g.types().size(), 0.0);
      s.wall_u[2 * p] = v ? v->ux : 0.0;
      s.wall_u[2 * p + 1] = v ? v->uy : 0.0;
      s.types.push_back(2);
      continue;
    }
    const char* names[] = {"fluid", "wall", "a moving wall or inlet (velocity node)", "an open boundary (pressure node)",
                           "a free-slip wall", "a disc", "a partially covered node"};
    not_yet(std::string(names[int(t)]));
  }
  return s;
}

class DeviceFluid final : public lbm::Fluid {
 public:
  DeviceFluid(lbm::Geometry g, const lbm::FluidParams& p, const std::string& device) : geo_(std::move(g)), p_(p) {
    if (p_.collision != lbm::Collision::trt) not_yet("a collision operator other than TRT");
    if (p_.smagorinsky > 0) not_yet("the Smagorinsky model (fluid.smagorinsky > 0)");
    if (p_.psm) not_yet("partially saturated cells");
    geo_.finalize();
    ctx_ = std::make_unique<DeviceContext>(device);
    fluid_ = std::make_unique<LatticeFluid>(*ctx_, spec_of(geo_), p_.tau, p_.magic, p_.single_precision);
    fluid_->set_force(p_.force_x, p_.force_y);
  }

  void step(long n) override {
    fluid_->step(n);
    cached_ = false;
  }
  long steps() const override { return fluid_->steps(); }
  const Device& device() const { return ctx_->device(); }
  const lbm::Geometry& geometry() const override { return geo_; }
  const lbm::FluidParams& params() const override { return p_; }
  void set_force(double fx, double fy) override {
    p_.force_x = fx;
    p_.force_y = fy;
    fluid_->set_force(fx, fy);
  }

  void init_equilibrium(const InitFn& init) override {
    const int nx = geo_.nx(), ny = geo_.ny();
    std::vector<double> g(std::size_t(9) * nx * ny, 0.0);
    for (int y = 0; y < ny; ++y)
      for (int x = 0; x < nx; ++x) {
        if (geo_.type(x, y) != lbm::Node::fluid) continue;
        double rho = 1, ux = 0, uy = 0;
        init(x, y, rho, ux, uy);
        for (int k = 0; k < 9; ++k) g[at(k, x, y)] = lbm::equilibrium(k, rho, ux, uy) - lbm::w[k];
      }
    fluid_->set(g);
    cached_ = false;
  }

  void moments(lbm::Moments& m) const override {
    const auto& g = populations();
    const int nx = geo_.nx(), ny = geo_.ny();
    m.nx = nx;
    m.ny = ny;
    m.rho.assign(std::size_t(nx) * ny, 1.0);
    m.ux.assign(std::size_t(nx) * ny, 0.0);
    m.uy.assign(std::size_t(nx) * ny, 0.0);
    for (int y = 0; y < ny; ++y)
      for (int x = 0; x < nx; ++x) {
        if (geo_.type(x, y) != lbm::Node::fluid) continue;
        double rho, jx, jy;
        lbm::sum_moments([&](int k) { return g[at(k, x, y)]; }, rho, jx, jy);
        const std::size_t o = std::size_t(x) + std::size_t(nx) * y;
        m.rho[o] = rho;
        m.ux[o] = (jx + 0.5 * p_.force_x) / rho;
        m.uy[o] = (jy + 0.5 * p_.force_y) / rho;
      }
  }
  void distributions(int x, int y, double* f) const override {
    const auto& g = populations();
    for (int k = 0; k < 9; ++k) f[k] = g[at(k, x, y)] + lbm::w[k];
  }
  double total_mass() const override {
    const auto& g = populations();
    double mass = 0;
    for (int y = 0; y < geo_.ny(); ++y)
      for (int x = 0; x < geo_.nx(); ++x) {
        if (geo_.type(x, y) != lbm::Node::fluid) continue;
        double rho = 1;
        for (int k = 0; k < 9; ++k) rho += g[at(k, x, y)];
        mass += rho;
      }
    return mass;
  }
  bool finite() const override {
    for (double v : populations())
      if (!std::isfinite(v)) return false;
    return true;
  }
  void set_discs(const std::vector<lbm::Disc>& discs) override {
    if (!discs.empty()) not_yet("moving discs");
  }
  const std::vector<lbm::DiscForce>& disc_forces() const override { return no_forces_; }
  void fill_covered(double) override {}  // no disc covers a node here
  void hold_mass(int every) override {
    if (every > 0) not_yet("the mass correction (fluid.hold_mass_every)");
  }
  void set_sponge(const std::function<double(int, int)>& sigma) override {
    if (sigma) not_yet("absorbing layers");
  }
  double mass_corrected() const override { return 0.0; }
  std::uint64_t hash() const override {
    const auto& g = populations();
    Fnv1a f;
    for (int y = 0; y < geo_.ny(); ++y)
      for (int x = 0; x < geo_.nx(); ++x)
        if (geo_.type(x, y) == lbm::Node::fluid)
          for (int k = 0; k < 9; ++k) {
            if (p_.single_precision) f.value(float(g[at(k, x, y)]));
            else f.value(g[at(k, x, y)]);
          }
    return f.h;
  }
  std::size_t storage_bytes() const override {
    return 2 * std::size_t(9) * std::size_t(geo_.nx()) * geo_.ny() * (p_.single_precision ? 4 : 8);
  }
  void save(Archive&, const std::string&) const override { not_yet("a checkpoint of the fluid"); }
  void load(const Archive&, const std::string&) override { not_yet("resuming the fluid from a checkpoint"); }

 private:
  std::size_t at(int k, int x, int y) const {
    return std::size_t(k) * std::size_t(geo_.nx()) * geo_.ny() + std::size_t(x) + std::size_t(geo_.nx()) * y;
  }
  // the device's populations, read back once per state
  const std::vector<double>& populations() const {
    if (!cached_) {
      g_ = fluid_->get();
      cached_ = true;
    }
    return g_;
  }
  lbm::Geometry geo_;
  lbm::FluidParams p_;
  std::unique_ptr<DeviceContext> ctx_;
  std::unique_ptr<LatticeFluid> fluid_;
  std::vector<lbm::DiscForce> no_forces_;
  mutable std::vector<double> g_;
  mutable bool cached_ = false;
};

}  // namespace

std::unique_ptr<lbm::Fluid> make_device_fluid(lbm::Geometry geometry, const lbm::FluidParams& params,
                                              const std::string& device, Device* chosen) {
  auto f = std::make_unique<DeviceFluid>(std::move(geometry), params, device);
  if (chosen) *chosen = f->device();
  return f;
}

}  // namespace runout::opencl
