// The fluid on an OpenCL device behind the CPU solver's interface (lbm::Fluid), so a case
// picks its backend in one place (fluid.backend): everything the collapse and the
// validation cases use (opencl/lattice_fluid.hpp) but partially saturated cells, which are
// refused with a config error naming fluid.backend.
// Its checkpoints are the CPU solver's: either backend resumes the other's.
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

class LatticeFluid;
// the device lattice behind a fluid of make_device_fluid; null for any other fluid
LatticeFluid* device_lattice(lbm::Fluid& fluid);

}  // namespace runout::opencl
