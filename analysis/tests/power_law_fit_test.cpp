// Power-law fits y = A x^b and y = A |x − x_c|^b on exact and on seeded noisy synthetic data.
#include "jamscale/analysis/power_law_fit.hpp"

#include <boost/test/unit_test.hpp>
#include <cmath>
#include <string>
#include <vector>

#include "jamscale/analysis/error.hpp"
#include "synthetic.hpp"

namespace an = jamscale::analysis;
namespace syn = jamscale::analysis::testing;
namespace tt = boost::test_tools;

namespace {

using syn::divergence;
using syn::Series;

// Exact fits: only round-off of the logs and of the 2×2 solve.
constexpr double kRoundOff = 1e-12;
// Stochastic checks: 4σ of the fit's own reported error (a 1-in-16000 two-sided fluctuation).
constexpr double kSigmas = 4.0;

// y = A x^b on log-spaced x in [x0, x1], 1σ relative error `rel` (noise added when seed ≠ 0).
Series power_law(double a, double b, double x0, double x1, int points, double rel,
                 std::uint64_t seed) {
  Series s;
  syn::Gaussian g(seed);
  for (int i = 0; i < points; ++i) {
    const double x = x0 * std::pow(x1 / x0, double(i) / (points - 1));
    const double y = a * std::pow(x, b);
    s.x.push_back(x);
    s.y.push_back(seed ? y * (1 + rel * g()) : y);
    s.sigma.push_back(rel * y);
  }
  return s;
}

using jamscale::analysis::testing::message_of;

}  // namespace

BOOST_AUTO_TEST_SUITE(power_law_fit)

BOOST_AUTO_TEST_CASE(exact_power_law_recovers_amplitude_and_exponent_to_round_off) {
  // δz ∼ 𝓙^0.30 over four decades, A = 2.
  const Series s = power_law(2.0, 0.30, 1e-5, 1e-1, 13, 0.01, 0);
  const auto f = an::fit_power_law(s.data());
  BOOST_TEST(f.converged());
  BOOST_TEST(f.exponent == 0.30, tt::tolerance(kRoundOff));
  BOOST_TEST(f.amplitude == 2.0, tt::tolerance(kRoundOff));
  BOOST_TEST(f.chi2 < 1e-20);  // residuals are round-off: (1e-15/0.01)² per point
  BOOST_TEST(f.points == 13u);
  BOOST_TEST(f.dof == 11u);
  BOOST_TEST(f.error_scale == 1.0);  // χ²/dof < 1 never shrinks the errors
  BOOST_TEST(f.x_first == 1e-5, tt::tolerance(kRoundOff));
  BOOST_TEST(f.x_last == 1e-1, tt::tolerance(kRoundOff));
}

BOOST_AUTO_TEST_CASE(errors_without_sigma_come_from_the_scatter) {
  const Series s = power_law(2.0, -0.5, 1e-4, 1e-1, 20, 0.03, 17);
  const auto f = an::fit_power_law({s.x, s.y, {}});
  BOOST_TEST((f.error_model == an::ErrorModel::kScatter));
  BOOST_TEST(f.error_scale == std::sqrt(f.chi2 / double(f.dof)), tt::tolerance(1e-14));
  // Stochastic (seed 17): the scatter-based error is an honest 1σ.
  BOOST_TEST(std::abs(f.exponent + 0.5) < kSigmas * f.exponent_error,
             "stochastic: b = " << f.exponent << " ± " << f.exponent_error);
}

BOOST_AUTO_TEST_CASE(noisy_power_law_recovers_the_exponent_within_its_error) {
  // 2 % noise on 25 points over three decades, seeds 1 … 20: every fit within 4σ, and the errors
  // are honest on average (mean pull² ≈ 1; 20 pulls give χ²_20/20 in [0.3, 2.0] at 99.8 %).
  double pull2 = 0;
  for (std::uint64_t seed = 1; seed <= 20; ++seed) {
    const Series s = power_law(0.7, -1.5, 1e-3, 1.0, 25, 0.02, seed);
    const auto f = an::fit_power_law(s.data());
    const double pull = (f.exponent + 1.5) / f.exponent_error;
    BOOST_TEST(std::abs(pull) < kSigmas, "stochastic: seed " << seed << " pull " << pull);
    pull2 += pull * pull / 20;
  }
  BOOST_TEST(pull2 > 0.3, "stochastic: mean pull² " << pull2);
  BOOST_TEST(pull2 < 2.0, "stochastic: mean pull² " << pull2);
}

BOOST_AUTO_TEST_CASE(window_selects_the_points_and_is_recorded) {
  const Series s = power_law(1.0, 2.0, 0.1, 10.0, 21, 0.01, 0);
  const an::FitWindow w{0.5, 5.0};
  const auto f = an::fit_power_law(s.data(), w);
  BOOST_TEST(f.window.xmin == 0.5);
  BOOST_TEST(f.window.xmax == 5.0);
  BOOST_TEST(f.x_first >= 0.5);
  BOOST_TEST(f.x_last <= 5.0);
  BOOST_TEST(f.points == 10u);  // x = 10^(−1 + k/10): k = 7 … 16 lie in [0.5, 5]
  BOOST_TEST(f.exponent == 2.0, tt::tolerance(kRoundOff));
}

BOOST_AUTO_TEST_CASE(poor_fit_inflates_the_errors_by_root_chi2_per_dof) {
  // The noise is 5 %, the stated error 1 %: χ²/dof ≈ 25 and the errors grow by √(χ²/dof).
  Series s = power_law(1.0, 1.0, 1.0, 100.0, 30, 0.05, 3);
  for (std::size_t i = 0; i < s.sigma.size(); ++i) s.sigma[i] = 0.01 * s.y[i];
  const auto f = an::fit_power_law(s.data());
  BOOST_TEST(f.chi2_per_dof() > 5.0);
  BOOST_TEST(f.error_scale == std::sqrt(f.chi2_per_dof()), tt::tolerance(1e-14));
  BOOST_TEST(std::abs(f.exponent - 1.0) < kSigmas * f.exponent_error, "stochastic: seed 3");
}

BOOST_AUTO_TEST_CASE(fixed_critical_fit_is_the_power_law_in_the_distance) {
  const Series s = divergence(0.05, -2.8, 0.84, 0.70, 0.83, 15, 0.02, 0);
  const auto f = an::fit_power_law_fixed_critical(s.data(), 0.84);
  BOOST_TEST((f.critical == an::CriticalPoint::kFixed));
  BOOST_TEST(f.exponent == -2.8, tt::tolerance(kRoundOff));
  BOOST_TEST(f.amplitude == 0.05, tt::tolerance(kRoundOff));
  BOOST_TEST(f.x_c == 0.84);
  BOOST_TEST(f.x_c_error == 0.0);
  std::vector<double> u;
  for (double x : s.x) u.push_back(0.84 - x);
  const auto g = an::fit_power_law({u, s.y, s.sigma});
  BOOST_TEST(f.exponent_error == g.exponent_error, tt::tolerance(1e-12));  // same linear problem
}

BOOST_AUTO_TEST_CASE(critical_fit_recovers_xc_amplitude_and_exponent_of_a_viscosity_divergence) {
  // η/η0 = 0.05 (0.84 − φ)^−2.8 on φ ∈ [0.70, 0.83], exact data, guess 0.85.
  const Series s = divergence(0.05, -2.8, 0.84, 0.70, 0.83, 20, 0.02, 0);
  const auto f = an::fit_power_law_critical(s.data(), 0.85);
  BOOST_REQUIRE(f.converged());
  BOOST_TEST((f.critical == an::CriticalPoint::kFree));
  // Solver tolerance 1e-10 (relative step); the exact optimum is reached to better than 1e-8.
  BOOST_TEST(f.x_c == 0.84, tt::tolerance(1e-8));
  BOOST_TEST(f.exponent == -2.8, tt::tolerance(1e-8));
  BOOST_TEST(f.amplitude == 0.05, tt::tolerance(1e-7));
  // x_c and b trade off (PHYSICS.md §4): strongly anticorrelated for a divergence seen from below.
  BOOST_TEST(f.exponent_x_c_correlation < -0.8);
  BOOST_TEST(f.x_c_error > 0.0);
  // Without a guess the χ² profile finds the start.
  const auto p = an::fit_power_law_critical(s.data(), std::nullopt);
  BOOST_REQUIRE(p.converged());
  BOOST_TEST(p.x_c == 0.84, tt::tolerance(1e-8));
}

BOOST_AUTO_TEST_CASE(noisy_critical_fit_recovers_the_parameters_within_their_errors) {
  const Series s = divergence(0.05, -2.8, 0.84, 0.70, 0.83, 20, 0.02, 7);
  const auto f = an::fit_power_law_critical(s.data(), std::nullopt);
  BOOST_REQUIRE(f.converged());
  // Stochastic (seed 7): 4σ of the covariance errors.
  BOOST_TEST(std::abs(f.x_c - 0.84) < kSigmas * f.x_c_error, "stochastic: x_c " << f.x_c);
  BOOST_TEST(std::abs(f.exponent + 2.8) < kSigmas * f.exponent_error,
             "stochastic: b " << f.exponent);
  BOOST_TEST(std::abs(f.log_amplitude - std::log(0.05)) < kSigmas * f.log_amplitude_error,
             "stochastic: A " << f.amplitude);
}

BOOST_AUTO_TEST_CASE(critical_fit_reports_non_convergence_on_garbage) {
  // Structureless data: y uniform in [1, 2], x_c undeterminable.
  Series s;
  syn::Gaussian g(13);
  for (int i = 0; i < 20; ++i) {
    s.x.push_back(0.70 + 0.13 * i / 19);
    s.y.push_back(1 + g.uniform());
    s.sigma.push_back(0.02);
  }
  const auto profiled = an::fit_power_law_critical(s.data(), std::nullopt);
  BOOST_TEST(!profiled.converged(), "status " << an::to_string(profiled.status));
  const auto guessed = an::fit_power_law_critical(s.data(), 0.84);
  BOOST_TEST(!guessed.converged(), "status " << an::to_string(guessed.status));
  // A constant has b = 0 and no information on x_c at all: a rank-deficient Jacobian.
  const std::vector<double> flat(20, 3.0);
  const auto constant = an::fit_power_law_critical({s.x, flat, s.sigma}, 0.84);
  BOOST_TEST((constant.status == an::FitStatus::kIllConditioned));
  BOOST_TEST(std::isnan(constant.exponent_error));
}

BOOST_AUTO_TEST_CASE(bad_input_names_the_point_value_and_requirement) {
  const std::vector<double> x{1, 2, 3, 4}, y{1, -2, 3, 4}, s{0.1, 0.1, 0.1, 0.1};
  const std::string neg = message_of([&] { an::fit_power_law({x, y, s, "phi", "eta", "err"}); });
  BOOST_TEST(neg.find("point 1 (phi = 2): eta = -2 must be finite and > 0") != std::string::npos,
             neg);
  const std::vector<double> y2{1, 2, 3, 4}, zero_sigma{0.1, 0, 0.1, 0.1};
  BOOST_TEST(message_of([&] {
               an::fit_power_law({x, y2, zero_sigma});
             }).find("sigma_y = 0") != std::string::npos);
  const std::vector<double> short_y{1, 2, 3};
  BOOST_TEST(message_of([&] {
               an::fit_power_law({x, short_y, {}});
             }).find("different lengths") != std::string::npos);
  BOOST_TEST(message_of([&] {
               an::fit_power_law({x, y2, s}, {3.5, 10});
             }).find("1 points") != std::string::npos);
  BOOST_TEST(message_of([&] {
               an::fit_power_law({x, y2, s}, {5, 1});
             }).find("xmin < xmax") != std::string::npos);
  BOOST_TEST(message_of([&] {
               an::fit_power_law_fixed_critical({x, y2, s}, 2.5);
             }).find("not beyond") != std::string::npos);
  BOOST_TEST(message_of([&] {
               an::fit_power_law_critical({x, y2, s}, 2.5);
             }).find("x_c guess") != std::string::npos);
  // A negative y outside the window is legitimate data.
  BOOST_CHECK_NO_THROW(an::fit_power_law({x, y, s}, {2.5, 4}));
  const std::vector<double> negative_x{-1, 2, 3, 4};
  BOOST_TEST(message_of([&] {
               an::fit_power_law({negative_x, y2, s});
             }).find("must be > 0") != std::string::npos);
}

BOOST_AUTO_TEST_SUITE_END()
