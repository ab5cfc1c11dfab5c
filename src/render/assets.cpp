#include "render/assets.hpp"

#include <string>

#include "core/error.hpp"

namespace runout::render {

std::string_view asset(std::string_view path) {
  for (const auto& a : embedded_assets())
    if (a.path == path) return a.text;
  throw io_error("asset '" + std::string(path) + "' was not embedded at build time (cmake/embed.cmake)");
}

}  // namespace runout::render
