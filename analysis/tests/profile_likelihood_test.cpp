// Profile-likelihood intervals of the critical power-law fit, against a brute-force grid of χ².
#include "jamscale/analysis/profile_likelihood.hpp"

#include <boost/test/unit_test.hpp>
#include <cmath>
#include <vector>

#include "jamscale/analysis/error.hpp"
#include "synthetic.hpp"

namespace an = jamscale::analysis;
namespace syn = jamscale::analysis::testing;

namespace {

using syn::divergence;
using syn::Series;

// χ² at (b, x_c) with ln A optimal, written out again here (the brute-force twin).
double chi2_at(const Series& s, double b, double x_c) {
  std::vector<double> r(s.x.size()), w(s.x.size());
  double sw = 0, swr = 0;
  for (std::size_t i = 0; i < s.x.size(); ++i) {
    w[i] = std::pow(s.y[i] / s.sigma[i], 2);  // 1/σ_lny²
    r[i] = std::log(s.y[i]) - b * std::log(std::abs(s.x[i] - x_c));
    sw += w[i];
    swr += w[i] * r[i];
  }
  double chi2 = 0;
  for (std::size_t i = 0; i < s.x.size(); ++i) chi2 += w[i] * std::pow(r[i] - swr / sw, 2);
  return chi2;
}

}  // namespace

BOOST_AUTO_TEST_SUITE(profile_likelihood)

BOOST_AUTO_TEST_CASE(the_intervals_match_a_brute_force_grid_of_chi2) {
  // Six noisy points of a viscosity-like divergence near its critical value: b and x_c trade off.
  const Series s = divergence(0.05, -2.0, 0.84, 0.76, 0.83, 6, 0.05, 11);
  const auto fit = an::fit_power_law_critical(s.data(), std::nullopt);
  BOOST_REQUIRE(fit.converged());
  const auto pb = an::profile_exponent(s.data(), fit);
  const auto pc = an::profile_critical_value(s.data(), fit);
  BOOST_TEST_MESSAGE("b = " << fit.exponent << " ± " << fit.exponent_error << ", profile [" << pb.lo
                            << ", " << pb.hi << "]; x_c = " << fit.x_c << " ± " << fit.x_c_error
                            << ", profile [" << pc.lo << ", " << pc.hi << "]");
  BOOST_REQUIRE(pb.bounded());
  BOOST_REQUIRE(pc.bounded());
  BOOST_TEST(pb.lo < fit.exponent);
  BOOST_TEST(pb.hi > fit.exponent);
  BOOST_TEST(pc.lo < fit.x_c);
  BOOST_TEST(pc.hi > fit.x_c);
  // The grid: x_c at distances 1e-4 … 0.3 above the data's edge 0.83 (log-spaced: 1 % steps),
  // b over ±8 of the profile's half width.
  const double threshold = fit.chi2 + pb.delta_chi2;
  constexpr int kGrid = 800;
  double b_lo = INFINITY, b_hi = -INFINITY, c_lo = INFINITY, c_hi = -INFINITY;
  const double b0 = fit.exponent - 8 * pb.half_width(), b1 = fit.exponent + 8 * pb.half_width();
  constexpr double kEdge = 0.83, d0 = 1e-4, d1 = 0.3;
  for (int i = 0; i <= kGrid; ++i) {
    const double b = b0 + (b1 - b0) * i / kGrid;
    for (int j = 0; j <= kGrid; ++j) {
      const double c = kEdge + d0 * std::pow(d1 / d0, double(j) / kGrid);
      if (chi2_at(s, b, c) <= threshold) {
        b_lo = std::min(b_lo, b);
        b_hi = std::max(b_hi, b);
        c_lo = std::min(c_lo, c);
        c_hi = std::max(c_hi, c);
      }
    }
  }
  // Agreement to the grid's resolution: two cells in b; in x_c two log-spaced cells at the end.
  const double cell = std::pow(d1 / d0, 1.0 / kGrid) - 1;
  const double db = 2 * (b1 - b0) / kGrid, dc = 2 * cell * (pc.hi - kEdge);
  BOOST_TEST(std::abs(b_lo - pb.lo) < db, b_lo << " vs " << pb.lo);
  BOOST_TEST(std::abs(b_hi - pb.hi) < db, b_hi << " vs " << pb.hi);
  BOOST_TEST(std::abs(c_lo - pc.lo) < dc, c_lo << " vs " << pc.lo);
  BOOST_TEST(std::abs(c_hi - pc.hi) < dc, c_hi << " vs " << pc.hi);
}

BOOST_AUTO_TEST_CASE(a_well_determined_fit_has_a_profile_close_to_its_covariance_error) {
  // Twenty points at 0.2 % over φ ∈ [0.70, 0.83]: χ² nearly quadratic, so the profile's half
  // width equals the covariance error to within a few per cent (10 %: the residual curvature).
  const Series s = divergence(0.05, -2.8, 0.84, 0.70, 0.83, 20, 0.002, 7);
  const auto fit = an::fit_power_law_critical(s.data(), std::nullopt);
  BOOST_REQUIRE(fit.converged());
  const auto pb = an::profile_exponent(s.data(), fit);
  const auto pc = an::profile_critical_value(s.data(), fit);
  BOOST_REQUIRE(pb.bounded());
  BOOST_REQUIRE(pc.bounded());
  BOOST_TEST(pb.half_width() == fit.exponent_error, boost::test_tools::tolerance(0.10));
  BOOST_TEST(pc.half_width() == fit.x_c_error, boost::test_tools::tolerance(0.10));
}

BOOST_AUTO_TEST_CASE(a_fit_without_a_free_critical_value_is_refused) {
  const Series s = divergence(0.05, -2.8, 0.84, 0.70, 0.83, 20, 0.002, 7);
  const auto fixed = an::fit_power_law_fixed_critical(s.data(), 0.84);
  BOOST_CHECK_THROW(an::profile_exponent(s.data(), fixed), an::AnalysisError);
  BOOST_CHECK_THROW(an::profile_critical_value(s.data(), fixed), an::AnalysisError);
}

BOOST_AUTO_TEST_SUITE_END()
