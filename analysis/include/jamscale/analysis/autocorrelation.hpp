#pragma once
/// \file autocorrelation.hpp
/// Normalized autocorrelation function and integrated autocorrelation time of a time series, with
/// Sokal's automatic window (A. D. Sokal, "Monte Carlo methods in statistical mechanics:
/// foundations and new algorithms", Cargèse lectures 1996, §3; N. Madras & A. D. Sokal, J. Stat.
/// Phys. 50, 109 (1988)). Times are in samples.

#include <cstddef>
#include <span>
#include <vector>

namespace jamscale::analysis {

/// The window factor c of Sokal's criterion M ≥ c τ_int(M); c = 5 is his recommendation for
/// autocorrelations that decay roughly exponentially (the neglected tail is ~e^{−c}).
inline constexpr double kSokalWindowFactor = 5.0;

/// Below this many samples per τ_int the estimate is flagged unreliable (not converged): the
/// truncated sum and the mean subtraction are biased by O(τ/n); 50 follows emcee's threshold.
inline constexpr double kMinSamplesPerTau = 50.0;

/// ρ(k) = C(k)/C(0) for k = 0 … max_lag, with
///     C(k) = (1/n) Σ_{i=0}^{n−1−k} (x_i − x̄)(x_{i+k} − x̄),
/// the 1/n estimator (positive semi-definite; biased by O(k/n), which the 1/(n−k) one trades for a
/// large variance at long lags). Computed by FFT with zero padding (O(n log n)). ρ(0) = 1.
/// Throws AnalysisError if n < 2, max_lag ≥ n, a sample is not finite (element() = its index), or
/// the series is constant (C(0) = 0).
std::vector<double> autocorrelation(std::span<const double> x, std::size_t max_lag);

/// The integrated autocorrelation time with its automatic window.
struct IntegratedTime {
  double tau = 0;           ///< τ_int = 1/2 + Σ_{k=1}^{M} ρ(k); var(x̄) ≈ 2 τ_int C(0)/n
  double error = 0;         ///< Madras–Sokal 1σ: τ_int √(2 (2M + 1)/n)
  std::size_t window = 0;   ///< M, the smallest lag with M ≥ c τ_int(M) (n − 1 if none)
  std::size_t samples = 0;  ///< n
  bool converged = false;   ///< a window was found and n ≥ kMinSamplesPerTau · τ_int
  /// c, the window factor used.
  double window_factor = kSokalWindowFactor;
};

/// τ_int with Sokal's window. Same input requirements as autocorrelation(); window_factor must be
/// finite and > 0.
IntegratedTime integrated_autocorrelation_time(std::span<const double> x,
                                               double window_factor = kSokalWindowFactor);

/// The same from an autocorrelation already computed, acf = autocorrelation(x, K) of a series of
/// `samples` samples (saves the second FFT when the function is wanted too). The window is sought
/// among lags ≤ K: pass K = samples − 1 for the search of integrated_autocorrelation_time().
/// Throws AnalysisError if acf has fewer than 2 lags or more than `samples`.
IntegratedTime sokal_integrated_time(std::span<const double> acf, std::size_t samples,
                                     double window_factor = kSokalWindowFactor);

}  // namespace jamscale::analysis
