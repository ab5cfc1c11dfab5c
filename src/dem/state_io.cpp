// Saving and restoring the DEM state (checkpoints): every array that changes while stepping,
// the contact history included, so a restored state steps on bit for bit.
#include <algorithm>
#include <cmath>
#include <string>

#include "core/archive.hpp"
#include "dem/dem.hpp"

namespace runout::dem {

void save(const State& s, Archive& a, const std::string& pre) {
  // per grain
  a.put(pre + "x", s.x);
  a.put(pre + "y", s.y);
  a.put(pre + "vx", s.vx);
  a.put(pre + "vy", s.vy);
  a.put(pre + "angle", s.angle);
  a.put(pre + "omega", s.omega);
  a.put(pre + "fx", s.fx);
  a.put(pre + "fy", s.fy);
  a.put(pre + "torque", s.torque);
  a.put(pre + "radius", s.radius);
  a.put(pre + "fx_ext", s.fx_ext);
  a.put(pre + "fy_ext", s.fy_ext);
  a.put(pre + "torque_ext", s.torque_ext);
  // the contact kernel's copy (radii, predicted velocities): a step that starts with
  // current forces reads it before writing it
  a.put(pre + "vpred", s.vpred);
  // walls and contact history
  a.put(pre + "wall_active", reinterpret_cast<const std::uint8_t*>(s.wall_active.data()), s.wall_active.size());
  const ContactTable& c = s.contacts;
  a.put(pre + "contacts/pi", c.pi);
  a.put(pre + "contacts/pj", c.pj);
  a.put(pre + "contacts/cn", c.cn);
  a.put(pre + "contacts/xi", c.xi);
  a.put(pre + "contacts/roll", c.roll);
  a.put(pre + "contacts/wi", c.wi);
  a.put(pre + "contacts/ww", c.ww);
  a.put(pre + "contacts/wcn", c.wcn);
  a.put(pre + "contacts/wxi", c.wxi);
  a.put(pre + "contacts/wroll", c.wroll);
  a.put(pre + "contacts/x0", c.x0);
  a.put(pre + "contacts/y0", c.y0);
  a.put_int(pre + "contacts/valid", c.valid ? 1 : 0);
  a.put_int(pre + "contacts/rebuilds", c.rebuilds);
  // counters
  a.put(pre + "t", s.t_si);
  a.put_int(pre + "step", s.step);
  a.put_int(pre + "external", s.external ? 1 : 0);
  a.put_int(pre + "forces_current", s.forces_current ? 1 : 0);
}

void load(State& s, const Archive& a, const std::string& pre) {
  const std::size_t n = size(s);
  if (a.get<double>(pre + "radius", n) != s.radius)
    throw io_error("checkpoint: the saved grains are not the grains of this deposit (radii differ)");
  for (auto [name, v] : {std::pair{"x", &s.x}, {"y", &s.y}, {"vx", &s.vx}, {"vy", &s.vy}, {"angle", &s.angle},
                         {"omega", &s.omega}, {"fx", &s.fx}, {"fy", &s.fy}, {"torque", &s.torque},
                         {"fx_ext", &s.fx_ext}, {"fy_ext", &s.fy_ext}, {"torque_ext", &s.torque_ext}})
    *v = a.get<double>(pre + name, n);
  s.vpred = a.get<double>(pre + "vpred");
  if (!s.vpred.empty() && s.vpred.size() != 8 * n) throw io_error("checkpoint: entry '" + pre + "vpred' does not fit the grains");
  const auto walls = a.get<std::uint8_t>(pre + "wall_active", s.wall_active.size());
  for (std::size_t w = 0; w < walls.size(); ++w) s.wall_active[w] = char(walls[w]);
  ContactTable& c = s.contacts;
  c.pi = a.get<std::int32_t>(pre + "contacts/pi");
  c.pj = a.get<std::int32_t>(pre + "contacts/pj", c.pi.size());
  c.cn = a.get<double>(pre + "contacts/cn", c.pi.size());
  c.xi = a.get<double>(pre + "contacts/xi", c.pi.size());
  c.roll = a.get<double>(pre + "contacts/roll", c.pi.size());
  c.wi = a.get<std::int32_t>(pre + "contacts/wi");
  c.ww = a.get<std::int32_t>(pre + "contacts/ww", c.wi.size());
  c.wcn = a.get<double>(pre + "contacts/wcn", c.wi.size());
  c.wxi = a.get<double>(pre + "contacts/wxi", c.wi.size());
  c.wroll = a.get<double>(pre + "contacts/wroll", c.wi.size());
  c.x0 = a.get<double>(pre + "contacts/x0");
  c.y0 = a.get<double>(pre + "contacts/y0", c.x0.size());
  for (std::size_t k = 0; k < c.pi.size(); ++k)
    if (c.pi[k] < 0 || c.pj[k] < 0 || std::size_t(c.pi[k]) >= n || std::size_t(c.pj[k]) >= n)
      throw io_error("checkpoint: entry '" + pre + "contacts/pi' names grains that do not exist");
  for (std::size_t k = 0; k < c.wi.size(); ++k)
    if (c.wi[k] < 0 || std::size_t(c.wi[k]) >= n || c.ww[k] < 0 || std::size_t(c.ww[k]) >= s.wall_active.size())
      throw io_error("checkpoint: entry '" + pre + "contacts/wi' names grains or walls that do not exist");
  c.valid = a.get_int(pre + "contacts/valid") != 0;
  c.rebuilds = long(a.get_int(pre + "contacts/rebuilds"));
  s.t_si = a.get_double(pre + "t");
  s.step = long(a.get_int(pre + "step"));
  s.external = a.get_int(pre + "external") != 0;
  s.forces_current = a.get_int(pre + "forces_current") != 0;
}

}  // namespace runout::dem

namespace runout::dem {

// the deepest overlap among the candidate pairs, relative to the smaller radius
Overlap deepest_overlap(const State& s) {
  Overlap o;
  const ContactTable& c = s.contacts;
  for (std::size_t k = 0; k < c.pi.size(); ++k) {
    const int i = c.pi[k], j = c.pj[k];
    const double d = std::hypot(s.x[i] - s.x[j], s.y[i] - s.y[j]);
    const double rel = (s.radius[i] + s.radius[j] - d) / std::min(s.radius[i], s.radius[j]);
    if (rel > o.relative) o = {rel, i, j};
  }
  return o;
}

}  // namespace runout::dem
