// The fluid on an OpenCL device behind the CPU solver's interface (lbm::Fluid), so a case
// picks its backend in one place (fluid.backend). What the device does so far: TRT, walls at
// rest and moving, free slip, periodic sides, a body force (opencl/lattice_fluid.hpp). What it
// does not do yet is refused with a config error naming fluid.backend: other collision
// operators, LES, open boundaries, moving discs, the mass correction, absorbing layers,
// checkpoints.
#pragma once
#include <memory>
#include <string>

#include "lbm/fluid.hpp"
#include "opencl/runtime.hpp"

namespace runout::opencl {

// `device`: an index of `runout devices` or a part of its name; the one chosen is described
// in `chosen` when given
std::unique_ptr<lbm::Fluid> make_device_fluid(lbm::Geometry geometry, const lbm::FluidParams& params,
                                              const std::string& device, Device* chosen = nullptr);

}  // namespace runout::opencl
