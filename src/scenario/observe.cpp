#include "scenario/observe.hpp"

#include <algorithm>
#include <cmath>
#include <memory>

#include "analysis/runout.hpp"
#include "core/error.hpp"

namespace runout::scenario {

namespace {
analysis::MetricsParams metrics_params(const Config& c) {
  analysis::MetricsParams p;
  p.grain_density = c.grains.density;
  p.fluid_density = c.fluid.density;
  p.g = setup::g_si;
  p.failure_angle_deg = c.analysis.failure_angle_deg;
  p.mobilized_speed = c.analysis.mobilized_speed;
  p.front_diameters = c.analysis.front_diameters;
  p.bin_diameters = c.analysis.bin_diameters;
  return p;
}
}  // namespace

Observer::Observer(const Config& c, const setup::Deposit& dep, const dem::Model& model, CollapseResult& res,
                   const FrameSink& frames, bool submerged, std::vector<std::string> extra_columns)
    : c_(c), model_(model), res_(res), frames_(frames), submerged_(submerged), length_(dep.length_si),
      height_(dep.height_si), layers_(initial_layers(dep.y, dep.height_si)),
      tracker_(metrics_params(c), submerged) {
  double m_mean = 0, d_mean = 0;
  const double n = double(dep.x.size());
  for (std::size_t i = 0; i < dep.x.size(); ++i) {
    m_mean += dem::disc_mass(model.material.density_si, dep.r[i]) / n;
    d_mean += 2 * dep.r[i] / n;
  }
  ke_rest_ = c.run.rest_ke * m_mean * setup::g_si * d_mean;
  // contacts for the runout: overlaps, and surfaces closer than run.contact_gap r_min (a
  // flowing front touches intermittently)
  gap_ = std::min(c.run.contact_gap * c.grains.r_min, model.skin_si);
  res.series.file = "series.csv";
  res.series.columns = {"t", "t_over_tau_c", "runout", "runout_normalized", "kinetic_energy"};
  for (auto& e : extra_columns) res.series.columns.push_back(std::move(e));
  for (auto& e : tracker_.columns()) res.series.columns.push_back(std::move(e));
}

void Observer::sample(dem::State& s, double t, const std::vector<double>& extra) {
  const auto contacts = dem::contact_pairs(model_, s, gap_);
  const analysis::Front f = analysis::runout_front(s.x, s.radius, contacts, 3);
  const std::vector<int> label = analysis::clusters(dem::size(s), contacts, sizes_);
  const int main = int(std::max_element(sizes_.begin(), sizes_.end()) - sizes_.begin());
  ke_main_ = 0;
  for (std::size_t i = 0; i < dem::size(s); ++i)
    if (label[i] == main)
      ke_main_ += 0.5 * s.mass[i] * (s.vx[i] * s.vx[i] + s.vy[i] * s.vy[i]) + 0.5 * s.inertia[i] * s.omega[i] * s.omega[i];
  ke_main_ /= double(sizes_[main]);
  const double lf = f.grain >= 0 ? f.position : 0.0;
  res_.final_runout_si = lf;
  res_.final_runout_normalized = (lf - length_) / length_;
  std::vector<double> row = {t, t / res_.tau_c, lf, (lf - length_) / length_, dem::kinetic_energy(s)};
  row.insert(row.end(), extra.begin(), extra.end());
  // the study's measurements on a snapshot of this sample (fluid fields only when wanted)
  auto snap = snapshot_at(s, t, 0);
  if (fields_ && tracker_.wants_fields(snap->t_tau)) fields_(snap->field);
  const std::vector<double> measured = tracker_.sample(*snap);
  row.insert(row.end(), measured.begin(), measured.end());
  res_.series.rows.push_back(std::move(row));
  res_.metrics = tracker_.metrics(at_rest(t));
}

std::shared_ptr<snapshot::Snapshot> Observer::snapshot_at(const dem::State& s, double t, long step) const {
  auto snap = std::make_shared<snapshot::Snapshot>();
  copy_grains(model_, s, layers_, snap->grains);
  snap->t = t;
  snap->t_tau = t / res_.tau_c;
  snap->tau_c = res_.tau_c;
  snap->runout = res_.final_runout_si;
  snap->length_initial = length_;
  snap->height_initial = height_;
  snap->step = step;
  snap->slope_deg = c_.bed.slope_deg;
  snap->submerged = submerged_;
  return snap;
}

bool Observer::at_rest(double t) const { return t > res_.tau_c && c_.run.rest_ke > 0 && ke_main_ < ke_rest_; }

void Observer::frame(const dem::State& s, double t, long step, const snapshot::Extent& domain,
                     const std::function<void(snapshot::FieldGrid&)>& fields) {
  if (!frames_ || t < next_frame_ - 1e-9 * res_.tau_c) return;
  auto snap = snapshot_at(s, t, step);
  if (fields) fields(snap->field);
  snap->domain = domain;
  snap->title = std::string(submerged_ ? "submerged" : "dry") + " collapse, L_i = " + fmt(length_) + " m, " +
                std::to_string(res_.grains) + " grains";
  if (!frames_(std::move(snap))) throw io_error("the frame recorder stopped");
  next_frame_ += c_.output.frame_every * res_.tau_c;
}

}  // namespace runout::scenario
