#include "engines/overdamped_hard/overdamped_hard.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <sstream>

#include "jamscale/sim/state_io.hpp"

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
// Projection: the gap errors of the active contacts (against the gaps they joined at) are driven
// below this (units of d_s), in at most kMaxProjections solves (each reuses or refreshes the
// factor); pairs that a step pushed into overlap by more than this join them. 1 % of the default
// max_overlap (1e-8) and 1e-4 of the contact window (1e-6): the gap errors it leaves are a step's
// and do not add up, since each contact is held at the gap it joined at, not at the gap the last
// restoration left. Measured at N = 256, 𝓙 = 1e-3, 0.2 strain: 1e-13 took 14.4 solves and 1.60
// Newton passes per step, 1e-10 11.3 and 1.05 (a Newton step leaves h²/d_s, below 1e-10 for the
// gap errors h ≲ 1e-5 of a step of 3e-3 d_s).
constexpr double kProjectionTolerance = 1e-10;
constexpr int kMaxProjections = 8;
// A singular S Sᵀ (a state of self-stress at the fixed box): the regularization of the factor
// that preconditions conjugate gradients, relative to the diagonal 2/ξ. The Sherman–Morrison
// cancellation costs ~1e-16/β = 1e-6 relative per application, which the iterations remove.
constexpr double kSingularRegularization = 1e-10;
// Conjugate gradients on the force solve: stop when ‖b − A'f‖ ≤ 1e-13 ‖b‖ (a little above the
// round-off of the residual itself); more than kMaxRefinements iterations on a regularized factor
// means the closing rates are incompatible with the network: jammed.
constexpr double kRefinementTolerance = 1e-13;
constexpr double kPowerTolerance = 1e-12;  // two decades below the 1e-9 the power balance promises
// The polish of a settled set solved with an exact factor stops at ‖b − A'f‖ ≤ 1e-10 ‖b‖ (the
// closing rates of the loaded contacts at 1e-10 of the affine ones, kRateTolerance, the
// round-off the complementarity checks accept), and at the power criterion above. A fresh
// factor's P b is there already in most steps: measured at N = 256, 𝓙 = 1e-3, 0.05 strain, its
// residual was 7e-13 … 1.3e-10 ‖b‖, and the CG iteration that took it to 1e-13 moved the forces
// by 3e-14 … 2.5e-12 of the largest (4.5e-11 at worst), far below the 1e-9 to which the dense and
// sparse solvers are held to agree; it cost 0.93 solves per step.
constexpr double kPolishTolerance = 1e-10;
constexpr int kMaxRefinements = 40;
constexpr double kJamRateFraction = 1e-3;
// A violation of the unpolished forces P b that counts as clear, relative to the force and rate
// scales of the tolerances above: the active set pivots on it without polishing first. P b is
// wrong by about 1e-16/rcond relative, so 1e-6 leaves a margin of 1e3 down to rcond = 1e-7;
// below, a pivot taken on round-off costs an iteration, and after nt iterations every pivot is
// taken on polished forces. Measured at N = 256, 𝓙 = 1e-3, 0.3 strain: pivoting on every
// violation of P b led into sets carrying states of self-stress 100 times more often and into
// two cycling episodes; with this margin the run took the same pivots as with polished forces
// throughout (every counter equal) with 16.3 instead of 19.9 solves per step.
constexpr double kClearViolation = 1e-6;
// CG iterations a stale factor (normals one or more steps old) may take before the set is
// factored afresh: a step rotates the normals by ~step_displacement, so a handful suffice.
constexpr int kStaleIterations = 8;
// β of the regularized restoration factor, relative to the diagonal 2/ξ of S Sᵀ/ξ: small enough
// that a pass still removes all but 1e-9 of a consistent gap error.
constexpr double kProjectionRegularization = 2e-9;
// A restoration treats an exact factor with a reciprocal condition below this as singular and
// takes the regularized one: a Newton step through a nearly singular S Sᵀ amplifies the gap error
// along the near state of self-stress by up to 1/√rcond (measured at 𝓙 = 1e-5, N = 256: with
// rcond 1.7e-13 the gap error grew to 1.5e-4 and then 2.6e-3 d_s, and a later step gave
// displacements of 1e19), while the regularized solve leaves that component in place. The
// nearly singular factors met there had rcond 1e-13 … 1e-12; above 1e-11 the amplification is
// at most ~3e5 on gap errors ≤ 1e-9 d_s, and a pass that still makes the error grow switches to
// the regularized factor (below).
constexpr double kRestorationRcond = 1e-11;
// The solver's pattern: the pairs with gaps below this (units of d_s) when it is set. Wide enough
// that a pair takes several steps to cross it and close (a step moves a particle by at most
// step_displacement = 3e-3 non-affinely), so analyses are rare against events; narrow enough that
// the pattern adds little fill beyond the contacts.
// Measured at N = 256, 𝓙 = 1e-3 (about 500 contacts), before the fixed-pattern factorization:
// 0.1 gives 610 candidates, nnz(L) 12.6e3, 200 analyses per strain and 37 s/strain; 0.03 gives
// 547, 9.3e3, 1000 and 34 s/strain; 0.01 gives 525, 8.5e3, 2400 and 34 s/strain. With it, the
// candidates not in contact are explicit zeros in every factor and solve, which favours a
// narrower window: 0.015 against 0.03, callgrind over 0.01 strain at N = 256, 𝓙 = 1e-3, 4.06e6
// against 4.26e6 instructions per step (−5 %); N = 1024, 𝓙 = 1e-2, three alternating rounds on
// one core, minima 2.10 against 2.19 ms per step; 3D N = 250 (reused factor) the same within the
// noise (1.241 against 1.225 … 1.269 ms). 0.01 was no better than 0.015.
constexpr double kPatternWindow = 0.015;
// numerics.factor = "auto": the previous factor preconditions CG between events (as "reuse")
// where a factorization takes more than this many flops per entry of L, a fresh factor per force
// solve otherwise. Measured, the two side by side on the same core (s per strain, reuse against
// fresh): 3D N = 250, 𝓙 = 1e-2, 100–133 flops per entry: 92.9 against 131.4 and 81.8 against
// 156.6 (1.4–1.9×); 2D N = 1024, 𝓙 = 1e-2, 45: 145.8 against 171.3 and 137.7 against 151.2, but
// 13 % more instructions (callgrind); 2D N = 256, 𝓙 = 1e-3, 27: 29.6 against 30.6 and 23.1
// against 21.5, 16 % more instructions. 2D up to N = 2048 (65 per entry) stays fresh.
constexpr double kReuseFlopsPerEntry = 80.0;

// A gap restoration that did not converge: the step is retried shorter (step()).
struct RestoreFailure : std::runtime_error {
  using std::runtime_error::runtime_error;
};
// Shorter retries of a step whose restoration failed (a quarter each: second-order gap errors
// shrink sixteenfold), before the engine gives up.
constexpr int kMaxStepRetries = 6;

std::string pair_text(std::uint32_t i, std::uint32_t j) {
  return "particles " + std::to_string(i) + " and " + std::to_string(j);
}

// out = (S Sᵀ/ξ) x on these contacts, exactly from their normals (U: workspace, one per particle).
template <int D>
void apply_contact_operator(const std::vector<SolverContact<D>>& contacts, double drag, VecArray<D>& U,
                            const Eigen::VectorXd& x, Eigen::VectorXd& out) {
  std::fill(U.begin(), U.end(), Vec<D>::Zero());
  for (std::size_t k = 0; k < contacts.size(); ++k) {
    const Vec<D> fn = x[Eigen::Index(k)] * contacts[k].normal;
    U[contacts[k].j] += fn;
    U[contacts[k].i] -= fn;
  }
  out.resize(Eigen::Index(contacts.size()));
  for (std::size_t k = 0; k < contacts.size(); ++k) {
    out[Eigen::Index(k)] = contacts[k].normal.dot(U[contacts[k].j] - U[contacts[k].i]) / drag;
  }
}

enum class CgOutcome { kConverged, kIterationLimit, kBreakdown };

// Preconditioned conjugate gradients on a symmetric positive (semi)definite operator, from the
// given x. Converged when ‖b − A x‖ ≤ max(kRefinementTolerance ‖b‖, `residual`) and, for
// `power`, the residual's share of x·b, |x·r| ≤ kPowerTolerance |x·b| (for the forces x·b is the
// dissipation: near jamming x·b ≪ |x||b|, so the first criterion alone would leave the power
// balance at 1e-13 √κ). `iterations` counts the iterations taken.
template <class Apply, class Precondition>
CgOutcome conjugate_gradients(const Apply& apply, const Precondition& precondition, const Eigen::VectorXd& b,
                              Eigen::VectorXd& x, int max_iterations, std::uint64_t& iterations,
                              double residual = 0.0, bool power = true) {
  if (b.size() == 0) return CgOutcome::kConverged;
  const double target = std::max(kRefinementTolerance * b.norm(), residual);
  Eigen::VectorXd r, z, p, ap;
  apply(x, ap);
  r = b - ap;
  double rz = 0.0;
  // The residual is checked before it is preconditioned: a converged start, or the last
  // iteration, costs no solve.
  for (int it = 0;; ++it) {
    if (r.norm() <= target && (!power || std::abs(x.dot(r)) <= kPowerTolerance * std::abs(x.dot(b)))) {
      return CgOutcome::kConverged;
    }
    if (it == max_iterations) return CgOutcome::kIterationLimit;
    precondition(r, z);
    const double rz_new = r.dot(z);
    if (it == 0) {
      p = z;
    } else {
      p = z + (rz_new / rz) * p;
    }
    rz = rz_new;
    apply(p, ap);
    const double curvature = p.dot(ap);
    if (!(curvature > 0.0) || !std::isfinite(rz)) return CgOutcome::kBreakdown;  // no descent left
    const double alpha = rz / curvature;
    x += alpha * p;
    r -= alpha * ap;
    ++iterations;
  }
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
  d_mean_ = mean_diameter(particles_.diameter);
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
  near_.clear();
  g.r.clear();
  g.gap.clear();
  const double window = pattern_window();
  g.min_gap = std::numeric_limits<double>::infinity();
  const auto& d = particles_.diameter;
  for (const Pair& p : neighbors_.pairs()) {
    const Vec<D> r = box_.minimum_image(particles_.position[p.j] - particles_.position[p.i]);
    const double sigma = 0.5 * (d[p.i] + d[p.j]);
    // Most listed pairs are beyond the window (about two in three at N = 256, 𝓙 = 1e-3): they
    // are passed over on the squared distance, without a square root.
    if (r.squaredNorm() >= (sigma + window) * (sigma + window)) continue;
    const double h = r.norm() - sigma;
    if (h < g.min_gap) {
      g.min_gap = h;
      g.worst_i = p.i;
      g.worst_j = p.j;
    }
    if (h < window) near_.push_back(p);
    if (h < params_.contact_gap) {
      g.touching.push_back(p);
      g.r.push_back(r);
      g.gap.push_back(h);
    }
  }
  // The solver's pattern must hold every touching pair; when one has come from beyond the window
  // the pattern is set again to the pairs now within it (one symbolic analysis).
  for (std::size_t t = 0, q = 0; t < g.touching.size(); ++t) {  // both sorted: a merge
    const Pair& p = g.touching[t];
    while (q < pattern_.size() && pattern_[q] < p) ++q;
    if (q == pattern_.size() || !(pattern_[q] == p)) {
      pattern_ = near_;
      solver_->set_pattern(pattern_, particles_.size());  // drops the factor
      factored_.clear();
      factor_exact_ = false;
      break;
    }
  }
}

template <int D>
void OverdampedHard<D>::solve_lcp(const Geometry& g, Solution& s) const {
  const std::size_t n = particles_.size();
  const std::size_t nt = g.touching.size();
  const std::uint64_t serial = ++solve_serial_;
  const bool restored = std::exchange(restored_factor_, false);  // the restoration's factor is here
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
  bool exact_cg_failed = false;  // the last set's exact factor did not polish: solve it regularized
  for (int it = 0;; ++it) {
    if (it > max_iter && it > 2 * int(nt) + 50) {
      // Cycling among sets that carry states of self-stress, even with the regularized operator:
      // the network cannot take the flow at contact.
      throw_jammed(std::size_t(std::count(on.begin(), on.end(), 1)), n);
    }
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
    ++lcp_solves_;
    double beta = 0.0;
    bool inconsistent = false;
    // After 2 nt + 50 iterations the active set is cycling among sets that carry states of
    // self-stress (where the complementarity problem has no unique solution): from there the
    // operator itself is regularized, A + β I, positive definite, for which the least-index rule
    // terminates. The regularization leaves ḣ = −β f on the loaded contacts; the power balance
    // counter shows what that costs.
    const bool regularize_lcp = it > 2 * int(nt) + 50;
    b.resize(Eigen::Index(na));
    for (std::size_t k = 0; k < na; ++k) b[Eigen::Index(k)] = -g_aff[idx[k]];
    u.resize(pc ? Eigen::Index(na) : 0);
    for (std::size_t k = 0; pc && k < na; ++k) u[Eigen::Index(k)] = a[idx[k]];
    // rhs = −g (+ u Ω p_t/ξ_Ω); operator A' = S Sᵀ/ξ (+ u uᵀ/ξ_Ω), applied exactly from the
    // normals; P ≈ A'⁻¹ from the factor (Sherman–Morrison for the rank-one dilation term).
    if (pc) b += (omega * params_.target_pressure / xi_omega) * u;
    auto apply = [&](const Eigen::VectorXd& x, Eigen::VectorXd& out) {
      apply_contact_operator<D>(contacts, params_.drag, U, x, out);
      if (pc) out += u * (u.dot(x) / xi_omega);
      if (regularize_lcp) out += beta * x;
    };
    // The factor: within this solve, the first set is factored afresh from this instant's normals
    // and every later set is reached from it by row deletions and additions (an active-set
    // iteration moves one contact). The factor the gap restoration left (of this configuration
    // to within the restoration tolerance) preconditions CG on the exact operator instead, moved
    // to this set the same way; so does, with reuse_factor(), the factor of an earlier
    // instant (normals a step or more old). When CG then needs more than kStaleIterations
    // iterations the set is factored afresh.
    const bool reuse = (reuse_factor() || restored) && !regularize_lcp && factor_exact_ && factor_serial_ != serial;
    double denom = 1.0;
    auto precondition = [&](const Eigen::VectorXd& r, Eigen::VectorXd& out) {
      solver_->solve(r, out);
      if (pc) out -= z * (u.dot(out) / denom);
    };
    // With a fresh exact factor, f = P b is exact but for round-off: the pivots are chosen on it
    // and conjugate gradients polish it once the set looks settled (below), which saves their
    // solves on every intermediate set.
    bool polished = true;
    const int first_attempt = std::exchange(exact_cg_failed, false) ? 2 : reuse ? 0 : 1;
    for (int attempt = first_attempt; attempt < 3; ++attempt) {
      if (attempt == 2) {
        // An exact factor whose CG did not converge (rcond near kSingularRcond: round-off
        // amplified by the conditioning; measured at 𝓙 = 1e-4, where 6 of 60000 samples had
        // power errors up to 23 % before this fallback): the set is solved as a singular one.
        factored_.clear();
        factor_exact_ = false;
        beta = kSingularRegularization * 2.0 / params_.drag;
        solver_->factor(contacts, n, params_.drag, beta);
        ++regularized_solves_;
        ++exact_cg_failures_;
      } else if (attempt == 0) {
        if (pairs != factored_ && !solver_->update(contacts)) {
          factored_.clear();
          factor_exact_ = false;
          continue;
        }
        factored_ = pairs;
        ++stale_factor_solves_;
      } else {
        const bool current = factor_exact_ && factor_serial_ == serial;
        bool ok = true;
        if (regularize_lcp) {
          ok = false;
          if (it == 2 * int(nt) + 51) ++regularized_lcps_;
        } else if (current) {
          ok = pairs == factored_ || solver_->update(contacts);
        } else {
          ok = solver_->factor(contacts, n, params_.drag);
          factor_serial_ = serial;
        }
        factored_ = pairs;
        factor_exact_ = true;
        if (!ok) {
          // Regularized (after cycling), or the active contacts carry a state of self-stress at
          // the fixed box (a contact closing onto a rigid cluster; under pressure control
          // possibly one the dilation resolves). The forces are then found with a regularized
          // factor of A = S Sᵀ/ξ as the preconditioner of conjugate gradients on the exact
          // operator (or on the regularized one, after cycling): they converge when the closing
          // rates are compatible with the network (a transient: the next iteration of the active
          // set drops a contact) and do not when the flow compresses the self-stressed cluster —
          // jammed.
          factored_.clear();
          factor_exact_ = false;
          beta = kSingularRegularization * 2.0 / params_.drag;
          solver_->factor(contacts, n, params_.drag, beta);
          if (!regularize_lcp) ++regularized_solves_;
        }
      }
      if (pc) {  // precondition(b, f), with the Sherman–Morrison vector z in the same pass
        solver_->solve2(u, b, z, f);
        denom = xi_omega + u.dot(z);
        f -= z * (u.dot(f) / denom);
      } else {
        precondition(b, f);
      }
      if (attempt == 1 && !(beta > 0.0) && !regularize_lcp) {
        polished = false;
        break;
      }
      // Preconditioned conjugate gradients from f = P b: with a stale factor they absorb a step's
      // rotation of the normals; with a regularized one they remove the regularization.
      const int max_cg = attempt == 0 ? kStaleIterations : kMaxRefinements;
      // Not converging: with a regularized factor the closing rates are incompatible with this
      // set. An intermediate set of the active-set iteration (a contact joined onto a rigid
      // cluster) is left to the force check below, which drops the contacts the regularized
      // solution overloads in tension; a settled set that stays incompatible is jammed. With an
      // exact factor the solution is as good as the conditioning allows.
      const bool converged =
          conjugate_gradients(apply, precondition, b, f, max_cg, refinements_) == CgOutcome::kConverged;
      if (!converged) inconsistent = beta > 0.0;
      if (converged || attempt == 2 || (attempt == 1 && (beta > 0.0 || regularize_lcp))) break;
      if (attempt == 0) ++stale_factor_failures_;
    }
    // The violations of f, once more after polishing: negative forces on the set, closing rates
    // below zero off it. Pivot rule: drop the most negative force, or else join the fastest
    // closing pair; after nt iterations switch to Murty's least-index rule (flip the violated
    // pair of lowest index), which terminates for a positive definite operator where greedy rules
    // can cycle. (The rule before also dropped every negative force at once at the first
    // iteration: with the landing pair in the warm start, step(), that took 3.5 iterations per
    // step at N = 256, 𝓙 = 1e-3, and 2.9 without it; this takes 2.1.)
    const bool least_index = it > int(nt);
    std::size_t drop = nt, join = nt;
    bool retry = false;
    double fmax = 0.0;
    for (;;) {
      if (!f.allFinite()) {
        if (beta > 0.0) throw_jammed(na, n);
        throw EngineError(EngineError::Kind::kUnstable,
                          "overdamped-hard: non-finite contact forces at strain " + std::to_string(box_.strain()));
      }
      if (inconsistent && regularize_lcp) throw_jammed(na, n);
      if (pc) edot = (u.dot(f) - omega * params_.target_pressure) / xi_omega;
      // U = Sᵀ f / ξ.
      std::fill(U.begin(), U.end(), Vec<D>::Zero());
      fmax = 0.0;
      for (std::size_t k = 0; k < na; ++k) {
        const auto& c = contacts[k];
        const Vec<D> fn = (f[Eigen::Index(k)] / params_.drag) * c.normal;
        U[c.j] += fn;
        U[c.i] -= fn;
        fmax = std::max(fmax, std::abs(f[Eigen::Index(k)]));
      }
      const double force_scale = std::max(fmax, params_.drag * rate * d_small_);
      const double f_tol = kForceTolerance * force_scale;
      double umax = 0.0;
      for (const auto& v : U) umax = std::max(umax, v.norm());
      const double rate_scale = rate * d_small_ + umax;
      const double v_tol = kRateTolerance * rate_scale;
      drop = join = nt;
      double fmin = -f_tol, hmin = -v_tol;
      for (std::size_t k = 0; k < na; ++k) {
        const double fk = f[Eigen::Index(k)];
        if (fk >= -f_tol) continue;
        if (least_index ? idx[k] < drop : fk < fmin) {
          drop = idx[k];
          fmin = fk;
        }
      }
      s.min_active_gap_rate = std::numeric_limits<double>::infinity();
      for (std::size_t t = 0; t < nt; ++t) {
        const Pair& p = g.touching[t];
        const double hdot = normal[t].dot(U[p.j] - U[p.i]) + g_aff[t] + a[t] * edot;
        s.min_active_gap_rate = std::min(s.min_active_gap_rate, hdot);
        if (on[t] || hdot >= -v_tol) continue;
        if (least_index ? t < join : hdot < hmin) {
          join = t;
          hmin = hdot;
        }
      }
      if (polished) break;
      // Pivots on P b only where they are clear: a violation far beyond the round-off of P b
      // (the landing pair's closing rate, a force gone clearly negative). A marginal one, or a
      // set that looks settled, is polished by conjugate gradients first and checked again.
      if (!least_index && drop < nt && fmin < -kClearViolation * force_scale) break;
      if (!least_index && drop == nt && join < nt && hmin < -kClearViolation * rate_scale) break;
      // An exact factor whose CG does not converge (rcond near kSingularRcond: round-off
      // amplified by the conditioning) sends the set back to be solved as a singular one
      // (attempt 2 above).
      polished = true;
      if (conjugate_gradients(apply, precondition, b, f, kMaxRefinements, refinements_, kPolishTolerance * b.norm()) !=
          CgOutcome::kConverged) {
        exact_cg_failed = true;
        retry = true;
        break;
      }
    }
    if (retry) continue;
    if (least_index && drop < nt && join < nt) {
      (drop < join ? on[drop] : on[join]) ^= 1;
      continue;
    }
    if (drop < nt) {
      on[drop] = 0;
      continue;
    }
    if (join < nt) {
      on[join] = 1;
      continue;
    }
    if (inconsistent) throw_jammed(na, n);
    // A regularized set leaves ḣ = −β f on its contacts: small when the closing rates are
    // compatible with the network; of the order of the rates themselves when they are not (the
    // forces then grow as 1/β): jammed. 1e-3 of the affine closing rate separates the two by
    // decades (compatible: β f ≲ 2e-10 ξ⁻¹ f, with f ≲ 1e4 ξ g even at 𝓛 = 1e4).
    if (regularize_lcp) {
      double gmax = rate * d_small_;
      for (std::size_t k = 0; k < na; ++k) gmax = std::max(gmax, std::abs(g_aff[idx[k]]));
      if (beta * fmax > kJamRateFraction * gmax) throw_jammed(na, n);
    }
    // Settled: record the solution (and, under pressure control, the factor's Sherman–Morrison
    // pair for the gap restoration: c = |r| = D u, so P c = D z).
    if (pc) {
      sm_z_ = double(D) * z;
      sm_c_ = double(D) * u;
      sm_state_ = factor_state();
    }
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
double OverdampedHard<D>::pattern_window() const {
  return std::max(kPatternWindow * d_small_, 2.0 * params_.contact_gap);
}

template <int D>
std::uint64_t OverdampedHard<D>::factor_state() const {
  return solver_->factorizations() + solver_->row_updates() + solver_->analyses();
}

template <int D>
bool OverdampedHard<D>::reuse_factor() const {
  using F = OverdampedHardParams::Factor;
  return params_.factor == F::kReuse ||
         (params_.factor == F::kAuto && solver_->flops_per_entry() > kReuseFlopsPerEntry);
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
    solve_at(g);
  }
  return solution_;
}

template <int D>
const typename OverdampedHard<D>::Solution& OverdampedHard<D>::solve_at(const Geometry& g) const {
  solve_lcp(g, solution_);
  active_ = solution_.active;
  solution_valid_ = true;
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
void OverdampedHard<D>::project(const std::vector<Pair>& pairs, const std::vector<std::pair<Pair, double>>& held) {
  const std::size_t np = pairs.size();
  if (np == 0) return;
  const auto& d = particles_.diameter;
  std::vector<SolverContact<D>> contacts(np);
  bool regularized = false;  // the solver holds a regularized factor of `pairs`
  bool fresh = false;        // the solver holds an exact factor of `pairs` from this restoration
  bool diverged = false;     // a pass made the gap error grow
  double previous_hmax = 0.0;
  restored_factor_ = false;
  const bool pc = params_.pressure_control;
  // Under pressure control: zc = P cz for the factor held (cz: the branch lengths when it was
  // solved for), and denom = w + cz·zc; `sm` while they are of the factor the solver holds. The
  // force solve's pair serves the first pass when the factor is still its own (measured at
  // N = 256, 𝓙 = 1e-3: a solve of two right-hand sides costs 1.7 of one).
  const double w = double(particles_.size()) * params_.drag;  // κ ξ
  Eigen::VectorXd zc, cz;
  double denom = 1.0;
  bool sm = pc && factor_exact_ && sm_state_ == factor_state() && pairs == factored_ && sm_z_.size() == Eigen::Index(np);
  if (sm) {
    zc = sm_z_;
    cz = sm_c_;
    denom = w + cz.dot(zc);
  }
  VecArray<D> work(particles_.size());
  Eigen::VectorXd h = Eigen::VectorXd::Zero(Eigen::Index(np)), length = Eigen::VectorXd::Zero(Eigen::Index(np)), lambda;
  // The target gap of each pair: the gap it was held at (a loaded contact keeps its gap, ḣ = 0,
  // wherever in the contact window it joined; one an inexact restoration left overlapping by up
  // to half the budget stays so, since pulling it shut through a state of self-stress is what
  // cannot be done), zero for the rest (new overlaps). Measured at 𝓙 = 1e-5, N = 256: with
  // overlaps pulled to zero, inexact restorations random-walked past the budget (−1.4e-8 at
  // strain 0.0097); held, none was needed to strain 0.03 and overlaps averaged 7e-10. Measured at
  // 𝓙 = 1e-3, N = 256, step_displacement = 3e-3: with held gaps capped at contact_gap/2, a pair
  // that joined at a gap of 8e-7 was pulled 3e-7 shut through a nearly rigid network, which
  // pushed a third pair 3e-8 into overlap along a state of self-stress, at every retry down to
  // steps of 1e-7 (the run stopped at strain 0.95); uncapped, the run went on.
  std::vector<double> target(np, 0.0);
  for (std::size_t k = 0, q = 0; k < np && q < held.size(); ++k) {  // both sorted: a merge
    while (q < held.size() && held[q].first < pairs[k]) ++q;
    if (q < held.size() && held[q].first == pairs[k]) {
      target[k] = std::clamp(held[q].second, -0.5 * params_.max_overlap, params_.contact_gap);
    }
  }
  for (int pass = 0; pass < kMaxProjections; ++pass) {
    double hmax = 0.0;
    for (std::size_t k = 0; k < np; ++k) {
      const Pair& p = pairs[k];
      const Vec<D> r = box_.minimum_image(particles_.position[p.j] - particles_.position[p.i]);
      const double len = r.norm();
      h[Eigen::Index(k)] = len - 0.5 * (d[p.i] + d[p.j]) - target[k];
      hmax = std::max(hmax, std::abs(h[Eigen::Index(k)]));
      contacts[k] = {p.i, p.j, r / len};
      length[Eigen::Index(k)] = len;
    }
    max_projection_ = std::max(max_projection_, pass == 0 ? hmax : 0.0);
    if (hmax <= kProjectionTolerance) {
      restored_factor_ = fresh;
      return;
    }
    // A pass that made the error grow (a nearly singular set the rcond test let through): the
    // rest of the restoration is regularized.
    if (pass > 0 && hmax > previous_hmax && !regularized) diverged = true;
    previous_hmax = hmax;
    const Eigen::VectorXd gap = h + Eigen::Map<const Eigen::VectorXd>(target.data(), Eigen::Index(np));
    if (pass == kMaxProjections - 1 && gap.minCoeff() >= -params_.max_overlap &&
        gap.maxCoeff() <= params_.contact_gap) {
      // Pairs whose gaps cannot all close together (a state of self-stress among them): what is
      // left is within the overlap budget and inside the contact window. Counted.
      ++inexact_restorations_;
      return;
    }
    if (pass == kMaxProjections - 1) {
      std::ostringstream m;
      m << "overdamped-hard: restoring " << np << " contacts left a gap error of " << hmax
        << " d_s (errors from " << h.minCoeff() << " to " << h.maxCoeff() << ") after "
        << kMaxProjections << " passes at strain " << box_.strain();
      throw RestoreFailure(m.str());
    }
    // (S Sᵀ/ξ) λ = −h, δR = Sᵀ λ/ξ: the smallest displacement that closes the gaps to first order.
    // Under pressure control the box scale s (log of the lengths) is one more coordinate, with
    // ∂h_c/∂s = |r_c| and weight κ = N (a unit of s moves every particle), which adds c cᵀ/(κξ),
    // c_c = |r_c|, to the operator: a state of self-stress of the fixed box, whose gaps no
    // particle displacement can close, is then restored too.
    //
    // The factor: the step's (normals a step old; the pairs that joined, overshooting landings,
    // enter it by row additions) preconditions CG on this configuration's exact operator, a
    // Newton step without a factorization. If none is held, or CG needs more than
    // kStaleIterations iterations, the pairs are factored afresh. A singular set (an overlapping
    // pair joined onto the active ones can close a state of self-stress, which a restoration must
    // survive), and every pass from the fourth, take a small regularization and a direct solve
    // instead (the least-squares displacement).
    if (pairs != factored_ && factor_exact_ && !regularized) {
      factor_serial_ = 0;  // its rows are of mixed age now
      sm = false;
      if (solver_->update(contacts)) {
        factored_ = pairs;
      } else {
        factored_.clear();
        factor_exact_ = false;
      }
    }
    const Eigen::VectorXd& c = length;  // ∂h_c/∂s = |r_c|
    // P' = (A_f + cz czᵀ/w)⁻¹ with A_f the factored operator: the preconditioner, symmetric
    // positive definite, of the exact A + c cᵀ/w.
    auto precondition = [&](const Eigen::VectorXd& r, Eigen::VectorXd& out) {
      solver_->solve(r, out);
      if (pc) out -= zc * (cz.dot(out) / denom);
    };
    auto apply = [&](const Eigen::VectorXd& x, Eigen::VectorXd& out) {
      apply_contact_operator<D>(contacts, params_.drag, work, x, out);
      if (pc) out += c * (c.dot(x) / w);
    };
    const Eigen::VectorXd minus_h = -h;
    // λ = P'(−h) with the current factor; under pressure control zc is solved in the same pass
    // unless it is held for this factor.
    auto newton_step = [&] {
      if (pc && !sm) {
        solver_->solve2(c, minus_h, zc, lambda);
        cz = c;
        denom = w + cz.dot(zc);
        sm = true;
        lambda -= zc * (cz.dot(lambda) / denom);
      } else {
        precondition(minus_h, lambda);
      }
    };
    bool regularize = pass >= 3 || regularized || diverged;
    bool solved = false;
    for (int attempt = 0; attempt < 2 && !regularize && !solved; ++attempt) {
      if (attempt == 1 || !factor_exact_ || pairs != factored_) {
        ++restoration_factorizations_;
        sm = false;
        if (!solver_->factor(contacts, particles_.size(), params_.drag) || solver_->rcond() < kRestorationRcond) {
          regularize = true;
          break;
        }
        factored_ = pairs;
        factor_exact_ = true;
        factor_serial_ = 0;
        fresh = true;
      }
      newton_step();
      // An inexact Newton step: solved to the size of the gap error the step itself leaves (the
      // curvature term h²/d_s), and to a tenth of the tolerance on the last pass.
      const double residual = std::max(0.1 * kProjectionTolerance, hmax * hmax / d_small_);
      solved = conjugate_gradients(apply, precondition, minus_h, lambda, fresh ? kMaxRefinements : kStaleIterations,
                                   refinements_, residual, false) == CgOutcome::kConverged ||
               fresh;  // a fresh exact factor: as good as the conditioning allows
    }
    if (regularize) {
      ++restoration_factorizations_;
      sm = false;
      solver_->factor(contacts, particles_.size(), params_.drag, kProjectionRegularization / params_.drag);
      factored_.clear();  // a regularized factor never serves the forces
      factor_exact_ = false;
      regularized = true;
      fresh = false;
      newton_step();
    }
    ++projections_;
    if (!lambda.allFinite()) {
      throw RestoreFailure("overdamped-hard: the restoration of " + std::to_string(np) +
                           " contacts gave non-finite displacements at strain " + std::to_string(box_.strain()));
    }
    if (pc) {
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
  // Power balance of this instant (constant volume: Ω σ ε̇ = ξ Σ|U|²; under pressure control the
  // barostat adds ξ_Ω ė² + p_t Ω ė). Relative to the largest of its terms: while the box compacts
  // p_t Ω ė < 0 cancels most of the rest, and the cancelling sum is no scale for round-off.
  {
    double diss = 0.0;
    for (const auto& v : s.nonaffine) diss += params_.drag * v.squaredNorm();
    const double inj = omega * s.shear_stress * rate;
    double scale = std::max(std::abs(inj), diss);
    if (params_.pressure_control) {
      const double xi_omega = omega * params_.target_pressure * params_.pressure_relaxation_strain / rate;
      const double damping = xi_omega * s.volume_rate * s.volume_rate;
      const double work = params_.target_pressure * omega * s.volume_rate;
      diss += damping + work;
      scale = std::max({scale, damping, std::abs(work)});
    }
    if (scale > 0) max_power_residual_ = std::max(max_power_residual_, std::abs(inj - diss) / scale);
  }
  if (trace_on_) {
    double u2 = 0.0;
    for (const auto& v : s.nonaffine) u2 += v.squaredNorm();
    trace_.push_back({box_.strain(), std::sqrt(u2 / double(particles_.size())) / (rate * d_mean_),
                      closed_since_trace_});
    closed_since_trace_ = false;
  }
  // The step: accuracy rule, first closing, target.
  double umax = 0.0;
  for (const auto& v : s.nonaffine) umax = std::max(umax, v.norm());
  double dt = params_.step_displacement * d_small_ / (umax + rate * cutoff_ + std::abs(s.volume_rate) * cutoff_);
  const auto& d = particles_.diameter;
  const double dil = s.volume_rate / D;
  bool closing = false;
  Pair landing{};
  // The pairs that can land within the step: a pair approaches at |ḣ| ≤ 2 umax + (rate + |ė|) |r|,
  // |r| ≤ cutoff + 2 skin for the pairs of the Verlet list, so within dt of the rule above by at
  // most reach = step_displacement d_s (2 + (cutoff + 2 skin)/cutoff). Where the pattern window
  // holds that (the default: 0.010 against 0.015 d_s), the pairs within it at the last geometry
  // (this configuration's) are the only candidates, and the same landing is found as over the
  // whole list (perf, N = 256, 𝓙 = 1e-3: this loop over all pairs was most of the step's own 7 %).
  const double reach = params_.step_displacement * d_small_ * (2.0 + (cutoff_ + 2.0 * neighbors_.skin()) / cutoff_);
  const std::vector<Pair>& candidates = reach + 0.5 * params_.contact_gap < pattern_window() ? near_ : neighbors_.pairs();
  for (const Pair& p : candidates) {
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
      landing = p;
    }
  }
  if (dt >= max_dt) {
    dt = max_dt;
    closing = false;
  }
  // Forward Euler: affine shear, non-affine motion and dilation; then the active gaps (and any
  // overshoot of a landing pair) are restored. A restoration that fails (pairs whose gaps cannot
  // close together) is retried from the same state: first with the contacts' current gaps as
  // targets (if they differ from the joined ones), then with a quarter of the step each time.
  const std::vector<Pair> before = active_;
  const std::vector<Pair> restore = s.active;
  // The target gaps: those the contacts joined at (held_), the current gap for the pairs that
  // joined at this solve. Both lists sorted: a merge.
  std::vector<std::pair<Pair, double>> held(restore.size()), now(restore.size());
  bool rejoined = false;  // a target differs from the gap the contact has now
  for (std::size_t k = 0, q = 0; k < restore.size(); ++k) {
    const Pair& p = restore[k];
    now[k] = {p, s.branch[k].norm() - 0.5 * (particles_.diameter[p.i] + particles_.diameter[p.j])};
    while (q < held_.size() && held_[q].first < p) ++q;
    held[k] = q < held_.size() && held_[q].first == p ? held_[q] : now[k];
    rejoined = rejoined || held[k].second != now[k].second;
  }
  const std::uint64_t inexact_before = inexact_restorations_;
  const VecArray<D> nonaffine = s.nonaffine;
  const VecArray<D> position0 = particles_.position;
  const LeesEdwardsBox<D> box0 = box_;
  solution_valid_ = false;
  Geometry g;  // of the configuration the step ends in: the next solve's
  for (int attempt = 0;; ++attempt) {
    try {
      const double scale = std::exp(dil * dt);
      for (std::size_t i = 0; i < particles_.size(); ++i) {
        Vec<D>& r = particles_.position[i];
        const Vec<D> v = box_.affine_velocity(r, rate) + nonaffine[i];
        r = scale * r + dt * v;
      }
      box_.scale(scale);
      box_.set_strain(box_.strain() + rate * dt);
      for (auto& r : particles_.position) box_.wrap(r);
      // The step's contacts are restored first. A pair the Euler step or the restoration pushed
      // into overlap joins them, and the restoration is repeated. (The configuration is not
      // looked at before the first restoration: at N = 256, 𝓙 = 1e-3 no pair overlapped after
      // the Euler step in 6000 steps, one of the two geometry passes a step took, 3.5 % of its
      // instructions; 7 % of the restorations push a pair into overlap.)
      std::vector<Pair> pairs = restore;
      project(pairs, held);
      for (int round = 1;; ++round) {
        geometry(g);
        std::vector<Pair> joined;  // pairs (sorted) stays searchable while this is filled
        for (std::size_t t = 0; t < g.touching.size(); ++t) {
          if (g.gap[t] < -kProjectionTolerance && !std::binary_search(pairs.begin(), pairs.end(), g.touching[t])) {
            joined.push_back(g.touching[t]);
          }
        }
        const std::size_t added = joined.size();
        if (added > 0) {  // usually none: a sorted merge of the few that joined
          std::sort(joined.begin(), joined.end());
          pairs.insert(pairs.end(), joined.begin(), joined.end());
          std::inplace_merge(pairs.begin(), pairs.end() - std::ptrdiff_t(added), pairs.end());
        }
        if (added == 0) break;
        if (round > kMaxProjections) {
          throw RestoreFailure("overdamped-hard: restoring the contacts keeps creating overlaps at strain " +
                               std::to_string(box_.strain()));
        }
        project(pairs, held);
      }
      break;
    } catch (const RestoreFailure& e) {
      if (attempt == kMaxStepRetries) throw EngineError(EngineError::Kind::kUnstable, e.what());
      particles_.position = position0;
      box_ = box0;
      ++retried_steps_;
      // The gaps the contacts joined at can be out of reach together where they carry a state
      // of self-stress (the network has moved since): the step is first retried with the gaps
      // they have now as targets, which the configuration satisfies (met at N = 256, 𝓙 = 1e-3,
      // at 1da1656: a restoration to joined gaps left errors of ±6.5e-8 d_s after 8 passes at
      // every shorter retry, and stopped the run at strain 1.27), then shorter.
      if (rejoined) {
        held = now;
        rejoined = false;
      } else {
        dt *= 0.25;
      }
    }
  }
  // An inexact restoration (gaps that cannot all close together) leaves its pairs where it could:
  // they are held there from now on, rather than pulled at again every step.
  if (inexact_restorations_ == inexact_before) {
    held_ = std::move(held);
  } else {
    held_.clear();
  }
  if (closing && dt < max_dt) ++closing_steps_;
  time_ += dt;
  ++steps_;
  if (!std::isfinite(box_.strain()) || !std::isfinite(particles_.position[0][0])) {
    throw EngineError(EngineError::Kind::kUnstable, "overdamped-hard: non-finite state at strain " +
                                                        std::to_string(box_.strain()));
  }
  // Events: the active set of the next solve (from the last geometry of the step, the
  // configuration it ends in) against this one. The pair the step landed joins the warm start:
  // it ends touching and loaded in 92 % of closing steps (N = 256, 𝓙 = 1e-3), which saves the
  // active-set iteration that would find it.
  if (closing) {
    const auto at = std::lower_bound(active_.begin(), active_.end(), landing);
    if (at == active_.end() || !(*at == landing)) active_.insert(at, landing);
  }
  const Solution& next = solve_at(g);
  std::vector<Pair> diff;
  std::set_difference(before.begin(), before.end(), next.active.begin(), next.active.end(), std::back_inserter(diff));
  contacts_opened_ += diff.size();
  diff.clear();
  std::set_difference(next.active.begin(), next.active.end(), before.begin(), before.end(), std::back_inserter(diff));
  contacts_closed_ += diff.size();
  if (!diff.empty()) closed_since_trace_ = true;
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
          {"row_updates", double(solver_->row_updates())},
          {"restoration_factorizations", double(restoration_factorizations_)},
          {"exact_factor_cg_failures", double(exact_cg_failures_)},
          {"solves", double(solver_->solves())},
          {"refinements", double(refinements_)},
          {"stale_factor_solves", double(stale_factor_solves_)},
          {"stale_factor_failures", double(stale_factor_failures_)},
          {"inexact_restorations", double(inexact_restorations_)},
          {"retried_steps", double(retried_steps_)},
          {"regularized_active_sets", double(regularized_lcps_)},
          {"regularized_solves", double(regularized_solves_)},
          {"projections", double(projections_)},
          {"largest_gap_restored", max_projection_},
          {"factor_flops_per_entry", solver_->flops_per_entry()},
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
  write_configuration<D>(w, "overdamped-hard", particles_.position, particles_.diameter, box_);
  w.value(time_);
  // The warm start of the next solve and the solver's pattern: after restart_point() the run
  // continues from exactly these, resumed or not.
  for (const auto* list : {&active_, &pattern_}) {
    w.value(static_cast<std::uint64_t>(list->size()));
    for (const Pair& p : *list) {
      w.value(p.i);
      w.value(p.j);
    }
  }
  for (std::uint64_t x : {steps_, closing_steps_, projections_, lcp_iterations_, lcp_solves_,
                          contacts_opened_, contacts_closed_, refinements_, regularized_solves_,
                          inexact_restorations_, retried_steps_, regularized_lcps_,
                          stale_factor_solves_, stale_factor_failures_, restoration_factorizations_,
                          exact_cg_failures_}) {
    w.value(x);
  }
  w.value(max_power_residual_);
  w.value(max_projection_);
  w.value(closed_since_trace_);
  w.tag("held-gaps");
  w.value(static_cast<std::uint64_t>(held_.size()));
  for (const auto& [p, gap] : held_) {
    w.value(p.i);
    w.value(p.j);
    w.value(gap);
  }
}

template <int D>
void OverdampedHard<D>::restart_point() {
  solution_valid_ = false;
  factored_.clear();
  factor_exact_ = false;
  factor_serial_ = 0;
  restored_factor_ = false;
  if (!pattern_.empty()) solver_->set_pattern(pattern_, particles_.size());
}

template <int D>
void OverdampedHard<D>::load_state(std::istream& in) {
  StateReader r(in);
  try {
    read_configuration<D>(r, "overdamped-hard", particles_.position, particles_.diameter, box_);
  } catch (const std::runtime_error& e) {
    throw EngineError(EngineError::Kind::kInvalid, e.what());
  }
  time_ = r.value<double>();
  for (auto* list : {&active_, &pattern_}) {
    list->resize(r.value<std::uint64_t>());
    for (Pair& p : *list) {
      p.i = r.value<std::uint32_t>();
      p.j = r.value<std::uint32_t>();
      if (p.i >= p.j || p.j >= particles_.size()) {
        throw EngineError(EngineError::Kind::kInvalid, "overdamped-hard: checkpoint names pair " +
                                                           pair_text(p.i, p.j) + " of " +
                                                           std::to_string(particles_.size()));
      }
    }
  }
  for (std::uint64_t* x : {&steps_, &closing_steps_, &projections_, &lcp_iterations_, &lcp_solves_,
                           &contacts_opened_, &contacts_closed_, &refinements_, &regularized_solves_,
                           &inexact_restorations_, &retried_steps_, &regularized_lcps_,
                           &stale_factor_solves_, &stale_factor_failures_, &restoration_factorizations_,
                           &exact_cg_failures_}) {
    *x = r.value<std::uint64_t>();
  }
  max_power_residual_ = r.value<double>();
  max_projection_ = r.value<double>();
  closed_since_trace_ = r.value<bool>();
  // Checkpoints written before the held gaps were kept lack them: the contacts are then held at
  // their gaps at the next step, as those builds did.
  held_.clear();
  if (r.optional_tag("held-gaps")) {
    const auto count = r.value<std::uint64_t>();
    // A contact per pair of neighbours: far fewer than 64 per particle in any packing.
    if (count > 64 * std::uint64_t(particles_.size())) {
      throw EngineError(EngineError::Kind::kInvalid, "overdamped-hard: checkpoint holds " + std::to_string(count) +
                                                         " held gaps for " + std::to_string(particles_.size()) +
                                                         " particles (corrupt)");
    }
    held_.resize(count);
    for (std::size_t k = 0; k < held_.size(); ++k) {
      auto& [p, gap] = held_[k];
      p.i = r.value<std::uint32_t>();
      p.j = r.value<std::uint32_t>();
      gap = r.value<double>();
      const bool ordered = k == 0 || held_[k - 1].first < p;  // sorted by pair, as saved
      if (p.i >= p.j || p.j >= particles_.size() || !std::isfinite(gap) || !ordered) {
        throw EngineError(EngineError::Kind::kInvalid, "overdamped-hard: checkpoint holds pair " +
                                                           pair_text(p.i, p.j) + " of " +
                                                           std::to_string(particles_.size()) + " at a gap of " +
                                                           std::to_string(gap) + " (pairs in range, in order, gaps finite)");
      }
    }
  }
  neighbors_.build(particles_.position, box_);
  restart_point();
}

template class OverdampedHard<2>;
template class OverdampedHard<3>;

}  // namespace jamscale::sim
