// A run's grains on an OpenCL device (dem::Stepper over opencl::DeviceGrains), and the link
// that couples them there to a device fluid (coupling::DeviceLink): the adapters the runs
// use (opencl/device_grains.hpp declares them).
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "core/error.hpp"
#include "opencl/device_grains.hpp"
#include "opencl/fluid_backend.hpp"
#include "opencl/lattice_fluid.hpp"

namespace runout::opencl {

namespace {

class DeviceStepper final : public dem::Stepper {
 public:
  explicit DeviceStepper(const std::string& which) : ctx_(shared_context(which)) {}
  void step(const dem::Model& model, dem::State& state, long n) override { run(model, state, n, DeviceGrains::Read::state); }
  void step_light(const dem::Model& model, dem::State& state, long n) override {
    run(model, state, n, DeviceGrains::Read::motion);
  }
  // n steps with nothing of the grains read back but the largest squared displacement
  // (DeviceGrains::Read::clock); `state` keeps the clock, the rest comes with sync()
  double step_dark(const dem::Model& model, dem::State& state, long n) {
    run(model, state, n, DeviceGrains::Read::clock);
    return grains_->max_move2();
  }
  void sync(dem::State& state) override {
    if (grains_) state = grains_->state();
  }
  long host_syncs() const override { return grains_ ? grains_->host_syncs() : 0; }
  const DeviceContext& context() const { return *ctx_; }
  DeviceGrains* grains() { return grains_.get(); }
  // the next call's external forces from a fluid's on the context (DeviceGrains::external_from)
  void hand_over(void* forces, double fs, double ts) {
    handed_ = true;
    forces_ = forces;
    fs_ = fs;
    ts_ = ts;
  }
  std::vector<double> previous() {
    if (grains_) return grains_->previous_forces();
    return prev_ ? *prev_ : std::vector<double>{};
  }
  void set_previous(const std::vector<double>& f) {
    if (grains_) grains_->set_previous_forces(f);
    else prev_ = f;
  }

 private:
  void run(const dem::Model& model, dem::State& state, long n, DeviceGrains::Read reads) {
    if (!grains_) {
      grains_ = std::make_unique<DeviceGrains>(*ctx_, model, state);
      if (prev_) grains_->set_previous_forces(*prev_);
      prev_.reset();
    } else if (state.step != step_ || state.t_si != t_ || state.wall_active != active_ || !state.forces_current) {
      grains_->set_state(state);
    } else if (state.external && !handed_) {
      grains_->set_external(state.fx_ext, state.fy_ext, state.torque_ext);
    }
    if (handed_) grains_->external_from(forces_, fs_, ts_);
    handed_ = false;
    grains_->reads(reads);
    grains_->step(n);
    switch (reads) {
      case DeviceGrains::Read::state: state = grains_->state(); break;
      case DeviceGrains::Read::motion: grains_->motion_into(state); break;
      case DeviceGrains::Read::clock: grains_->clock_into(state); break;
    }
    step_ = state.step;
    t_ = state.t_si;
    active_ = state.wall_active;
  }

  std::shared_ptr<const DeviceContext> ctx_;  // (the fluid's, when it is on the same device)
  std::unique_ptr<DeviceGrains> grains_;
  long step_ = -1;  // the state the device has: its step, time and walls
  double t_ = 0;
  std::vector<char> active_;
  bool handed_ = false;  // hand_over: the forces of the next call
  void* forces_ = nullptr;
  double fs_ = 0, ts_ = 0;
  std::optional<std::vector<double>> prev_;  // set_previous before the grains are on the device
};

// The fluid's forces into the grains' external forces, the grains' steps and their discs
// into the fluid's solid map, all on the device
class OnDevice final : public coupling::DeviceLink {
 public:
  OnDevice(LatticeFluid& fluid, DeviceStepper& grains) : fluid_(fluid), grains_(grains) {}
  void hand_over(double fs, double ts) override { grains_.hand_over(fluid_.force_buffer(), fs, ts); }
  double step_grains(const dem::Model& model, dem::State& state, long n) override {
    return grains_.step_dark(model, state, n);
  }
  void record(int slot, int slots, double buoy) override { grains().record(slot, slots, buoy); }
  std::vector<double> ring() override { return grains().ring(); }
  void positions_before(std::vector<double>& x, std::vector<double>& y) override { grains().positions_before(x, y); }
  void place_discs(const coupling::DiscScale& scale) override {
    DeviceGrains& g = grains();
    g.discs_into(fluid_.next_discs(g.size()), scale);
    fluid_.commit_discs();
  }
  std::vector<lbm::DiscForce> previous() override {
    const std::vector<double> f = grains_.previous();
    std::vector<lbm::DiscForce> out(f.size() / 3);
    for (std::size_t i = 0; i < out.size(); ++i) out[i] = {f[3 * i], f[3 * i + 1], f[3 * i + 2]};
    return out;
  }
  void set_previous(const std::vector<lbm::DiscForce>& f) override {
    std::vector<double> v;
    v.reserve(3 * f.size());
    for (const auto& d : f) v.insert(v.end(), {d.fx, d.fy, d.torque});
    grains_.set_previous(v);
  }

 private:
  DeviceGrains& grains() {
    DeviceGrains* g = grains_.grains();
    if (!g) throw Error(Exit::usage, "OpenCL link: the grains are not on the device yet (step_grains first)");
    return *g;
  }
  LatticeFluid& fluid_;
  DeviceStepper& grains_;
};

}  // namespace

std::unique_ptr<coupling::DeviceLink> link_on_device(lbm::Fluid& fluid, dem::Stepper& grains) {
  LatticeFluid* lattice = device_lattice(fluid);
  auto* dev = dynamic_cast<DeviceStepper*>(&grains);
  if (!lattice || !dev || &lattice->context() != &dev->context()) return nullptr;
  lattice->keep_forces(true);
  return std::make_unique<OnDevice>(*lattice, *dev);
}

std::unique_ptr<dem::Stepper> make_device_stepper(const std::string& which) { return std::make_unique<DeviceStepper>(which); }

}  // namespace runout::opencl
