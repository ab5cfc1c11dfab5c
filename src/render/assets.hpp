// Shaders (shaders/) and colormaps (assets/colormaps/) are embedded in the executable at
// build time by cmake/embed.cmake; this is how the renderer reads them.
#pragma once
#include <span>
#include <string_view>

namespace runout::render {

struct EmbeddedAsset {
  std::string_view path;  // relative to the repository root, e.g. "shaders/field.frag"
  std::string_view text;
};

// every embedded file
std::span<const EmbeddedAsset> embedded_assets();
// the text of one; throws Error(io) when it was not embedded
std::string_view asset(std::string_view path);

}  // namespace runout::render
