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

void copy_grains(const dem::Model& model, const dem::State& s, const std::vector<std::uint16_t>& layer,
                 snapshot::Grains& g) {
  g.x = s.x;
  g.y = s.y;
  g.r = s.radius;
  g.vx = s.vx;
  g.vy = s.vy;
  g.angle = s.angle;
  g.omega = s.omega;
  g.layer = layer;
  // the fluid's force (held by the coupling in the external force), none when dry
  if (s.external) {
    g.fx_hydro = s.fx_ext;
    g.fy_hydro = s.fy_ext;
  } else {
    g.fx_hydro.clear();
    g.fy_hydro.clear();
  }
  g.fy_bed = dem::wall_normal_forces(model, s, "floor");
}

}  // namespace runout::scenario
