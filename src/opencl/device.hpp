// An OpenCL device ready for work: its context and in-order queue, programs built from the
// embedded kernels, device buffers. Errors are runout::Error: no loader, no such device or a
// kernel that does not build is Exit::usage naming what was asked and what there is (the
// build log included); a failing call on the device is Exit::io naming the call and its code.
#pragma once
#include <cstddef>
#include <memory>
#include <string>

#include "opencl/runtime.hpp"

namespace runout::opencl {

class Program;

// the device `which` names: an index of `runout devices`, or a substring of its name (first
// match); Error(usage) saying what there is when none does, or what to install when there is
// no OpenCL at all
Device find_device(const std::string& which);

class DeviceContext {
 public:
  // `which`: a device index of `runout devices`, or a substring of its name (first match)
  explicit DeviceContext(const std::string& which);
  ~DeviceContext();
  DeviceContext(const DeviceContext&) = delete;
  DeviceContext& operator=(const DeviceContext&) = delete;
  const Device& device() const { return device_; }
  // the bytes read back from the device so far by everything that uses this context (what
  // crossed to the host: a coupled step with everything on the device reads a few)
  long long bytes_read() const;

  struct Impl;
  Impl& impl() const { return *impl_; }

 private:
  Device device_;
  std::unique_ptr<Impl> impl_;
};

// The context of the device `which` names, shared by everything of the process that runs
// there while any of it lives (the fluid and the grains of a run): one context and one
// in-order queue, so their kernels go in one stream, in the order queued, without switching
// contexts between them, and a buffer of one is the other's to use.
std::shared_ptr<const DeviceContext> shared_context(const std::string& which);

// A program built from source for the context's device; `options` as clBuildProgram takes
// them. Throws Error(usage) with the build log when it does not build.
class Program {
 public:
  Program(const DeviceContext& ctx, const std::string& source, const std::string& options, const std::string& name);
  ~Program();
  Program(const Program&) = delete;
  Program& operator=(const Program&) = delete;
  struct Impl;
  Impl& impl() const { return *impl_; }

 private:
  std::unique_ptr<Impl> impl_;
};

}  // namespace runout::opencl
