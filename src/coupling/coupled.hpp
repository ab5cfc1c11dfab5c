// Fluid and grains coupled: the only module that sees both lbm and dem.
//
// One coupled step reads like the algorithm (STYLE.md):
//   1. fluid step: collide, stream, boundary links; the grains' hydrodynamic circles are
//      moving walls (interpolated bounce-back) and the momentum exchanged over their links is
//      the hydrodynamic force and torque on each grain;
//   2. those forces, averaged over the last two fluid steps (the momentum exchange of a moving
//      boundary oscillates from step to step; averaging removes it, Rettinger & Ruede, Comput.
//      Fluids 154 (2017) 74; without it a grain resting on the bed over a one-cell gap is
//      pumped by that gap's pressure), converted to SI, become the grains' external forces,
//      held constant over
//   3. n DEM substeps (contacts, gravity with buoyancy, integration);
//   4. the solid map is rebuilt from the grains' new positions and velocities (nodes a grain
//      uncovers are refilled).
// References: Ladd, J. Fluid Mech. 271 (1994) 285 (moving-boundary LBM for suspensions);
// Feng, Han & Owen, Int. J. Numer. Meth. Eng. 72 (2007) 1111 (LBM-DEM with sub-cycling);
// Kumar, Soga, Delenne & Radjai, Phys. Rev. Fluids (2017) (the study's coupling, hydrodynamic
// radius 0.8 R in 2D so that pores stay open).
#pragma once
#include <string>
#include <vector>

#include "core/archive.hpp"
#include "core/timing.hpp"

#include "core/units.hpp"
#include "dem/dem.hpp"
#include "lbm/fluid.hpp"

namespace runout::coupling {

struct Params {
  FluidUnits units;           // lattice scales (dx, dt, density)
  double hydro_radius = 0.8;  // fraction of the contact radius the fluid sees
  double origin_x_si = 0.0;   // SI position of the lattice's left wall (node 0 sits at +dx/2)
  double origin_y_si = 0.0;   // SI position of the lattice's bottom wall
  int hold_mass_every = 20;   // fluid steps between corrections of the total mass (0: none)
};

// DEM substeps per LBM step so that the DEM step stays at or below dt_dem_max.
int substeps(double dt_lbm_si, double dt_dem_max_si);

// One grain at the end of one LBM step, SI: where it was, how fast, and the forces on it by
// kind (the hydrodynamic force held over the step's substeps; the contact force and the
// submerged weight of the step's last substep).
struct GrainRecord {
  long step = 0;  // coupled steps since the start (settling included)
  int grain = -1;
  double x = 0, y = 0, vx = 0, vy = 0;
  double fx_hydro = 0, fy_hydro = 0, fx_contact = 0, fy_contact = 0, fx_weight = 0, fy_weight = 0;
};

// What the coupling saw when a grain moved too far in one LBM step: the grain, how far, and
// the last Coupled::kHistory steps of it and of the grains around it.
struct Instability {
  int grain = -1;
  long step = 0;         // the coupled step that moved it
  double cells = 0;      // how far it moved in that step, lattice cells
  double x = 0, y = 0;   // where it got to, m
  double radius = 0;     // m
  std::vector<int> neighbours;        // grains whose surfaces are within 2 r_max of its surface
  std::vector<GrainRecord> history;   // by grain (the failing one first), then by step
};

// How a grain becomes a disc of the fluid: its centre (x - origin_x) / dx - 0.5 (lattice
// node 0 sits at +dx/2), the radius the fluid sees hydro_radius r / dx, its velocity
// v / velocity, its rotation omega dt.
struct DiscScale {
  double origin_x = 0, origin_y = 0, dx = 1, hydro_radius = 1, velocity = 1, dt = 1;
};

// A fluid and grains that live on one device can be coupled there, so that nothing of the
// grains crosses to the host in a step (opencl::link_on_device): Coupled hands the forces
// over, steps the grains, keeps their recent steps and puts them into the fluid through
// this, and reads back only the largest displacement of a step (and the rest when a grain
// moved too far, or when the steps end: dem::Stepper::sync).
class DeviceLink {
 public:
  virtual ~DeviceLink() = default;
  // step 2 of a coupled step, where they live: the forces of the fluid's last step, averaged
  // with the previous step's (the same on the first), times fs (forces) and ts (torques), as
  // the grains' external forces for their next substeps
  virtual void hand_over(double fs, double ts) = 0;
  // step 3: n substeps of the grains there (`state` keeps the clock, the time, step and walls;
  // the rest is behind until the stepper's sync), and the largest squared displacement of a
  // grain over them back, m^2
  virtual double step_grains(const dem::Model& model, dem::State& state, long n) = 0;
  // the grains now into slot `slot` of a ring of `slots` steps kept there, laid out as
  // Coupled's (buoy: the buoyant fraction of the weight); the ring, and where the grains were
  // before the last step_grains, read back
  virtual void record(int slot, int slots, double buoy) = 0;
  virtual std::vector<double> ring() = 0;
  virtual void positions_before(std::vector<double>& x, std::vector<double>& y) = 0;
  // step 4: the grains as they are now into the fluid's solid map
  virtual void place_discs(const DiscScale& scale) = 0;
  // the previous step's forces, lattice units (a checkpoint's; empty before the first step)
  virtual std::vector<lbm::DiscForce> previous() = 0;
  virtual void set_previous(const std::vector<lbm::DiscForce>& f) = 0;
};

class Coupled {
 public:
  // The DEM model's dt must be dt_lbm / substeps; the grains are put into the fluid at once.
  // `stepper` steps the grains (null: dem::step on the host); it must outlive this.
  Coupled(lbm::Fluid& fluid, const dem::Model& model, dem::State& state, const Params& params,
          dem::Stepper* stepper = nullptr);

  // n coupled steps (each one LBM step and its DEM substeps)
  void step(long n = 1);
  // couple through `link` from now on (null: on the host): its grains are the ones `stepper`
  // steps (opencl::link_on_device of this fluid and that stepper); it must outlive this
  void link(DeviceLink* link) { link_ = link; }

  int substeps() const { return substeps_; }
  // wall seconds so far by phase: the fluid's (lbm::Fluid::timing), the DEM substeps and the
  // coupling's own work
  Timing timing() const;
  long steps() const { return steps_; }
  // largest grain displacement during the last LBM step, in lattice cells
  double max_displacement_cells() const { return max_move_; }
  // steps of every grain kept for an Instability report (the cost: 10 doubles a grain a step)
  static constexpr int kHistory = 64;
  // after step() threw (a grain moved half a cell or more in one step): what it saw
  const Instability& instability() const { return instability_; }
  // the coupling's own state (step count, forces of the previous step) into `a` under
  // `prefix`; the fluid and the grains save themselves
  void save(Archive& a, const std::string& prefix) const;
  void load(const Archive& a, const std::string& prefix);
  // SI <-> lattice positions
  double x_to_lattice(double x_si) const { return (x_si - p_.origin_x_si) / p_.units.dx - 0.5; }
  double y_to_lattice(double y_si) const { return (y_si - p_.origin_y_si) / p_.units.dx - 0.5; }

 private:
  DiscScale disc_scale() const;
  double buoyancy() const;  // the buoyant fraction of the weight
  void place_discs();
  void take_forces();
  void record();  // this step's GrainRecords into the ring of the last kHistory steps
  void note_recorded();  // (the ring's bookkeeping, on the host wherever the ring is)
  void report(std::size_t grain, double cells);  // fill instability_

  lbm::Fluid& fluid_;
  const dem::Model& model_;
  dem::State& state_;
  dem::Stepper host_stepper_;
  dem::Stepper* stepper_;
  DeviceLink* link_ = nullptr;
  Params p_;
  int substeps_;
  long steps_ = 0;
  double max_move_ = 0;
  std::vector<lbm::Disc> discs_;
  std::vector<double> x0_, y0_;  // the grains' positions before the substeps (kept: no allocation a step)
  double dem_seconds_ = 0, coupling_seconds_ = 0;  // (the latter: all after the fluid step)
  double fluid_solid_seconds() const;
  std::vector<lbm::DiscForce> prev_;  // forces of the previous step
  // the last kHistory steps of every grain: slot k % kHistory holds step k, 10 doubles a
  // grain (x, y, vx, vy, hydrodynamic, contact and weight force)
  std::vector<double> ring_;
  std::vector<long> ring_step_;
  long recorded_ = 0;
  Instability instability_;
};

}  // namespace runout::coupling
