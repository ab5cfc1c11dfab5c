#include "opencl/assets.hpp"

#include <string>

#include "core/error.hpp"

namespace runout::opencl {

std::string_view asset(std::string_view path) {
  for (const auto& a : embedded_assets())
    if (a.path == path) return a.text;
  throw io_error("kernel '" + std::string(path) + "' was not embedded at build time (cmake/embed.cmake)");
}

}  // namespace runout::opencl
