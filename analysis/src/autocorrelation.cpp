#include "jamscale/analysis/autocorrelation.hpp"

#include <gsl/gsl_fft_halfcomplex.h>
#include <gsl/gsl_fft_real.h>

#include <algorithm>
#include <cmath>
#include <numeric>
#include <string>

#include "gsl_support.hpp"
#include "jamscale/analysis/error.hpp"
#include "validation.hpp"

namespace jamscale::analysis {
namespace {

std::size_t next_power_of_two(std::size_t n) {
  std::size_t p = 1;
  while (p < n) p <<= 1;
  return p;
}

// n·C(k) for k = 0 … n−1 by the Wiener–Khinchin theorem: the inverse FFT of the power spectrum
// of the centred series, padded with zeros to a power of two ≥ 2n so that the circular
// correlation equals the linear one. Real FFTs in GSL's half-complex layout (z[k] = Re, z[m−k] =
// Im for 0 < k < m/2).
std::vector<double> autocovariance_sums(std::span<const double> x) {
  detail::use_gsl_without_abort();
  const double mean = std::accumulate(x.begin(), x.end(), 0.0) / static_cast<double>(x.size());
  const std::size_t m = next_power_of_two(2 * x.size());
  std::vector<double> z(m, 0.0);
  for (std::size_t i = 0; i < x.size(); ++i) z[i] = x[i] - mean;
  detail::check_gsl(gsl_fft_real_radix2_transform(z.data(), 1, m), "autocorrelation FFT");
  z[0] *= z[0];
  z[m / 2] *= z[m / 2];
  for (std::size_t k = 1; k < m / 2; ++k) {
    z[k] = z[k] * z[k] + z[m - k] * z[m - k];
    z[m - k] = 0;
  }
  detail::check_gsl(gsl_fft_halfcomplex_radix2_inverse(z.data(), 1, m), "autocorrelation FFT");
  z.resize(x.size());
  return z;
}

std::vector<double> normalized_autocorrelation(std::span<const double> x) {
  detail::require_samples(x.size(), 2, "autocorrelation");
  detail::require_finite(x, "sample");
  std::vector<double> rho = autocovariance_sums(x);
  const double c0 = rho[0];
  // Relative to the series' own scale, so that a constant series with round-off is caught too.
  double scale = 0;
  for (double v : x) scale = std::max(scale, v * v);
  if (!(c0 > 1e-28 * scale * static_cast<double>(x.size()))) {
    throw AnalysisError("autocorrelation: the series is constant (variance 0): undefined");
  }
  for (double& r : rho) r /= c0;
  return rho;
}

}  // namespace

std::vector<double> autocorrelation(std::span<const double> x, std::size_t max_lag) {
  detail::require_samples(x.size(), 2, "autocorrelation");
  if (max_lag >= x.size()) {
    throw AnalysisError("autocorrelation: max lag " + std::to_string(max_lag) +
                        " must be < the number of samples, " + std::to_string(x.size()));
  }
  std::vector<double> rho = normalized_autocorrelation(x);
  rho.resize(max_lag + 1);
  return rho;
}

IntegratedTime integrated_autocorrelation_time(std::span<const double> x, double window_factor) {
  const std::vector<double> rho = normalized_autocorrelation(x);
  return sokal_integrated_time(rho, x.size(), window_factor);
}

IntegratedTime sokal_integrated_time(std::span<const double> acf, std::size_t samples,
                                     double window_factor) {
  if (!(std::isfinite(window_factor) && window_factor > 0)) {
    throw AnalysisError("integrated autocorrelation time: window factor " +
                        detail::show(window_factor) + " must be finite and > 0");
  }
  if (acf.size() < 2 || acf.size() > samples) {
    throw AnalysisError("integrated autocorrelation time: " + std::to_string(acf.size()) +
                        " lags of the autocorrelation, needs 2 … " + std::to_string(samples) +
                        " (the number of samples)");
  }
  IntegratedTime t;
  t.window_factor = window_factor;
  t.samples = samples;
  t.tau = 0.5;
  t.window = acf.size() - 1;
  bool found = false;
  for (std::size_t m = 1; m < acf.size() && !found; ++m) {
    t.tau += acf[m];
    if (static_cast<double>(m) >= window_factor * t.tau) {
      t.window = m;
      found = true;
    }
  }
  const auto n = static_cast<double>(samples);
  t.error = t.tau * std::sqrt(2.0 * (2.0 * static_cast<double>(t.window) + 1.0) / n);
  t.converged = found && n >= kMinSamplesPerTau * t.tau;
  return t;
}

}  // namespace jamscale::analysis
