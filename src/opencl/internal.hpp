// The handles behind DeviceContext and Program; internal to the module.
#pragma once
#include "opencl/api.hpp"
#include "opencl/device.hpp"

namespace runout::opencl {

struct DeviceContext::Impl {
  const detail::Api* api = nullptr;
  cl_device_id device = nullptr;
  cl_context context = nullptr;
  cl_command_queue queue = nullptr;
  // the waits for the queue so far, by any of its users: an upload staged before one has
  // been read by the device (the queue is in order)
  mutable long waits = 0;
  mutable long long read_bytes = 0;  // the bytes read back from the device so far, by any of its users
};

struct Program::Impl {
  const detail::Api* api = nullptr;
  cl_program program = nullptr;
};

// throws Error(io) naming the call when code is not CL_SUCCESS
void check(int code, const char* what);

}  // namespace runout::opencl
