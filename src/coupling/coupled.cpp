#include "coupling/coupled.hpp"

#include <algorithm>
#include <cmath>
#include <exception>
#include <string>

#include "core/error.hpp"

namespace runout::coupling {

int substeps(double dt_lbm_si, double dt_dem_max_si) {
  return std::max(1, int(std::ceil(dt_lbm_si / dt_dem_max_si * (1.0 - 1e-12))));
}

Coupled::Coupled(lbm::Fluid& fluid, const dem::Model& model, dem::State& state, const Params& params,
                 dem::Stepper* stepper)
    : fluid_(fluid), model_(model), state_(state), stepper_(stepper ? stepper : &host_stepper_), p_(params) {
  const double ratio = p_.units.dt / model.dt_si;
  substeps_ = int(std::lround(ratio));
  if (substeps_ < 1 || std::abs(ratio - substeps_) > 1e-9 * ratio)
    throw std::invalid_argument("coupling: the DEM step " + fmt(model.dt_si) + " s must divide the LBM step " +
                                fmt(p_.units.dt) + " s");
  discs_.resize(dem::size(state));
  state_.external = true;  // the DEM adds fx_ext, fy_ext, torque_ext from now on
  place_discs();
  // the mass with the grains in place is the mass to keep
  if (p_.hold_mass_every > 0) fluid_.hold_mass(p_.hold_mass_every);
}

void Coupled::step(long n) {
  // the grains' state whole again when the steps end, or stop (the stepper may leave what
  // only it needs behind while they go)
  struct Sync {
    dem::Stepper* stepper;
    dem::State& state;
    ~Sync() noexcept(false) {
      if (std::uncaught_exceptions() == 0) {
        stepper->sync(state);
        return;
      }
      try {
        stepper->sync(state);
      } catch (...) {  // (the error under way is the one to report)
      }
    }
  } sync{stepper_, state_};
  const double dx = p_.units.dx;
  for (long s = 0; s < n; ++s) {
    // 1. fluid step; the forces on the discs come out of its boundary pass
    fluid_.step(1);
    Timed t(coupling_seconds_);
    // 2. hydrodynamic force and torque, averaged over this and the previous step, held
    //    constant over
    // 3. the DEM substeps (with everything on one device: there, the largest displacement
    //    alone read back, the grains' record kept there)
    double move2 = 0;
    if (link_) {
      link_->hand_over(p_.units.force_scale(), p_.units.force_scale() * p_.units.dx);
      {
        Timed d(dem_seconds_);
        move2 = link_->step_grains(model_, state_, substeps_);
      }
      link_->record(int(recorded_ % kHistory), kHistory, buoyancy());
      note_recorded();
    } else {
      take_forces();
      x0_ = state_.x;
      y0_ = state_.y;
      {
        Timed d(dem_seconds_);
        stepper_->step_light(model_, state_, substeps_);
      }
      for (std::size_t i = 0; i < x0_.size(); ++i) {
        const double ddx = state_.x[i] - x0_[i], ddy = state_.y[i] - y0_[i];
        move2 = std::max(move2, ddx * ddx + ddy * ddy);
      }
      record();
    }
    max_move_ = std::sqrt(move2) / dx;
    if (max_move_ > 0.5) {
      if (link_) {  // what the report reads, from the device
        stepper_->sync(state_);
        link_->positions_before(x0_, y0_);
        ring_ = link_->ring();
      }
      const std::vector<double>&x0 = x0_, &y0 = y0_;
      std::size_t worst = 0;
      double w2 = -1;
      for (std::size_t i = 0; i < x0.size(); ++i) {
        const double ddx = state_.x[i] - x0[i], ddy = state_.y[i] - y0[i];
        if (ddx * ddx + ddy * ddy > w2) {
          w2 = ddx * ddx + ddy * ddy;
          worst = i;
        }
      }
      report(worst, max_move_);
      throw unstable_error("coupling: grain " + std::to_string(worst) + " moved " +
                           fmt(std::round(max_move_ * 1000) / 1000) + " lattice cells in one LBM step (step " +
                           std::to_string(steps_) + "); the moving-boundary scheme needs < 0.5");
    }
    // 4. solid map at the new positions
    if (link_) link_->place_discs(disc_scale());
    else place_discs();
    ++steps_;
  }
}

Timing Coupled::timing() const {
  Timing t = fluid_.timing();
  t.push_back({"dem", dem_seconds_, "grains: the DEM substeps (contacts, walls, integration)"});
  t.push_back({"coupling", coupling_seconds_ - dem_seconds_ - fluid_solid_seconds(),
               "coupling: forces to the grains, the displacement check, the grains' recent history"});
  return t;
}

double Coupled::fluid_solid_seconds() const {
  for (const auto& p : fluid_.timing())
    if (p.name == "solid_map") return p.seconds;
  return 0;
}

double Coupled::buoyancy() const {
  return model_.fluid_density_si > 0 ? 1.0 - model_.fluid_density_si / model_.material.density_si : 1.0;
}

void Coupled::note_recorded() {
  if (ring_step_.size() != std::size_t(kHistory)) ring_step_.assign(kHistory, -1);
  ring_step_[std::size_t(recorded_ % kHistory)] = steps_;
  ++recorded_;
}

void Coupled::record() {
  const std::size_t n = dem::size(state_);
  constexpr std::size_t W = 10;
  if (ring_.size() != std::size_t(kHistory) * W * n) {
    ring_.assign(std::size_t(kHistory) * W * n, 0.0);
    ring_step_.assign(kHistory, -1);
    recorded_ = 0;
  }
  const std::size_t slot = std::size_t(recorded_ % kHistory);
  const double buoy = buoyancy();
  double* r = ring_.data() + slot * W * n;
  for (std::size_t i = 0; i < n; ++i, r += W) {
    const double wx = state_.mass[i] * model_.gx_si * buoy, wy = state_.mass[i] * model_.gy_si * buoy;
    r[0] = state_.x[i];
    r[1] = state_.y[i];
    r[2] = state_.vx[i];
    r[3] = state_.vy[i];
    r[4] = state_.fx_ext[i];
    r[5] = state_.fy_ext[i];
    // the total of the last substep less what is not contact
    r[6] = state_.fx[i] - wx - state_.fx_ext[i];
    r[7] = state_.fy[i] - wy - state_.fy_ext[i];
    r[8] = wx;
    r[9] = wy;
  }
  note_recorded();
}

void Coupled::report(std::size_t grain, double cells) {
  const std::size_t n = dem::size(state_);
  constexpr std::size_t W = 10;
  Instability& in = instability_;
  in = Instability{};
  in.grain = int(grain);
  in.step = steps_;
  in.cells = cells;
  in.x = state_.x[grain];
  in.y = state_.y[grain];
  in.radius = state_.radius[grain];
  double r_max = 0;
  for (double r : state_.radius) r_max = std::max(r_max, r);
  std::vector<int> who{int(grain)};
  for (std::size_t j = 0; j < n; ++j) {
    const double gap = std::hypot(state_.x[j] - in.x, state_.y[j] - in.y) - state_.radius[j] - in.radius;
    if (j != grain && gap < 2 * r_max) {
      in.neighbours.push_back(int(j));
      who.push_back(int(j));
    }
  }
  const long kept = std::min<long>(recorded_, kHistory);
  for (const int g : who)
    for (long k = recorded_ - kept; k < recorded_; ++k) {
      const std::size_t slot = std::size_t(k % kHistory);
      const double* r = ring_.data() + (slot * n + std::size_t(g)) * W;
      in.history.push_back({ring_step_[slot], g, r[0], r[1], r[2], r[3], r[4], r[5], r[6], r[7], r[8], r[9]});
    }
}

DiscScale Coupled::disc_scale() const {
  return {p_.origin_x_si, p_.origin_y_si, p_.units.dx, p_.hydro_radius, p_.units.velocity_scale(), p_.units.dt};
}

void Coupled::place_discs() {
  const DiscScale k = disc_scale();
  for (std::size_t i = 0; i < discs_.size(); ++i) {
    lbm::Disc& d = discs_[i];
    d.x = x_to_lattice(state_.x[i]);
    d.y = y_to_lattice(state_.y[i]);
    d.r = k.hydro_radius * state_.radius[i] / k.dx;
    d.ux = state_.vx[i] / k.velocity;
    d.uy = state_.vy[i] / k.velocity;
    d.omega = state_.omega[i] * k.dt;
  }
  fluid_.set_discs(discs_);
}

void Coupled::save(Archive& a, const std::string& pre) const {
  a.put_int(pre + "steps", steps_);
  a.put(pre + "max_move", max_move_);
  const std::vector<lbm::DiscForce> held = link_ ? link_->previous() : prev_;
  std::vector<double> prev;
  prev.reserve(3 * held.size());
  for (const auto& f : held) prev.insert(prev.end(), {f.fx, f.fy, f.torque});
  a.put(pre + "previous_forces", prev);
}

void Coupled::load(const Archive& a, const std::string& pre) {
  steps_ = long(a.get_int(pre + "steps"));
  max_move_ = a.get_double(pre + "max_move");
  const auto prev = a.get<double>(pre + "previous_forces");
  if (prev.size() % 3 || (!prev.empty() && prev.size() != 3 * discs_.size()))
    throw io_error("checkpoint: entry '" + pre + "previous_forces' does not fit the grains");
  prev_.resize(prev.size() / 3);
  for (std::size_t i = 0; i < prev_.size(); ++i) prev_[i] = {prev[3 * i], prev[3 * i + 1], prev[3 * i + 2]};
  if (link_) link_->set_previous(prev_);
}

void Coupled::take_forces() {
  const auto& f = fluid_.disc_forces();
  const double fs = p_.units.force_scale(), ts = fs * p_.units.dx;
  if (prev_.size() != f.size()) prev_ = f;
  for (std::size_t i = 0; i < f.size(); ++i) {
    state_.fx_ext[i] = 0.5 * (f[i].fx + prev_[i].fx) * fs;
    state_.fy_ext[i] = 0.5 * (f[i].fy + prev_[i].fy) * fs;
    state_.torque_ext[i] = 0.5 * (f[i].torque + prev_[i].torque) * ts;
  }
  prev_ = f;
}

}  // namespace runout::coupling
