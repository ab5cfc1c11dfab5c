// What each field looks like: its colormap, label, unit and colour range; grain colours.
//
// Colour ranges when none is fixed (RenderOptions::range), from the snapshot itself:
//   vorticity  [-a, a], a = 99th percentile of |omega|   colormap rdbu (blue - white - red,
//                                                          white at zero)
//   pressure   [-a, a], a = 99th percentile of |p|       viridis (zero is the middle colour);
//              p is the excess pore pressure / (gamma_w H_i)
//   pore_pressure  [-a, a], a = Snapshot::pore_pressure_range (output.pore_pressure_range,
//              0.3 by default; 0: the 99th percentile)  rdbu (white at zero); p averaged in time
//   speed      [0, s], s = 99th percentile of |u|         viridis
//   solid      [0, 1]                                     viridis
// Values outside the range take the end colours. A zero scale falls back to 1.
// Percentiles skip NaN and sample at most 2^15 nodes (evenly strided) of large grids.
#pragma once
#include <array>
#include <cstdint>
#include <span>
#include <string>
#include <vector>

#include "snapshot/snapshot.hpp"

namespace runout::render {

using Rgb = std::array<std::uint8_t, 3>;

struct Colormap {
  std::string name;
  std::vector<Rgb> table;  // 256 entries, low to high
  // colour of t in [0, 1] (clamped), nearest of the 256 entries
  Rgb at(double t) const;
};

// "viridis" or "rdbu" (loaded once from the embedded assets/colormaps/<name>.csv);
// throws Error(usage) for another name
const Colormap& colormap(const std::string& name);

enum class Field { none, vorticity, pressure, pore_pressure, speed, solid };
// "vorticity", "pressure", "pore_pressure", "speed", "solid" or "none"; throws Error(usage) otherwise
Field parse_field(const std::string& name);
const char* field_name(Field f);

struct FieldStyle {
  const char* colormap;  // name for colormap()
  const char* label;     // colorbar title
  const char* unit;      // colorbar unit
};
FieldStyle field_style(Field f);

struct ValueRange {
  float lo = 0.0f;
  float hi = 1.0f;
  bool operator==(const ValueRange&) const = default;
};

// the field's values in a snapshot (empty when the snapshot does not carry it)
std::span<const float> field_values(const snapshot::Snapshot& s, Field f);
// the documented automatic colour range above
ValueRange auto_range(const snapshot::Snapshot& s, Field f);
// whether auto_range is the field's own fixed range rather than one taken from the data
// (the averaged pore pressure with output.pore_pressure_range set, the solid fraction, none)
bool fixed_range(const snapshot::Snapshot& s, Field f);
// the q-quantile (0..1) of |v| over finite values (0 when none)
float abs_quantile(std::span<const float> v, double q);

// where a submerged front stands against its dry twin's, for a caption (render --compare):
// "ahead of the dry front by X L_i", "level with the dry front" (within 0.01 L_i) or "behind
// the dry front by X L_i" and why (the dilating column draws water in)
std::string race_caption(const snapshot::Snapshot& submerged, const snapshot::Snapshot& dry);

// colour of initial layer k: alternating sand and dark brown bands, like the layered
// columns of the paper's Figure 2
Rgb layer_colour(int k);

}  // namespace runout::render
