#include "scenario/frames.hpp"

#include <algorithm>
#include <cmath>

namespace runout::scenario {

std::vector<std::uint16_t> initial_layers(const std::vector<double>& y, double height_si, int layers) {
  std::vector<std::uint16_t> out(y.size());
  for (std::size_t i = 0; i < y.size(); ++i)
    out[i] = std::uint16_t(std::clamp(int(std::floor(y[i] / height_si * layers)), 0, layers - 1));
  return out;
}

void copy_grains(const dem::State& s, const std::vector<std::uint16_t>& layer, snapshot::Grains& g) {
  g.x = s.x;
  g.y = s.y;
  g.r = s.radius;
  g.vx = s.vx;
  g.vy = s.vy;
  g.angle = s.angle;
  g.omega = s.omega;
  g.layer = layer;
}

}  // namespace runout::scenario
