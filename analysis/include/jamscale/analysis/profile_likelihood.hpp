#pragma once
/// \file profile_likelihood.hpp
/// Profile-likelihood intervals for the critical power-law fit y = A |x − x_c|^b with x_c free
/// (fit_power_law_critical). Over less than about three decades b and x_c trade off (PHYSICS.md
/// §4) and χ² is far from quadratic in them, so the covariance errors can be much too small (or
/// large) on one side. The profile of a parameter θ is χ²_prof(θ) = min of χ² over the other two
/// parameters with θ held; the interval is where χ²_prof(θ) − χ²_min ≤ s², s the fit's error
/// scale (Δχ² = 1: the 68 % interval of one parameter; scaled by s² like the covariance errors
/// when the points scatter more than their errors say).
///
/// - x_c profile: with x_c held the fit is linear in (ln A, b): χ²_prof(x_c) is the χ² of
///   fit_power_law_fixed_critical, scanned from x_c towards the data's edge and away from it out
///   to the runaway limit of the critical fit (100 data spans).
/// - b profile: with b held, ln A is a weighted mean and χ² a function of x_c alone, minimized
///   over distances |x_edge − x_c| = span·10^t, t ∈ [−6, 2] on a grid then by golden section; b
///   is scanned outward from its best value in steps of a quarter of its covariance error, up
///   to 40 of them, and each crossing refined by bisection.
/// An end the scan does not reach is reported as unbounded (the data bound the parameter on one
/// side only): the interval is then not an error bar.

#include <limits>

#include "jamscale/analysis/power_law_fit.hpp"

namespace jamscale::analysis {

struct ProfileInterval {
  static constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
  double lo = kNaN, hi = kNaN;  ///< the ends (the scan's last value where unbounded)
  bool lo_bounded = false, hi_bounded = false;
  double delta_chi2 = 1.0;  ///< the threshold used, s²
  bool bounded() const { return lo_bounded && hi_bounded; }
  /// (hi − lo)/2 when bounded, +∞ otherwise.
  double half_width() const;
};

/// The interval of b of a converged critical-free fit `fit` of `data` (same window). Throws
/// AnalysisError if `fit` is not a converged kFree fit.
ProfileInterval profile_exponent(const FitData& data, const PowerLawFit& fit,
                                 const FitWindow& window = {});

/// The interval of x_c, as above.
ProfileInterval profile_critical_value(const FitData& data, const PowerLawFit& fit,
                                       const FitWindow& window = {});

}  // namespace jamscale::analysis
