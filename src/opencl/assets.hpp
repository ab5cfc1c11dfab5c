// The OpenCL kernels (kernels/*.cl) are embedded in the executable at build time by
// cmake/embed.cmake; this is how the module reads them.
#pragma once
#include <span>
#include <string_view>

namespace runout::opencl {

struct EmbeddedAsset {
  std::string_view path;  // relative to the repository root, e.g. "kernels/d2q9_trt.cl"
  std::string_view text;
};

std::span<const EmbeddedAsset> embedded_assets();
// the text of one; throws Error(io) when it was not embedded
std::string_view asset(std::string_view path);

}  // namespace runout::opencl
