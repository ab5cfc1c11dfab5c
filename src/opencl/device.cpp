#include "opencl/device.hpp"

#include <algorithm>
#include <cstdlib>
#include <map>
#include <mutex>
#include <vector>

#include "core/error.hpp"
#include "opencl/api.hpp"
#include "opencl/internal.hpp"

namespace runout::opencl {

Device find_device(const std::string& which) {
  const Inventory inv = inventory();
  if (!inv.loaded) throw config_error("OpenCL: " + inv.why + "; " + install_hint());
  if (inv.devices.empty()) throw config_error("OpenCL: " + inv.why + "; " + install_hint());
  char* end = nullptr;
  const long k = std::strtol(which.c_str(), &end, 10);
  if (!which.empty() && end && *end == '\0') {
    if (k >= 0 && std::size_t(k) < inv.devices.size()) return inv.devices[std::size_t(k)];
  } else {
    for (const auto& d : inv.devices)
      if (d.name.find(which) != std::string::npos) return d;
  }
  std::string have;
  for (const auto& d : inv.devices) have += (have.empty() ? "" : ", ") + std::to_string(d.index) + ": " + d.name;
  throw config_error("OpenCL device '" + which + "' (fluid.device, --device) not found; allowed: an index or a part of a name of " +
                     have + " (runout devices)");
}

DeviceContext::DeviceContext(const std::string& which) {
  const Device pick = find_device(which);
  device_ = pick;
  impl_ = std::make_unique<Impl>();
  std::string why;
  impl_->api = detail::api(why);
  const auto ids = detail::device_ids(*impl_->api);
  impl_->device = ids.at(std::size_t(device_.index));
  cl_int e = CL_SUCCESS;
  impl_->context = impl_->api->CreateContext(nullptr, 1, &impl_->device, nullptr, nullptr, &e);
  check(e, "clCreateContext");
  impl_->queue = impl_->api->CreateCommandQueue(impl_->context, impl_->device, 0, &e);
  check(e, "clCreateCommandQueue");
}

DeviceContext::~DeviceContext() {
  if (!impl_) return;
  if (impl_->queue) impl_->api->ReleaseCommandQueue(impl_->queue);
  if (impl_->context) impl_->api->ReleaseContext(impl_->context);
}

long long DeviceContext::bytes_read() const { return impl_->read_bytes; }

std::shared_ptr<const DeviceContext> shared_context(const std::string& which) {
  static std::mutex lock;
  static std::map<int, std::weak_ptr<const DeviceContext>> open;
  const Device pick = find_device(which);
  const std::lock_guard<std::mutex> hold(lock);
  if (auto there = open[pick.index].lock()) return there;
  auto made = std::make_shared<const DeviceContext>(std::to_string(pick.index));
  open[pick.index] = made;
  return made;
}

void check(int code, const char* what) {
  if (code != CL_SUCCESS) throw io_error(std::string("OpenCL: ") + what + " failed with code " + std::to_string(code));
}

Program::Program(const DeviceContext& ctx, const std::string& source, const std::string& options,
                 const std::string& name)
    : impl_(std::make_unique<Impl>()) {
  const auto& c = ctx.impl();
  impl_->api = c.api;
  const char* src = source.c_str();
  const size_t len = source.size();
  cl_int e = CL_SUCCESS;
  impl_->program = c.api->CreateProgramWithSource(c.context, 1, &src, &len, &e);
  check(e, "clCreateProgramWithSource");
  e = c.api->BuildProgram(impl_->program, 1, &c.device, options.c_str(), nullptr, nullptr);
  if (e != CL_SUCCESS) {
    size_t n = 0;
    c.api->GetProgramBuildInfo(impl_->program, c.device, CL_PROGRAM_BUILD_LOG, 0, nullptr, &n);
    std::string log(n, '\0');
    if (n) c.api->GetProgramBuildInfo(impl_->program, c.device, CL_PROGRAM_BUILD_LOG, n, log.data(), nullptr);
    while (!log.empty() && (log.back() == '\0' || log.back() == '\n')) log.pop_back();
    // (a constructor that throws runs no destructor: the program is released here, or the
    // driver keeps what it allocated for it)
    c.api->ReleaseProgram(impl_->program);
    impl_->program = nullptr;
    throw config_error("OpenCL: " + name + " does not build on " + ctx.device().name + " (options '" + options +
                       "', code " + std::to_string(e) + "):\n" + log);
  }
}

Program::~Program() {
  if (impl_ && impl_->program) impl_->api->ReleaseProgram(impl_->program);
}

}  // namespace runout::opencl
