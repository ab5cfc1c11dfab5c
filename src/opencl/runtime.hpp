// OpenCL, loaded at run time: the ICD loader libOpenCL.so.1 is opened with dlopen on first
// use (as the renderer loads GL), never linked, so the binary runs and every CPU command works
// where there is none. This module is the only one that sees OpenCL; lbm and dem never do.
#pragma once
#include <cstdint>
#include <string>
#include <vector>

namespace runout::opencl {

// One OpenCL device as its platform reports it.
struct Device {
  int index = 0;                      // across all platforms, in their order
  int platform = 0;                   // the platform's index
  std::string platform_name, platform_vendor, platform_version;
  std::string name, vendor, version, driver;
  std::string type;                   // "cpu", "gpu", "accelerator" or "other"
  std::uint64_t global_memory_bytes = 0;
  std::uint64_t max_alloc_bytes = 0;  // the largest single buffer
  int compute_units = 0;
  bool doubles = false;               // cl_khr_fp64 (needed for fluid.precision = "double")
};

// What this machine offers: whether the loader opened, why not, and the devices.
struct Inventory {
  std::string library;        // the loader asked for ($RUNOUT_OPENCL_LIBRARY, else libOpenCL.so.1)
  bool loaded = false;        // the loader opened and has the entry points
  std::string why;            // when it did not, or when no platform or device was found
  int platforms = 0;
  std::vector<Device> devices;
};

// The loader and its devices. Never throws: a missing library or driver is a state, not an
// error (the CPU solver needs neither).
Inventory inventory();

// What to install where there is no OpenCL, for messages.
std::string install_hint();

}  // namespace runout::opencl
