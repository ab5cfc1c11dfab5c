// runout devices: the OpenCL platforms and devices this machine offers.
#include <cstdio>
#include <nlohmann/json.hpp>

#include "app/commands.hpp"
#include "opencl/runtime.hpp"

namespace runout::app {

int cmd_devices(const DevicesArgs& a) {
  const opencl::Inventory inv = opencl::inventory();
  if (a.json) {
    nlohmann::json devs = nlohmann::json::array();
    for (const auto& d : inv.devices)
      devs.push_back({{"index", d.index},
                      {"platform", d.platform},
                      {"platform_name", d.platform_name},
                      {"platform_vendor", d.platform_vendor},
                      {"platform_version", d.platform_version},
                      {"name", d.name},
                      {"vendor", d.vendor},
                      {"version", d.version},
                      {"driver", d.driver},
                      {"type", d.type},
                      {"global_memory_bytes", d.global_memory_bytes},
                      {"max_alloc_bytes", d.max_alloc_bytes},
                      {"compute_units", d.compute_units},
                      {"doubles", d.doubles}});
    nlohmann::json j = {{"library", inv.library}, {"loaded", inv.loaded}, {"platforms", inv.platforms},
                        {"devices", devs}};
    j["why"] = inv.why.empty() ? nlohmann::json(nullptr) : nlohmann::json(inv.why);
    std::printf("%s\n", j.dump().c_str());
    return 0;
  }
  if (!inv.loaded) {
    std::printf("OpenCL: none: %s; %s (the CPU solver needs none)\n", inv.why.c_str(), opencl::install_hint().c_str());
    return 0;
  }
  std::printf("OpenCL (%s): %d platform(s), %zu device(s)%s%s\n", inv.library.c_str(), inv.platforms,
              inv.devices.size(), inv.why.empty() ? "" : ": ", inv.why.c_str());
  for (const auto& d : inv.devices)
    std::printf("  %d: %s (%s, %s, %d compute units, %.1f GiB, %s) on platform %d: %s, %s\n", d.index, d.name.c_str(),
                d.vendor.c_str(), d.type.c_str(), d.compute_units, double(d.global_memory_bytes) / (1024.0 * 1024 * 1024),
                d.doubles ? "doubles" : "no doubles", d.platform, d.platform_name.c_str(), d.platform_version.c_str());
  return 0;
}

}  // namespace runout::app
