// Autocorrelation and integrated time on AR(1), where ρ(k) = ρ^k and τ_int = (1+ρ)/(2(1−ρ)).
#include "jamscale/analysis/autocorrelation.hpp"

#include <boost/test/unit_test.hpp>
#include <cmath>
#include <numeric>
#include <vector>

#include "jamscale/analysis/error.hpp"
#include "synthetic.hpp"

namespace an = jamscale::analysis;
namespace syn = jamscale::analysis::testing;

namespace {

// The slow, obviously correct twin of the FFT: the defining double sum.
std::vector<double> direct_autocorrelation(const std::vector<double>& x, std::size_t max_lag) {
  const double n = double(x.size());
  const double mean = std::accumulate(x.begin(), x.end(), 0.0) / n;
  std::vector<double> c(max_lag + 1, 0.0);
  for (std::size_t k = 0; k <= max_lag; ++k) {
    for (std::size_t i = 0; i + k < x.size(); ++i) c[k] += (x[i] - mean) * (x[i + k] - mean);
  }
  for (std::size_t k = max_lag + 1; k-- > 0;) c[k] /= c[0];
  return c;
}

// Bartlett's variance of the estimated ρ(k) for AR(1) (Box & Jenkins):
// (1/n)[(1+ρ²)(1−ρ^{2k})/(1−ρ²) − 2kρ^{2k}].
double bartlett_sd(double rho, std::size_t k, std::size_t n) {
  const double r2k = std::pow(rho, 2.0 * double(k));
  return std::sqrt(((1 + rho * rho) * (1 - r2k) / (1 - rho * rho) - 2.0 * double(k) * r2k) /
                   double(n));
}

}  // namespace

BOOST_AUTO_TEST_SUITE(autocorrelation)

BOOST_AUTO_TEST_CASE(fft_matches_the_direct_sum) {
  const auto x = syn::ar1(1000, 0.7, 21);  // 1000: not a power of two, so the padding is exercised
  const auto fast = an::autocorrelation(x, 999);
  const auto slow = direct_autocorrelation(x, 999);
  for (std::size_t k = 0; k < fast.size(); ++k) {
    BOOST_TEST(std::abs(fast[k] - slow[k]) < 1e-12, "lag " << k);  // FFT round-off, O(ε log n)
  }
}

BOOST_AUTO_TEST_CASE(ar1_autocorrelation_is_rho_to_the_lag) {
  const std::size_t n = 131072;
  const double rho = 0.9;
  const auto acf = an::autocorrelation(syn::ar1(n, rho, 4), 40);
  BOOST_TEST(acf[0] == 1.0);
  for (std::size_t k = 1; k <= 40; ++k) {
    // Stochastic (seed 4): 4σ of Bartlett's sampling error of ρ̂(k).
    BOOST_TEST(std::abs(acf[k] - std::pow(rho, double(k))) < 4 * bartlett_sd(rho, k, n),
               "stochastic: lag " << k << " acf " << acf[k]);
  }
}

BOOST_AUTO_TEST_CASE(ar1_integrated_time_matches_the_analytic_value) {
  const double rho = 0.9;
  const auto t = an::integrated_autocorrelation_time(syn::ar1(131072, rho, 8));
  const double analytic = (1 + rho) / (2 * (1 - rho));  // 9.5
  BOOST_TEST(t.converged);
  BOOST_TEST(double(t.window) >= an::kSokalWindowFactor * t.tau);
  // Stochastic (seed 8): 4σ of the Madras–Sokal error; the truncation bias ρ^M/(1−ρ) at M ≈ 48 is
  // 0.06, a fraction of that.
  BOOST_TEST(std::abs(t.tau - analytic) < 4 * t.error,
             "stochastic: tau " << t.tau << " ± " << t.error << " vs " << analytic);
}

BOOST_AUTO_TEST_CASE(white_noise_has_tau_one_half) {
  const auto t = an::integrated_autocorrelation_time(syn::iid_gaussian(65536, 0, 1, 2));
  BOOST_TEST(t.converged);
  BOOST_TEST(std::abs(t.tau - 0.5) < 4 * t.error, "stochastic: tau " << t.tau);  // 4σ, seed 2
}

BOOST_AUTO_TEST_CASE(integrated_time_from_a_computed_autocorrelation_is_the_same) {
  const auto x = syn::ar1(5000, 0.6, 12);
  const auto direct = an::integrated_autocorrelation_time(x);
  const auto from_acf = an::sokal_integrated_time(an::autocorrelation(x, x.size() - 1), x.size());
  BOOST_TEST(from_acf.tau == direct.tau);
  BOOST_TEST(from_acf.window == direct.window);
  // Fewer lags than the window needs: the search stops at the last lag, unconverged.
  const auto truncated = an::sokal_integrated_time(an::autocorrelation(x, 2), x.size());
  BOOST_TEST(!truncated.converged);
  BOOST_TEST(truncated.window == 2u);
}

BOOST_AUTO_TEST_CASE(short_correlated_series_is_flagged) {
  // τ_int ≈ 1000 for ρ = 0.999: far fewer than 50 τ samples.
  const auto t = an::integrated_autocorrelation_time(syn::ar1(2000, 0.999, 1));
  BOOST_TEST(!t.converged);
}

BOOST_AUTO_TEST_CASE(rejects_bad_input) {
  const std::vector<double> constant(100, 2.0), x{1, 2, 3};
  BOOST_CHECK_THROW(an::autocorrelation(constant, 5), an::AnalysisError);
  BOOST_CHECK_THROW(an::autocorrelation(x, 3), an::AnalysisError);  // max lag must be < n
  BOOST_CHECK_THROW(an::integrated_autocorrelation_time(x, 0.0), an::AnalysisError);
  BOOST_CHECK_THROW(an::integrated_autocorrelation_time(x, NAN), an::AnalysisError);
}

BOOST_AUTO_TEST_SUITE_END()
