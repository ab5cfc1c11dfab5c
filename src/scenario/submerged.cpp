#include "scenario/submerged.hpp"

#include "scenario/solver_params.hpp"
#include "scenario/drive.hpp"
#include "scenario/observe.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <thread>
#include <limits>
#include <memory>

#include "analysis/runout.hpp"
#include "core/constants.hpp"
#include "core/error.hpp"
#include "core/hash.hpp"
#include "coupling/coupled.hpp"
#include "dem/dem.hpp"
#include "lbm/fluid.hpp"
#include "setup/column.hpp"

namespace runout::scenario {

namespace {
const FluidDomain& fluid_of(const CollapseSpec& spec) {
  if (!spec.fluid) throw config_error("a submerged system needs fluid.enabled = true");
  return *spec.fluid;
}
}  // namespace

SubmergedSystem::SubmergedSystem(const CollapseSpec& spec, const setup::Deposit& dep) : domain(fluid_of(spec)) {
  const Config& c = spec.config;
  const FluidDomain& fd = domain;
  // grains: the tank's walls (the fluid ends at its end wall), submerged weight
  const auto [gx, gy] = dem::gravity(g_si, c.bed.slope_deg);
  model = dem::make_model(spec.material, tank_walls(spec.tank, dep, c.grains.r_max), gx, gy, spec.dem_dt_si,
                          setup::dem_skin(c), c.run.threads);
  model.fluid_density_si = c.fluid.density;
  grains = dem::make_state(model, dep.x, dep.y, dep.r);

  // fluid: walls on the bed, left and right, free-slip lid; no gravity in the fluid, so its
  // pressure deviation is the excess pore pressure
  lbm::Geometry geo(fd.nx, fd.ny);
  lbm::BoundaryValue lid;
  lid.normal_axis = 1;
  geo.set_side('N', lbm::Node::free_slip, lid);
  fluid = make_fluid(c, std::move(geo), fluid_params(c, c.fluid.tau));
  fluid->init_equilibrium([](int, int, double&, double&, double&) {});
  // the averaged pore pressure: a running average of the density over
  // output.pore_pressure_window, updated about 50 times a window
  if (c.output.pore_pressure_window > 0) {
    const double window_steps = c.output.pore_pressure_window * std::sqrt(dep.height_si / g_si) / fd.units.dt;
    const int every = std::max(1, int(window_steps / 50));
    fluid->average_density(every, std::min(1.0, every / window_steps));
  }
  // absorbing layers under the lid and before the end wall: the relaxation grows as the
  // square of the depth into them (a gradual layer reflects less than an abrupt one)
  const int top = int(std::lround(c.fluid.sponge_top * dep.height_si / fd.units.dx));
  const int end = int(std::lround(c.fluid.sponge_end * dep.length_si / fd.units.dx));
  const bool sponge = top > 0 || end > 0;
  if (sponge) {
    const int nx = fd.nx, ny = fd.ny;
    const double s0 = c.fluid.sponge_strength;
    fluid->set_sponge([=](int x, int y) {
      const double a = top > 0 ? std::max(0.0, double(y - (ny - top)) + 1.0) / top : 0.0;
      const double b = end > 0 ? std::max(0.0, double(x - (nx - end)) + 1.0) / end : 0.0;
      const double depth = std::min(1.0, std::max(a, b));
      return s0 * depth * depth;
    });
  }
  stepper = make_grain_stepper(c);
  coupled = std::make_unique<coupling::Coupled>(*fluid, model, grains, coupling_params(c, fd.units, sponge), stepper.get());
  device_link = opencl::link_on_device(*fluid, *stepper);  // (null unless both are on one device)
  coupled->link(device_link.get());
  mass0 = fluid->total_mass();
}

void fill_fields(const SubmergedSystem& sys, const Config& c, double H, int k, snapshot::FieldGrid& f) {
  lbm::SampledMoments& m = sys.samples;
  const bool with_avg = c.output.pore_pressure_window > 0;
  sys.fluid->sampled_moments(k, with_avg, m);
  const FluidUnits& u = sys.domain.units;
  f.nx = m.nx;
  f.ny = m.ny;
  f.x0 = f.y0 = 0.5 * u.dx;
  f.dx = f.dy = k * u.dx;
  const std::size_t n = f.nodes();
  for (auto* v : {&f.vorticity, &f.pressure, &f.speed, &f.solid, &f.ux, &f.uy}) v->assign(n, 0.0f);
  if (with_avg) f.pore_pressure.assign(n, 0.0f);
  const double vs = u.velocity_scale(), pnorm = u.pressure_scale() / (c.fluid.density * g_si * H);
  const float nan = std::numeric_limits<float>::quiet_NaN();
#pragma omp parallel for schedule(static) num_threads(c.run.threads)
  for (int j = 0; j < f.ny; ++j)
    for (int i = 0; i < f.nx; ++i) {
      const std::size_t o = std::size_t(i) + std::size_t(f.nx) * j;
      if (!m.fluid[o]) {
        f.solid[o] = 1.0f;
        f.vorticity[o] = f.pressure[o] = nan;
        if (with_avg) f.pore_pressure[o] = nan;
        continue;
      }
      const double ux = m.ux[o] * vs, uy = m.uy[o] * vs;
      f.ux[o] = float(ux);
      f.uy[o] = float(uy);
      f.speed[o] = float(std::hypot(ux, uy));
      f.pressure[o] = float((m.rho[o] - 1.0) * cs2 * pnorm);
      if (with_avg) {
        // (a node uncovered since the average's last update has no average yet: its value now)
        const float a = m.average[o];
        f.pore_pressure[o] = std::isnan(a) ? f.pressure[o] : float(double(a) * cs2 * pnorm);
      }
      // central differences, one-sided next to solids and the domain edge (lbm::sample_moments)
      f.vorticity[o] = float((m.dvdx[o] - m.dudy[o]) * vs / u.dx);
    }
}

void check_fluid(const lbm::Fluid& fluid, double dx, long step, double t_tau, const FluidExpect& expect) {
  const lbm::FlowCheck c = fluid.flow_check();
  const bool finite = c.finite, nan = !c.moments_finite;
  const double fastest = c.speed;
  if (finite && !nan && fastest <= kMaxLatticeVelocity) return;
  const std::string node = "node (" + std::to_string(c.x) + ", " + std::to_string(c.y) + ") at (" +
                           fmt((double(c.x) + 0.5) * dx) + ", " + fmt((double(c.y) + 0.5) * dx) + ") m";
  const std::string when = " at LBM step " + std::to_string(step) + ", t = " + fmt(std::round(t_tau * 1000) / 1000) + " tau_c";
  // a blow-up of a flow the run expected to be slow, near tau = 1/2: lowering dt (tau or dx
  // at the same viscosity) moves tau closer to 1/2 and makes it worse
  const double ue = expect.u_expected, margin = expect.tau - 0.5;
  const bool unresolved = ue > 0 && 2 * ue < kMaxLatticeVelocity && expect.tau > 0 && margin < kUnderResolvedTau &&
                          (nan || !finite || fastest > 2 * ue);
  std::string advice;
  if (unresolved) {
    advice = "; the collapse's velocity scale sqrt(g H_i) is " + fmt(std::round(ue * 1000) / 1000) +
             " lattice units (Mach " + fmt(std::round(ue * std::sqrt(3.0) * 100) / 100) +
             "), so this is not a fast collapse but an instability of the flow around the grains, which the lattice " +
             "does not resolve at tau - 1/2 = " + fmt(std::round(margin * 1e5) / 1e5) + " (fluid.tau = " + fmt(expect.tau) +
             "): raise fluid.smagorinsky (now " + fmt(expect.smagorinsky) +
             "; 0.1-0.2 is the usual range), or raise fluid.tau together with fluid.viscosity (same dt), or use a "
             "finer fluid.dx; a smaller fluid.tau makes it worse";
  } else if (!finite || nan) {
    advice = " (a smaller fluid.dx or larger fluid.tau keeps the lattice Mach number down)";
  } else {
    advice = "; lower fluid.tau or fluid.dx (and fluid.max_mach) so the flow stays below Mach 0.3";
  }
  if (!finite || nan)
    throw unstable_error("submerged collapse: the fluid is not finite" + (nan ? " at " + node : std::string()) + when +
                         advice);
  throw unstable_error("submerged collapse: the fluid moves at " + fmt(std::round(fastest * 1000) / 1000) +
                       " lattice units (Mach " + fmt(std::round(fastest * std::sqrt(3.0) * 100) / 100) + ", bound " +
                       fmt(kMaxLatticeVelocity) + ") at " + node + when + advice);
}

namespace {

// The submerged collapse: the grains settle with the gate in place (carrying their submerged
// weight), then the gate goes; t counts from then.
class SubmergedCollapse final : public CollapseSystem {
 public:
  SubmergedCollapse(const CollapseSpec& spec, const setup::Deposit& dep, const CollapseResult& res)
      : c_(spec.config), dep_(dep), sys_(spec, dep), fd_(sys_.domain), tau_c_(res.tau_c),
        per_row_(std::max(1L, long(std::llround(c_.run.series_every * tau_c_ / fd_.units.dt)))),
        total_(long(std::ceil(c_.run.t_end * tau_c_ / fd_.units.dt))),
        field_stride_(std::max(1, (fd_.nx + 1999) / 2000)),
        mass0_(sys_.mass0) {}

  const FluidDomain& domain() const { return fd_; }
  long total() const { return total_; }
  const dem::Model& model() const override { return sys_.model; }
  dem::State& grains() override { return sys_.grains; }
  double t() const override { return sys_.grains.t_si - t0_; }
  long row_steps() const override { return per_row_; }
  long steps_left() const override {
    if (done_ >= total_ || (c_.run.max_steps != 0 && done_ >= c_.run.max_steps)) return 0;
    return total_ - done_;
  }
  void advance(long n, CollapseResult& res) override {
    sys_.coupled->step(n);
    done_ += n;
    res.steps += n * fd_.substeps;
    res.fluid_steps = done_;
  }
  long step() const override { return done_; }
  bool submerged() const override { return true; }
  Timing timing() const override { return sys_.coupled->timing(); }
  std::string fluid_backend() const { return sys_.fluid->backend(); }
  double lattice_nodes() const override { return double(fd_.nx) * double(fd_.ny); }
  std::vector<std::string> extra_columns() const override { return {"mass_corrected"}; }
  // the row at the gate's removal reads 0
  std::vector<double> extras() const override {
    return {done_ == 0 ? 0.0 : sys_.fluid->mass_corrected() / mass0_};
  }
  // at most ~2000 nodes across
  std::function<void(snapshot::FieldGrid&)> fields() override {
    return [this](snapshot::FieldGrid& f) { fill_fields(sys_, c_, dep_.height_si, field_stride_, f); };
  }
  snapshot::Extent window() const override { return {0.0, 0.0, fd_.length_si, fd_.height_si}; }
  void start() override {
    const long settle = long(std::llround(c_.fluid.settle_time * tau_c_ / fd_.units.dt));
    sys_.coupled->step(settle);
    dem::set_wall_active(sys_.model, sys_.grains, "gate", false);
    t0_ = sys_.grains.t_si;
  }
  void check(double t_tau) const override {
    check_fluid(*sys_.fluid, fd_.units.dx, done_, t_tau, {fd_.units.u_expected, c_.fluid.tau, c_.fluid.smagorinsky});
    check_grains(sys_.grains, done_, t_tau);
  }
  std::string progress_note(double wall, long steps) const override {
    if (steps <= 0) return {};
    const double mlups = double(fd_.nx) * fd_.ny * double(steps) / wall / 1e6;
    return ", " + fmt(std::round(mlups * 10) / 10) + " MLUPS, ETA " +
           fmt(std::round(wall / double(steps) * double(total_ - done_))) + " s";
  }
  void save(Archive& a) const override {
    sys_.fluid->save(a, "fluid/");
    save_rest(a);
  }
  // on a device the fluid's part stays there until a diagnostic asks for it
  void save_good(Archive& a) override {
    fluid_kept_ = sys_.fluid->keep();
    if (!fluid_kept_) sys_.fluid->save(a, "fluid/");
    save_rest(a);
  }
  void complete_good(Archive& a) const override {
    if (fluid_kept_) sys_.fluid->save_kept(a, "fluid/");
  }
  void save_rest(Archive& a) const {
    dem::save(sys_.grains, a, "grains/");
    sys_.coupled->save(a, "coupling/");
    a.put("run/t0", t0_);
    a.put("run/mass0", mass0_);
  }
  void load(const Archive& a) override {
    if (!a.has("fluid/f")) throw io_error("checkpoint: it holds another run (a dry one)");
    sys_.fluid->load(a, "fluid/");
    dem::load(sys_.grains, a, "grains/");
    sys_.coupled->load(a, "coupling/");
    t0_ = a.get_double("run/t0");
    mass0_ = a.get_double("run/mass0");
    done_ = long(a.get_int("run/fluid_steps"));
  }
  Table instability(std::string& what) const override {
    const double t_tau = t() / tau_c_;
    const coupling::Instability& in = sys_.coupled->instability();
    Table report;
    report.file = "instability.csv";
    if (in.grain < 0 || in.step != sys_.coupled->steps()) return report;
    // the grain that moved too far: where, when, how fast, and its last steps
    const double L = dep_.length_si, dt = fd_.units.dt;
    const double speed = in.cells * fd_.units.dx / dt, limit = 0.5 * fd_.units.dx / dt;
    what = "coupling: grain " + std::to_string(in.grain) + " (r = " + fmt(std::round(in.radius * 1e6) / 1e3) +
           " mm) moved " + fmt(std::round(in.cells * 1000) / 1000) + " lattice cells in one LBM step (" +
           fmt(std::round(speed * 100) / 100) + " m/s; the moving-boundary scheme needs < 0.5, " +
           fmt(std::round(limit * 100) / 100) + " m/s here) at t = " + fmt(std::round(t_tau * 1000) / 1000) +
           " tau_c (coupled step " + std::to_string(in.step) + "), at x = " + fmt(std::round(in.x * 1e5) / 1e5) +
           " m = " + fmt(std::round(in.x / L * 1000) / 1000) + " L_i, y = " + fmt(std::round(in.y * 1e5) / 1e5) +
           " m = " + fmt(std::round(in.y / L * 1000) / 1000) + " L_i; the report has its last " +
           std::to_string(coupling::Coupled::kHistory) + " steps and those of its " +
           std::to_string(in.neighbours.size()) + " neighbours, forces by kind";
    report.columns = {"step", "t_over_tau_c", "grain", "x", "y", "vx", "vy", "fx_hydro", "fy_hydro",
                      "fx_contact", "fy_contact", "fx_weight", "fy_weight"};
    for (const auto& r : in.history)
      report.rows.push_back({double(r.step), t_tau - double(in.step - r.step) * dt / tau_c_, double(r.grain), r.x, r.y,
                             r.vx, r.vy, r.fx_hydro, r.fy_hydro, r.fx_contact, r.fy_contact, r.fx_weight, r.fy_weight});
    return report;
  }
  void finish(CollapseResult& res) override {
    res.fluid_steps = done_;
    // grains and fluid together
    res.state_hash = hash_combine(dem::state_hash(sys_.grains), sys_.fluid->hash());
    res.mass_corrected = sys_.fluid->mass_corrected() / mass0_;
    res.notes.push_back("fluid mass: the correction put back " + fmt(res.mass_corrected) +
                        " of the total; drift left " + fmt((sys_.fluid->total_mass() - mass0_) / mass0_));
  }

 private:
  const Config& c_;
  const setup::Deposit& dep_;
  SubmergedSystem sys_;
  const FluidDomain& fd_;
  double tau_c_;
  long per_row_, total_;
  int field_stride_;
  double mass0_;
  double t0_ = 0;
  bool fluid_kept_ = false;  // the last good state's fluid is on the device (save_good)
  long done_ = 0;
};

}  // namespace

void run_submerged(const CollapseSpec& spec, const setup::Deposit& dep, CollapseResult& res, const ProgressFn& progress,
                   const RunHooks& hooks) {
  const Config& c = spec.config;
  const auto t0 = std::chrono::steady_clock::now();
  SubmergedCollapse sys(spec, dep, res);
  res.timing.push_back({"fluid_setup", std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count(),
                        "the fluid: lattice, grains in it, absorbing layers"});
  const FluidDomain& fd = sys.domain();
  res.dt_si = sys.model().dt_si;
  res.fluid_backend = sys.fluid_backend();
  res.notes.push_back("fluid " + std::to_string(fd.nx) + " x " + std::to_string(fd.ny) + " nodes (" +
                      fmt3(fd.length_si) + " x " + fmt3(fd.height_si) + " m), dx " + fmt3(fd.units.dx) + " m, dt " +
                      fmt3(fd.units.dt) + " s, tau " + fmt(c.fluid.tau) + ", " + name(c.fluid.collision) + ", expected Mach " +
                      fmt(std::round(fd.units.mach * 1e3) / 1e3) + ", " + std::to_string(fd.substeps) +
                      " DEM substeps of " + fmt3(fd.dt_dem_si) + " s; " + std::to_string(sys.total()) +
                      " LBM steps to t_end; on " + res.fluid_backend);
  if (progress) progress(res.notes.back());
  drive_collapse(c, dep, sys, res, progress, hooks, "submerged collapse");
}

}  // namespace runout::scenario
