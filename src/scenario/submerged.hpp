// The submerged collapse: its grains and fluid coupled in the tank (scenario/tank.hpp), the
// run, the checks of its fluid and the fields of its snapshots.
#pragma once
#include <memory>

#include "core/config.hpp"
#include "core/units.hpp"
#include "coupling/coupled.hpp"
#include "dem/dem.hpp"
#include "lbm/fluid.hpp"
#include "scenario/collapse.hpp"
#include "scenario/spec.hpp"
#include "scenario/tank.hpp"
#include "setup/column.hpp"
#include "snapshot/snapshot.hpp"

namespace runout::scenario {

// Grains of a deposit in the fluid domain, coupled, gate still in place.
struct SubmergedSystem {
  FluidDomain domain;
  dem::Model model;
  dem::State grains;
  std::unique_ptr<dem::Stepper> stepper;  // where the grains step (grains.backend)
  std::unique_ptr<lbm::Fluid> fluid;
  std::unique_ptr<coupling::DeviceLink> device_link;  // the coupling on the device, where both are there
  std::unique_ptr<coupling::Coupled> coupled;
  double mass0 = 0;  // fluid mass with the grains in place
  mutable lbm::SampledMoments samples;  // the snapshots' samples of the fluid, kept (no fresh arrays a frame)

  // the compiled collapse (its fluid domain, material, DEM step and tank) and its deposit;
  // Error(Exit::usage) for a dry one
  SubmergedSystem(const CollapseSpec& spec, const setup::Deposit& dep);
};

// Run the submerged collapse of a deposit, filling the result like the dry run does.
void run_submerged(const CollapseSpec& spec, const setup::Deposit& dep, CollapseResult& res, const ProgressFn& progress,
                   const RunHooks& hooks);

// What the run expected of its fluid, so that check_fluid can tell a flow too fast for the
// lattice (lower dt) from an instability of a flow the lattice does not resolve near
// tau = 1/2, where a lower dt or tau makes it worse.
struct FluidExpect {
  double u_expected = 0;    // the collapse's velocity scale sqrt(g H_i), lattice units (0: unknown)
  double tau = 0;           // fluid.tau (0: unknown)
  double smagorinsky = 0;   // fluid.smagorinsky
};

// Exit 3 (runout::unstable_error) naming the step, the time and the node (lattice and SI,
// spacing dx) when the fluid is not finite or faster than kMaxLatticeVelocity (observe.hpp),
// with what to change: a fluid far (2x) faster than an expected velocity well inside the
// lattice's range, at tau - 1/2 below kUnderResolvedTau, is an instability (more Smagorinsky, a larger tau at a larger viscosity,
// or a finer lattice), otherwise the Mach number is too high (a smaller tau or dx).
void check_fluid(const lbm::Fluid& fluid, double dx, long step, double t_tau, const FluidExpect& expect = {});
// tau - 1/2 below this: the flow around grains of a few cells is under-resolved and needs
// Smagorinsky LES to stay stable (configs/teaching/hydroplaning.toml)
inline constexpr double kUnderResolvedTau = 0.02;

// The fluid fields of the system as a snapshot grid (every `stride`-th node): excess pore
// pressure over gamma_w H_i, vorticity (1/s), speed (m/s), velocity, solid (1 inside grains).
void fill_fields(const SubmergedSystem& sys, const Config& c, double height_si, int stride, snapshot::FieldGrid& f);

}  // namespace runout::scenario
