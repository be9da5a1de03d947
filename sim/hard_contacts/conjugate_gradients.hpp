#pragma once
/// \file conjugate_gradients.hpp
/// Preconditioned conjugate gradients on a symmetric positive (semi)definite operator: the
/// polish of the contact forces and of the gap restoration's Newton steps, preconditioned by a
/// factor (possibly stale, regularized, or of a neighbouring contact set).

#include <Eigen/Core>
#include <algorithm>
#include <cmath>
#include <cstdint>

namespace jamscale::sim {

/// Stop when ‖b − A x‖ ≤ 1e-13 ‖b‖: a little above the round-off of the residual itself.
inline constexpr double kRefinementTolerance = 1e-13;
/// The residual's share of the power x·b: two decades below the 1e-9 the power balance promises.
inline constexpr double kPowerTolerance = 1e-12;

/// CG iterations on an exact or regularized factor beyond which the solve has not converged (on
/// a regularized one: the closing rates are incompatible with the network, jammed).
inline constexpr int kMaxRefinements = 40;
/// CG iterations a stale factor (normals one or more steps old) may take before the set is
/// factored afresh: a step rotates the normals by ~step_displacement, so a handful suffice.
inline constexpr int kStaleIterations = 8;

enum class CgOutcome { kConverged, kIterationLimit, kBreakdown };

/// Conjugate gradients from the given x. Converged when ‖b − A x‖ ≤ max(kRefinementTolerance ‖b‖,
/// `residual`) and, with `power`, the residual's share of x·b, |x·r| ≤ kPowerTolerance |x·b|
/// (for the forces x·b is the dissipation: near jamming x·b ≪ |x||b|, so the first criterion
/// alone would leave the power balance at 1e-13 √κ). `iterations` counts the iterations taken.
/// The residual is checked before it is preconditioned: a converged start, or the last
/// iteration, costs no application of the preconditioner.
template <class Apply, class Precondition>
CgOutcome conjugate_gradients(const Apply& apply, const Precondition& precondition,
                              const Eigen::VectorXd& b, Eigen::VectorXd& x, int max_iterations,
                              std::uint64_t& iterations, double residual = 0.0, bool power = true) {
  if (b.size() == 0) return CgOutcome::kConverged;
  const double target = std::max(kRefinementTolerance * b.norm(), residual);
  Eigen::VectorXd r, z, p, ap;
  apply(x, ap);
  r = b - ap;
  double rz = 0.0;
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

}  // namespace jamscale::sim
