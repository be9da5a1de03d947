#include "engines/overdamped_soft/overdamped_soft.hpp"

#include <algorithm>
#include <cmath>
#include <istream>
#include <ostream>
#include <sstream>

#include "jamscale/sim/pair_loop.hpp"
#include "jamscale/sim/state_io.hpp"

namespace jamscale::sim {

namespace {
// The smallest step, in units of ξ/k, before the engine declares the state unstable.
constexpr double kMinStepOverRelaxationTime = 1e-10;
}  // namespace

template <int D>
OverdampedSoft<D>::OverdampedSoft(Particles<D> particles, LeesEdwardsBox<D> box,
                                  const OverdampedSoftParams& params)
    : particles_(std::move(particles)),
      box_(box),
      params_(params),
      law_{params.stiffness},
      barostat_{params.target_pressure, params.pressure_relaxation_strain, params.shear_rate},
      cutoff_(*std::max_element(particles_.diameter.begin(), particles_.diameter.end())),
      neighbors_(cutoff_, params.skin) {
  if (!(params.shear_rate > 0.0)) {
    throw EngineError(EngineError::Kind::kInvalid, "overdamped-soft: shear rate must be > 0");
  }
  // First step: a tenth of the contact relaxation time ξ/k; adapted from there on.
  dt_ = 0.1 * params_.drag / params_.stiffness;
  for (auto& r : particles_.position) box_.wrap(r);
}

template <int D>
void OverdampedSoft<D>::rates(const VecArray<D>& position, const LeesEdwardsBox<D>& box,
                              Rates& out) const {
  const std::size_t n = position.size();
  out.velocity.assign(n, Vec<D>::Zero());
  try {
    neighbors_.update(position, box);
  } catch (const std::invalid_argument& e) {
    throw EngineError(EngineError::Kind::kInvalid,
                      std::string("overdamped-soft: ") + e.what() + ": too few particles for this box");
  }
  pair_evaluations_ += neighbors_.pairs().size();
  // The pair forces go into out.velocity first and are divided by ξ below.
  const PairForceSums sums = accumulate_pair_forces<D>(neighbors_.pairs(), position,
                                                       particles_.diameter, box, law_, out.velocity);
  out.max_overlap = sums.max_overlap;
  out.worst_i = sums.worst_i;
  out.worst_j = sums.worst_j;
  out.pressure = sums.virial / (D * box.volume());
  out.volume_rate = params_.pressure_control ? barostat_.volume_rate(out.pressure) : 0.0;
  const double dilation = out.volume_rate / D;  // d ln L / dt
  const double inv_drag = 1.0 / params_.drag;
  // V_i = F_i/ξ + (ε̇ y_i x̂ + (d ln L/dt) R_i), the drift built from its components in registers,
  // the same operations as box.affine_velocity() + dilation R_i (0 + … kept: it turns −0 into +0).
  // Through affine_velocity()'s vector, stored in halves and loaded whole, every particle waited
  // on a failed store forwarding: 23 % of rates() in a 2D N = 256 run (perf annotate).
  static_assert(kFlow == 0 && kGradient == 1);
  const double rate = params_.shear_rate;
  for (std::size_t i = 0; i < n; ++i) {
    const Vec<D>& r = position[i];
    Vec<D> drift;
    if constexpr (D == 2) {
      drift = Vec<2>(rate * r[1] + dilation * r[0], 0.0 + dilation * r[1]);
    } else {
      drift = Vec<3>(rate * r[1] + dilation * r[0], 0.0 + dilation * r[1], 0.0 + dilation * r[2]);
    }
    out.velocity[i] = out.velocity[i] * inv_drag + drift;
  }
}

template <int D>
bool OverdampedSoft<D>::try_step(double dt) {
  const std::size_t n = particles_.size();
  rates(particles_.position, box_, k1_);
  if (initial_max_overlap_ < 0.0) initial_max_overlap_ = k1_.max_overlap;
  if (!overlap_limit_armed_ && k1_.max_overlap <= params_.max_overlap) {
    overlap_limit_armed_ = true;
    armed_at_strain_ = box_.strain();
  }
  if (overlap_limit_armed_ && k1_.max_overlap > params_.max_overlap) {
    std::ostringstream msg;
    msg << "overdamped-soft: overlap " << k1_.max_overlap << " d_s of particles " << k1_.worst_i
        << " and " << k1_.worst_j << " exceeds numerics.max_overlap = " << params_.max_overlap
        << " at strain " << box_.strain() << " (too dense or too stiff a drive for soft particles)";
    throw EngineError(EngineError::Kind::kOverlap, msg.str());
  }
  LeesEdwardsBox<D> box1 = box_;
  box1.scale(std::exp(dt * k1_.volume_rate / D));
  box1.set_strain(box_.strain() + params_.shear_rate * dt);
  predicted_.resize(n);
  for (std::size_t i = 0; i < n; ++i) predicted_[i] = particles_.position[i] + dt * k1_.velocity[i];
  rates(predicted_, box1, k2_);
  double err2 = 0.0;
  for (std::size_t i = 0; i < n; ++i) {
    err2 = std::max(err2, (k2_.velocity[i] - k1_.velocity[i]).squaredNorm());
  }
  const double err = 0.5 * dt * std::sqrt(err2);
  if (!std::isfinite(err)) {
    throw EngineError(EngineError::Kind::kUnstable,
                      "overdamped-soft: non-finite state at strain " + std::to_string(box_.strain()));
  }
  const double tol = params_.tolerance;
  const double factor = err > 0.0 ? std::clamp(0.9 * std::sqrt(tol / err), 0.2, 2.0) : 2.0;
  if (err > tol) {
    ++rejected_;
    dt_ = dt * factor;
    if (dt_ < kMinStepOverRelaxationTime * params_.drag / params_.stiffness) {
      throw EngineError(EngineError::Kind::kUnstable,
                        "overdamped-soft: step fell below 1e-10 xi/k at strain " +
                            std::to_string(box_.strain()) + " (local error " + std::to_string(err) +
                            " > tolerance " + std::to_string(tol) + ")");
    }
    return false;
  }
  // Accept: Heun update of positions, volume and strain.
  const double vol_rate = 0.5 * (k1_.volume_rate + k2_.volume_rate);
  const double new_strain = box_.strain() + params_.shear_rate * dt;
  const double scale = std::exp(dt * vol_rate / D);
  box_.scale(scale);
  box_.set_strain(new_strain);
  for (std::size_t i = 0; i < n; ++i) {
    particles_.position[i] += 0.5 * dt * (k1_.velocity[i] + k2_.velocity[i]);
    box_.wrap(particles_.position[i]);
  }
  time_ += dt;
  ++steps_;
  max_local_error_ = std::max(max_local_error_, err);
  sum_local_error_ += err;
  dt_ = dt * factor;
  return true;
}

template <int D>
void OverdampedSoft<D>::advance_to_strain(double target) {
  while (box_.strain() < target) {
    const double remaining = (target - box_.strain()) / params_.shear_rate;
    const double proposal = dt_;
    const bool last = proposal >= remaining;
    const bool accepted = try_step(last ? remaining : proposal);
    if (accepted && last) {
      box_.set_strain(target);  // land exactly on the target despite round-off in the sum
      dt_ = std::max(dt_, proposal);  // a truncated last step must not shrink the next proposal
      break;
    }
  }
}

template <int D>
Snapshot<D> OverdampedSoft<D>::snapshot(unsigned fields) const {
  Snapshot<D> s;
  s.strain = box_.strain();
  s.time = time_;
  s.shear_rate = params_.shear_rate;
  s.box = box_;
  s.diameter = particles_.diameter;
  s.drag = params_.drag;
  Rates r;
  rates(particles_.position, box_, r);
  s.max_overlap = r.max_overlap;
  s.volume_rate = r.volume_rate;
  if (fields & kPositions) s.position = particles_.position;
  if (fields & kVelocities) {
    s.velocity = r.velocity;
    s.nonaffine_velocity.resize(particles_.size());
    const double dilation = r.volume_rate / D;
    for (std::size_t i = 0; i < particles_.size(); ++i) {
      s.nonaffine_velocity[i] = r.velocity[i] -
                                box_.affine_velocity(particles_.position[i], params_.shear_rate) -
                                dilation * particles_.position[i];
    }
  }
  if (fields & kContacts) {
    for_each_overlap<D>(neighbors_.pairs(), particles_.position, particles_.diameter, box_,
                        [&](const PairOverlap<D>& c) {
                          s.contacts.push_back(
                              {c.i, c.j, c.branch, law_.force(c.overlap), c.overlap});
                        });
  }
  return s;
}

template <int D>
std::map<std::string, double> OverdampedSoft<D>::counters() const {
  return {{"steps", double(steps_)},
          {"pair_evaluations", double(pair_evaluations_)},
          {"rejected_steps", double(rejected_)},
          {"neighbor_list_builds", double(neighbors_.builds())},
          {"local_error_max", max_local_error_},
          {"local_error_sum", sum_local_error_},
          {"local_error_tolerance", params_.tolerance},
          {"time", time_},
          {"initial_max_overlap", initial_max_overlap_},
          {"overlap_limit_armed_at_strain", armed_at_strain_}};
}

template <int D>
std::vector<std::string> OverdampedSoft<D>::components() const {
  std::vector<std::string> c{"lees-edwards-box", "harmonic-repulsion", "verlet-list",
                             "heun-euler-adaptive-integrator"};
  c.push_back(neighbors_.uses_cells() ? "cell-list" : "all-pairs-list");
  if (params_.pressure_control) c.push_back("isotropic-barostat");
  return c;
}

template <int D>
void OverdampedSoft<D>::save_state(std::ostream& out) const {
  StateWriter w(out);
  write_configuration<D>(w, "overdamped-soft", particles_.position, particles_.diameter, box_);
  w.value(time_);
  w.value(dt_);
  w.value(steps_);
  w.value(rejected_);
  w.value(max_local_error_);
  w.value(sum_local_error_);
  w.value(overlap_limit_armed_);
  w.value(armed_at_strain_);
  w.value(initial_max_overlap_);
}

template <int D>
void OverdampedSoft<D>::load_state(std::istream& in) {
  StateReader r(in);
  try {
    read_configuration<D>(r, "overdamped-soft", particles_.position, particles_.diameter, box_);
  } catch (const std::runtime_error& e) {
    throw EngineError(EngineError::Kind::kInvalid, e.what());
  }
  time_ = r.value<double>();
  dt_ = r.value<double>();
  steps_ = r.value<std::uint64_t>();
  rejected_ = r.value<std::uint64_t>();
  max_local_error_ = r.value<double>();
  sum_local_error_ = r.value<double>();
  overlap_limit_armed_ = r.value<bool>();
  armed_at_strain_ = r.value<double>();
  initial_max_overlap_ = r.value<double>();
  neighbors_.build(particles_.position, box_);
}

template class OverdampedSoft<2>;
template class OverdampedSoft<3>;

}  // namespace jamscale::sim
