#pragma once
/// \file fit_uncertainty.hpp
/// The two errors of a fitted exponent beyond the covariance of one fit (PHYSICS.md §4): the
/// bootstrap over the fitted points (statistical) and the spread over fit windows (systematic:
/// corrections to scaling make the exponent drift with the window).

#include <cstddef>
#include <cstdint>
#include <vector>

#include "jamscale/analysis/bootstrap.hpp"
#include "jamscale/analysis/power_law_fit.hpp"

namespace jamscale::analysis {

/// Window scan. The points inside the outer window, sorted by x with equal x merged, are
/// x_(1) < … < x_(m). Every contiguous sub-window [x_(i), x_(j)] holding at least `min_points`
/// points is fitted with the same model. `min_points` = 0 means max(parameters + 2, ⌈n/2⌉), n the
/// number of points in the outer window: shorter windows would mostly measure noise.
struct ScanOptions {
  std::size_t min_points = 0;
  std::size_t max_windows = 20000;  ///< refuse (AnalysisError) scans that would fit more windows
};

/// Invariant: fits.size() ≥ 1; the extrema and spread are over the converged fits only.
struct WindowScan {
  std::vector<PowerLawFit> fits;  ///< ordered by first point, then by last point
  std::size_t min_points = 0;     ///< the value used
  std::size_t failed = 0;         ///< fits that did not converge (excluded below)
  double exponent_min = 0, exponent_max = 0;
  double spread = 0;        ///< exponent_max − exponent_min
  double exponent_std = 0;  ///< standard deviation of the exponent over the windows
  /// spread/2: the half-width of the band holding every window's exponent, reported as the
  /// systematic error next to the main fit's statistical error.
  double systematic_error = 0;
  /// The median of the windows' own exponent errors. A spread not much larger than this is mostly
  /// the statistical scatter of the shorter windows, not a drift from corrections to scaling.
  double median_window_error = 0;
};

/// Fits every window (kFree: starting from model.x_c, else from the profile guess of each window).
/// Throws AnalysisError if no window has min_points points, more than max_windows would be fitted,
/// or no window's fit converges.
WindowScan scan_fit_windows(const FitData& data, const PowerLawModel& model,
                            const FitWindow& outer = {}, const ScanOptions& options = {});

/// Bootstrap of a fit over its points (the pairs bootstrap: resample (x_i, y_i, σ_i) inside the
/// window; each point is one independent measurement, e.g. one run). kFree resamples start from
/// the x_c of the fit to the full sample; a resample whose fit does not converge or is degenerate
/// counts as failed.
struct FitBootstrap {
  double exponent_mean = 0, exponent_std = 0;
  double amplitude_mean = 0, amplitude_std = 0;
  double x_c_mean = 0, x_c_std = 0;  ///< NaN unless kFree
  std::size_t resamples = 0, failed = 0;
  std::uint64_t seed = 0;
};

FitBootstrap bootstrap_power_law(const FitData& data, const PowerLawModel& model,
                                 const FitWindow& window = {},
                                 const BootstrapOptions& options = {});

}  // namespace jamscale::analysis
