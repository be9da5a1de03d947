// GSL as the fits will use it: error handler off (never abort), status checked, a weighted linear
// fit of a hand-made power law recovering its exponent.
#include <gsl/gsl_errno.h>
#include <gsl/gsl_fit.h>

#include <boost/test/unit_test.hpp>
#include <cmath>
#include <vector>

BOOST_AUTO_TEST_CASE(gsl_weighted_fit_recovers_an_exact_power_law) {
  gsl_set_error_handler_off();
  // y = 2 x^0.35 on x = 1e-4 … 1e-1: log y = log 2 + 0.35 log x, exact data.
  std::vector<double> lx, ly, w;
  for (int k = 0; k <= 12; ++k) {
    const double x = std::pow(10.0, -4.0 + 0.25 * k);
    lx.push_back(std::log(x));
    ly.push_back(std::log(2.0 * std::pow(x, 0.35)));
    w.push_back(1.0);
  }
  double c0, c1, cov00, cov01, cov11, chisq;
  const int status = gsl_fit_wlinear(lx.data(), 1, w.data(), 1, ly.data(), 1, lx.size(), &c0, &c1,
                                     &cov00, &cov01, &cov11, &chisq);
  BOOST_REQUIRE(status == GSL_SUCCESS);
  BOOST_TEST(std::abs(c1 - 0.35) < 1e-12);  // exact data: round-off only
  BOOST_TEST(std::abs(std::exp(c0) - 2.0) < 1e-11);
  // Degenerate input returns an error status instead of aborting.
  const double one[] = {1.0};
  const int degenerate = gsl_fit_wlinear(one, 1, one, 1, one, 1, 1, &c0, &c1, &cov00, &cov01,
                                         &cov11, &chisq);
  BOOST_TEST((degenerate != GSL_SUCCESS || !std::isfinite(c1)));
}
