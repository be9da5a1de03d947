// The bootstrap: deterministic per seed, and σ/√n for the mean of iid data.
#include "jamscale/analysis/bootstrap.hpp"

#include <boost/test/unit_test.hpp>
#include <cmath>
#include <numeric>
#include <vector>

#include "jamscale/analysis/error.hpp"
#include "synthetic.hpp"

namespace an = jamscale::analysis;
namespace syn = jamscale::analysis::testing;

namespace {

double mean_of(const std::vector<double>& v) {
  return std::accumulate(v.begin(), v.end(), 0.0) / double(v.size());
}

an::BootstrapStatistic mean_statistic(const std::vector<double>& x) {
  return [&x](std::span<const std::size_t> idx) {
    return std::vector<double>{mean_of(an::resample(x, idx))};
  };
}

}  // namespace

BOOST_AUTO_TEST_SUITE(bootstrap)

BOOST_AUTO_TEST_CASE(std_of_the_mean_of_iid_data_is_sigma_over_sqrt_n) {
  const std::size_t n = 400, resamples = 2000;
  const auto x = syn::iid_gaussian(n, 1.0, 3.0, 31);
  const auto r = an::bootstrap(n, mean_statistic(x), {resamples, 99});
  double s2 = 0;
  const double m = mean_of(x);
  for (double v : x) s2 += (v - m) * (v - m) / double(n);  // plug-in variance: what it resamples
  const double expected = std::sqrt(s2 / double(n));
  BOOST_TEST(r.estimate[0] == m);
  BOOST_TEST(r.failed == 0u);
  // Stochastic (seed 99): the bootstrap std over B resamples scatters by 1/√(2B) = 1.6 %; 4σ.
  BOOST_TEST(std::abs(r.std[0] / expected - 1) < 4 / std::sqrt(2.0 * double(resamples)),
             "stochastic: bootstrap " << r.std[0] << " vs " << expected);
  // And the plug-in σ/√n agrees with the true 3/√400 = 0.15 within 4 × its 1/√(2n) = 3.5 %.
  BOOST_TEST(std::abs(expected / 0.15 - 1) < 4 / std::sqrt(2.0 * double(n)), "stochastic: seed 31");
}

BOOST_AUTO_TEST_CASE(same_seed_same_result_other_seed_other_result) {
  const auto x = syn::iid_gaussian(50, 0.0, 1.0, 1);
  const auto a = an::bootstrap(50, mean_statistic(x), {200, 7});
  const auto b = an::bootstrap(50, mean_statistic(x), {200, 7});
  const auto c = an::bootstrap(50, mean_statistic(x), {200, 8});
  BOOST_TEST(a.std[0] == b.std[0]);
  BOOST_TEST(a.mean[0] == b.mean[0]);
  BOOST_TEST(a.std[0] != c.std[0]);
}

BOOST_AUTO_TEST_CASE(degenerate_resamples_are_counted_not_fatal) {
  // Fails whenever the resample repeats unit 0 twice or more: some, not all, resamples.
  const an::BootstrapStatistic stat = [](std::span<const std::size_t> idx) {
    if (std::count(idx.begin(), idx.end(), std::size_t{0}) > 1) throw an::AnalysisError("repeat");
    return std::vector<double>{double(idx[0])};
  };
  const auto r = an::bootstrap(5, stat, {500, 3});
  BOOST_TEST(r.failed > 0u);
  BOOST_TEST(r.failed < 500u);
  BOOST_TEST(r.resamples == 500u);
}

BOOST_AUTO_TEST_CASE(rejects_bad_arguments) {
  const auto x = syn::iid_gaussian(10, 0.0, 1.0, 1);
  BOOST_CHECK_THROW(an::bootstrap(1, mean_statistic(x), {}), an::AnalysisError);
  BOOST_CHECK_THROW(an::bootstrap(10, mean_statistic(x), {1, 1}), an::AnalysisError);
  const an::BootstrapStatistic always_fails =
      [](std::span<const std::size_t>) -> std::vector<double> { throw an::AnalysisError("no"); };
  BOOST_CHECK_THROW(an::bootstrap(10, always_fails, {}), an::AnalysisError);
}

BOOST_AUTO_TEST_SUITE_END()
