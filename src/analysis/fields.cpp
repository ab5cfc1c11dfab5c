#include "analysis/fields.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

#include "analysis/metrics.hpp"

namespace runout::analysis {

namespace {

// running sums over 2 h + 1 entries along one direction of a grid, in place
// (n lines of m entries each, entry k of line l at base(l) + k stride)
void window_sums(std::vector<double>& a, std::size_t lines, std::size_t m, std::size_t line_step,
                 std::size_t stride, int h) {
  std::vector<double> line(m);
  for (std::size_t l = 0; l < lines; ++l) {
    const std::size_t base = l * line_step;
    for (std::size_t k = 0; k < m; ++k) line[k] = a[base + k * stride];
    double s = 0.0;
    const std::size_t hh = std::size_t(h);
    for (std::size_t k = 0; k < std::min(m, hh); ++k) s += line[k];
    for (std::size_t k = 0; k < m; ++k) {
      if (k + hh < m) s += line[k + hh];
      if (k > hh) s -= line[k - hh - 1];
      a[base + k * stride] = s;
    }
  }
}

}  // namespace

std::vector<float> box_mean(std::span<const float> v, int nx, int ny, int h) {
  std::vector<float> out(v.begin(), v.end());
  if (h <= 0 || nx <= 0 || ny <= 0) return out;
  const std::size_t X = std::size_t(nx), Y = std::size_t(ny), n = X * Y;
  std::vector<double> sum(n), count(n);
  for (std::size_t k = 0; k < n; ++k) {
    const bool ok = std::isfinite(v[k]);
    sum[k] = ok ? double(v[k]) : 0.0;
    count[k] = ok ? 1.0 : 0.0;
  }
  for (auto* a : {&sum, &count}) {
    window_sums(*a, Y, X, X, 1, h);  // along x, row by row
    window_sums(*a, X, Y, 1, X, h);  // along y, column by column
  }
  const float nan = std::numeric_limits<float>::quiet_NaN();
  for (std::size_t k = 0; k < n; ++k) out[k] = count[k] > 0.5 ? float(sum[k] / count[k]) : nan;
  return out;
}

std::vector<float> grain_cover(const snapshot::Grains& g, const snapshot::FieldGrid& f) {
  std::vector<float> c(f.nodes(), 0.0f);
  if (f.nodes() == 0 || !(f.dx > 0.0) || !(f.dy > 0.0)) return c;
  for (std::size_t p = 0; p < g.size(); ++p) {
    const double x = g.x[p], y = g.y[p], r = g.r[p];
    const int i0 = std::max(0, int(std::ceil((x - r - f.x0) / f.dx)));
    const int i1 = std::min(f.nx - 1, int(std::floor((x + r - f.x0) / f.dx)));
    const int j0 = std::max(0, int(std::ceil((y - r - f.y0) / f.dy)));
    const int j1 = std::min(f.ny - 1, int(std::floor((y + r - f.y0) / f.dy)));
    for (int j = j0; j <= j1; ++j)
      for (int i = i0; i <= i1; ++i) {
        const double ex = f.x0 + i * f.dx - x, ey = f.y0 + j * f.dy - y;
        if (ex * ex + ey * ey <= r * r) c[std::size_t(i) + std::size_t(f.nx) * std::size_t(j)] = 1.0f;
      }
  }
  return c;
}

int box_half_width(const snapshot::Snapshot& s, double diameters) {
  const double d = mean_diameter(s.grains), dx = std::max(s.field.dx, s.field.dy);
  if (!(d > 0.0) || !(dx > 0.0) || !(diameters > 0.0)) return 0;
  return std::max(1, int(std::lround(0.5 * diameters * d / dx)));
}

void coarse_grain_pore_pressure(snapshot::Snapshot& s, double smoothing, double min_solid_fraction) {
  snapshot::FieldGrid& f = s.field;
  auto& pp = f.pore_pressure;
  if (pp.size() != f.nodes() || f.nodes() == 0 || (smoothing <= 0.0 && min_solid_fraction <= 0.0)) return;
  const std::vector<float> cover = grain_cover(s.grains, f);
  if (smoothing > 0.0) {
    const int h = box_half_width(s, smoothing);
    std::vector<float> smooth = box_mean(pp, f.nx, f.ny, h);
    const float nan = std::numeric_limits<float>::quiet_NaN();
    for (std::size_t k = 0; k < smooth.size(); ++k)
      if (!std::isfinite(pp[k]) && cover[k] == 0.0f) smooth[k] = nan;  // a wall, not a grain
    pp = std::move(smooth);
  }
  if (min_solid_fraction > 0.0) {
    const int h = box_half_width(s, smoothing > 0.0 ? smoothing : 2.0);
    const std::vector<float> fraction = box_mean(cover, f.nx, f.ny, h);
    for (std::size_t k = 0; k < pp.size(); ++k)
      if (!(fraction[k] >= min_solid_fraction)) pp[k] = std::numeric_limits<float>::quiet_NaN();
  }
}

PackFlow pack_flow(const snapshot::Snapshot& s, double x_max, double y_max, double static_speed) {
  PackFlow out;
  const snapshot::FieldGrid& f = s.field;
  const snapshot::Grains& g = s.grains;
  if (f.nodes() == 0 || f.speed.size() != f.nodes() || !(f.dx > 0.0) || !(f.dy > 0.0) || g.size() == 0) return out;
  // the grains by column of nodes: how many, their summed speed, their top
  const std::size_t X = std::size_t(f.nx);
  std::vector<double> count(X, 0.0), speed(X, 0.0), top(X, -1e300);
  for (std::size_t p = 0; p < g.size(); ++p) {
    const long i = std::lround((g.x[p] - f.x0) / f.dx);
    if (i < 0 || i >= long(X)) continue;
    count[std::size_t(i)] += 1;
    speed[std::size_t(i)] += std::hypot(g.vx[p], g.vy[p]);
    top[std::size_t(i)] = std::max(top[std::size_t(i)], g.y[p] + g.r[p]);
  }
  const double d = mean_diameter(g);
  const int h = std::max(1, int(std::lround(d / f.dx)));
  const int i1 = std::min(f.nx, int(std::ceil((x_max - f.x0) / f.dx)));
  const int j1 = std::min(f.ny, int(std::ceil((y_max - f.y0) / f.dy)));
  if (j1 <= 0) return out;
  for (int i = 0; i < i1; ++i) {
    double n = 0, v = 0, y_top = -1e300;
    for (int k = std::max(0, i - h); k <= std::min(f.nx - 1, i + h); ++k) {
      n += count[std::size_t(k)];
      v += speed[std::size_t(k)];
      y_top = std::max(y_top, top[std::size_t(k)]);
    }
    if (n < kPackFlowGrains || !(v / n < static_speed) || y_top < y_max + 2.0 * d) continue;
    double sum = 0;
    for (int j = 0; j < j1; ++j) {
      const float u = f.speed[std::size_t(i) + X * std::size_t(j)];
      if (std::isfinite(u)) sum += u;
    }
    if (sum / j1 > out.speed) out = {sum / j1, f.x0 + i * f.dx};
  }
  return out;
}

}  // namespace runout::analysis
