// Flyvbjerg–Petersen blocking on series whose error of the mean is known exactly.
#include "jamscale/analysis/blocking.hpp"

#include <boost/test/unit_test.hpp>
#include <cmath>
#include <vector>

#include "jamscale/analysis/error.hpp"
#include "synthetic.hpp"

namespace an = jamscale::analysis;
namespace syn = jamscale::analysis::testing;

BOOST_AUTO_TEST_SUITE(blocking)

BOOST_AUTO_TEST_CASE(iid_gaussian_error_is_sigma_over_sqrt_n) {
  const std::size_t n = 65536;
  const auto x = syn::iid_gaussian(n, 3.0, 2.0, 11);
  const auto e = an::block_average(x);
  const double expected = 2.0 / std::sqrt(double(n));
  BOOST_TEST(e.converged);
  BOOST_TEST(e.samples == n);
  // Stochastic (seed 11): 4σ bands, σ the known error of the error (and the error of the mean).
  BOOST_TEST(
      std::abs(e.error - expected) < 4 * e.error_of_error,
      "stochastic: error " << e.error << " vs σ/√n " << expected << " ± " << e.error_of_error);
  BOOST_TEST(std::abs(e.mean - 3.0) < 4 * expected, "stochastic: mean " << e.mean);
  // For iid data the naive error is already right: the plateau starts at once.
  BOOST_TEST(e.level <= 2);
}

BOOST_AUTO_TEST_CASE(ar1_error_matches_the_analytic_value_and_the_naive_error_is_too_small) {
  const std::size_t n = 131072;
  const double rho = 0.9;  // τ_int = 9.5 samples
  const auto e = an::block_average(syn::ar1(n, rho, 5));
  const double analytic = syn::ar1_error_of_mean(rho, n);
  BOOST_TEST(e.converged);
  // Stochastic (seed 5): the 0.5 % and 99.5 % quantiles of error/analytic over 1000 seeds of this
  // very series are 0.90 and 1.22 (blocking_calibration; the plateau rule is biased ~2 % low).
  BOOST_TEST(e.error / analytic > 0.85, "stochastic: " << e.error << " vs " << analytic);
  BOOST_TEST(e.error / analytic < 1.25, "stochastic: " << e.error << " vs " << analytic);
  // The naive error misses the factor √((1+ρ)/(1−ρ)) = 4.36; a third is far outside its noise.
  BOOST_TEST(e.naive_error() < analytic / 3);
  // s = (σ/σ0)² ≈ 2 τ_int = 19, within the same quantile band squared.
  BOOST_TEST(e.statistical_inefficiency() > 0.85 * 0.85 * 19);
  BOOST_TEST(e.statistical_inefficiency() < 1.25 * 1.25 * 19);
}

BOOST_AUTO_TEST_CASE(table_rows_halve_the_blocks_and_repeat_the_chosen_level) {
  const auto e = an::block_average(syn::iid_gaussian(1000, 0, 1, 3));
  // 1000, 500, 250, 125, 62, 31, 15, 7, 3: a trailing odd block is dropped at each level.
  const std::size_t blocks[] = {1000, 500, 250, 125, 62, 31, 15, 7, 3};
  BOOST_REQUIRE(e.levels.size() == std::size(blocks));
  for (std::size_t k = 0; k < e.levels.size(); ++k) {
    BOOST_TEST(e.levels[k].level == int(k));
    BOOST_TEST(e.levels[k].blocks == blocks[k]);
    BOOST_TEST(e.levels[k].block_size == std::size_t{1} << k);
    const double n = double(blocks[k]);
    BOOST_TEST(e.levels[k].error_of_error == e.levels[k].error / std::sqrt(2 * (n - 1)),
               boost::test_tools::tolerance(1e-14));  // the formula itself: round-off
  }
  BOOST_TEST(e.error == e.levels[std::size_t(e.level)].error);
  BOOST_TEST(e.block_size == std::size_t{1} << e.level);
}

BOOST_AUTO_TEST_CASE(hand_computed_four_samples) {
  // x = 1, 2, 3, 4: mean 2.5, c0 = (2.25 + 0.25 + 0.25 + 2.25)/4 = 1.25, σ0 = √(1.25/3);
  // level 1: means 1.5, 3.5, c0 = 1, σ1 = √(1/1) = 1.
  const std::vector<double> x{1, 2, 3, 4};
  const auto e = an::block_average(x);
  BOOST_TEST(e.mean == 2.5);
  BOOST_REQUIRE(e.levels.size() == 2u);
  BOOST_TEST(e.levels[0].error == std::sqrt(1.25 / 3), boost::test_tools::tolerance(1e-15));
  BOOST_TEST(e.levels[1].error == 1.0, boost::test_tools::tolerance(1e-15));
  // Too short for a plateau (no level has 16 blocks): flagged, and the largest estimate is used.
  BOOST_TEST(!e.converged);
  BOOST_TEST(e.error == 1.0, boost::test_tools::tolerance(1e-15));
}

BOOST_AUTO_TEST_CASE(series_much_shorter_than_its_correlation_time_is_not_converged) {
  // ρ = 0.999: τ_int ≈ 1000 samples in a series of 1000; σ_k rises at every level.
  const auto e = an::block_average(syn::ar1(1000, 0.999, 9));
  BOOST_TEST(!e.converged);
  double largest = 0;
  for (const auto& r : e.levels) {
    if (r.blocks >= an::kMinPlateauBlocks) largest = std::max(largest, r.error);
  }
  BOOST_TEST(e.error == largest);
}

BOOST_AUTO_TEST_CASE(constant_series_has_zero_error) {
  const std::vector<double> x(256, 1.5);
  const auto e = an::block_average(x);
  BOOST_TEST(e.mean == 1.5);
  BOOST_TEST(e.error == 0.0);
  BOOST_TEST(e.converged);
}

BOOST_AUTO_TEST_CASE(rejects_short_and_non_finite_series_naming_the_sample) {
  const std::vector<double> one{1.0};
  BOOST_CHECK_THROW(an::block_average(one), an::AnalysisError);
  const std::vector<double> bad{1.0, 2.0, NAN, 4.0};
  try {
    an::block_average(bad);
    BOOST_FAIL("no exception");
  } catch (const an::AnalysisError& err) {
    BOOST_TEST(std::string(err.what()).find("sample[2] = nan") != std::string::npos, err.what());
    BOOST_TEST(err.element().value() == 2u);
  }
}

BOOST_AUTO_TEST_SUITE_END()
