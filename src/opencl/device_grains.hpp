// The grains on an OpenCL device (kernels/dem.cl): the contact law of dem::step (pairs and
// walls, tangential history, rolling resistance), its velocity Verlet and its neighbour list
// (a uniform grid, the pairs sorted, the history carried) run as kernels, the grains' state
// kept on the device; it crosses to the host when state() asks for it. The steps go ahead of
// the rebuild flag in runs of up to 32 (a fluid step's substeps in one), each from a copy of
// what it changes; where a rebuild was due on the way, the run goes again up to that step and
// the list is rebuilt there, waiting once for its size. A step is dem::step's with
// model.threads = 1, to the bit, the list included (tests/opencl/test_opencl_grains.cpp).
#pragma once
#include <memory>
#include <string>
#include <vector>

#include "coupling/coupled.hpp"
#include "dem/dem.hpp"
#include "lbm/fluid.hpp"
#include "opencl/device.hpp"

namespace runout::opencl {

class DeviceGrains {
 public:
  // the grains of `state` on the device of `ctx`, stepped with `model` (its threads are the
  // host's and not read); doubles on the device are needed
  DeviceGrains(const DeviceContext& ctx, const dem::Model& model, const dem::State& state);
  ~DeviceGrains();
  DeviceGrains(const DeviceGrains&) = delete;
  DeviceGrains& operator=(const DeviceGrains&) = delete;

  // the number of grains
  std::size_t size() const;
  // as dem::step(model, state, n): timed wall removals, Error(Exit::unstable) when a grain's
  // position goes non-finite
  void step(long n = 1);
  // as dem::set_wall_active
  void set_wall_active(const std::string& name, bool active);
  // start again from `state` (the same grains, another state of them: a checkpoint, a state
  // changed on the host)
  void set_state(const dem::State& state);
  // the external force and torque of every grain (n each), held through the next steps
  void set_external(const std::vector<double>& fx, const std::vector<double>& fy, const std::vector<double>& torque);
  // The external forces from a fluid's on the same context (`forces`: a cl_mem of 3 doubles a
  // grain, fx, fy, torque in lattice units), as coupling::Coupled::take_forces makes them:
  // 0.5 (f + f_prev) times fs (forces) and ts (torques), then f_prev = f (f_prev = f on the
  // first). Nothing crosses; from now on the state read back brings the external forces.
  void external_from(void* forces, double fs, double ts);
  // f_prev (3 n doubles; empty before the first external_from), and setting it (a checkpoint's)
  std::vector<double> previous_forces();
  void set_previous_forces(const std::vector<double>& f);
  // the state now, read back from the device when it has stepped since the last call
  // (positions, velocities, forces, the contact history): what dem::step would go on from
  const dem::State& state();
  // What the read at the end of each call brings: the whole state (state()); the grains'
  // motion only (positions, velocities, forces, the external ones too: what a coupled step on
  // the host reads of them), not the contact history, the list or the predicted velocities;
  // or nothing of the grains (the clock: the time, step and walls are the host's anyway) but
  // the largest squared displacement of a grain over the call (max_move2), what a coupled
  // step with everything on the device reads. state() still brings everything.
  enum class Read { state, motion, clock };
  void reads(Read r);
  // the motion now (as Read::motion names it), the time, step and walls, into `out`
  void motion_into(dem::State& out);
  // the time, step, walls and whether the forces are current, into `out` (nothing read)
  void clock_into(dem::State& out) const;
  // with Read::clock: the largest (x - x0)^2 + (y - y0)^2 of a grain over the last call, m^2,
  // x0, y0 where it was at the call's start (as coupling::Coupled::step takes it); and those
  // starting positions, read back
  double max_move2() const;
  void positions_before(std::vector<double>& x, std::vector<double>& y) const;
  // the grains now as the discs of a fluid on the same context (`discs`: a cl_mem of 6
  // doubles a disc, LatticeFluid::next_discs), as Coupled::place_discs makes them
  void discs_into(void* discs, const coupling::DiscScale& scale);
  // the grains now into slot `slot` of a ring of `slots` steps kept here, laid out as
  // coupling::Coupled's (10 doubles a grain a step, slot by slot; buoy: the buoyant fraction
  // of the weight), and the ring read back
  void record(int slot, int slots, double buoy);
  std::vector<double> ring() const;
  // the calls so far that waited for the device: each run of up to 32 steps reads the flag
  // (did a grain move half the skin on the way, and at which step) once, the last of a call
  // with the state; a rebuild on the way reads the list's size
  long host_syncs() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

// A run's grains on the device `which` names (a device index or part of its name): each call
// steps them there from `state` and leaves the result in it. The device keeps the grains
// between calls and takes `state` again only when it has changed on the host (another step
// or time, a wall switched, its forces not current); the external forces go every call.
std::unique_ptr<dem::Stepper> make_device_stepper(const std::string& which);

// Where `fluid` (make_device_fluid) and `grains` (make_device_stepper) are on one device: the
// link that couples them there (coupling::Coupled::link): the fluid's forces handed to the
// grains, the grains stepped, recorded and put into the fluid's solid map, nothing of them
// crossing but the largest displacement of each step. Null otherwise (then the host couples
// them).
std::unique_ptr<coupling::DeviceLink> link_on_device(lbm::Fluid& fluid, dem::Stepper& grains);

}  // namespace runout::opencl
