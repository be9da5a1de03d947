#include "jamscale/sim/overdamped_hard.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <sstream>

#include "jamscale/sim/state_io.hpp"

namespace jamscale::sim {

namespace {

// Active-set iterations per solve, beyond which the complementarity problem counts as not
// settling (each iteration moves one contact in or out; a few per event are typical).
constexpr int kMaxLcpIterationsPerContact = 4;
constexpr int kMaxLcpIterationsFloor = 50;
// Round-off levels of the complementarity conditions, relative to the force and velocity scales
// of the solution: well above the 1e-16 of double arithmetic times the condition-number growth
// near jamming, well below any physical force or closing rate.
constexpr double kForceTolerance = 1e-11;
constexpr double kRateTolerance = 1e-10;
// Projection: gaps of the active contacts are driven below this (units of d_s), in at most
// kMaxProjections solves (each reuses or refreshes the factor).
constexpr double kProjectionTolerance = 1e-13;
constexpr int kMaxProjections = 8;
// A singular S Sᵀ (a state of self-stress at the fixed box): the regularization of the factor
// that preconditions conjugate gradients, relative to the diagonal 2/ξ. The Sherman–Morrison
// cancellation costs ~1e-16/β = 1e-6 relative per application, which the iterations remove.
constexpr double kSingularRegularization = 1e-10;
// Conjugate gradients on the force solve: stop when ‖b − A'f‖ ≤ 1e-13 ‖b‖ (a little above the
// round-off of the residual itself); more than kMaxRefinements iterations on a regularized factor
// means the closing rates are incompatible with the network: jammed.
constexpr double kRefinementTolerance = 1e-13;
constexpr int kMaxRefinements = 40;
// β of the regularized restoration factor, relative to the diagonal 2/ξ of S Sᵀ/ξ: small enough
// that a pass still removes all but 1e-9 of a consistent gap error.
constexpr double kProjectionRegularization = 2e-9;

std::string pair_text(std::uint32_t i, std::uint32_t j) {
  return "particles " + std::to_string(i) + " and " + std::to_string(j);
}

}  // namespace

template <int D>
OverdampedHard<D>::OverdampedHard(Particles<D> particles, LeesEdwardsBox<D> box,
                                  const OverdampedHardParams& params)
    : particles_(std::move(particles)),
      box_(box),
      params_(params),
      cutoff_(*std::max_element(particles_.diameter.begin(), particles_.diameter.end())),
      neighbors_(cutoff_, params.skin),
      solver_(make_contact_solver<D>(params.solver)) {
  if (!(params.shear_rate > 0.0)) {
    throw EngineError(EngineError::Kind::kInvalid, "overdamped-hard: shear rate must be > 0");
  }
  if (params.pressure_control && !(params.target_pressure > 0.0)) {
    throw EngineError(EngineError::Kind::kInvalid, "overdamped-hard: target pressure must be > 0");
  }
  d_small_ = *std::min_element(particles_.diameter.begin(), particles_.diameter.end());
  for (auto& r : particles_.position) box_.wrap(r);
  try {
    neighbors_.build(particles_.position, box_);
  } catch (const std::invalid_argument& e) {
    throw EngineError(EngineError::Kind::kInvalid,
                      std::string("overdamped-hard: ") + e.what() + ": too few particles for this box");
  }
}

template <int D>
void OverdampedHard<D>::geometry(Geometry& g) const {
  neighbors_.update(particles_.position, box_);
  g.touching.clear();
  g.r.clear();
  g.gap.clear();
  g.min_gap = std::numeric_limits<double>::infinity();
  const auto& d = particles_.diameter;
  for (const Pair& p : neighbors_.pairs()) {
    const Vec<D> r = box_.minimum_image(particles_.position[p.j] - particles_.position[p.i]);
    const double h = r.norm() - 0.5 * (d[p.i] + d[p.j]);
    if (h < g.min_gap) {
      g.min_gap = h;
      g.worst_i = p.i;
      g.worst_j = p.j;
    }
    if (h < params_.contact_gap) {
      g.touching.push_back(p);
      g.r.push_back(r);
      g.gap.push_back(h);
    }
  }
}

template <int D>
void OverdampedHard<D>::solve_lcp(const Geometry& g, Solution& s) const {
  const std::size_t n = particles_.size();
  const std::size_t nt = g.touching.size();
  const double rate = params_.shear_rate;
  const double omega = box_.volume();
  const bool pc = params_.pressure_control;
  // ξ_Ω = Ω p_t Δγ_p / ε̇: the barostat law of the soft engine, d ln Ω/dt = (ε̇/Δγ_p)(p/p_t − 1).
  const double xi_omega = pc ? omega * params_.target_pressure * params_.pressure_relaxation_strain / rate : 0.0;
  std::vector<Vec<D>> normal(nt);
  std::vector<double> g_aff(nt), a(nt);
  for (std::size_t t = 0; t < nt; ++t) {
    const double len = g.r[t].norm();
    normal[t] = g.r[t] / len;
    g_aff[t] = rate * normal[t][kFlow] * g.r[t][kGradient];
    a[t] = len / D;
  }
  // Warm start: the previous active set, restricted to the touching pairs (both sorted).
  std::vector<char> on(nt, 0);
  {
    std::size_t k = 0;
    for (std::size_t t = 0; t < nt && k < active_.size(); ++t) {
      while (k < active_.size() && active_[k] < g.touching[t]) ++k;
      if (k < active_.size() && active_[k] == g.touching[t]) on[t] = 1;
    }
  }
  std::vector<std::size_t> idx;
  std::vector<SolverContact<D>> contacts;
  std::vector<Pair> pairs;
  Eigen::VectorXd b, y, u, z, f;
  VecArray<D> U(n);
  double edot = 0.0;
  const int max_iter = kMaxLcpIterationsFloor + kMaxLcpIterationsPerContact * int(nt);
  for (int it = 0;; ++it) {
    if (it > max_iter) {
      std::ostringstream m;
      m << "overdamped-hard: the contact forces did not settle after " << max_iter
        << " active-set iterations at strain " << box_.strain() << " (" << nt << " touching pairs)";
      throw EngineError(EngineError::Kind::kUnstable, m.str());
    }
    ++lcp_iterations_;
    idx.clear();
    contacts.clear();
    pairs.clear();
    for (std::size_t t = 0; t < nt; ++t) {
      if (!on[t]) continue;
      idx.push_back(t);
      contacts.push_back({g.touching[t].i, g.touching[t].j, normal[t]});
      pairs.push_back(g.touching[t]);
    }
    const std::size_t na = idx.size();
    const bool same = pairs == pattern_;
    pattern_ = pairs;
    factored_ = pairs;
    ++lcp_solves_;
    double beta = 0.0;
    if (!solver_->factor(contacts, n, params_.drag, same)) {
      // The active contacts carry a state of self-stress at the fixed box (a contact closing
      // onto a rigid cluster; under pressure control possibly one the dilation resolves). The
      // forces are then found with a regularized factor of A = S Sᵀ/ξ as the preconditioner of
      // conjugate gradients on the exact operator: they converge when the closing rates are
      // compatible with the network (a transient: the next iteration of the active set drops a
      // contact) and do not when the flow compresses the self-stressed cluster — jammed.
      factored_.clear();
      beta = kSingularRegularization * 2.0 / params_.drag;
      solver_->factor(contacts, n, params_.drag, true, beta);
      ++regularized_solves_;
    }
    b.resize(Eigen::Index(na));
    for (std::size_t k = 0; k < na; ++k) b[Eigen::Index(k)] = -g_aff[idx[k]];
    u.resize(pc ? Eigen::Index(na) : 0);
    for (std::size_t k = 0; pc && k < na; ++k) u[Eigen::Index(k)] = a[idx[k]];
    // rhs = −g (+ u Ω p_t/ξ_Ω); operator A' = S Sᵀ/ξ (+ u uᵀ/ξ_Ω), applied exactly from the
    // normals; P ≈ A'⁻¹ from the factor (Sherman–Morrison for the rank-one dilation term).
    if (pc) b += (omega * params_.target_pressure / xi_omega) * u;
    if (pc) solver_->solve(u, z);
    const double denom = pc ? xi_omega + u.dot(z) : 1.0;
    auto precondition = [&](const Eigen::VectorXd& r, Eigen::VectorXd& out) {
      solver_->solve(r, out);
      if (pc) out -= z * (u.dot(out) / denom);
    };
    auto apply = [&](const Eigen::VectorXd& x, Eigen::VectorXd& out) {
      std::fill(U.begin(), U.end(), Vec<D>::Zero());
      for (std::size_t k = 0; k < na; ++k) {
        const Vec<D> fn = x[Eigen::Index(k)] * contacts[k].normal;
        U[contacts[k].j] += fn;
        U[contacts[k].i] -= fn;
      }
      out.resize(Eigen::Index(na));
      for (std::size_t k = 0; k < na; ++k) {
        out[Eigen::Index(k)] = contacts[k].normal.dot(U[contacts[k].j] - U[contacts[k].i]) / params_.drag;
      }
      if (pc) out += u * (u.dot(x) / xi_omega);
    };
    precondition(b, f);
    // Preconditioned conjugate gradients from f = P b: with the exact factor one or two
    // iterations polish round-off; with the regularized one they remove the regularization.
    {
      const double bnorm = b.norm();
      Eigen::VectorXd r, zr, pdir, ap;
      apply(f, ap);
      r = b - ap;
      precondition(r, zr);
      pdir = zr;
      double rz = r.dot(zr);
      for (int cg = 0; na > 0 && r.norm() > kRefinementTolerance * bnorm; ++cg) {
        if (cg == kMaxRefinements) {
          if (beta > 0.0) throw_jammed(na, n);
          break;  // exact factor: the solution is as good as the conditioning allows
        }
        apply(pdir, ap);
        const double alpha = rz / pdir.dot(ap);
        f += alpha * pdir;
        r -= alpha * ap;
        precondition(r, zr);
        const double rz_new = r.dot(zr);
        pdir = zr + (rz_new / rz) * pdir;
        rz = rz_new;
        ++refinements_;
      }
    }
    if (pc) edot = (u.dot(f) - omega * params_.target_pressure) / xi_omega;
    // U = Sᵀ f / ξ.
    std::fill(U.begin(), U.end(), Vec<D>::Zero());
    double fmax = 0.0;
    for (std::size_t k = 0; k < na; ++k) {
      const auto& c = contacts[k];
      const Vec<D> fn = (f[Eigen::Index(k)] / params_.drag) * c.normal;
      U[c.j] += fn;
      U[c.i] -= fn;
      fmax = std::max(fmax, std::abs(f[Eigen::Index(k)]));
    }
    // Forces: drop the negative ones (all at the first iteration, then the most negative).
    const double f_tol = kForceTolerance * std::max(fmax, params_.drag * rate * d_small_);
    std::size_t worst = na;
    double fmin = -f_tol;
    for (std::size_t k = 0; k < na; ++k) {
      if (f[Eigen::Index(k)] < fmin) {
        fmin = f[Eigen::Index(k)];
        worst = k;
        if (it == 0) on[idx[k]] = 0;
      }
    }
    if (worst < na) {
      on[idx[worst]] = 0;
      continue;
    }
    // Closing rates of the other touching pairs: join the most negative one.
    double umax = 0.0;
    for (const auto& v : U) umax = std::max(umax, v.norm());
    const double v_tol = kRateTolerance * (rate * d_small_ + umax);
    std::size_t join = nt;
    double hmin = -v_tol;
    s.min_active_gap_rate = std::numeric_limits<double>::infinity();
    for (std::size_t t = 0; t < nt; ++t) {
      const Pair& p = g.touching[t];
      const double hdot = normal[t].dot(U[p.j] - U[p.i]) + g_aff[t] + a[t] * edot;
      s.min_active_gap_rate = std::min(s.min_active_gap_rate, hdot);
      if (on[t] || hdot >= hmin) continue;
      hmin = hdot;
      join = t;
    }
    if (join < nt) {
      on[join] = 1;
      continue;
    }
    // Settled: record the solution.
    s.active = pairs;
    s.force.assign(f.data(), f.data() + na);
    for (double& x : s.force) x = std::max(x, 0.0);  // within f_tol of zero: round-off
    s.branch.clear();
    double virial = 0.0, shear = 0.0;
    for (std::size_t k = 0; k < na; ++k) {
      const Vec<D>& r = g.r[idx[k]];
      s.branch.push_back(r);
      virial += s.force[k] * r.norm();
      shear -= s.force[k] * r[kFlow] * normal[idx[k]][kGradient];
    }
    s.nonaffine = U;
    s.volume_rate = edot;
    s.pressure = virial / (D * omega);
    s.shear_stress = shear / omega;
    s.max_overlap = std::max(0.0, -g.min_gap);
    s.worst_i = g.worst_i;
    s.worst_j = g.worst_j;
    if (nt == 0) s.min_active_gap_rate = 0.0;
    return;
  }
}

template <int D>
void OverdampedHard<D>::throw_jammed(std::size_t contacts, std::size_t n) const {
  std::ostringstream m;
  m << "overdamped-hard: the contact network is singular (a state of self-stress: jammed) at strain "
    << box_.strain() << " with " << contacts << " force-carrying contacts on " << n
    << " particles (d N = " << D * n << "), rcond " << solver_->rcond()
    << (params_.pressure_control ? " (with the box dilation as a degree of freedom)" : "");
  throw EngineError(EngineError::Kind::kJammed, m.str());
}

template <int D>
const typename OverdampedHard<D>::Solution& OverdampedHard<D>::solve_now() const {
  if (!solution_valid_) {
    Geometry g;
    geometry(g);
    solve_lcp(g, solution_);
    active_ = solution_.active;
    solution_valid_ = true;
  }
  return solution_;
}

template <int D>
void OverdampedHard<D>::fail_overlap(double overlap, std::uint32_t i, std::uint32_t j) const {
  std::ostringstream m;
  m << "overdamped-hard: overlap " << overlap << " d_s of " << pair_text(i, j)
    << " exceeds numerics.max_overlap = " << params_.max_overlap << " at strain " << box_.strain()
    << " (lower numerics.step_displacement, or start from a state without overlaps)";
  throw EngineError(EngineError::Kind::kOverlap, m.str());
}

template <int D>
void OverdampedHard<D>::project(const std::vector<Pair>& pairs) {
  const std::size_t np = pairs.size();
  if (np == 0) return;
  const auto& d = particles_.diameter;
  std::vector<SolverContact<D>> contacts(np);
  bool regularized = false;  // the solver holds a regularized factor of `pairs`
  Eigen::VectorXd h = Eigen::VectorXd::Zero(Eigen::Index(np)), lambda;
  for (int pass = 0; pass < kMaxProjections; ++pass) {
    double hmax = 0.0;
    for (std::size_t k = 0; k < np; ++k) {
      const Pair& p = pairs[k];
      const Vec<D> r = box_.minimum_image(particles_.position[p.j] - particles_.position[p.i]);
      const double len = r.norm();
      h[Eigen::Index(k)] = len - 0.5 * (d[p.i] + d[p.j]);
      hmax = std::max(hmax, std::abs(h[Eigen::Index(k)]));
      contacts[k] = {p.i, p.j, r / len};
    }
    max_projection_ = std::max(max_projection_, pass == 0 ? hmax : 0.0);
    if (hmax <= kProjectionTolerance) return;
    if (pass == kMaxProjections - 1) {
      std::ostringstream m;
      m << "overdamped-hard: restoring " << np << " contacts left a gap error of " << hmax
        << " d_s after " << kMaxProjections << " passes at strain " << box_.strain();
      throw EngineError(EngineError::Kind::kUnstable, m.str());
    }
    // The factor of the step serves while the pairs are the same (its normals are one step old:
    // the iteration then converges linearly, by the rotation of a step per pass). Otherwise the
    // pairs are factored afresh with a small regularization: an overlapping pair joined to the
    // active ones can close a state of self-stress, which a gap restoration must survive.
    if (pass > 1 || (pairs != factored_ && !regularized)) {
      ++lcp_solves_;
      solver_->factor(contacts, particles_.size(), params_.drag, pairs == pattern_,
                      kProjectionRegularization / params_.drag);
      pattern_ = pairs;
      factored_.clear();  // a regularized factor never serves the forces
      regularized = true;
    }
    ++projections_;
    // (S Sᵀ/ξ) μ = −h, δR = Sᵀ μ/ξ: the smallest displacement that closes the gaps to first order.
    // Under pressure control the box scale s (log of the lengths) is one more coordinate, with
    // ∂h_c/∂s = |r_c| and weight κ = N (a unit of s moves every particle): a state of self-stress
    // of the fixed box, whose gaps no particle displacement can close, is then restored too.
    const Eigen::VectorXd minus_h = -h;
    solver_->solve(minus_h, lambda);
    if (params_.pressure_control) {
      Eigen::VectorXd c = Eigen::VectorXd::Zero(Eigen::Index(np)), zc;
      for (std::size_t k = 0; k < np; ++k) {
        const Pair& p = pairs[k];
        c[Eigen::Index(k)] = box_.minimum_image(particles_.position[p.j] - particles_.position[p.i]).norm();
      }
      const double w = double(particles_.size()) * params_.drag;  // κ ξ
      solver_->solve(c, zc);
      lambda -= zc * (c.dot(lambda) / (w + c.dot(zc)));
      const double ds = c.dot(lambda) / w;
      const double factor = std::exp(ds);
      box_.scale(factor);
      for (auto& r : particles_.position) r *= factor;
    }
    for (std::size_t k = 0; k < np; ++k) {
      const Vec<D> dr = (lambda[Eigen::Index(k)] / params_.drag) * contacts[k].normal;
      particles_.position[pairs[k].j] += dr;
      particles_.position[pairs[k].i] -= dr;
    }
    for (std::size_t k = 0; k < np; ++k) {
      box_.wrap(particles_.position[pairs[k].i]);
      box_.wrap(particles_.position[pairs[k].j]);
    }
  }
}

template <int D>
void OverdampedHard<D>::step(double max_dt) {
  const Solution& s = solve_now();
  if (s.max_overlap > params_.max_overlap) fail_overlap(s.max_overlap, s.worst_i, s.worst_j);
  const double rate = params_.shear_rate;
  const double omega = box_.volume();
  // Power balance of this instant (constant volume: Ω σ ε̇ = ξ Σ|U|²).
  {
    double diss = 0.0;
    for (const auto& v : s.nonaffine) diss += params_.drag * v.squaredNorm();
    double inj = omega * s.shear_stress * rate;
    if (params_.pressure_control) {
      const double xi_omega = omega * params_.target_pressure * params_.pressure_relaxation_strain / rate;
      diss += xi_omega * s.volume_rate * s.volume_rate + params_.target_pressure * omega * s.volume_rate;
    }
    const double scale = std::max(std::abs(inj), std::abs(diss));
    if (scale > 0) max_power_residual_ = std::max(max_power_residual_, std::abs(inj - diss) / scale);
  }
  // The step: accuracy rule, first closing, target.
  double umax = 0.0;
  for (const auto& v : s.nonaffine) umax = std::max(umax, v.norm());
  double dt = params_.step_displacement * d_small_ / (umax + rate * cutoff_ + std::abs(s.volume_rate) * cutoff_);
  const double dt_accuracy = dt;
  const auto& d = particles_.diameter;
  const double dil = s.volume_rate / D;
  bool closing = false;
  for (const Pair& p : neighbors_.pairs()) {
    const Vec<D> r = box_.minimum_image(particles_.position[p.j] - particles_.position[p.i]);
    const double len = r.norm();
    const double h = len - 0.5 * (d[p.i] + d[p.j]);
    if (h < params_.contact_gap) continue;  // touching: the complementarity problem governs it
    const Vec<D> n = r / len;
    const double hdot = n.dot(s.nonaffine[p.j] - s.nonaffine[p.i]) + rate * n[kFlow] * r[kGradient] + dil * len;
    if (hdot >= 0.0) continue;
    const double t = (h - 0.5 * params_.contact_gap) / -hdot;
    if (t < dt) {
      dt = t;
      closing = true;
    }
  }
  if (dt >= max_dt) {
    dt = max_dt;
    closing = false;
  }
  if (closing) ++closing_steps_;
  (void)dt_accuracy;
  // Forward Euler: affine shear, non-affine motion and dilation.
  const std::vector<Pair> before = active_;
  const double scale = std::exp(dil * dt);
  for (std::size_t i = 0; i < particles_.size(); ++i) {
    Vec<D>& r = particles_.position[i];
    const Vec<D> v = box_.affine_velocity(r, rate) + s.nonaffine[i];
    r = scale * r + dt * v;
  }
  const std::vector<Pair> restore = s.active;
  solution_valid_ = false;
  box_.scale(scale);
  box_.set_strain(box_.strain() + rate * dt);
  for (auto& r : particles_.position) box_.wrap(r);
  time_ += dt;
  ++steps_;
  // Restore the active gaps (and close any overshoot of a landing pair).
  // A projection can push a third pair into overlap: it joins, and the projection is repeated.
  std::vector<Pair> pairs = restore;
  for (int round = 0;; ++round) {
    Geometry g;
    geometry(g);
    std::size_t added = 0;
    for (std::size_t t = 0; t < g.touching.size(); ++t) {
      if (g.gap[t] < -kProjectionTolerance && !std::binary_search(pairs.begin(), pairs.end(), g.touching[t])) {
        pairs.push_back(g.touching[t]);
        ++added;
      }
    }
    std::sort(pairs.begin(), pairs.end());
    if (round > 0 && added == 0) break;
    if (round > kMaxProjections) {
      throw EngineError(EngineError::Kind::kUnstable,
                        "overdamped-hard: restoring the contacts keeps creating overlaps at strain " +
                            std::to_string(box_.strain()));
    }
    project(pairs);
  }
  if (!std::isfinite(box_.strain()) || !std::isfinite(particles_.position[0][0])) {
    throw EngineError(EngineError::Kind::kUnstable, "overdamped-hard: non-finite state at strain " +
                                                        std::to_string(box_.strain()));
  }
  // Events: the active set of the next solve against this one.
  const Solution& next = solve_now();
  std::vector<Pair> diff;
  std::set_difference(before.begin(), before.end(), next.active.begin(), next.active.end(), std::back_inserter(diff));
  contacts_opened_ += diff.size();
  diff.clear();
  std::set_difference(next.active.begin(), next.active.end(), before.begin(), before.end(), std::back_inserter(diff));
  contacts_closed_ += diff.size();
}

template <int D>
void OverdampedHard<D>::advance_to_strain(double target) {
  while (box_.strain() < target) {
    const double remaining = (target - box_.strain()) / params_.shear_rate;
    step(remaining);
    if (target - box_.strain() <= 1e-14 * std::max(1.0, std::abs(target))) {
      box_.set_strain(target);  // land exactly on the target despite round-off in the sum
      solution_valid_ = false;
      break;
    }
  }
}

template <int D>
Snapshot<D> OverdampedHard<D>::snapshot(unsigned fields) const {
  Snapshot<D> out;
  out.strain = box_.strain();
  out.time = time_;
  out.shear_rate = params_.shear_rate;
  out.box = box_;
  out.diameter = particles_.diameter;
  out.drag = params_.drag;
  if (fields & kPositions) out.position = particles_.position;
  if (fields == kPositions) return out;  // no solve: also usable on a jammed state
  const Solution& s = solve_now();
  out.max_overlap = s.max_overlap;
  out.volume_rate = s.volume_rate;
  if (fields & kVelocities) {
    out.nonaffine_velocity = s.nonaffine;
    out.velocity.resize(particles_.size());
    const double dil = s.volume_rate / D;
    for (std::size_t i = 0; i < particles_.size(); ++i) {
      out.velocity[i] = box_.affine_velocity(particles_.position[i], params_.shear_rate) +
                        dil * particles_.position[i] + s.nonaffine[i];
    }
  }
  if (fields & kContacts) {
    const auto& d = particles_.diameter;
    for (std::size_t k = 0; k < s.active.size(); ++k) {
      if (!(s.force[k] > 0.0)) continue;
      const Pair& p = s.active[k];
      const double overlap = 0.5 * (d[p.i] + d[p.j]) - s.branch[k].norm();
      out.contacts.push_back({p.i, p.j, s.branch[k], s.force[k], std::max(0.0, overlap)});
    }
  }
  return out;
}

template <int D>
std::map<std::string, double> OverdampedHard<D>::counters() const {
  return {{"steps", double(steps_)},
          {"closing_steps", double(closing_steps_)},
          {"contacts_closed", double(contacts_closed_)},
          {"contacts_opened", double(contacts_opened_)},
          {"active_set_iterations", double(lcp_iterations_)},
          {"factorizations", double(solver_->factorizations())},
          {"symbolic_analyses", double(solver_->analyses())},
          {"solves", double(solver_->solves())},
          {"refinements", double(refinements_)},
          {"regularized_solves", double(regularized_solves_)},
          {"projections", double(projections_)},
          {"largest_gap_restored", max_projection_},
          {"power_balance_residual_max", max_power_residual_},
          {"neighbor_list_builds", double(neighbors_.builds())},
          {"time", time_}};
}

template <int D>
std::vector<std::string> OverdampedHard<D>::components() const {
  std::vector<std::string> c{"lees-edwards-box", "verlet-list", "hard-contact-solver",
                             solver_->name() == "cholmod" ? "cholmod-contact-factor" : "dense-contact-factor",
                             "event-bounded-euler-integrator", "gap-projection"};
  c.push_back(neighbors_.uses_cells() ? "cell-list" : "all-pairs-list");
  if (params_.pressure_control) c.push_back("implicit-dilation-barostat");
  return c;
}

template <int D>
void OverdampedHard<D>::save_state(std::ostream& out) const {
  StateWriter w(out);
  w.tag("overdamped-hard");
  w.value(D);
  w.vec_array<D>(particles_.position);
  w.vector(particles_.diameter);
  w.vec<D>(box_.lengths());
  w.value(box_.strain());
  w.value(box_.offset_origin());
  w.value(time_);
  w.value(static_cast<std::uint64_t>(active_.size()));
  for (const Pair& p : active_) {
    w.value(p.i);
    w.value(p.j);
  }
  for (std::uint64_t x : {steps_, closing_steps_, projections_, lcp_iterations_, lcp_solves_,
                          contacts_opened_, contacts_closed_, refinements_, regularized_solves_}) {
    w.value(x);
  }
  w.value(max_power_residual_);
  w.value(max_projection_);
}

template <int D>
void OverdampedHard<D>::load_state(std::istream& in) {
  StateReader r(in);
  r.expect_tag("overdamped-hard");
  if (r.value<int>() != D) throw EngineError(EngineError::Kind::kInvalid, "checkpoint dimension");
  r.vec_array<D>(particles_.position);
  std::vector<double> diam;
  r.vector(diam);
  if (diam != particles_.diameter) {
    throw EngineError(EngineError::Kind::kInvalid, "checkpoint: particle diameters differ from the scene");
  }
  const Vec<D> lengths = r.vec<D>();
  const double strain = r.value<double>();
  const double origin = r.value<double>();
  box_ = LeesEdwardsBox<D>(lengths, strain, origin);
  time_ = r.value<double>();
  active_.resize(r.value<std::uint64_t>());
  for (Pair& p : active_) {
    p.i = r.value<std::uint32_t>();
    p.j = r.value<std::uint32_t>();
  }
  for (std::uint64_t* x : {&steps_, &closing_steps_, &projections_, &lcp_iterations_, &lcp_solves_,
                           &contacts_opened_, &contacts_closed_, &refinements_, &regularized_solves_}) {
    *x = r.value<std::uint64_t>();
  }
  max_power_residual_ = r.value<double>();
  max_projection_ = r.value<double>();
  factored_.clear();
  pattern_.clear();
  solution_valid_ = false;
  neighbors_.build(particles_.position, box_);
}

template class OverdampedHard<2>;
template class OverdampedHard<3>;

}  // namespace jamscale::sim
