#include "hard_contacts/active_set_lcp.hpp"

#include <algorithm>
#include <cassert>
#include <cmath>
#include <limits>
#include <sstream>
#include <utility>

#include "hard_contacts/conjugate_gradients.hpp"
#include "jamscale/sim/engine.hpp"

namespace jamscale::sim {

namespace {

// Active-set iterations per solve, beyond which the complementarity problem counts as not
// settling (each iteration moves one contact in or out; a few per event are typical).
constexpr int kMaxLcpIterationsPerContact = 10;
constexpr int kMaxLcpIterationsFloor = 50;
// Round-off levels of the complementarity conditions, relative to the force and velocity scales
// of the solution: well above the 1e-16 of double arithmetic times the condition-number growth
// near jamming, well below any physical force or closing rate.
constexpr double kForceTolerance = 1e-11;
constexpr double kRateTolerance = 1e-10;
// A singular S W Sᵀ (a state of self-stress at the fixed box): the regularization of the factor
// that preconditions conjugate gradients, relative to the diagonal 2/ξ. The Sherman–Morrison
// cancellation costs ~1e-16/β = 1e-6 relative per application, which the iterations remove.
constexpr double kSingularRegularization = 1e-10;
// The polish of a settled set solved with an exact factor stops at ‖b − A'f‖ ≤ 1e-10 ‖b‖: the
// closing rates of the loaded contacts at 1e-10 of the affine ones (kRateTolerance, the
// round-off the complementarity checks accept), and at the power criterion of CG. A fresh
// factor's P b is there already in most steps, and the polish moves it far below the 1e-9 to
// which the dense and sparse solvers are held to agree.
constexpr double kPolishTolerance = 1e-10;
// A regularized set leaves ḣ = −β f on its contacts: small when the closing rates are compatible
// with the network; of the order of the rates themselves when they are not (the forces then grow
// as 1/β): jammed. 1e-3 of the affine closing rate separates the two by decades (compatible:
// β f ≲ 2e-10 ξ⁻¹ f, with f ≲ 1e4 ξ g even at 𝓛 = 1e4).
constexpr double kJamRateFraction = 1e-3;
// A violation of the unpolished forces P b that counts as clear, relative to the force and rate
// scales of the tolerances above: the active set pivots on it without polishing first. P b is
// wrong by about 1e-16/rcond relative, so 1e-6 leaves a margin of 1e3 down to rcond = 1e-7;
// below, a pivot taken on round-off costs an iteration, and after nt iterations every pivot is
// taken on polished forces. With this margin the pivots are those taken on polished forces.
constexpr double kClearViolation = 1e-6;

}  // namespace

template <int D>
void ActiveSetLcp<D>::solve(const LcpInput<D>& in, const LcpSettings& settings, LcpSolution<D>& out) {
  in_ = &in;
  set_ = &settings;
  nt_ = in.touching.size();
  assert(in.normal.size() == nt_ && in.imposed_rate.size() == nt_ && in.dilation_column.size() == nt_);
  restored_ = cache_.begin_force_solve();  // the restoration's factor is here
  exact_cg_failed_ = false;
  edot_ = 0.0;
  work_.resize(in.particles);  // apply_contact_operator clears it
  idx_.clear();
  warm_start();
  const int nt = int(nt_);
  const int max_iter = kMaxLcpIterationsFloor + kMaxLcpIterationsPerContact * nt;
  for (int it = 0;; ++it) {
    if (it > max_iter && it > 2 * nt + 50) {
      // Cycling among sets that carry states of self-stress, even with the regularized operator:
      // the network cannot take the flow at contact.
      throw_jammed(std::size_t(std::count(on_.begin(), on_.end(), 1)));
    }
    if (it > max_iter) {
      std::ostringstream m;
      m << settings.engine << ": the contact forces did not settle after " << max_iter
        << " active-set iterations at strain " << settings.strain << " (" << nt_ << " touching pairs)";
      throw EngineError(EngineError::Kind::kUnstable, m.str());
    }
    ++counters_.active_set_iterations;
    gather_set();
    ++counters_.active_set_solves;
    // After 2 nt + 50 iterations the active set is cycling among sets that carry states of
    // self-stress: from there the operator itself is regularized, A + β I, positive definite, for
    // which the least-index rule terminates. The regularization leaves ḣ = −β f on the loaded
    // contacts; the power balance counter shows what that costs.
    regularize_lcp_ = it > 2 * nt + 50;
    solve_set(it, regularize_lcp_);
    assert(f_.size() == Eigen::Index(idx_.size()));
    const Pivot pv = check_and_polish(it > nt, regularize_lcp_);
    if (pv.retry) continue;
    if (it > nt && pv.drop < nt_ && pv.join < nt_) {  // least index: the lower of the two
      (pv.drop < pv.join ? on_[pv.drop] : on_[pv.join]) ^= 1;
      continue;
    }
    if (pv.drop < nt_) {
      on_[pv.drop] = 0;
      continue;
    }
    if (pv.join < nt_) {
      on_[pv.join] = 1;
      continue;
    }
    const std::size_t na = idx_.size();
    if (inconsistent_) throw_jammed(na);
    if (regularize_lcp_) {
      double gmax = settings.rate_floor;
      for (std::size_t k = 0; k < na; ++k) gmax = std::max(gmax, std::abs(in.imposed_rate[idx_[k]]));
      if (beta_ * fmax_ > kJamRateFraction * gmax) throw_jammed(na);
    }
    record(out);
    return;
  }
}

template <int D>
void ActiveSetLcp<D>::warm_start() {
  // The warm start restricted to the touching pairs (both sorted: a merge).
  const auto& active = in_->warm_start;
  assert(std::is_sorted(active.begin(), active.end()));
  assert(std::is_sorted(in_->touching.begin(), in_->touching.end()));
  on_.assign(nt_, 0);
  std::size_t k = 0;
  for (std::size_t t = 0; t < nt_ && k < active.size(); ++t) {
    while (k < active.size() && active[k] < in_->touching[t]) ++k;
    if (k < active.size() && active[k] == in_->touching[t]) on_[t] = 1;
  }
}

template <int D>
void ActiveSetLcp<D>::gather_set() {
  idx_prev_.swap(idx_);
  f_prev_.swap(f_);
  idx_.clear();
  contacts_.clear();
  pairs_.clear();
  for (std::size_t t = 0; t < nt_; ++t) {
    if (!on_[t]) continue;
    idx_.push_back(t);
    contacts_.push_back({in_->touching[t].i, in_->touching[t].j, in_->normal[t]});
    pairs_.push_back(in_->touching[t]);
  }
}

template <int D>
void ActiveSetLcp<D>::apply(const Eigen::VectorXd& x, Eigen::VectorXd& out) {
  // A' = S W Sᵀ (+ u uᵀ/ξ_Ω) (+ βI after cycling), exactly from the normals.
  apply_contact_operator<D>(contacts_, set_->drag, cache_.solver().weights(), work_, x, out);
  if (set_->dilation.on) out += u_ * (u_.dot(x) / set_->dilation.drag);
  if (regularize_lcp_) out += beta_ * x;
}

template <int D>
void ActiveSetLcp<D>::precondition(const Eigen::VectorXd& r, Eigen::VectorXd& out) {
  // P ≈ A'⁻¹ from the factor (Sherman–Morrison for the rank-one dilation term).
  cache_.solver().solve(r, out);
  if (set_->dilation.on) out -= z_ * (u_.dot(out) / denom_);
}

template <int D>
void ActiveSetLcp<D>::precondition_rhs() {
  if (set_->dilation.on) {  // precondition(b, f), with the Sherman–Morrison vector z in the same pass
    cache_.solver().solve2(u_, b_, z_, f_);
    denom_ = set_->dilation.drag + u_.dot(z_);
    f_ -= z_ * (u_.dot(f_) / denom_);
  } else {
    precondition(b_, f_);
  }
}

template <int D>
bool ActiveSetLcp<D>::start_from_previous_set() {
  // CG on a stale factor starts from the previous set's forces (the set differs by a contact:
  // most forces barely change), the joining contact at zero, instead of from P b; under pressure
  // control z = P u is still needed, alone. Only where stale factors serve between events (the
  // other policies keep their trajectories), and not for a solve's first set.
  if (!cache_.reuse_between_events() || idx_prev_.empty() || f_prev_.size() != Eigen::Index(idx_prev_.size())) {
    return false;
  }
  const std::size_t na = idx_.size();
  f_.setZero(Eigen::Index(na));
  for (std::size_t k = 0, q = 0; k < na && q < idx_prev_.size(); ++k) {  // both ascending: a merge
    while (q < idx_prev_.size() && idx_prev_[q] < idx_[k]) ++q;
    if (q < idx_prev_.size() && idx_prev_[q] == idx_[k]) f_[Eigen::Index(k)] = f_prev_[Eigen::Index(q)];
  }
  if (set_->dilation.on) {
    cache_.solver().solve(u_, z_);
    denom_ = set_->dilation.drag + u_.dot(z_);
  }
  return true;
}

template <int D>
void ActiveSetLcp<D>::factor_fresh(int iteration, bool regularize_lcp) {
  const std::size_t n = in_->particles;
  bool ok = true;
  if (regularize_lcp) {
    ok = false;
    if (iteration == 2 * int(nt_) + 51) ++counters_.regularized_active_sets;
  } else if (cache_.state() == FactorState::kFresh) {
    ok = cache_.move_to(contacts_, pairs_);
  } else {
    ok = cache_.factor_exact(contacts_, pairs_, n, set_->drag, FactorState::kFresh);
  }
  if (ok) return;
  // Regularized (after cycling), or the active contacts carry a state of self-stress at the
  // fixed box (a contact closing onto a rigid cluster; under pressure control possibly one the
  // dilation resolves). The forces are then found with a regularized factor of S W Sᵀ as the
  // preconditioner of conjugate gradients on the exact operator (or on the regularized one,
  // after cycling): they converge when the closing rates are compatible with the network (a
  // transient: the next iteration of the active set drops a contact) and do not when the flow
  // compresses the self-stressed cluster — jammed.
  beta_ = kSingularRegularization * 2.0 / set_->drag;
  cache_.factor_regularized(contacts_, n, set_->drag, beta_);
  if (!regularize_lcp) ++counters_.regularized_solves;
}

template <int D>
void ActiveSetLcp<D>::solve_set(int iteration, bool regularize_lcp) {
  const std::size_t na = idx_.size();
  const bool pc = set_->dilation.on;
  beta_ = 0.0;
  inconsistent_ = false;
  b_.resize(Eigen::Index(na));
  for (std::size_t k = 0; k < na; ++k) b_[Eigen::Index(k)] = -in_->imposed_rate[idx_[k]];
  u_.resize(pc ? Eigen::Index(na) : 0);
  for (std::size_t k = 0; pc && k < na; ++k) u_[Eigen::Index(k)] = in_->dilation_column[idx_[k]];
  // rhs = −g (+ u Ω p_t/ξ_Ω).
  if (pc) b_ += (set_->dilation.drive / set_->dilation.drag) * u_;
  denom_ = 1.0;
  // The factor: within a solve, the first set is factored afresh from this instant's normals and
  // every later set is reached from it by row deletions and additions (an iteration moves one
  // contact). The factor the gap restoration left (of this configuration to within its
  // tolerance) preconditions CG on the exact operator instead, moved to this set the same way; so
  // does, where the policy reuses factors, the factor of an earlier instant. When CG then needs
  // more than kStaleIterations iterations the set is factored afresh. With a fresh exact factor,
  // f = P b is exact but for round-off: the pivots are chosen on it and CG polishes it once the
  // set looks settled (check_and_polish), which saves its solves on every intermediate set.
  const bool reuse = (cache_.reuse_between_events() || restored_) && !regularize_lcp &&
                     cache_.state() == FactorState::kStale;
  polished_ = true;
  Attempt attempt = std::exchange(exact_cg_failed_, false) ? Attempt::kRegularizedAfterCgFailure
                    : reuse                                 ? Attempt::kStaleFactor
                                                            : Attempt::kFreshFactor;
  for (;;) {
    if (attempt == Attempt::kRegularizedAfterCgFailure) {
      // An exact factor whose CG did not converge (rcond near kSingularRcond: round-off amplified
      // by the conditioning): the set is solved as a singular one.
      beta_ = kSingularRegularization * 2.0 / set_->drag;
      cache_.factor_regularized(contacts_, in_->particles, set_->drag, beta_);
      ++counters_.regularized_solves;
      ++counters_.exact_factor_cg_failures;
    } else if (attempt == Attempt::kStaleFactor) {
      if (!cache_.move_to(contacts_, pairs_)) {
        attempt = Attempt::kFreshFactor;
        continue;
      }
      ++counters_.stale_factor_solves;
    } else {
      factor_fresh(iteration, regularize_lcp);
    }
    if (attempt != Attempt::kStaleFactor || !start_from_previous_set()) precondition_rhs();
    if (attempt == Attempt::kFreshFactor && !(beta_ > 0.0) && !regularize_lcp) {
      polished_ = false;
      return;
    }
    // CG from f = P b: with a stale factor it absorbs a step's rotation of the normals; with a
    // regularized one it removes the regularization. Not converging with a regularized factor:
    // the closing rates are incompatible with this set. An intermediate set (a contact joined
    // onto a rigid cluster) is left to the force check, which drops the contacts the regularized
    // solution overloads in tension; a settled set that stays incompatible is jammed.
    const int max_cg = attempt == Attempt::kStaleFactor ? kStaleIterations : kMaxRefinements;
    auto apply_op = [this](const Eigen::VectorXd& x, Eigen::VectorXd& o) { apply(x, o); };
    auto precond = [this](const Eigen::VectorXd& r, Eigen::VectorXd& o) { precondition(r, o); };
    const bool converged =
        conjugate_gradients(apply_op, precond, b_, f_, max_cg, counters_.refinements) == CgOutcome::kConverged;
    if (!converged) inconsistent_ = beta_ > 0.0;
    if (converged || attempt != Attempt::kStaleFactor) return;
    ++counters_.stale_factor_failures;
    attempt = Attempt::kFreshFactor;
  }
}

template <int D>
typename ActiveSetLcp<D>::Pivot ActiveSetLcp<D>::check_and_polish(bool least_index, bool regularize_lcp) {
  // The violations of f (once more after polishing): negative forces on the set, closing rates
  // below zero off it. Greedy: drop the most negative force, or else join the fastest closing
  // pair; least index: the violated pair of lowest index.
  const std::size_t na = idx_.size();
  const LcpInput<D>& in = *in_;
  Pivot pv{nt_, nt_};
  for (;;) {
    if (!f_.allFinite()) {
      if (beta_ > 0.0) throw_jammed(na);
      throw EngineError(EngineError::Kind::kUnstable,
                        set_->engine + ": non-finite contact forces at strain " + std::to_string(set_->strain));
    }
    if (inconsistent_ && regularize_lcp) throw_jammed(na);
    if (set_->dilation.on) edot_ = (u_.dot(f_) - set_->dilation.drive) / set_->dilation.drag;
    particle_response<D>(contacts_, set_->drag, cache_.solver().weights(), f_, in.particles, U_);
    fmax_ = 0.0;
    for (std::size_t k = 0; k < na; ++k) fmax_ = std::max(fmax_, std::abs(f_[Eigen::Index(k)]));
    const double force_scale = std::max(fmax_, set_->force_floor);
    const double f_tol = kForceTolerance * force_scale;
    double umax = 0.0;
    for (const auto& v : U_) umax = std::max(umax, v.norm());
    const double rate_scale = set_->rate_floor + umax;
    const double v_tol = kRateTolerance * rate_scale;
    pv.drop = pv.join = nt_;
    double fmin = -f_tol, hmin = -v_tol;
    for (std::size_t k = 0; k < na; ++k) {
      const double fk = f_[Eigen::Index(k)];
      if (fk >= -f_tol) continue;
      if (least_index ? idx_[k] < pv.drop : fk < fmin) {
        pv.drop = idx_[k];
        fmin = fk;
      }
    }
    min_rate_ = std::numeric_limits<double>::infinity();
    for (std::size_t t = 0; t < nt_; ++t) {
      const Pair& p = in.touching[t];
      const double hdot = contact_rate<D>(in.normal[t], U_, p.i, p.j) + in.imposed_rate[t] + in.dilation_column[t] * edot_;
      min_rate_ = std::min(min_rate_, hdot);
      if (on_[t] || hdot >= -v_tol) continue;
      if (least_index ? t < pv.join : hdot < hmin) {
        pv.join = t;
        hmin = hdot;
      }
    }
    if (polished_) return pv;
    // Pivots on P b only where they are clear: a violation far beyond the round-off of P b (the
    // landing pair's closing rate, a force gone clearly negative). A marginal one, or a set that
    // looks settled, is polished by CG first and checked again.
    if (!least_index && pv.drop < nt_ && fmin < -kClearViolation * force_scale) return pv;
    if (!least_index && pv.drop == nt_ && pv.join < nt_ && hmin < -kClearViolation * rate_scale) return pv;
    // An exact factor whose CG does not converge (rcond near kSingularRcond: round-off amplified
    // by the conditioning) sends the set back to be solved as a singular one.
    polished_ = true;
    auto apply_op = [this](const Eigen::VectorXd& x, Eigen::VectorXd& o) { apply(x, o); };
    auto precond = [this](const Eigen::VectorXd& r, Eigen::VectorXd& o) { precondition(r, o); };
    if (conjugate_gradients(apply_op, precond, b_, f_, kMaxRefinements, counters_.refinements,
                            kPolishTolerance * b_.norm()) != CgOutcome::kConverged) {
      exact_cg_failed_ = true;
      pv.retry = true;
      return pv;
    }
  }
}

template <int D>
void ActiveSetLcp<D>::record(LcpSolution<D>& out) {
  const std::size_t na = idx_.size();
  assert(f_.size() == Eigen::Index(na) && U_.size() == in_->particles);
  // Under pressure control the factor's Sherman–Morrison pair serves the gap restoration: its
  // column is the branch lengths c = |r| = D u, so P c = D z.
  if (set_->dilation.on) cache_.keep_sherman_morrison(double(D) * z_, double(D) * u_);
  out.active = idx_;
  out.force.assign(f_.data(), f_.data() + na);
  for (double& x : out.force) x = std::max(x, 0.0);  // within f_tol of zero: round-off
  out.response = U_;
  out.volume_rate = edot_;
  out.min_rate = nt_ == 0 ? 0.0 : min_rate_;
}

template <int D>
void ActiveSetLcp<D>::throw_jammed(std::size_t contacts) const {
  const std::size_t n = in_->particles;
  std::ostringstream m;
  m << set_->engine << ": the contact network is singular (a state of self-stress: jammed) at strain "
    << set_->strain << " with " << contacts << " force-carrying contacts on " << n << " particles (d N = " << D * n
    << "), rcond " << cache_.solver().rcond()
    << (set_->dilation.on ? " (with the box dilation as a degree of freedom)" : "");
  throw EngineError(EngineError::Kind::kJammed, m.str());
}

template class ActiveSetLcp<2>;
template class ActiveSetLcp<3>;

}  // namespace jamscale::sim
