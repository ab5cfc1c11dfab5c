#include "scenario/observe.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <memory>

#include "analysis/fields.hpp"
#include "analysis/runout.hpp"
#include "core/error.hpp"
#include "core/run_dir.hpp"

namespace runout::scenario {

analysis::MetricsParams metrics_params(const Config& c) {
  analysis::MetricsParams p;
  p.grain_density = c.grains.density;
  p.fluid_density = c.fluid.density;
  p.g = g_si;
  p.failure_angle_deg = c.analysis.failure_angle_deg;
  p.mobilized_speed = c.analysis.mobilized_speed;
  p.front_diameters = c.analysis.front_diameters;
  p.bin_diameters = c.analysis.bin_diameters;
  p.lift_diameters = c.analysis.lift_diameters;
  p.lift_contact = c.analysis.lift_contact;
  p.lift_off_fraction = c.analysis.lift_off_fraction;
  p.froude_bulk = c.analysis.froude_density == FroudeDensity::bulk;
  p.window_tc = c.analysis.window;
  p.pore_band_diameters = c.analysis.pore_band_diameters;
  return p;
}

Observer::Observer(const Config& c, const setup::Deposit& dep, const dem::Model& model, CollapseResult& res,
                   const FrameSink& frames, bool submerged, std::vector<std::string> extra_columns)
    : c_(c), model_(model), res_(res), frames_(frames), submerged_(submerged), length_(dep.length_si),
      height_(dep.height_si), layers_(initial_layers(dep.y, dep.height_si)),
      runout_(c.analysis.runout_window), tracker_(metrics_params(c), submerged) {
  double m_mean = 0, d_mean = 0;
  const double n = double(dep.x.size());
  for (std::size_t i = 0; i < dep.x.size(); ++i) {
    m_mean += dem::disc_mass(model.material.density_si, dep.r[i]) / n;
    d_mean += 2 * dep.r[i] / n;
  }
  ke_rest_ = c.run.rest_ke * m_mean * g_si * d_mean;
  d_mean_ = d_mean;
  // contacts for the runout: overlaps, and surfaces closer than run.contact_gap r_min (a
  // flowing front touches intermittently)
  gap_ = std::min(c.run.contact_gap * c.grains.r_min, model.skin_si);
  for (const auto& w : model.walls)
    if (w.name == "end") end_x_ = std::min(w.ax_si, w.bx_si);
  res.series.file = run_dir::series;
  res.series.columns = {"t", "t_over_tau_c", "runout", "runout_normalized", "kinetic_energy", "front_position",
                        "runout_max_normalized"};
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
  // a grain at the tank's end wall: said once, the runout may be cut short from then on
  if (end_x_ > 0 && !res_.reached_end_wall)
    for (std::size_t i = 0; i < dem::size(s); ++i)
      if (s.x[i] + s.radius[i] >= end_x_) {
        res_.reached_end_wall = true;
        res_.reached_end_wall_t_tc = t / res_.tau_c;
        const std::string w = "warning: grain " + std::to_string(i) + " touches the tank's end wall (x = " +
                              fmt(std::round(end_x_ * 1e4) / 1e4) + " m = " +
                              fmt(std::round(end_x_ / length_ * 100) / 100) + " L_i) at t = " +
                              fmt(std::round(t / res_.tau_c * 100) / 100) +
                              " tau_c: the runout may be cut short (a longer fluid.domain_length)";
        res_.notes.push_back(w);
        if (warn_) warn_(w);
        break;
      }
  // the front now, and the runout: the front filtered over analysis.runout_window (a flowing
  // front touches the main mass only intermittently, so the front of one row jumps ahead and
  // falls back by grain diameters); the furthest front of any row is kept beside it
  const double front = f.grain >= 0 ? f.position : 0.0;
  if (f.grain >= 0 || runout_.empty()) runout_.push(t / res_.tau_c, front);
  runout_max_ = std::max(runout_max_, front);
  front_now_ = front;
  const double lf = runout_.value();
  res_.final_runout_si = lf;
  res_.final_runout_normalized = (lf - length_) / length_;
  res_.runout_max_normalized = (runout_max_ - length_) / length_;
  std::vector<double> row = {t, t / res_.tau_c, lf, (lf - length_) / length_, dem::kinetic_energy(s), front,
                             res_.runout_max_normalized};
  row.insert(row.end(), extra.begin(), extra.end());
  // the study's measurements on a snapshot of this sample (fluid fields only when wanted)
  auto snap = snapshot_at(s, t, 0);
  snap->runout = front;  // the front region of the metrics follows the front now
  if (fields_ && tracker_.wants_fields(snap->t_tau)) fields_(snap->field);
  const std::vector<double> measured = tracker_.sample(*snap);
  row.insert(row.end(), measured.begin(), measured.end());
  res_.series.rows.push_back(std::move(row));
  res_.metrics = tracker_.metrics(at_rest(t));
  if (row_sink_) row_sink_(res_.series);
}

std::shared_ptr<snapshot::Snapshot> Observer::snapshot_at(const dem::State& s, double t, long step) const {
  auto snap = std::make_shared<snapshot::Snapshot>();
  copy_grains(model_, s, layers_, snap->grains);
  snap->t = t;
  snap->t_tau = t / res_.tau_c;
  snap->tau_c = res_.tau_c;
  snap->runout = res_.final_runout_si;
  snap->front = front_now_;
  snap->runout_max = runout_max_;
  snap->length_initial = length_;
  snap->height_initial = height_;
  snap->step = step;
  snap->slope_deg = c_.bed.slope_deg;
  snap->submerged = submerged_;
  snap->pore_pressure_range = c_.output.pore_pressure_range;
  return snap;
}

void Observer::hydroplaning(snapshot::Snapshot& snap) const {
  const analysis::MetricsParams& p = tracker_.params();
  snapshot::Snapshot now = snap;  // measured at the front now, as the series rows are
  now.runout = front_now_;
  snap.froude_threshold = p.froude_threshold;
  if (const auto fr = analysis::froude(now, p)) snap.froude = fr->densimetric;
  if (const auto fl = analysis::front_lift(now, p)) {
    const double d = analysis::mean_diameter(now.grains);
    const analysis::FrontRegion f = analysis::front_region(now, p);
    snap.head_gap = fl->gap * d;
    snap.head_x1 = f.x1;
    snap.head_x0 = std::max(f.x0, f.x1 - p.lift_diameters * d);
    snap.lift_off = fl->off_bed > p.lift_off_fraction;
  }
  // the first row whose Fr_d passed the threshold
  const auto& names = res_.series.columns;
  const auto col = std::find(names.begin(), names.end(), "froude");
  if (col == names.end()) return;
  const std::size_t k = std::size_t(col - names.begin());
  for (const auto& row : res_.series.rows)
    if (k < row.size() && row[k] > p.froude_threshold) {
      snap.hydroplaning_since = row[1];  // (column 1: t / tau_c)
      break;
    }
}

analysis::FrontRest Observer::front_rest() const {
  std::vector<double> t, front;
  const auto& rows = res_.series.rows;
  // (the rows of the last window and the one before it: columns t_over_tau_c and runout)
  std::size_t k = rows.size();
  while (k > 0 && rows[k - 1][1] > (rows.empty() ? 0.0 : rows.back()[1]) - c_.run.rest_window) --k;
  for (std::size_t j = k > 0 ? k - 1 : 0; j < rows.size(); ++j) {
    t.push_back(rows[j][1]);
    front.push_back(rows[j][2]);
  }
  return analysis::front_rest(t, front, c_.run.rest_window, c_.run.rest_distance * d_mean_);
}

bool Observer::at_rest(double t) const {
  if (!(t > res_.tau_c) || c_.run.rest_distance <= 0 || res_.series.rows.empty()) return false;
  if (c_.run.rest_ke > 0 && !(ke_main_ < ke_rest_)) return false;
  // the collapse has happened and is ending: the grains' kinetic energy (column 4) is below
  // run.rest_ke_fraction of its peak so far (a submerged column can creep for more than a
  // window before it runs out; the water's sound keeps an absolute threshold from ever
  // being reached)
  double peak = 0;
  for (const auto& r : res_.series.rows) peak = std::max(peak, r[4]);
  if (!(res_.series.rows.back()[4] <= c_.run.rest_ke_fraction * peak)) return false;
  return front_rest().at_rest;
}

void Observer::frame(const dem::State& s, double t, long step, const snapshot::Extent& domain,
                     const std::function<void(snapshot::FieldGrid&)>& fields) {
  if (!frames_ || t < next_frame_ - 1e-9 * res_.tau_c) return;
  auto snap = snapshot_at(s, t, step);
  if (fields) {
    fields(snap->field);
    analysis::coarse_grain_pore_pressure(*snap, c_.output.pore_pressure_smoothing,
                                         c_.output.pore_pressure_min_solid_fraction);
  }
  snap->domain = domain;
  if (submerged_) hydroplaning(*snap);
  snap->title = std::string(submerged_ ? "submerged" : "dry") + " collapse, L_i = " + fmt3(length_) + " m, " +
                std::to_string(res_.grains) + " grains";
  // the pore water of the column's static core (x < 0.8 L_i, y < 0.6 H_i, where the grains
  // move slower than the metrics' mobilized speed); the frame is kept: it shows what stopped
  // the run
  const double scale = std::sqrt(g_si * height_);
  analysis::PackFlow pack;
  if (fields && submerged_ && c_.run.pack_flow_max > 0)
    pack = analysis::pack_flow(*snap, kPackFlowLength * length_, kPackFlowHeight * height_,
                               tracker_.params().mobilized_speed * scale);
  const double t_tau = snap->t_tau;
  if (!frames_(std::move(snap))) throw io_error("the frame recorder stopped");
  next_frame_ += c_.output.frame_every * res_.tau_c;
  ++frames_done_;
  if (pack.speed > c_.run.pack_flow_max * scale)
    throw unstable_error(
        "submerged collapse: the pore water of the column's static core flows at " + fmt3(pack.speed) +
        " m/s on the mean of the column at x = " + fmt3(pack.x) + " m (" + fmt3(pack.speed / scale) +
        " sqrt(g H_i); bound run.pack_flow_max = " + fmt(c_.run.pack_flow_max) + ") at t = " +
        fmt(std::round(t_tau * 1000) / 1000) + " tau_c, where the grains around it move slower than " +
        fmt3(tracker_.params().mobilized_speed) +
        " sqrt(g H_i): a pulse running through the static pack, a numerical instability of the pore flow "
        "that grows until the fluid blows up (docs/instability.md, \"A pulse through the pack\")");
}

void check_grains(const dem::State& s, long step, double t_tau) {
  const auto at = [&](int i) { return "(" + fmt(s.x[std::size_t(i)]) + ", " + fmt(s.y[std::size_t(i)]) + ") m"; };
  for (std::size_t i = 0; i < dem::size(s); ++i)
    if (!std::isfinite(s.x[i]) || !std::isfinite(s.y[i]) || !std::isfinite(s.vx[i]) || !std::isfinite(s.vy[i]))
      throw unstable_error("grain " + std::to_string(i) + " is not finite (x = " + fmt(s.x[i]) + ", v = " + fmt(s.vx[i]) +
                           ") at step " + std::to_string(step) + ", t = " + fmt(t_tau) + " tau_c");
  const dem::Overlap o = dem::deepest_overlap(s);
  if (o.relative > kMaxOverlap)
    throw unstable_error("grains " + std::to_string(o.i) + " and " + std::to_string(o.j) + " overlap by " +
                         fmt(std::round(o.relative * 1000) / 10) + " % of the smaller radius (bound " +
                         fmt(kMaxOverlap * 100) + " %) at " + at(o.i) + ", step " + std::to_string(step) + ", t = " +
                         fmt(t_tau) + " tau_c: the contacts are too soft for the load (grains.stiffness) or the time "
                         "step too long (grains.steps_per_contact)");
}

void LastGood::offer(double t_tau, const CollapseResult& res, const std::function<void(Archive&)>& fill) {
  if (every_ <= 0 || (has_ && t_tau - t_ < every_ - 1e-9)) return;
  Archive a;
  a.put_int("run/steps", res.steps);
  a.put_int("run/fluid_steps", res.fluid_steps);
  a.put_int("run/grains", res.grains);
  fill(a);
  a_.assign_owned(a);  // (into the last copy's memory: one copy of the distributions at a time)
  t_ = t_tau;
  has_ = true;
  offered_ = true;
}

void LastGood::complete(const std::function<void(Archive&)>& fill) {
  if (!has_ || !offered_) return;
  fill(a_);
  offered_ = false;
}

void LastGood::seed(const Archive& a, double t_tau) {
  if (every_ <= 0) return;
  a_ = Archive{};
  a_ = a.owned();
  t_ = t_tau;
  has_ = true;
  offered_ = false;
}

void stop_unstable(const RunHooks& hooks, const LastGood& good, const Table& report, const std::string& what) {
  if (hooks.unstable) hooks.unstable(good.get(), report, what);
  throw unstable_error(what);
}

bool checkpoint_point(const RunHooks& hooks, CollapseResult& res, const std::function<void(Archive&)>& fill) {
  const bool stop = hooks.stop_requested && hooks.stop_requested();
  if (hooks.checkpoint && (stop || (hooks.checkpoint_due && !res.series.rows.empty() && hooks.checkpoint_due(res.series.rows.back()[1])))) {
    Archive a;
    a.put_int("run/steps", res.steps);
    a.put_int("run/fluid_steps", res.fluid_steps);
    a.put_int("run/grains", res.grains);
    fill(a);
    hooks.checkpoint(a, res.series);
  }
  if (stop) res.interrupted = true;
  return stop;
}

namespace {
// the tracker's per-sample series by their checkpoint names
template <class State>
auto tracker_series(State& t) {
  return std::array{std::pair{"t_tc", &t.t_tc}, std::pair{"front_velocity", &t.front_velocity},
                    std::pair{"front_thickness", &t.front_thickness}, std::pair{"front_lift", &t.front_lift},
                    std::pair{"front_lift_off", &t.front_lift_off}, std::pair{"froude", &t.froude},
                    std::pair{"froude_printed", &t.froude_printed}, std::pair{"hydro_ratio", &t.hydro_ratio},
                    std::pair{"free_surface", &t.free_surface}, std::pair{"free_surface_norm", &t.free_surface_norm},
                    std::pair{"stress", &t.stress}, std::pair{"stress_ratio", &t.stress_ratio}};
}
}  // namespace

void Observer::save(Archive& a) const {
  a.put("observer/next_frame", next_frame_);
  a.put("observer/ke_main", ke_main_);
  a.put_int("observer/frames", frames_done_);
  a.put_int("observer/columns", std::int64_t(res_.series.columns.size()));
  std::vector<double> rows;
  for (const auto& r : res_.series.rows) rows.insert(rows.end(), r.begin(), r.end());
  a.put("observer/series", rows);
  a.put("observer/final_runout", res_.final_runout_si);
  a.put("observer/end_wall_t_tc", res_.reached_end_wall ? res_.reached_end_wall_t_tc : -1.0);
  // the paper's measurements so far
  const analysis::TrackerState& t = tracker_.state;
  for (auto [name, v] : tracker_series(t)) a.put(std::string("observer/tracker/") + name, *v);
  a.put("observer/tracker/scalars",
        std::vector<double>{t.pore_sum, t.pore_n, t.angle_sum, t.angle_n, t.from_velocity_n, t.fixed_sum, t.fixed_n});
}

void Observer::load(const Archive& a) {
  next_frame_ = a.get_double("observer/next_frame");
  ke_main_ = a.get_double("observer/ke_main");
  frames_done_ = long(a.get_int("observer/frames"));
  const std::size_t cols = std::size_t(a.get_int("observer/columns"));
  if (cols != res_.series.columns.size())
    throw io_error("checkpoint: its series has " + std::to_string(cols) + " columns; this run writes " +
                   std::to_string(res_.series.columns.size()));
  const auto rows = a.get<double>("observer/series");
  if (rows.size() % cols) throw io_error("checkpoint: entry 'observer/series' is malformed");
  res_.series.rows.clear();
  for (std::size_t k = 0; k < rows.size(); k += cols)
    res_.series.rows.emplace_back(rows.begin() + std::ptrdiff_t(k), rows.begin() + std::ptrdiff_t(k + cols));
  res_.final_runout_si = a.get_double("observer/final_runout");
  // (checkpoints from before the end wall was watched have no entry)
  const double end_t = a.has("observer/end_wall_t_tc") ? a.get_double("observer/end_wall_t_tc") : -1.0;
  res_.reached_end_wall = end_t >= 0;
  res_.reached_end_wall_t_tc = end_t >= 0 ? end_t : 0.0;
  // the runout's filter and maximum from the rows (columns t_over_tau_c, front_position)
  runout_max_ = 0;
  runout_ = analysis::FrontFilter(c_.analysis.runout_window);
  for (const auto& r : res_.series.rows) {
    runout_max_ = std::max(runout_max_, r[5]);
    if (r[5] > 0 || runout_.empty()) runout_.push(r[1], r[5]);  // as sample() does
  }
  res_.runout_max_normalized = (runout_max_ - length_) / length_;
  analysis::TrackerState& t = tracker_.state;
  for (auto [name, v] : tracker_series(t)) *v = a.get<double>(std::string("observer/tracker/") + name);
  // (seven since the fixed plane's pore pressure; five before it)
  const auto sc = a.get<double>("observer/tracker/scalars");
  if (sc.size() != 5 && sc.size() != 7) throw io_error("checkpoint: entry 'observer/tracker/scalars' is malformed");
  for (auto [k, v] : {std::pair{0, &t.pore_sum}, {1, &t.pore_n}, {2, &t.angle_sum}, {3, &t.angle_n},
                      {4, &t.from_velocity_n}, {5, &t.fixed_sum}, {6, &t.fixed_n}})
    *v = std::size_t(k) < sc.size() ? sc[std::size_t(k)] : 0.0;
  res_.metrics = tracker_.metrics(false);
  res_.final_runout_normalized = (res_.final_runout_si - length_) / length_;
}

}  // namespace runout::scenario
