#include "engines/quasistatic/quasistatic.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <iomanip>
#include <limits>
#include <sstream>
#include <stdexcept>

#include "jamscale/sim/neighbor_list.hpp"
#include "jamscale/sim/pair_loop.hpp"
#include "minimize/fire.hpp"

namespace jamscale::sim {

namespace {

// Below this residual bound (in units of the tolerance) the exact rattler removal is worth its
// cost: the bound over particles with ≥ d+1 contacts (an upper bound of the residual over
// non-rattlers) is cheap; the iterative removal runs only when the bound is near convergence.
constexpr double kExactRattlerCheckBelow = 1e3;
// Relative slack when the geometric pressure schedule lands on the target (round-off of the
// repeated division).
constexpr double kScheduleSlack = 1e-9;

// FIRE's steps in units of √(m/k) (unit masses, forces in units of k): the first one, and the
// largest under FIRE 2.0. The semi-implicit Euler step is stable below 2/ω_max, ω_max² ≈ 2z k/m
// for a particle with z contacts (ω_max ≈ 3 at z = 4–6): 0.4 keeps a margin; 0.7 and above made
// FIRE 2.0 oscillate for 10 to 100 times more iterations (2D, N = 256, p/k = 1e-6).
constexpr double kFireStartStep = 0.1;
constexpr double kFire2MaxStep = 0.4;

// One stage of the schedule: its targets and whether the shear is free.
struct ScheduleStage {
  double pressure_over_stiffness;
  bool shear_free;
  double shear_stress_over_stiffness;  ///< σ_t/k (shear free)
  bool ramp_step;                      ///< a step of the stress ramp or of the strain steps
  double strain_increment = 0.0;       ///< strain-steps: the affine shear applied first
};

// The cell became too small for its neighbour range: the target is out of reach.
struct Unreachable : std::runtime_error {
  using std::runtime_error::runtime_error;
};

// The enthalpy H/k of one stage as a function of the FIRE coordinates y (N + 1 entries: the
// displacements u_i from the reference positions, then q in y[N][0] and, with the shear free,
// s = ℓ Δγ in y[N][1]); see quasistatic.hpp.
template <int D>
class EnthalpyProblem {
 public:
  EnthalpyProblem(const std::vector<double>& diameter, const QuasistaticParams& params)
      : diameter_(diameter),
        params_(params),
        length_scale_(std::sqrt(double(diameter.size())) * mean_diameter(diameter)),
        list_(*std::max_element(diameter.begin(), diameter.end()), params.skin) {}

  // A new stage: the reference configuration, the stage's p/k and whether the shear is free.
  void rebase(const VecArray<D>& position, const LeesEdwardsBox<D>& box, const ScheduleStage& stage) {
    reference_ = position;
    reference_box_ = box;
    reference_pairs_.clear();  // the separations are recomputed for the new reference
    target_ = stage.pressure_over_stiffness;
    shear_free_ = stage.shear_free;
    shear_target_ = stage.shear_stress_over_stiffness;
  }

  std::size_t size() const { return diameter_.size(); }

  // Fills force (−∇H/k) at y and returns the residual in units of the tolerances (≤ 1:
  // converged). Throws Unreachable when the cell cannot hold the neighbour range.
  double evaluate(const VecArray<D>& y, VecArray<D>& force) {
    const std::size_t n = size();
    const double eta = std::expm1(y[n][0] / length_scale_);
    const double scale = 1.0 + eta;
    const double shear = y[n][1] / length_scale_;  // Δγ since the reference (0 unless free)
    // A = I + Δγ x̂ ŷᵀ: the shear of the cell since the reference.
    // A v, built from components (vec.hpp's with_flow()).
    auto sheared = [shear](const Vec<D>& v) {
      return with_flow<D>(v, v[kFlow] + shear * v[kGradient]);
    };
    box_ = reference_box_;
    box_.scale(scale);
    box_.set_strain(reference_box_.strain() + shear);
    current_.resize(n);
    for (std::size_t i = 0; i < n; ++i) {
      current_[i] = scale * sheared(reference_[i] + y[i]);
      box_.wrap(current_[i]);
    }
    try {
      if (list_.update(current_, box_) || reference_pairs_.size() != list_.pairs().size()) {
        // c = X_j − X_i and |c| of every listed pair: fixed while the list and the reference are.
        reference_pairs_.clear();
        for (const Pair& p : list_.pairs()) {
          const Vec<D> c = reference_box_.minimum_image(reference_[p.j] - reference_[p.i]);
          reference_pairs_.push_back({c, c.norm()});
        }
      }
    } catch (const std::invalid_argument& e) {
      std::ostringstream m;
      m << "the cell shrank to " << box_.length(0) << " d_s, too small for the neighbour range "
        << list_.range() << " d_s of its " << n
        << " particles: the target pressure cannot be reached with this many particles";
      throw Unreachable(m.str());
    }
    degree_.assign(n, 0);
    contacts_.clear();
    double virial = 0.0, shear_virial = 0.0, force_sum = 0.0;
    for (std::size_t k = 0; k < list_.pairs().size(); ++k) {
      const Pair& p = list_.pairs()[k];
      const Vec<D>& c = reference_pairs_[k].separation;
      const double cn = reference_pairs_[k].distance;
      const Vec<D> du = y[p.j] - y[p.i];
      const Vec<D> s = c + du;
      const Vec<D> w = reference_box_.minimum_image(s);  // = s unless the image changed
      // A w, and e = A w − c (w − c, plus the shear's part), built from components (vec.hpp's
      // with_flow(): 14 % of this loop waited on the partial stores of `e[kFlow] += …`).
      const Vec<D> aw = sheared(w);
      const Vec<D> t = du + (w - s);
      const Vec<D> e = with_flow<D>(t, t[kFlow] + shear * w[kGradient]);
      const double awn = aw.norm();
      const double contact = 0.5 * (diameter_[p.i] + diameter_[p.j]);
      const double gap = (cn - contact) + (2.0 * c.dot(e) + e.squaredNorm()) / (awn + cn) + eta * awn;
      if (!(gap < 0.0)) {
        if (std::isnan(gap)) return std::numeric_limits<double>::quiet_NaN();
        continue;
      }
      const double f = -gap;  // f/k = δ
      // −∂(U/k)/∂u_j = (1 + η) f Aᵀ n, n = A w/|A w|.
      const Vec<D> gaw = (scale * f / awn) * aw;
      const Vec<D> fu = with_component<kGradient, D>(gaw, gaw[kGradient] + shear * gaw[kFlow]);
      force[p.i] -= fu;
      force[p.j] += fu;
      virial += f * scale * awn;
      shear_virial += f * scale * aw[kFlow] * aw[kGradient] / awn;  // f r_x n_y
      force_sum += f;
      ++degree_[p.i];
      ++degree_[p.j];
      contacts_.push_back({p.i, p.j, scale * aw, params_.stiffness * f, f});
    }
    const double volume = box_.volume();
    pressure_ = virial / (D * volume);  // P/k
    const double shear_stress = -shear_virial / volume;  // σ/k = −σ_xy/k
    force[n] = Vec<D>::Zero();
    force[n][0] = (virial - D * target_ * volume) / length_scale_;
    pressure_error_ = std::abs(pressure_ - target_) / target_;
    if (shear_free_) {
      force[n][1] = volume * (shear_target_ - shear_stress) / length_scale_;
      pressure_error_ = std::max(pressure_error_, std::abs(shear_stress - shear_target_) / target_);
    }
    const double mean_force = contacts_.empty() ? 0.0 : force_sum / double(contacts_.size());
    // The net force on particle i is force[i]/scale (force[i] is the gradient in u).
    auto ratio = [&](std::size_t i) { return mean_force > 0 ? force[i].norm() / scale / mean_force : 0.0; };
    double bound = 0.0;
    for (std::size_t i = 0; i < n; ++i) {
      if (degree_[i] >= D + 1) bound = std::max(bound, ratio(i));
    }
    residual_force_ = bound;
    const double pressure_part = pressure_error_ / params_.pressure_tolerance;
    if (bound > params_.force_tolerance && bound <= kExactRattlerCheckBelow * params_.force_tolerance &&
        pressure_part <= 1.0) {
      const Coordination<D> z = coordination<D>(n, contacts_);
      double exact = 0.0;
      for (std::size_t i = 0; i < n; ++i) {
        if (!z.rattler[i]) exact = std::max(exact, ratio(i));
      }
      residual_force_ = exact;
    }
    const double residual = std::max(residual_force_ / params_.force_tolerance, pressure_part);
    return std::isfinite(residual) ? residual : std::numeric_limits<double>::quiet_NaN();
  }

  // The state of the last evaluation.
  const LeesEdwardsBox<D>& box() const { return box_; }
  const VecArray<D>& positions() const { return current_; }
  const std::vector<Contact<D>>& contacts() const { return contacts_; }
  double residual_force() const { return residual_force_; }
  double pressure_error() const { return pressure_error_; }

 private:
  const std::vector<double>& diameter_;
  const QuasistaticParams& params_;
  double length_scale_;  ///< ℓ = √N ⟨d⟩
  NeighborList<D> list_;
  VecArray<D> reference_;
  LeesEdwardsBox<D> reference_box_;
  struct ReferencePair {
    Vec<D> separation;  ///< c, minimum image in the reference cell
    double distance;    ///< |c|
  };
  std::vector<ReferencePair> reference_pairs_;  ///< per listed pair, in list order
  double target_ = 0.0;  ///< p/k of the stage
  bool shear_free_ = false;
  double shear_target_ = 0.0;  ///< σ_t/k of the stage (shear free)
  // The last evaluation.
  LeesEdwardsBox<D> box_;
  VecArray<D> current_;
  std::vector<int> degree_;
  std::vector<Contact<D>> contacts_;
  double pressure_ = 0.0, pressure_error_ = 0.0, residual_force_ = 0.0;
};

// The stages: schedule_start (or the target, if larger), then divided by schedule_factor while
// above the target, ending exactly on the target; then, under stress-ramp, one stage per step
// of the stress ratio at the target pressure. Under shear-jam and stress-ramp the cell's shear is
// free at every stage: released only at the target, the shear mode (stiffness ∝ G ∝
// (p/k)^{1/2}) takes FIRE hundreds of times longer near the hard limit (2D, N = 64, p/k = 1e-9:
// not converged in 2e6 iterations, against ~1e4 this way).
std::vector<ScheduleStage> pressure_schedule(const QuasistaticParams& p) {
  const double target = p.target_pressure / p.stiffness;
  const double shear_target = p.target_shear_stress / p.stiffness;
  std::vector<ScheduleStage> stages;
  const bool shear = p.protocol == PackingProtocol::kShearJam || p.protocol == PackingProtocol::kStressRamp;
  for (double s = std::max(p.schedule_start, target); s > target * (1 + kScheduleSlack); s /= p.schedule_factor) {
    stages.push_back({s, shear, shear_target, false});
  }
  stages.push_back({target, shear, shear_target, false});
  if (p.protocol == PackingProtocol::kStrainSteps) {
    for (long k = 1; double(k) * p.strain_step <= p.strain_max * (1 + kScheduleSlack); ++k) {
      stages.push_back({target, false, 0.0, true, p.strain_step});
    }
  }
  if (p.protocol == PackingProtocol::kStressRamp) {
    const double mu0 = p.target_shear_stress / p.target_pressure;
    for (long k = 1; mu0 + double(k) * p.stress_ratio_step <= p.stress_ratio_max * (1 + kScheduleSlack); ++k) {
      stages.push_back({target, true, (mu0 + double(k) * p.stress_ratio_step) * target, true});
    }
  }
  return stages;
}

// Contacts present in `a` and not in `b` (both in the neighbour list's sorted pair order);
// with `rattler` (a's), only those of a's backbone.
template <int D>
std::size_t contacts_not_in(const std::vector<Contact<D>>& a, const std::vector<Contact<D>>& b,
                            const std::vector<bool>* rattler = nullptr) {
  std::size_t missing = 0, k = 0;
  for (const auto& c : a) {
    while (k < b.size() && std::pair(b[k].i, b[k].j) < std::pair(c.i, c.j)) ++k;
    const bool counted = !rattler || !((*rattler)[c.i] || (*rattler)[c.j]);
    missing += counted && !(k < b.size() && b[k].i == c.i && b[k].j == c.j);
  }
  return missing;
}

}  // namespace

template <int D>
std::size_t Packing<D>::non_rattlers() const {
  return std::size_t(std::count(coordination.rattler.begin(), coordination.rattler.end(), false));
}

template <int D>
std::size_t Packing<D>::isostatic_contacts() const {
  const std::size_t n = non_rattlers();
  return n == 0 ? 0 : D * (n - 1) + 1 + (shear_jammed ? 1 : 0);
}

template <int D>
Packing<D> make_packing(const Particles<D>& particles, const LeesEdwardsBox<D>& box,
                        const QuasistaticParams& params) {
  if (!(params.target_pressure > 0.0) || !(params.stiffness > 0.0)) {
    throw EngineError(EngineError::Kind::kInvalid, "quasistatic: pressure and stiffness must be > 0");
  }
  const std::size_t n = particles.size();
  Packing<D> out;
  out.diameter = particles.diameter;
  out.shear_jammed = params.protocol == PackingProtocol::kShearJam || params.protocol == PackingProtocol::kStressRamp;
  out.box = box;
  out.position = particles.position;
  for (auto& r : out.position) out.box.wrap(r);
  EnthalpyProblem<D> problem(out.diameter, params);
  FireProblem<D> fire;
  fire.evaluate = [&](const VecArray<D>& y, VecArray<D>& force) { return problem.evaluate(y, force); };
  FireParams fire_params = params.fire2 ? fire2_params(kFireStartStep, kFire2MaxStep) : FireParams{};
  fire_params.max_iterations = int(std::min<std::int64_t>(params.max_iterations, std::numeric_limits<int>::max()));
  for (const ScheduleStage& schedule_stage : pressure_schedule(params)) {
    const double stage = schedule_stage.pressure_over_stiffness;
    if (schedule_stage.strain_increment != 0.0) {
      // An affine step of simple shear: x += Δγ y, the images shifted with it.
      out.box.set_strain(out.box.strain() + schedule_stage.strain_increment);
      for (auto& r : out.position) {
        r[kFlow] += schedule_stage.strain_increment * r[kGradient];
        out.box.wrap(r);
      }
    }
    problem.rebase(out.position, out.box, schedule_stage);
    VecArray<D> y(n + 1, Vec<D>::Zero()), force(n + 1, Vec<D>::Zero());
    PackingStage record{stage, schedule_stage.shear_free, 0, 0.0, 0.0, ""};
    try {
      const FireResult r = fire_minimize<D>(y, fire, 1.0, fire_params);
      record.iterations = r.iterations;
      record.status = std::string(to_string(r.status));
      // The state at the final coordinates (FIRE's last move follows its last evaluation when it
      // runs out of iterations).
      std::fill(force.begin(), force.end(), Vec<D>::Zero());
      problem.evaluate(y, force);
      if (!r.converged()) {
        std::ostringstream m;
        m << "stage p/k = " << stage << ": " << record.status << " after " << r.iterations
          << " FIRE iterations (residual force " << problem.residual_force() << " of the mean contact force, "
          << "tolerance " << params.force_tolerance << "; pressure error " << problem.pressure_error()
          << ", tolerance " << params.pressure_tolerance << ")";
        out.message = m.str();
      }
    } catch (const Unreachable& e) {
      record.status = "unreachable";
      out.message = std::string("stage p/k = ") + std::to_string(stage) + ": " + e.what();
    }
    out.iterations += record.iterations;
    if (record.status == "unreachable") {
      out.stages.push_back(record);
      out.status = record.status;
      break;
    }
    record.residual_force = problem.residual_force();
    record.pressure_error = problem.pressure_error();
    out.stages.push_back(record);
    out.status = record.status;
    if (schedule_stage.ramp_step) {
      const Coordination<D> previous = coordination<D>(n, out.contacts);
      const Coordination<D> z = coordination<D>(n, problem.contacts());
      const Mat<D> sigma = contact_stress<D>(problem.contacts(), problem.box().volume());
      const bool stress_step = schedule_stage.shear_free;
      out.ramp.push_back({stress_step ? schedule_stage.shear_stress_over_stiffness / stage : std::nan(""),
                          -sigma(kFlow, kGradient) / (sigma.trace() / D), problem.box().strain(),
                          z.backbone_contacts, std::size_t(std::count(z.rattler.begin(), z.rattler.end(), false)),
                          contacts_not_in<D>(out.contacts, problem.contacts()),
                          contacts_not_in<D>(problem.contacts(), out.contacts),
                          contacts_not_in<D>(out.contacts, problem.contacts(), &previous.rattler),
                          record.iterations, record.status});
    }
    out.box = problem.box();
    out.position = problem.positions();
    out.contacts = problem.contacts();
    out.residual_force = record.residual_force;
    out.pressure_error = record.pressure_error;
    if (record.status != "converged") break;
  }
  out.coordination = coordination<D>(n, out.contacts);
  const Mat<D> sigma = contact_stress<D>(out.contacts, out.box.volume());
  out.pressure = sigma.trace() / D;
  out.shear_stress = -sigma(kFlow, kGradient);
  out.packing_fraction = sim::packing_fraction<D>(out.diameter, out.box);
  return out;
}

template <int D>
double residual_from_positions(const Packing<D>& p, double skin) {
  const std::size_t n = p.diameter.size();
  NeighborList<D> list(*std::max_element(p.diameter.begin(), p.diameter.end()), skin);
  try {
    list.build(p.position, p.box);
  } catch (const std::invalid_argument&) {
    return std::numeric_limits<double>::quiet_NaN();  // a cell too small for the range (unreachable)
  }
  VecArray<D> force(n, Vec<D>::Zero());
  const HarmonicRepulsion law{1.0};
  accumulate_pair_forces<D>(list.pairs(), p.position, p.diameter, p.box, law, force);
  double sum = 0.0;
  std::size_t count = 0;
  for_each_overlap<D>(list.pairs(), p.position, p.diameter, p.box, [&](const PairOverlap<D>& c) {
    sum += c.overlap;
    ++count;
  });
  if (count == 0) return 0.0;
  double worst = 0.0;
  for (std::size_t i = 0; i < n; ++i) {
    if (!p.coordination.rattler[i]) worst = std::max(worst, force[i].norm());
  }
  return worst / (sum / double(count));
}

JammingFit extrapolate_jamming(const std::vector<double>& pressure_over_stiffness,
                               const std::vector<double>& packing_fraction) {
  JammingFit fit;
  std::vector<std::pair<double, double>> points;
  for (std::size_t k = 0; k < std::min(pressure_over_stiffness.size(), packing_fraction.size()); ++k) {
    if (pressure_over_stiffness[k] > 0.0 && std::isfinite(packing_fraction[k])) {
      points.emplace_back(pressure_over_stiffness[k], packing_fraction[k]);
    }
  }
  std::sort(points.begin(), points.end());
  points.erase(std::unique(points.begin(), points.end(),
                           [](const auto& a, const auto& b) { return a.first == b.first; }),
               points.end());
  if (points.size() < 2) {
    fit.note = "fewer than two stages with distinct p/k > 0 and a finite packing fraction";
    return fit;
  }
  const auto [p1, phi1] = points[0];
  const auto [p2, phi2] = points[1];
  fit.slope = (phi2 - phi1) / (p2 - p1);
  fit.phi_J = phi1 - fit.slope * p1;
  fit.stages = 2;
  if (points.size() >= 3) {
    // The parabola through the three lowest stages at p = 0 (Lagrange): its difference with the
    // line is the error of the leading-order form (the next order's share at the lowest stages).
    const double p[3] = {points[0].first, points[1].first, points[2].first};
    double at_zero = 0.0;
    for (int i = 0; i < 3; ++i) {
      double w = 1.0;
      for (int j = 0; j < 3; ++j) {
        if (j != i) w *= p[j] / (p[j] - p[i]);
      }
      at_zero += w * points[std::size_t(i)].second;
    }
    fit.error = std::abs(at_zero - fit.phi_J);
    fit.stages = 3;
  }
  return fit;
}

template <int D>
JammingPoint jamming_point(const Packing<D>& packing, const QuasistaticParams& params,
                           double jamming_pressure_over_stiffness) {
  const auto start = std::chrono::steady_clock::now();
  JammingPoint out;
  const std::size_t n = packing.diameter.size();
  // A branch row of packing p; `previous` the previous row's packing (null for the first).
  auto row = [](const Packing<D>& p, double pk, const Packing<D>* previous) {
    BranchStage b;
    b.pressure_over_stiffness = pk;
    b.packing_fraction = p.packing_fraction;
    b.contacts = p.backbone_contacts();
    b.non_rattlers = p.non_rattlers();
    b.isostatic_contacts = p.isostatic_contacts();
    b.excess_coordination = b.non_rattlers > 0 ? 2.0 * (double(b.contacts) - double(b.isostatic_contacts)) /
                                                     double(b.non_rattlers)
                                               : std::nan("");
    if (previous) {
      b.opened = contacts_not_in<D>(previous->contacts, p.contacts, &previous->coordination.rattler);
      b.closed = contacts_not_in<D>(p.contacts, previous->contacts, &p.coordination.rattler);
    }
    b.iterations = p.iterations;
    b.status = p.status;
    return b;
  };
  const double target = params.target_pressure / params.stiffness;
  out.branch.push_back(row(packing, target, nullptr));
  out.branch.back().iterations = 0;  // the packing's own iterations are in its summary
  // The stages: target/f, target/f², … while above the jamming pressure, then the jamming
  // pressure exactly (as pressure_schedule ends on the target).
  std::vector<double> stages;
  for (double s = target / params.schedule_factor; s > jamming_pressure_over_stiffness * (1 + kScheduleSlack);
       s /= params.schedule_factor) {
    stages.push_back(s);
  }
  if (jamming_pressure_over_stiffness < target * (1 - kScheduleSlack)) stages.push_back(jamming_pressure_over_stiffness);
  QuasistaticParams stage = params;
  stage.protocol = PackingProtocol::kCompress;
  Packing<D> previous = packing;
  out.status = "converged";
  for (const double pk : stages) {
    // One stage from the previous packing: make_packing with a one-stage schedule is the
    // schedule's own step (rebase on the previous packing, FIRE from rest).
    stage.target_pressure = pk * params.stiffness;
    stage.schedule_start = pk;
    Particles<D> particles;
    particles.resize(n);
    particles.diameter = previous.diameter;
    particles.position = previous.position;
    Packing<D> next = make_packing<D>(particles, previous.box, stage);
    out.branch.push_back(row(next, pk, &previous));
    const BranchStage& b = out.branch.back();
    out.rearrangements += b.closed > 0;
    if (!next.converged()) {
      out.status = next.status;
      out.message = next.message;
      break;
    }
    if (b.non_rattlers == 0 || b.contacts < b.isostatic_contacts) {
      std::ostringstream m;
      m << "stage p/k = " << pk << " converged without a rigid backbone (" << b.contacts << " contacts among "
        << b.non_rattlers << " non-rattlers, " << b.isostatic_contacts << " needed): unjammed at p > 0";
      out.status = "unjammed";
      out.message = m.str();
      break;
    }
    previous = std::move(next);
  }
  if (out.status == "converged") {
    std::vector<double> p, phi;
    for (const auto& b : out.branch) {
      p.push_back(b.pressure_over_stiffness);
      phi.push_back(b.packing_fraction);
    }
    out.fit = extrapolate_jamming(p, phi);
    if (std::isfinite(out.fit.phi_J)) out.delta_phi = out.branch.front().packing_fraction - out.fit.phi_J;
    // The branch is ordered by falling p: the fit's stages are the last `stages` rows.
    out.fit_network_fixed = out.fit.stages >= 2;
    for (std::size_t k = out.branch.size() - out.fit.stages + 1; k < out.branch.size() && out.fit.stages >= 2; ++k) {
      if (out.branch[k].opened + out.branch[k].closed > 0) out.fit_network_fixed = false;
    }
  } else {
    out.fit.note = "the continuation stopped: " + out.message;
  }
  out.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  return out;
}

std::string branch_tsv(const JammingPoint& point) {
  std::ostringstream s;
  s << std::setprecision(17);
  s << "# the packing's branch below its target (the first row), at fixed cell shape: one row per "
       "stage; excess_coordination = 2 (contacts - isostatic_contacts)/non_rattlers of the backbone; "
       "opened: contacts of the previous row's backbone lost, closed: contacts of this row's backbone "
       "the previous row did not have (made while decompressing: a rearrangement)\n";
  s << "stage\tpressure_over_stiffness\tpacking_fraction\tcontacts\tnon_rattlers\tisostatic_contacts\t"
       "excess_coordination\topened\tclosed\titerations\tstatus\n";
  for (std::size_t k = 0; k < point.branch.size(); ++k) {
    const BranchStage& b = point.branch[k];
    s << k << '\t' << b.pressure_over_stiffness << '\t' << b.packing_fraction << '\t' << b.contacts << '\t'
      << b.non_rattlers << '\t' << b.isostatic_contacts << '\t' << b.excess_coordination << '\t' << b.opened
      << '\t' << b.closed << '\t' << b.iterations << '\t' << b.status << '\n';
  }
  return s.str();
}

template <int D>
std::string contacts_tsv(const Packing<D>& packing) {
  std::ostringstream s;
  s << std::setprecision(17);
  s << "# contacts of the packing (i < j; branch r = R_j − R_i, minimum image; force f = k δ > 0 "
       "repulsive; overlap δ = d_ij − |r|; rattler = 1 when i or j is a rattler)\n";
  s << "i\tj\trx\try";
  if (D == 3) s << "\trz";
  s << "\tforce\toverlap\trattler\n";
  for (const auto& c : packing.contacts) {
    s << c.i << '\t' << c.j;
    for (int a = 0; a < D; ++a) s << '\t' << c.branch[a];
    s << '\t' << c.force << '\t' << c.overlap << '\t'
      << int(packing.coordination.rattler[c.i] || packing.coordination.rattler[c.j]) << '\n';
  }
  return s.str();
}

template <int D>
std::string ramp_tsv(const Packing<D>& packing) {
  std::ostringstream s;
  s << std::setprecision(17);
  s << "# the shear steps at the target pressure: one row per step of the target stress ratio "
       "(stress-ramp) or of the cell's strain (strain-steps; target_mu nan); opened and closed count "
       "the contacts lost and made since the previous step (rattlers' included), backbone_opened the "
       "lost ones that were in the previous step's backbone; strain is the cell's Lees–Edwards strain\n";
  s << "step\ttarget_mu\tmu\tstrain\tcontacts\tnon_rattlers\topened\tclosed\tbackbone_opened\titerations\tstatus\n";
  for (std::size_t k = 0; k < packing.ramp.size(); ++k) {
    const RampStep& r = packing.ramp[k];
    s << k + 1 << '\t' << r.target_mu << '\t' << r.mu << '\t' << r.strain << '\t' << r.contacts << '\t'
      << r.non_rattlers << '\t' << r.opened << '\t' << r.closed << '\t' << r.backbone_opened << '\t' << r.iterations << '\t' << r.status << '\n';
  }
  return s.str();
}

template struct Packing<2>;
template struct Packing<3>;
template Packing<2> make_packing<2>(const Particles<2>&, const LeesEdwardsBox<2>&, const QuasistaticParams&);
template Packing<3> make_packing<3>(const Particles<3>&, const LeesEdwardsBox<3>&, const QuasistaticParams&);
template double residual_from_positions<2>(const Packing<2>&, double);
template double residual_from_positions<3>(const Packing<3>&, double);
template std::string ramp_tsv<2>(const Packing<2>&);
template std::string ramp_tsv<3>(const Packing<3>&);
template std::string contacts_tsv<2>(const Packing<2>&);
template std::string contacts_tsv<3>(const Packing<3>&);
template JammingPoint jamming_point<2>(const Packing<2>&, const QuasistaticParams&, double);
template JammingPoint jamming_point<3>(const Packing<3>&, const QuasistaticParams&, double);

}  // namespace jamscale::sim
