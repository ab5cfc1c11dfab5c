// Files embedded in the executable at build time (cmake/embed.cmake): each module that has
// them (render: shaders and colormaps; opencl: kernels) lists them through its own
// embedded_assets() and finds one by path with find_embedded.
#pragma once
#include <span>
#include <string>
#include <string_view>

#include "core/error.hpp"

namespace runout {

struct EmbeddedAsset {
  std::string_view path;  // relative to the repository root, e.g. "shaders/field.frag"
  std::string_view text;
};

// the text of the file at `path`; throws Error(io) when it was not embedded
inline std::string_view find_embedded(std::span<const EmbeddedAsset> all, std::string_view path) {
  for (const auto& a : all)
    if (a.path == path) return a.text;
  throw io_error("'" + std::string(path) + "' was not embedded at build time (cmake/embed.cmake)");
}

}  // namespace runout
