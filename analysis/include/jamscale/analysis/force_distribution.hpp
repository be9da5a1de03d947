#pragma once
/// \file force_distribution.hpp
/// The small-force exponent θ of a distribution of contact forces, P(x) ∼ x^θ at small x (paper
/// Eq. (08): θe for extended contacts; θ_ℓ for localized ones), from the cumulative distribution
/// of several packings' forces, never from a log-binned histogram.
///
/// **Input.** Per packing, the normalized forces x ≥ 0 of one class of contacts (f/⟨f⟩ or f/p:
/// the normalization is the caller's). Packings are the independent units; forces within a
/// packing are correlated (they balance each other), so every error resamples packings.
///
/// **The fit.** The pooled forces (n of them) sorted, x_(1) ≤ … ≤ x_(n), the empirical cumulative
/// C(x) = (#{x' ≤ x} − 1/2)/n (the midpoint of the ECDF's step). C(x) ∼ x^{1+θ}: ln C(x_q) is
/// fitted by a + (1 + θ) ln x_q (ordinary least squares) at 16 points x_q evenly spaced in ln x
/// over the window (so every stretch of ln x weighs the same: the forces themselves crowd the
/// top of the window, where a smooth correction bends the law)
///     x_lo = x_(n_lo)              (n_lo = lowest_count = 20: fewer than 20 forces lie below,
///                                   so the cumulative at x_lo is known to ≈ 1/√20 ≈ 22 %),
///     x_hi = x_(⌈c_hi n⌉)          (c_hi = upper_fraction = 0.1: the smallest tenth of the
///                                   forces, where a P(x) ∼ x^θ g(x) with g smooth has bent the
///                                   cumulative's local slope by a few percent only).
/// A fixed fraction of the distribution rather than "where the local slope stops drifting":
/// the drift rule needs the local slope's noise, which at the bottom of the window is as large as
/// the drift it looks for, while a fixed fraction is the same rule for every class and N.
///
/// **Errors.** σ_bootstrap: the bootstrap over packings (bootstrap.hpp; the window re-chosen by
/// the same rule on every resample). σ_window: the larger shift of θ when x_hi is halved or
/// doubled. σ = √(σ_bootstrap² + σ_window²).
///
/// **Is it a power law?** Reported as kNoPowerLaw (with θ still computed, never hidden) when
///   - θ of the window exceeds max_theta (3): the cumulative rises faster than x⁴, the onset
///     of a gap below a finite smallest force, not a small-force power law (θe and θ_ℓ are
///     below 1); θ is then reported without errors (NaN) and without the local slopes, or
///   - θ from the lower and the upper half of the window (split at the geometric middle) differ
///     by more than drift_sigmas (3) bootstrap σ of the difference plus drift_tolerance (0.15:
///     several times the ≈ 0.04 between the halves of a Weibull law, x^θ e^{−x^{1+θ}}).
/// Too few packings or forces (or a window with too few points) is refused: AnalysisError.
///
/// **Local slope.** θ_loc(x) = ln(C(x√2)/C(x/√2))/ln 2 − 1 at slope_points log-spaced x from
/// x_lo √2 to 2 x_hi (beyond the window, to show where the power law ends), with its bootstrap σ:
/// the figure's check that the fitted window sits on a plateau.

#include <cstddef>
#include <cstdint>
#include <span>
#include <string>
#include <vector>

namespace jamscale::analysis {

struct SmallForceOptions {
  std::size_t lowest_count = 20;   ///< n_lo: x_lo is the n_lo-th smallest force
  double upper_fraction = 0.1;     ///< c_hi: x_hi is where the cumulative reaches c_hi
  std::size_t min_in_window = 50;  ///< fewer forces in the window: refused
  std::size_t min_packings = 4;    ///< fewer packings: refused (the bootstrap needs units)
  double max_theta = 3.0;          ///< θ of the window above this: no power law
  double drift_sigmas = 3.0;       ///< the drift test's allowance in bootstrap σ …
  double drift_tolerance = 0.15;   ///< … plus this absolute drift of θ
  std::size_t slope_points = 8;    ///< local-slope points
  std::size_t resamples = 200;     ///< bootstrap resamples
  std::uint64_t seed = 1;          ///< bootstrap seed
};

enum class SmallForceVerdict { kPowerLaw, kNoPowerLaw };

/// θ_loc at x (see the file comment), from `below` forces under the lower edge x/√2.
struct LocalSlope {
  double x = 0.0, theta = 0.0, sigma = 0.0;
  std::size_t below = 0;
};

struct SmallForceExponent {
  SmallForceVerdict verdict = SmallForceVerdict::kPowerLaw;
  std::string reason;  ///< why kNoPowerLaw (empty otherwise)
  double theta = 0.0;  ///< the fit on the full sample
  double sigma = 0.0, sigma_bootstrap = 0.0, sigma_window = 0.0;
  double theta_x_hi_half = 0.0, theta_x_hi_double = 0.0;  ///< the window systematic's fits
  double theta_lower_half = 0.0, theta_upper_half = 0.0;  ///< the drift test's fits
  double sigma_drift = 0.0;  ///< bootstrap σ of θ_lower_half − θ_upper_half
  double x_lo = 0.0, x_hi = 0.0;
  std::size_t packings = 0, contacts = 0, in_window = 0;
  std::size_t resamples = 0, failed = 0;  ///< the bootstrap's
  std::vector<LocalSlope> local;
};

/// θ of the small-x power law of the pooled forces (see the file comment). Throws AnalysisError
/// for fewer than min_packings packings, a negative or non-finite force, a window holding fewer
/// than min_in_window forces (or fewer than 10 once x_hi is halved), or at least n_lo zero forces.
SmallForceExponent small_force_exponent(std::span<const std::vector<double>> packings,
                                        const SmallForceOptions& options = {});

}  // namespace jamscale::analysis
