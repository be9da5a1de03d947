// The run estimators √⟨x²⟩ and ⟨a⟩/⟨b⟩ on series whose errors are known analytically.
#include "jamscale/analysis/estimators.hpp"

#include <boost/test/unit_test.hpp>
#include <cmath>
#include <limits>
#include <vector>

#include "jamscale/analysis/blocking.hpp"
#include "jamscale/analysis/error.hpp"
#include "synthetic.hpp"

namespace an = jamscale::analysis;
namespace syn = jamscale::analysis::testing;
namespace tt = boost::test_tools;

namespace {

// Round-off of sums of a few thousand O(1) numbers.
constexpr double kRoundOff = 1e-12;

// a = μa + x1, b = μb + c x1 + s x2 with x1, x2 independent unit-variance series (iid or AR(1)):
// var a = 1, var b = c² + s², cov(a, b) = c.
struct Pair {
  std::vector<double> a, b;
};
Pair correlated_pair(const std::vector<double>& x1, const std::vector<double>& x2, double mu_a,
                     double mu_b, double c, double s) {
  Pair p{std::vector<double>(x1.size()), std::vector<double>(x1.size())};
  for (std::size_t i = 0; i < x1.size(); ++i) {
    p.a[i] = mu_a + x1[i];
    p.b[i] = mu_b + c * x1[i] + s * x2[i];
  }
  return p;
}

// The delta-method variance of ⟨a⟩/⟨b⟩ per unit variance of the means: var(ā) = var(b̄)/(c²+s²)
// = V, cov(ā, b̄) = c V, so var R = V (1/μb² − 2 c μa/μb³ + (c² + s²) μa²/μb⁴).
double delta_method_factor(double mu_a, double mu_b, double c, double s) {
  return 1 / (mu_b * mu_b) - 2 * c * mu_a / (mu_b * mu_b * mu_b) +
         (c * c + s * s) * mu_a * mu_a / (mu_b * mu_b * mu_b * mu_b);
}

}  // namespace

BOOST_AUTO_TEST_SUITE(estimators)

BOOST_AUTO_TEST_CASE(iid_ratio_error_matches_the_delta_method_within_its_own_error) {
  const std::size_t n = 65536;
  const double mu_a = 2, mu_b = 4, c = 0.5, s = 1;
  const auto p = correlated_pair(syn::iid_gaussian(n, 0, 1, 21), syn::iid_gaussian(n, 0, 1, 22),
                                 mu_a, mu_b, c, s);
  const auto r = an::ratio_of_means(p.a, p.b);
  const double analytic = std::sqrt(delta_method_factor(mu_a, mu_b, c, s) / double(n));
  BOOST_TEST(r.converged);
  BOOST_TEST(r.samples == n);
  // Stochastic (seeds 21, 22): 4σ of the jackknife's own error; the delta method's next order,
  // (σ_b/μ_b)²/n ≈ 1e-6 relative, is far below it.
  BOOST_TEST(std::abs(r.error - analytic) < 4 * r.error_of_error,
             "stochastic: " << r.error << " vs " << analytic << " ± " << r.error_of_error);
  BOOST_TEST(std::abs(r.value - mu_a / mu_b) < 4 * analytic, "stochastic: " << r.value);
  // The value is the ratio of the plain means, not the mean of the ratios.
  const auto ma = an::block_average(p.a).mean, mb = an::block_average(p.b).mean;
  BOOST_TEST(r.value == ma / mb, tt::tolerance(kRoundOff));
}

BOOST_AUTO_TEST_CASE(
    ar1_ratio_error_needs_the_plateau_blocks_and_the_naive_jackknife_is_too_small) {
  const std::size_t n = 131072;
  const double rho = 0.9;  // τ_int = 9.5 samples
  const double mu_a = 3, mu_b = 5, c = 0.6, s = 0.8;
  const auto p = correlated_pair(syn::ar1(n, rho, 31), syn::ar1(n, rho, 32), mu_a, mu_b, c, s);
  const auto r = an::ratio_of_means(p.a, p.b);
  const double v = syn::ar1_error_of_mean(rho, n);
  const double analytic = v * std::sqrt(delta_method_factor(mu_a, mu_b, c, s));
  BOOST_TEST(r.converged);
  BOOST_TEST(r.block_size > 1u);
  // Stochastic (seeds 31, 32): the 0.5 % and 99.5 % quantiles of error/analytic over 1000 seed
  // pairs of this very series are 0.877 and 1.180 (estimators_calibration; like the blocking the
  // estimate is ~1.5 % low on average); the band is a little wider than that.
  constexpr double kLow = 0.85, kHigh = 1.25;
  BOOST_TEST(r.error / analytic > kLow, "stochastic: " << r.error << " vs " << analytic);
  BOOST_TEST(r.error / analytic < kHigh, "stochastic: " << r.error << " vs " << analytic);
  // The level-0 jackknife misses the factor √((1+ρ)/(1−ρ)) = 4.36; a third is far outside its
  // noise (its own error is 0.3 %).
  BOOST_TEST(an::ratio_jackknife_error(p.a, p.b, 1) < analytic / 3);
}

BOOST_AUTO_TEST_CASE(the_jackknife_of_a_mean_over_a_unit_denominator_is_its_standard_error) {
  // a = 1, 2, 3, 4 and b ≡ 1: R_(j) = (10 − a_j)/3 = 3, 8/3, 7/3, 2, mean 5/2; Σ (R_(j) − 5/2)² =
  // 1/4 + 1/36 + 1/36 + 1/4 = 5/9, times 3/4 = 5/12: σ = √(5/12), the standard error √(1.25/3).
  const std::vector<double> a{1, 2, 3, 4}, b{1, 1, 1, 1};
  BOOST_TEST(an::ratio_jackknife_error(a, b, 1) == std::sqrt(5.0 / 12.0), tt::tolerance(1e-15));
  // Blocks of 2: sums 3, 7 over 2, 2: R_(j) = 7/2, 3/2, mean 5/2, Σ dev² = 2, times 1/2: σ = 1,
  // the blocking's level-1 error (blocking_test's hand-computed case).
  BOOST_TEST(an::ratio_jackknife_error(a, b, 2) == 1.0, tt::tolerance(1e-15));
  const auto r = an::ratio_of_means(a, b);
  BOOST_TEST(r.value == 2.5);
  // Four samples make no plateau: flagged.
  BOOST_TEST(!r.converged);
}

BOOST_AUTO_TEST_CASE(a_ratio_over_fewer_than_the_minimum_blocks_is_not_converged) {
  // 24 iid samples: the blockings have no level with 16 blocks and three levels after it.
  const auto a = syn::iid_gaussian(24, 2, 1, 41), b = syn::iid_gaussian(24, 4, 1, 42);
  const auto r = an::ratio_of_means(a, b);
  BOOST_TEST(!r.converged);
  BOOST_TEST(std::isfinite(r.error));
}

BOOST_AUTO_TEST_CASE(a_denominator_held_by_one_block_leaves_the_error_undefined) {
  // b is nonzero in the first sample only: leaving out block 0 leaves B − B_0 = 0.
  std::vector<double> a(64, 1.0), b(64, 0.0);
  b[0] = 1;
  const auto r = an::ratio_of_means(a, b);
  BOOST_TEST(r.value == 64.0);
  BOOST_TEST(std::isnan(r.error));
  BOOST_TEST(!r.converged);
}

BOOST_AUTO_TEST_CASE(rms_of_a_constant_is_its_magnitude_with_zero_error) {
  // 1.5² = 2.25 and its sums and pair means are exact in binary: the blocked variance is 0.
  const std::vector<double> x(1000, -1.5);
  const auto e = an::rms_estimate(x);
  BOOST_TEST(e.value == 1.5);
  BOOST_TEST(e.error == 0.0);
  BOOST_TEST(e.samples == 1000u);
  const auto zero = an::rms_estimate(std::vector<double>(100, 0.0));
  BOOST_TEST(zero.value == 0.0);
  BOOST_TEST(zero.error == 0.0);  // not 0/0
}

BOOST_AUTO_TEST_CASE(rms_of_iid_gaussians_has_the_delta_method_error) {
  // x ~ N(μ, σ²): ⟨x²⟩ = μ² + σ², var x² = 2σ⁴ + 4μ²σ², so σ(√m) = √(var x²/n)/(2√(μ² + σ²)).
  const std::size_t n = 65536;
  const double mu = 1, sigma = 2;
  const auto e = an::rms_estimate(syn::iid_gaussian(n, mu, sigma, 51));
  const double m = mu * mu + sigma * sigma;
  const double analytic =
      std::sqrt((2 * std::pow(sigma, 4) + 4 * mu * mu * sigma * sigma) / double(n)) /
      (2 * std::sqrt(m));
  BOOST_TEST(e.converged);
  // Stochastic (seed 51): 4σ bands, σ the error's own error and the error itself.
  BOOST_TEST(std::abs(e.error - analytic) < 4 * e.error_of_error,
             "stochastic: " << e.error << " vs " << analytic << " ± " << e.error_of_error);
  BOOST_TEST(std::abs(e.value - std::sqrt(m)) < 4 * analytic, "stochastic: " << e.value);
  // The root of the mean square, not the mean of |x|: for this series they differ by far more
  // than the error (⟨|x|⟩ ≈ 1.79 against √5 = 2.24, 74 errors apart).
  double mean_abs = 0;
  for (double v : syn::iid_gaussian(n, mu, sigma, 51)) mean_abs += std::abs(v) / double(n);
  BOOST_TEST(e.value - mean_abs > 50 * e.error);
}

BOOST_AUTO_TEST_CASE(empty_short_mismatched_or_non_finite_series_are_refused_with_their_reason) {
  const std::vector<double> empty, one{1.0}, two{1.0, 2.0}, three{1.0, 2.0, 3.0};
  const std::vector<double> with_nan{1.0, std::nan(""), 2.0}, zeros{0.0, 0.0, 0.0};
  BOOST_TEST(syn::message_of([&] { an::rms_estimate(empty); }) ==
             "rms estimate: 0 samples, needs at least 2");
  BOOST_TEST(syn::message_of([&] { an::rms_estimate(one); }) ==
             "rms estimate: 1 samples, needs at least 2");
  BOOST_TEST(syn::message_of([&] { an::rms_estimate(with_nan); }) ==
             "sample[1] = nan is not finite");
  BOOST_TEST(syn::message_of([&] { an::ratio_of_means(empty, empty); }) ==
             "ratio of means: 0 samples, needs at least 2");
  BOOST_TEST(syn::message_of([&] { an::ratio_of_means(two, three); }) ==
             "ratio of means: numerator has 2 samples, denominator 3");
  BOOST_TEST(syn::message_of([&] { an::ratio_of_means(three, with_nan); }) ==
             "denominator sample[1] = nan is not finite");
  BOOST_TEST(syn::message_of([&] { an::ratio_of_means(three, zeros); }) ==
             "ratio of means: the mean of the denominator is 0");
  BOOST_TEST(syn::message_of([&] { an::ratio_jackknife_error(three, three, 2); }) ==
             "ratio jackknife: 3 samples make 1 block(s) of 2, needs at least 2");
  BOOST_TEST(syn::message_of([&] { an::ratio_jackknife_error(three, three, 0); }) ==
             "ratio jackknife: block size 0, needs at least 1");
}

BOOST_AUTO_TEST_SUITE_END()
