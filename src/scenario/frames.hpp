// Snapshots of a running collapse for the frame recorder and other consumers.
#pragma once
#include <cstdint>
#include <functional>
#include <vector>

#include "dem/dem.hpp"
#include "snapshot/snapshot.hpp"

namespace runout::scenario {

// Receives each snapshot at output times; returns false when the consumer has failed (the
// run then stops with the consumer's error).
using FrameSink = std::function<bool(snapshot::SnapshotPtr)>;

// Initial horizontal layer of each grain: `layers` bands of equal height over [0, height).
std::vector<std::uint16_t> initial_layers(const std::vector<double>& y, double height_si, int layers = 8);

// The grains of a DEM state as snapshot arrays, with the hydrodynamic force (when the state
// carries one) and the floor's normal contact force on each grain.
void copy_grains(const dem::Model& model, const dem::State& s, const std::vector<std::uint16_t>& layer,
                 snapshot::Grains& out);

}  // namespace runout::scenario
