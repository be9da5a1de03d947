#pragma once
/// \file gap_restoration.hpp
/// The projection after each step of an event-bounded integrator: the gaps of the contacts
/// (and of pairs pushed into overlap) are returned to their targets by the smallest
/// displacement, a few Newton passes of
///
///     (S W Sᵀ) λ = −(h − h_target),    δR = W Sᵀ λ,
///
/// (W = diag(ω_i/ξ): contact_geometry.hpp). The target of a contact is the gap it joined at
/// (`held`, clamped to [−max_overlap/2, contact_gap]), so that the restoration's residual errors
/// do not ratchet; pairs not held are closed to zero. Under pressure control the box scale s (the
/// log of the lengths) is one more coordinate, with ∂h_c/∂s = |r_c| and weight N ξ (a unit of s
/// moves every particle), which adds c cᵀ/(Nξ), c_c = |r_c|, to the operator: a state of
/// self-stress of the fixed box, whose gaps no particle displacement can close, is restored too.
///
/// Each pass reuses the factor it finds (FactorCache): the step's, moved to the pairs by row
/// updates, as the preconditioner of CG on this configuration's exact operator (a Newton step
/// without a factorization); a fresh factor where there is none or CG needs more than
/// kStaleIterations; a small regularization and a direct solve (the least-squares displacement)
/// for a singular set, a pass that made the error grow, and every pass from the fourth. A
/// restoration that converges with a factor of its own leaves it kRestored: the next force solve
/// starts from it.
///
/// Outcomes: converged (gap errors ≤ kRestorationTolerance); inexact (after kMaxRestorationPasses
/// the gaps are within the overlap budget and the contact window but cannot all close together:
/// counted, returned); RestoreFailure otherwise (the caller retries the step shorter).

#include <Eigen/Core>
#include <stdexcept>
#include <string>
#include <utility>
#include <vector>

#include "hard_contacts/contact_geometry.hpp"
#include "hard_contacts/factor_cache.hpp"
#include "hard_contacts/hard_contact_counters.hpp"
#include "jamscale/sim/box.hpp"

namespace jamscale::sim {

/// The gap errors of the restored pairs are driven below this (units of d_s): 1 % of the default
/// max_overlap (1e-8) and 1e-4 of the contact window (1e-6). The errors it leaves are a step's and
/// do not add up, since each contact is held at the gap it joined at, not at the gap the last
/// restoration left; a Newton step leaves h²/d_s, below it for the gap errors of a step.
inline constexpr double kRestorationTolerance = 1e-10;
/// Newton passes of one restoration (and rounds of pairs joining it, in the engine).
inline constexpr int kMaxRestorationPasses = 8;

/// A gap restoration that did not converge: the caller retries the step.
struct RestoreFailure : std::runtime_error {
  using std::runtime_error::runtime_error;
};

struct RestorationSettings {
  double drag = 1.0;           ///< ξ of W = diag(ω_i/ξ); the ω_i are the solver's (set_weights)
  bool box_scale = false;      ///< the box scale is a coordinate (pressure control)
  double max_overlap = 0.0;    ///< the overlap budget, d_s
  double contact_gap = 0.0;    ///< the contact window, d_s
  double d_small = 1.0;        ///< d_s
  std::string engine = "hard contacts";  ///< for messages
};

/// (pair, target gap), sorted by pair.
using HeldGaps = std::vector<std::pair<Pair, double>>;

template <int D>
class GapRestoration {
 public:
  GapRestoration(FactorCache<D>& cache, HardContactCounters& counters) : cache_(cache), counters_(counters) {}
  /// Restores the gaps of `pairs` (sorted) to their targets in `held` (sorted; zero for pairs not
  /// held), moving `position` (and, with box_scale, `box`).
  void restore(const std::vector<Pair>& pairs, const HeldGaps& held, const std::vector<double>& diameter,
               VecArray<D>& position, LeesEdwardsBox<D>& box, const RestorationSettings& settings);

 private:
  void set_targets(const HeldGaps& held);
  double measure(const VecArray<D>& position, const LeesEdwardsBox<D>& box);
  void newton_step(int pass, double hmax);
  void solve_with_factor();
  void displace(VecArray<D>& position, LeesEdwardsBox<D>& box) const;
  void apply(const Eigen::VectorXd& x, Eigen::VectorXd& out);
  void precondition(const Eigen::VectorXd& r, Eigen::VectorXd& out);

  FactorCache<D>& cache_;
  HardContactCounters& counters_;
  const RestorationSettings* set_ = nullptr;
  const std::vector<Pair>* pairs_ = nullptr;
  const std::vector<double>* diameter_ = nullptr;
  std::size_t n_ = 0;
  bool regularized_ = false;  ///< the solver holds a regularized factor of the pairs
  bool diverged_ = false;     ///< a pass made the gap error grow
  bool sm_ = false;           ///< zc_, cz_ are of the factor the solver holds
  double w_ = 1.0;            ///< N ξ: the box scale's weight
  double denom_ = 1.0;        ///< w + cz·zc
  std::vector<SolverContact<D>> contacts_;
  std::vector<double> target_;
  Eigen::VectorXd h_, length_, minus_h_, lambda_, zc_, cz_;
  VecArray<D> work_;
};

}  // namespace jamscale::sim
