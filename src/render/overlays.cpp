#include "render/overlays.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <span>
#include <string>
#include <vector>

#include "core/error.hpp"

namespace runout::render {
namespace {

// a round length near `target` metres: 1, 2 or 5 times a power of ten
double nice_length(double target) {
  const double p = std::pow(10.0, std::floor(std::log10(target)));
  for (double m : {5.0, 2.0, 1.0})
    if (m * p <= target) return m * p;
  return p;
}

std::string length_label(double m) {
  char b[32];
  if (m >= 1.0) std::snprintf(b, sizeof b, "%g m", m);
  else if (m >= 0.01) std::snprintf(b, sizeof b, "%g cm", m * 100.0);
  else std::snprintf(b, sizeof b, "%g mm", m * 1000.0);
  return b;
}

std::string value_label(double v) {
  char b[32];
  if (v == 0.0) return "0";
  const double a = std::fabs(v);
  if (a >= 1e4 || a < 1e-2) std::snprintf(b, sizeof b, "%.2e", v);
  else std::snprintf(b, sizeof b, "%.3g", v);
  return b;
}

}  // namespace

// the domain's corners in pixels, counter-clockwise from the bed's start
std::array<ImVec2, 4> domain_corners(const snapshot::Snapshot& s, const Layout& l) {
  std::array<ImVec2, 4> c;
  int k = 0;
  for (const auto& p : {l.to_px(s.domain.x0, s.domain.y0), l.to_px(s.domain.x1, s.domain.y0),
                        l.to_px(s.domain.x1, s.domain.y1), l.to_px(s.domain.x0, s.domain.y1)})
    c[std::size_t(k++)] = ImVec2(float(p[0]), float(p[1]));
  return c;
}

// fluid velocity arrows on a coarse grid, longest where the speed reaches its 99th percentile
// the fluid's velocity as arrows on a grid of `cols` columns over `region` (the domain)
void Overlays::add_arrows(const snapshot::Snapshot& s, const Layout& l) { add_arrows(s, l, s.domain, 48); }
void Overlays::add_arrows(const snapshot::Snapshot& s, const Layout& l, const snapshot::Extent& region, int cols) {
  const auto& f = s.field;
  if (f.ux.empty() || f.uy.empty() || f.nodes() == 0) return;
  const double step = region.width() / cols;
  const float uref = abs_quantile(f.speed.empty() ? std::span<const float>(f.ux) : std::span<const float>(f.speed), 0.99);
  if (!(uref > 0.0f)) return;
  const double len_px = 0.9 * step * l.s;
  for (double y = region.y0 + 0.5 * step; y < region.y1; y += step)
    for (double x = region.x0 + 0.5 * step; x < region.x1; x += step) {
      const int i = int(std::lround((x - f.x0) / f.dx)), j = int(std::lround((y - f.y0) / f.dy));
      if (i < 0 || j < 0 || i >= f.nx || j >= f.ny) continue;
      const std::size_t k = std::size_t(i) + std::size_t(f.nx) * std::size_t(j);
      const double u = f.ux[k], v = f.uy[k], sp = std::hypot(u, v);
      if (!std::isfinite(sp) || sp < 0.05 * uref) continue;
      const double a = len_px * std::min(1.0, sp / uref) / sp;
      const auto p = l.to_px(x, y);
      const auto q = l.dir_px(u, v);  // (pixel axes, y down)
      const ImVec2 p0(float(p[0] - 0.5 * a * q[0]), float(p[1] - 0.5 * a * q[1]));
      const ImVec2 p1(float(p[0] + 0.5 * a * q[0]), float(p[1] + 0.5 * a * q[1]));
      const ImVec2 d(float(q[0] / sp), float(q[1] / sp)), nrm(-d.y, d.x);
      const float hs = std::max(3.0f, 0.18f * float(len_px));
      const ImU32 col = rgba(255, 255, 255, 220);
      const float lw = std::max(1.0f, font_px / 12.0f);
      dl.AddLine(p0, p1, rgba(0, 0, 0, 160), lw + 2.0f);  // dark edge: visible on white too
      dl.AddLine(p0, p1, col, lw);
      dl.AddTriangleFilled(ImVec2(p1.x + d.x * hs * 0.5f, p1.y + d.y * hs * 0.5f),
                           ImVec2(p1.x - d.x * hs * 0.5f + nrm.x * hs * 0.4f, p1.y - d.y * hs * 0.5f + nrm.y * hs * 0.4f),
                           ImVec2(p1.x - d.x * hs * 0.5f - nrm.x * hs * 0.4f, p1.y - d.y * hs * 0.5f - nrm.y * hs * 0.4f), col);
    }
}

float Overlays::text_width(float size, const std::string& t) const { return font->CalcTextSizeA(size, 1e9f, 0.0f, t.c_str()).x; }
void Overlays::text(float size, ImVec2 pos, ImU32 col, const std::string& t, float align_x) {
  if (align_x != 0.0f) pos.x -= align_x * font->CalcTextSizeA(size, 1e9f, 0.0f, t.c_str()).x;
  // a dark drop shadow keeps text readable over light field colours (one copy: every
  // glyph quad costs fill on llvmpipe)
  const float o = std::max(1.0f, std::round(size / 15.0f));
  dl.AddText(font, size, ImVec2(pos.x + o, pos.y + o), rgba(0, 0, 0, 200), t.c_str());
  dl.AddText(font, size, pos, col, t.c_str());
}

// the head's basal gap: a cyan band from the bed to the gap under the head's stretch of
// bed, at least two pixels thick, in layout `l`; returns its corner at the bed's start
ImVec2 Overlays::gap_band(const snapshot::Snapshot& s, const Layout& l, int alpha) {
  const double gap = std::max(s.head_gap, 2.0 / l.s), x0 = s.domain.x0 + s.head_x0, x1 = s.domain.x0 + s.head_x1;
  std::array<ImVec2, 4> band;
  int k = 0;
  for (const auto& p : {l.to_px(x0, s.domain.y0), l.to_px(x1, s.domain.y0), l.to_px(x1, s.domain.y0 + gap),
                        l.to_px(x0, s.domain.y0 + gap)})
    band[std::size_t(k++)] = ImVec2(float(p[0]), float(p[1]));
  dl.AddConvexPolyFilled(band.data(), 4, rgba(80, 230, 255, alpha));
  return band[0];
}

// the front inset's frame, the region it magnifies outlined on the domain, the water's
// velocity under and around the head, the basal gap, and a caption saying what happens
void Overlays::add_inset(const snapshot::Snapshot& s, const Layout& l, const FrontInset& in) {
  const float fs = font_px;
  const ImU32 cyan = rgba(80, 230, 255);
  const Layout& li = in.layout;
  // the region on the domain, and the frame around the inset
  std::array<ImVec2, 4> box;
  int k = 0;
  for (const auto& p : {l.to_px(in.region.x0, in.region.y0), l.to_px(in.region.x1, in.region.y0),
                        l.to_px(in.region.x1, in.region.y1), l.to_px(in.region.x0, in.region.y1)})
    box[std::size_t(k++)] = ImVec2(float(p[0]), float(p[1]));
  dl.AddPolyline(box.data(), 4, cyan, ImDrawFlags_Closed, std::max(1.5f, fs / 14.0f));
  dl.PushClipRect(ImVec2(in.x0, in.y0), ImVec2(in.x1, in.y1), true);
  add_arrows(s, li, in.region, 16);
  if (s.lift_off && std::isfinite(s.head_gap)) gap_band(s, li, 140);
  dl.PopClipRect();
  dl.AddRect(ImVec2(in.x0 - 1, in.y0 - 1), ImVec2(in.x1 + 1, in.y1 + 1), cyan, 0.0f, 0, std::max(2.0f, fs / 10.0f));
  // what happens, under the inset
  double d = 0.0;
  for (std::size_t i = 0; i < s.grains.size(); ++i) d += 2.0 * s.grains.r[i];
  d = s.grains.size() ? d / double(s.grains.size()) : 0.0;
  char b[160];
  std::snprintf(b, sizeof b, "the front, x%.0f", in.zoom);
  text(fs, ImVec2(in.x0 + 0.3f * fs, in.y0 + 0.2f * fs), cyan, b);
  std::string what;
  const bool planing = std::isfinite(s.froude) && s.froude > s.froude_threshold;
  if (s.lift_off && std::isfinite(s.head_gap) && d > 0.0) {
    std::snprintf(b, sizeof b, "water under the head: a gap of %.2g grain diameters", s.head_gap / d);
    what = b;
  }
  if (planing) {
    std::snprintf(b, sizeof b, "Fr_d %.2f > %.1f: the front rides on water (hydroplaning)", s.froude, s.froude_threshold);
    what += (what.empty() ? "" : "; ") + std::string(b);
  }
  if (!what.empty()) {
    // on one line when it fits the inset's width, else at most two
    const float room = in.x1 - in.x0;
    const std::size_t cut = what.find("; ");
    if (text_width(fs, what) <= room || cut == std::string::npos) {
      text(fs, ImVec2(in.x1, in.y1 + 0.3f * fs), cyan, what, 1.0f);
    } else {
      text(fs, ImVec2(in.x1, in.y1 + 0.3f * fs), cyan, what.substr(0, cut), 1.0f);
      text(fs, ImVec2(in.x1, in.y1 + 1.5f * fs), cyan, what.substr(cut + 2), 1.0f);
    }
  }
}

// the overlays over and around the domain: the header, the markers, the frame, the scale
// bar, the colorbar, and the Froude gauge between the last two
void Overlays::add_overlays(const snapshot::Snapshot& s, const RenderOptions& opt, const Layout& l, ValueRange range) {
  add_header(s, l);
  add_markers(s, l);
  add_frame(s, l);
  const auto [scale_x0, row_left] = add_scale_bar(s, l);
  float row_right = float(w) - 0.5f * margin();
  if (opt.field != Field::none && !field_values(s, opt.field).empty()) row_right = add_colorbar(opt, l, range);
  if (s.submerged && std::isfinite(s.froude)) add_froude_gauge(s, l, row_left, row_right, scale_x0);
}

float Overlays::margin() const { return 0.03f * float(w); }
float Overlays::line_width() const { return std::max(1.5f, font_px / 10.0f); }

void Overlays::add_header(const snapshot::Snapshot& s, const Layout& l) {
  const float fs = font_px, big = 1.4f * font_px, m = margin();
  const ImU32 white = rgba(240, 240, 240);
  char b[256];
  // the header above the domain: the title and the clock, then the slope line (left) and
  // the runout (right), on one row when both fit, else stacked; in a small frame what does
  // not fit above the domain goes, the slope line first, then the runout's "furthest"
  const std::string title = s.title.empty() ? std::string("runout") : s.title;
  std::snprintf(b, sizeof b, "t = %.3g s   t/tau_c = %.2f", s.t, s.t_tau);
  const std::string clock = b;
  std::snprintf(b, sizeof b, "slope %.1f deg, %s, step %ld", s.slope_deg, s.submerged ? "submerged" : "dry", s.step);
  const std::string slope_line = b;
  std::string runout_full, runout_short;
  if (s.length_initial > 0.0) {
    // the paper's three-contact front, and beside it the furthest any row reached: the
    // former falls back (below zero early on) when toe grains lose their contacts
    const double lf = s.runout_normalized();
    const double far = s.runout_max > 0.0 ? (s.runout_max - s.length_initial) / s.length_initial : lf;
    std::snprintf(b, sizeof b, "runout (L_f - L_i)/L_i = %.3g", lf);
    runout_short = b;
    if (far > lf + 5e-4)
      std::snprintf(b, sizeof b, "runout (L_f - L_i)/L_i = %.3g (furthest %.3g)%s", lf, far,
                    lf < 0.0 ? ": the front of three contacts is behind the gate" : "");
    runout_full = b;
  }
  const float room = float(w) - 2.0f * m, gap = 2.0f * fs;
  // the clock beside the title when both fit on the line, else on the row below
  const bool one_line = text_width(big, title) + text_width(big, clock) + gap <= room;
  // (a title too long for the line on its own is drawn smaller)
  const float title_px = std::min(big, big * room / std::max(1.0f, text_width(big, title)));
  struct Row {
    std::string left, right;
  };
  const auto pack = [&](bool with_slope, const std::string& runout) {
    std::vector<std::string> lefts, rights;
    if (!one_line) rights.push_back(clock);
    if (with_slope) lefts.push_back(slope_line);
    if (!runout.empty()) rights.push_back(runout);
    std::vector<Row> rows;
    std::size_t i = 0, j = 0;
    while (i < lefts.size() || j < rights.size()) {
      if (i < lefts.size() && j < rights.size() && text_width(fs, lefts[i]) + text_width(fs, rights[j]) + gap <= room)
        rows.push_back({lefts[i++], rights[j++]});
      else if (i < lefts.size())
        rows.push_back({lefts[i++], ""});
      else
        rows.push_back({"", rights[j++]});
    }
    return rows;
  };
  const float avail = l.plot_y0 - 0.2f * fs - 0.01f * h;
  const auto height_of = [&](const std::vector<Row>& rows) { return 1.25f * big + 1.2f * fs * float(rows.size()); };
  std::vector<Row> rows;
  for (const auto& [with_slope, runout] : {std::pair{true, runout_full}, std::pair{false, runout_full},
                                           std::pair{false, runout_short}, std::pair{false, std::string()}}) {
    rows = pack(with_slope, runout);
    if (height_of(rows) <= avail) break;
  }
  float ty = std::max(0.02f * h, l.plot_y0 - 0.12f * h);
  if (ty + height_of(rows) > l.plot_y0 - 0.2f * fs) ty = std::max(0.01f * h, l.plot_y0 - 0.2f * fs - height_of(rows));
  text(title_px, ImVec2(m, ty), white, title);
  if (one_line) text(big, ImVec2(float(w) - m, ty), white, clock, 1.0f);
  float y = ty + 1.25f * big;
  for (const Row& r : rows) {
    if (!r.left.empty()) text(fs, ImVec2(m, y), rgba(200, 200, 200), r.left);
    if (!r.right.empty()) text(fs, ImVec2(float(w) - m, y), r.right == clock ? white : rgba(200, 200, 200), r.right, 1.0f);
    y += 1.2f * fs;
  }
}

// the runout marker (solid, L_f), the initial length (dashed, L_i), the head's lift-off and
// hydroplaning, clipped to the domain
void Overlays::add_markers(const snapshot::Snapshot& s, const Layout& l) {
  const float fs = font_px;
  // the markers run across the domain, normal to the bed
  dl.PushClipRect(ImVec2(l.plot_x0, l.plot_y0 - 2.0f * fs), ImVec2(l.plot_x1, l.plot_y1), true);
  const float lw = line_width();
  const auto across = [&](double x) {  // the marker's ends, bed first
    const auto a = l.to_px(x, s.domain.y0), b = l.to_px(x, s.domain.y1);
    return std::pair{ImVec2(float(a[0]), float(a[1])), ImVec2(float(b[0]), float(b[1]))};
  };
  if (s.runout > 0.0) {
    const auto [p0, p1] = across(s.domain.x0 + s.runout);
    dl.AddLine(p0, p1, rgba(255, 220, 40), lw);
    text(fs, ImVec2(p1.x + 0.3f * fs, p1.y + 0.2f * fs), rgba(255, 220, 40), "L_f");
  }
  if (s.length_initial > 0.0) {
    const auto [p0, p1] = across(s.domain.x0 + s.length_initial);
    const float len = std::hypot(p1.x - p0.x, p1.y - p0.y), dash = fs * 0.6f;
    // white dashes over dark ones a little wider: seen on a white field as on a dark one
    for (const auto& [col, width] : {std::pair{rgba(20, 20, 24, 220), lw + 2.0f}, std::pair{rgba(255, 255, 255, 230), lw}})
      for (float t = 0; t < len; t += 2.0f * dash) {
        const float t1 = std::min(t + dash, len);
        dl.AddLine(ImVec2(p0.x + (p1.x - p0.x) * t / len, p0.y + (p1.y - p0.y) * t / len),
                   ImVec2(p0.x + (p1.x - p0.x) * t1 / len, p0.y + (p1.y - p0.y) * t1 / len), col, width);
      }
    text(fs, ImVec2(p1.x + 0.3f * fs, p1.y + 1.3f * fs), rgba(255, 255, 255), "L_i");
  }
  // the head's basal gap while it is off the bed (submerged runs): a band from the bed to
  // the gap under the head's stretch of bed, at least two pixels thick
  if (s.submerged && s.lift_off && std::isfinite(s.head_gap) && s.head_x1 > s.head_x0) {
    const ImVec2 start = gap_band(s, l, 200);
    text(fs, ImVec2(start.x, start.y + 0.2f * fs), rgba(80, 230, 255), "lift-off", 0.0f);
  }
  // hydroplaning: said at the front while Fr_d is above the threshold
  const bool planing = s.submerged && std::isfinite(s.froude) && s.froude > s.froude_threshold;
  if (planing && s.runout > 0.0) {
    const auto top = l.to_px(s.domain.x0 + s.runout, s.domain.y1);
    text(fs, ImVec2(float(top[0]) + 0.3f * fs, float(top[1]) + 2.4f * fs), rgba(255, 120, 60), "hydroplaning", 0.0f);
  }
  dl.PopClipRect();
}

void Overlays::add_frame(const snapshot::Snapshot& s, const Layout& l) {
  if (l.turned()) {
    const auto corners = domain_corners(s, l);
    dl.AddPolyline(corners.data(), 4, rgba(160, 160, 160), ImDrawFlags_Closed, 1.0f);
  } else {
    dl.AddRect(ImVec2(l.plot_x0 - 1, l.plot_y0 - 1), ImVec2(l.plot_x1 + 1, l.plot_y1 + 1), rgba(160, 160, 160), 0.0f, 0, 1.0f);
  }
}

// the scale bar, bottom left; returns its left end and where the row's left part ends
std::pair<float, float> Overlays::add_scale_bar(const snapshot::Snapshot& s, const Layout& l) {
  const float fs = font_px, lw = line_width();
  const ImU32 white = rgba(240, 240, 240);
  const double len = nice_length(0.2 * s.domain.width());
  const float sx0 = l.plot_x0, sx1 = float(l.plot_x0 + len * l.s);
  const float sy = l.plot_y1 + 0.05f * h;
  dl.AddRectFilled(ImVec2(sx0, sy), ImVec2(sx1, sy + 0.25f * fs), white);
  dl.AddLine(ImVec2(sx0, sy - 0.3f * fs), ImVec2(sx0, sy + 0.55f * fs), white, lw);
  dl.AddLine(ImVec2(sx1, sy - 0.3f * fs), ImVec2(sx1, sy + 0.55f * fs), white, lw);
  const std::string scale_label = length_label(len);
  text(fs, ImVec2(0.5f * (sx0 + sx1), sy + 0.6f * fs), white, scale_label, 0.5f);
  // what the row's left takes: the gauge goes between it and the colorbar
  return {sx0, std::max(sx1, 0.5f * (sx0 + sx1) + 0.5f * text_width(fs, scale_label))};
}

// the colorbar, bottom right: label and unit above, ticks below; returns where it starts
// (the row's right part)
float Overlays::add_colorbar(const RenderOptions& opt, const Layout& l, ValueRange range) {
  const float fs = font_px, m = margin();
  const ImU32 white = rgba(240, 240, 240);
  char b[256];
  const FieldStyle st = field_style(opt.field);
  const Colormap& cm = colormap(st.colormap);
  // (at the frame's right, not the domain's: a narrow domain leaves the gauge room)
  const float cx1 = std::max(l.plot_x1, float(w) - m), cx0 = cx1 - 0.3f * float(w);
  const float cy0 = l.plot_y1 + 0.06f * h, cy1 = cy0 + 0.9f * fs;
  const int segs = 128;
  for (int k = 0; k < segs; ++k) {
    const float a = cx0 + (cx1 - cx0) * float(k) / segs, bb = cx0 + (cx1 - cx0) * float(k + 1) / segs;
    const ImU32 c0 = rgba(cm.at(double(k) / segs)), c1 = rgba(cm.at(double(k + 1) / segs));
    dl.AddRectFilledMultiColor(ImVec2(a, cy0), ImVec2(bb + 0.5f, cy1), c0, c1, c1, c0);
  }
  dl.AddRect(ImVec2(cx0 - 1, cy0 - 1), ImVec2(cx1 + 1, cy1 + 1), rgba(200, 200, 200));
  std::snprintf(b, sizeof b, "%s [%s]", st.label, st.unit);
  // centred over the bar, but kept inside the frame
  const float lw_px = text_width(fs, b), right = float(w) - 0.5f * m;
  const float lx = std::min(0.5f * (cx0 + cx1) + 0.5f * lw_px, right) - lw_px;
  text(fs, ImVec2(std::max(0.5f * m, lx), cy0 - 1.2f * fs), white, b, 0.0f);
  const double mid = 0.5 * (double(range.lo) + double(range.hi));
  text(fs, ImVec2(cx0, cy1 + 0.2f * fs), white, value_label(range.lo), 0.0f);
  text(fs, ImVec2(0.5f * (cx0 + cx1), cy1 + 0.2f * fs), white, value_label(mid), 0.5f);
  text(fs, ImVec2(cx1, cy1 + 0.2f * fs), white, value_label(range.hi), 1.0f);
  return std::min(cx0, std::max(0.5f * m, lx));
}


// the front's densimetric Froude number as a small gauge below the domain, between the
// scale bar and the colorbar: the bar filled to Fr_d, a tick at the threshold (0.4),
// orange above it; under it (right of it when on the row below), whether it hydroplanes
// and when Fr_d first passed the threshold
void Overlays::add_froude_gauge(const snapshot::Snapshot& s, const Layout& l, float left, float right, float row_x0) {
  const float fs = font_px;
  const bool planing = s.froude > s.froude_threshold;
  const std::string title = "front Fr_d = " + fmt3(s.froude), threshold = fmt3(s.froude_threshold);
  const GaugeSpan span = gauge_span(left, right, row_x0, w, fs, text_width(fs, title));
  const float gx0 = span.x0, gx1 = span.x1;
  const float gy0 = l.plot_y1 + 0.06f * h + (span.below ? 3.4f * fs : 0.0f), gy1 = gy0 + 0.6f * fs;
  // (a frame too small for the row below: no gauge; the front's "hydroplaning" mark stays)
  if (span.below && gy1 + 1.3f * fs > float(h)) return;
  const double top = std::max(1.0, std::ceil(1.2 * s.froude * 10.0) / 10.0);
  const auto at = [&](double v) { return gx0 + (gx1 - gx0) * float(std::clamp(v / top, 0.0, 1.0)); };
  const ImU32 fill = planing ? rgba(255, 120, 60) : rgba(120, 200, 120);
  dl.AddRectFilled(ImVec2(gx0, gy0), ImVec2(gx1, gy1), rgba(70, 70, 76));
  dl.AddRectFilled(ImVec2(gx0, gy0), ImVec2(at(s.froude), gy1), fill);
  dl.AddRect(ImVec2(gx0 - 1, gy0 - 1), ImVec2(gx1 + 1, gy1 + 1), rgba(200, 200, 200));
  const float tx = at(s.froude_threshold);
  dl.AddLine(ImVec2(tx, gy0 - 0.3f * fs), ImVec2(tx, gy1 + 0.3f * fs), rgba(255, 255, 255), std::max(1.5f, fs / 10.0f));
  text(fs, ImVec2(tx, gy1 + 0.3f * fs), rgba(240, 240, 240), threshold, 0.5f);
  text(fs, ImVec2(gx0, gy0 - 1.2f * fs), planing ? rgba(255, 150, 90) : rgba(240, 240, 240), title, 0.0f);
  // (hydroplaning_since is the first time past the threshold: Fr_d may have dropped back
  // and passed it again since)
  std::string state;
  if (planing) state = "hydroplaning";
  if (std::isfinite(s.hydroplaning_since))
    state += (planing ? "; first" : "first") + std::string(" above ") + threshold + " at " +
             fmt3(s.hydroplaning_since) + " tau_c";
  if (state.empty()) return;
  const ImVec2 at_state = span.below ? ImVec2(gx1 + fs, gy0 - 0.2f * fs) : ImVec2(gx0, gy1 + 1.6f * fs);
  text(fs, at_state, planing ? rgba(255, 150, 90) : rgba(200, 200, 200), state, 0.0f);
}

}  // namespace runout::render
