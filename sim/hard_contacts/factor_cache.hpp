#pragma once
/// \file factor_cache.hpp
/// Which factor of the contact operator the solver holds, and what it may serve.
///
/// The force solve (active_set_lcp.hpp) and the gap restoration (gap_restoration.hpp) share one
/// ContactSolver, whose factor is expensive to make and cheap to reuse: as the preconditioner of
/// conjugate gradients on a neighbouring problem (the same contacts with normals a step old, the
/// configuration the restoration just produced), or moved to another contact set by row updates.
/// FactorCache names the factor's provenance as a state and keeps the contacts it was made for:
///
///   kNone         no usable factor (a new pattern, a restart, a failed row update)
///   kRegularized  of A + βI for a singular set: it preconditions that set only, serves nothing else
///   kFresh        exact, from the normals of the current force solve (row updates keep it so)
///   kRestored     exact, factored by the last gap restoration from the configuration it left
///   kStale        exact, from the normals of an earlier configuration
///
/// Transitions: a force solve begins by ageing kFresh and kRestored to kStale (reporting whether
/// it was kRestored: that factor serves the solve's first set as a preconditioner whatever the
/// policy); a restoration begins by ageing them the same way, and its exact factorizations are
/// kRestored until it ends without converging. factored() is valid in the exact
/// states (kFresh, kRestored, kStale) only.
///
/// The policy (numerics.factor) says whether a kStale factor preconditions the force solves
/// between events: kFresh never, kReuse always, kAuto where a factorization is expensive (more
/// than kReuseFlopsPerEntry flops per entry of the factor: in practice 3D).
///
/// Under pressure control the force solve also leaves the Sherman–Morrison pair of its factor
/// (z = P c for the branch lengths c of its contacts), valid while the solver's factor is
/// unchanged; the restoration's first pass starts from it instead of solving for it again.

#include <Eigen/Core>
#include <cassert>
#include <cstdint>
#include <memory>
#include <string_view>
#include <vector>

#include "hard_contacts/contact_solver.hpp"

namespace jamscale::sim {

enum class FactorPolicy { kAuto, kFresh, kReuse };
/// The policy of a scene's numerics.factor ("auto", "fresh", "reuse"; anything else is kAuto:
/// scenes are validated before).
constexpr FactorPolicy factor_policy_named(std::string_view name) {
  return name == "reuse" ? FactorPolicy::kReuse : name == "fresh" ? FactorPolicy::kFresh : FactorPolicy::kAuto;
}
enum class FactorState { kNone, kRegularized, kFresh, kRestored, kStale };

/// kAuto reuses a stale factor where a factorization takes more than this many flops per entry of
/// L, and factors afresh per force solve otherwise (docs/benchmarks.md has the side-by-side
/// timings that chose it: reuse wins in 3D, where factors are dense, and loses in 2D).
inline constexpr double kReuseFlopsPerEntry = 80.0;

template <int D>
class FactorCache {
 public:
  FactorCache(std::unique_ptr<ContactSolver<D>> solver, FactorPolicy policy)
      : solver_(std::move(solver)), policy_(policy) {}

  ContactSolver<D>& solver() { return *solver_; }
  const ContactSolver<D>& solver() const { return *solver_; }
  FactorState state() const { return state_; }
  bool exact() const {
    return state_ == FactorState::kFresh || state_ == FactorState::kRestored || state_ == FactorState::kStale;
  }
  /// The contacts of the exact factor, in solve order (valid while exact()).
  const std::vector<Pair>& factored() const {
    assert(exact());
    return factored_;
  }
  /// Whether the policy lets a stale factor precondition the force solves between events.
  bool reuse_between_events() const;

  /// The solver's candidate pairs (its symbolic analysis).
  const std::vector<Pair>& pattern() const { return pattern_; }
  /// Sets the pattern (one symbolic analysis): the factor is dropped.
  void set_pattern(const std::vector<Pair>& pairs, std::size_t n);
  /// Makes the pattern hold every pair of `touching` (sorted): where one is missing the pattern
  /// becomes `near` (the pairs within the pattern window, a superset). Returns whether it changed.
  bool cover(const std::vector<Pair>& touching, const std::vector<Pair>& near, std::size_t n);
  /// After a checkpoint's pattern was assigned (or the run restarts): no factor, the analysis of
  /// pattern() made again, so that the run continues from exactly this state, resumed or not.
  void restart(std::vector<Pair> pattern, std::size_t n);

  /// A force solve begins: kFresh and kRestored age to kStale; returns whether it was kRestored.
  bool begin_force_solve();
  /// A gap restoration begins: kFresh and kRestored age to kStale.
  void begin_restoration();
  /// A restoration that ends without converging: its factor is not the configuration's.
  void end_restoration_inexact();

  /// Factors S W Sᵀ exactly for these contacts (pairs: the same, in order) into state `as`
  /// (kFresh or kRestored). Returns false when singular: the factor is then unusable (kNone).
  bool factor_exact(const std::vector<SolverContact<D>>& contacts, const std::vector<Pair>& pairs,
                    std::size_t n, double drag, FactorState as);
  /// Factors S W Sᵀ + βI (kRegularized).
  void factor_regularized(const std::vector<SolverContact<D>>& contacts, std::size_t n, double drag, double beta);
  /// Moves the exact factor to these contacts by row updates (nothing to do where they are the
  /// factored ones); the state is kept. Returns false when the updated factor is singular: kNone.
  bool move_to(const std::vector<SolverContact<D>>& contacts, const std::vector<Pair>& pairs);
  /// Drops the factor (kNone), e.g. when the caller found it not positive definite.
  void drop() {
    state_ = FactorState::kNone;
    factored_.clear();
  }

  /// Keeps the force solve's Sherman–Morrison pair z = P c of the current factor.
  void keep_sherman_morrison(Eigen::VectorXd z, Eigen::VectorXd c);
  /// The kept pair, if it is of the current exact factor of exactly `pairs`.
  bool sherman_morrison_for(const std::vector<Pair>& pairs, Eigen::VectorXd& z, Eigen::VectorXd& c) const;

 private:
  /// Changes whenever the solver's factor does (its factorization, row-update and analysis counts).
  std::uint64_t solver_state() const {
    return solver_->factorizations() + solver_->row_updates() + solver_->analyses();
  }

  std::unique_ptr<ContactSolver<D>> solver_;
  FactorPolicy policy_;
  FactorState state_ = FactorState::kNone;
  std::vector<Pair> factored_;  ///< the contacts of the exact factor, in order
  std::vector<Pair> pattern_;   ///< the solver's candidate pairs
  Eigen::VectorXd sm_z_, sm_c_;
  std::uint64_t sm_state_ = ~std::uint64_t(0);  ///< solver_state() when sm_z_ was kept
};

}  // namespace jamscale::sim
