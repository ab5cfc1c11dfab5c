// D2Q9 fluid solver: one array of distributions updated in place (AA pattern), collide and
// stream fused, OpenMP over rows of fluid nodes.
//
// AA pattern (Bailey, Myre, Walsh, Lilja & Saar, ICPP 2009): even steps read the node's own
// nine values and write them back in the opposite slots; odd steps read from the neighbours
// and write to the neighbours. Each value is read and written by one node per step, so the
// update is race-free in place and moves 2 x 9 values per node per step.
//
// Boundaries are links (see geometry.hpp). After each sweep a pass writes, for every link,
// the population the next sweep will read from the boundary side, computed from the
// post-collision values of the sweep just done. The sweep itself never branches on node types.
#pragma once
#include <cstdint>
#include <functional>
#include <memory>
#include <string>
#include <vector>

#include "lbm/geometry.hpp"

namespace runout::lbm {

enum class Collision { bgk, trt, mrt };

struct FluidParams {
  double tau = 0.8;             // relaxation time (shear viscosity nu = (tau - 1/2)/3)
  Collision collision = Collision::trt;
  double magic = 3.0 / 16.0;    // TRT / MRT magic parameter Lambda
  double smagorinsky = 0.0;     // Smagorinsky constant C_s (0: no LES)
  double mrt_s_e = 1.4;         // MRT rate of the energy moment (bulk viscosity)
  double mrt_s_eps = 1.4;       // MRT rate of the energy-square moment
  double force_x = 0.0;         // uniform body force density, lattice units
  double force_y = 0.0;
  bool single_precision = false;  // store distributions as float
  int threads = 1;              // OpenMP threads
};

Collision parse_collision(const std::string& name);  // "bgk", "trt", "mrt"

// Moments of the fluid on the nx x ny domain, row-major (index x + nx * y); solid nodes hold
// rho = 1 and u = 0.
struct Moments {
  int nx = 0, ny = 0;
  std::vector<double> rho, ux, uy;
};

class Fluid {
 public:
  virtual ~Fluid() = default;

  // advance n time steps
  virtual void step(long n = 1) = 0;
  virtual long steps() const = 0;
  virtual const Geometry& geometry() const = 0;
  virtual const FluidParams& params() const = 0;
  virtual void set_force(double fx, double fy) = 0;

  // set every fluid node to equilibrium at the density and velocity given by init(x, y)
  using InitFn = std::function<void(int x, int y, double& rho, double& ux, double& uy)>;
  virtual void init_equilibrium(const InitFn& init) = 0;
  // density and velocity (force-corrected) at the current time
  virtual void moments(Moments& out) const = 0;
  // the nine distributions at fluid node (x, y) at the current time (unshifted f_i)
  virtual void distributions(int x, int y, double* f) const = 0;
  // sum of the density over fluid nodes (the fluid mass in lattice units)
  virtual double total_mass() const = 0;
  // false when any stored value is NaN or infinite
  virtual bool finite() const = 0;
  // bytes of distribution storage
  virtual std::size_t storage_bytes() const = 0;
};

std::unique_ptr<Fluid> make_fluid(Geometry geometry, const FluidParams& params);

}  // namespace runout::lbm
