// Window scans (systematic error) and bootstraps (statistical error) of fitted exponents.
#include "jamscale/analysis/fit_uncertainty.hpp"

#include <boost/test/unit_test.hpp>
#include <cmath>
#include <vector>

#include "jamscale/analysis/error.hpp"
#include "synthetic.hpp"

namespace an = jamscale::analysis;
namespace syn = jamscale::analysis::testing;

namespace {

using syn::Series;

// y = x^b (1 + c x^ω) on log-spaced x in [1e-4, 1]: a leading power law with a correction to
// scaling of relative size c x^ω (c = 0: a pure power law). 2 % errors, noise when seed ≠ 0.
Series corrected_power_law(double b, double c, double omega, int points, std::uint64_t seed) {
  Series s;
  syn::Gaussian g(seed);
  for (int i = 0; i < points; ++i) {
    const double x = std::pow(10.0, -4.0 + 4.0 * i / (points - 1));
    const double y = std::pow(x, b) * (1 + c * std::pow(x, omega));
    s.x.push_back(x);
    s.y.push_back(seed ? y * (1 + 0.02 * g()) : y);
    s.sigma.push_back(0.02 * y);
  }
  return s;
}

}  // namespace

BOOST_AUTO_TEST_SUITE(fit_uncertainty)

BOOST_AUTO_TEST_CASE(window_scan_spread_is_zero_for_exact_power_law_data) {
  const Series s = corrected_power_law(-0.5, 0.0, 0.5, 17, 0);
  const auto scan = an::scan_fit_windows(s.data(), {});
  // min_points defaults to max(2 + 2, ⌈17/2⌉) = 9: windows [i, j] with j − i ≥ 8, 45 of them.
  BOOST_TEST(scan.min_points == 9u);
  BOOST_TEST(scan.fits.size() == 45u);
  BOOST_TEST(scan.failed == 0u);
  BOOST_TEST(scan.spread < 1e-12);  // round-off of exact fits
  BOOST_TEST(scan.systematic_error == 0.5 * scan.spread);
}

BOOST_AUTO_TEST_CASE(window_scan_spread_is_positive_with_a_correction_to_scaling) {
  // A 50 % correction at x = 1 decaying as x^0.5: the local exponent drifts from −0.5 to −0.33.
  const Series s = corrected_power_law(-0.5, 0.5, 0.5, 17, 0);
  const auto main = an::fit_power_law(s.data());
  const auto scan = an::scan_fit_windows(s.data(), {});
  BOOST_TEST(scan.spread > 0.05);
  BOOST_TEST(scan.exponent_min <= main.exponent);
  BOOST_TEST(scan.exponent_max >= main.exponent);
  // The window closest to the scaling regime (small x) is closest to the true −0.5.
  BOOST_TEST(std::abs(scan.fits.front().exponent + 0.5) < std::abs(main.exponent + 0.5));
}

BOOST_AUTO_TEST_CASE(window_scan_of_a_critical_fit_uses_the_main_fit_as_start) {
  Series s;
  for (int i = 0; i < 16; ++i) {
    const double x = 0.70 + 0.13 * i / 15;
    s.x.push_back(x);
    s.y.push_back(0.05 * std::pow(0.84 - x, -2.8));
    s.sigma.push_back(0.02 * s.y.back());
  }
  const auto scan = an::scan_fit_windows(s.data(), {an::CriticalPoint::kFree, 0.845});
  BOOST_TEST(scan.min_points == 8u);  // max(3 + 2, ⌈16/2⌉)
  BOOST_TEST(scan.failed == 0u);
  BOOST_TEST(scan.spread < 1e-6);  // exact data: solver tolerance only
}

BOOST_AUTO_TEST_CASE(window_scan_refuses_too_many_windows_and_too_few_points) {
  // 300 points with windows of ≥ 3: 298·299/2 = 44551 windows, above the limit of 20000.
  const Series big = corrected_power_law(-0.5, 0.0, 0.5, 300, 0);
  BOOST_CHECK_THROW(an::scan_fit_windows(big.data(), {}, {}, {3, 20000}), an::AnalysisError);
  // A free critical point has 3 parameters: windows of 2 points cannot be fitted.
  Series small;
  for (int i = 0; i < 8; ++i) {
    small.x.push_back(0.7 + 0.01 * i);
    small.y.push_back(std::pow(0.84 - small.x.back(), -2.0));
    small.sigma.push_back(0.01 * small.y.back());
  }
  BOOST_CHECK_THROW(an::scan_fit_windows(small.data(), {an::CriticalPoint::kFree, 0.85}, {}, {2}),
                    an::AnalysisError);
}

BOOST_AUTO_TEST_CASE(bootstrap_error_of_the_exponent_matches_the_fit_error) {
  const Series s = corrected_power_law(-0.5, 0.0, 0.5, 100, 23);
  const auto fit = an::fit_power_law(s.data());
  const auto boot = an::bootstrap_power_law(s.data(), {}, {}, {500, 5});
  BOOST_TEST(boot.failed == 0u);
  BOOST_TEST(std::isnan(boot.x_c_std));
  // Stochastic (seeds 23, 5): the pairs-bootstrap error of a regression slope over 100 points
  // scatters by ≈ 1/√(2·100) = 7 % (plus 1/√(2·500) = 3 % from the resampling); 4σ ≈ 30 %.
  BOOST_TEST(boot.exponent_std / fit.exponent_error > 0.7,
             "stochastic: " << boot.exponent_std << " vs " << fit.exponent_error);
  BOOST_TEST(boot.exponent_std / fit.exponent_error < 1.3,
             "stochastic: " << boot.exponent_std << " vs " << fit.exponent_error);
  BOOST_TEST(std::abs(boot.exponent_mean - fit.exponent) < 4 * fit.exponent_error);
}

BOOST_AUTO_TEST_CASE(bootstrap_of_a_critical_fit_gives_an_error_of_xc) {
  Series s;
  syn::Gaussian g(41);
  for (int i = 0; i < 30; ++i) {
    const double x = 0.70 + 0.13 * i / 29;
    const double y = 0.05 * std::pow(0.84 - x, -2.8);
    s.x.push_back(x);
    s.y.push_back(y * (1 + 0.02 * g()));
    s.sigma.push_back(0.02 * y);
  }
  const auto fit = an::fit_power_law_critical(s.data(), std::nullopt);
  BOOST_REQUIRE(fit.converged());
  const auto boot = an::bootstrap_power_law(s.data(), {an::CriticalPoint::kFree, {}}, {}, {200, 2});
  BOOST_TEST(boot.failed < 10u);  // a few resamples may be degenerate; most fit
  // Stochastic (seeds 41, 2): the bootstrap error of x_c within a factor 2 of the covariance error
  // (30 points, 200 resamples, and a nonlinear model: looser than the linear case).
  BOOST_TEST(boot.x_c_std / fit.x_c_error > 0.5, "stochastic: " << boot.x_c_std);
  BOOST_TEST(boot.x_c_std / fit.x_c_error < 2.0, "stochastic: " << boot.x_c_std);
}

BOOST_AUTO_TEST_SUITE_END()
