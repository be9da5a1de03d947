// Observables on hand-built contact sets.
#include <boost/test/unit_test.hpp>
#include <cmath>

#include "jamscale/sim/observables.hpp"

namespace sim = jamscale::sim;
namespace tt = boost::test_tools;

namespace {
constexpr double kRoundOff = 1e-12;

sim::Contact<2> contact(std::uint32_t i, std::uint32_t j, double rx, double ry, double f) {
  return {i, j, sim::Vec<2>(rx, ry), f, 0.0};
}
}  // namespace

BOOST_AUTO_TEST_SUITE(observables)

BOOST_AUTO_TEST_CASE(stress_of_two_known_contacts) {
  // Ω = 100. Contact A: r = (1, 0), f = 2. Contact B: r = (0.6, −0.8), f = 1.
  // Σ f r n^T = [[2 + 0.36, −0.48], [−0.48, 0.64]]; σ = that / 100.
  const std::vector<sim::Contact<2>> c{contact(0, 1, 1, 0, 2), contact(1, 2, 0.6, -0.8, 1)};
  const sim::Mat<2> s = sim::contact_stress<2>(c, 100.0);
  BOOST_TEST(s(0, 0) == 0.0236, tt::tolerance(kRoundOff));
  BOOST_TEST(s(0, 1) == -0.0048, tt::tolerance(kRoundOff));
  BOOST_TEST(s(1, 0) == -0.0048, tt::tolerance(kRoundOff));
  BOOST_TEST(s(1, 1) == 0.0064, tt::tolerance(kRoundOff));

  sim::Snapshot<2> snap;
  snap.box = sim::LeesEdwardsBox<2>(sim::Vec<2>(10, 10));
  snap.diameter.assign(3, 1.0);
  snap.contacts = c;
  snap.shear_rate = 1e-3;
  snap.drag = 1.0;
  const auto o = sim::instantaneous_observables<2>(snap);
  BOOST_TEST(o.at("pressure") == 0.015, tt::tolerance(kRoundOff));      // (2.36 + 0.64)/2/100
  BOOST_TEST(o.at("shear_stress") == 0.0048, tt::tolerance(kRoundOff));  // −σ_xy
  BOOST_TEST(o.at("mu") == 0.32, tt::tolerance(kRoundOff));
  // 𝓙 = ξ ε̇/p = 1e-3/0.015; η/η0 = μ/𝓙.
  BOOST_TEST(o.at("viscous_number") == 1e-3 / 0.015, tt::tolerance(kRoundOff));
  BOOST_TEST(o.at("viscosity") == 0.32 * 15.0, tt::tolerance(kRoundOff));
  BOOST_TEST(o.count("lever") == 0u);  // no velocities in the snapshot: no lever
}

BOOST_AUTO_TEST_CASE(mu_is_undefined_without_contacts_not_zero) {
  // p = 0 at an instant without contacts: σ/p is NaN, which the runner leaves out of the averages
  // and counts; it used to be 0, which pulled the run's μ down.
  sim::Snapshot<2> snap;
  snap.box = sim::LeesEdwardsBox<2>(sim::Vec<2>(10, 10));
  snap.diameter.assign(3, 1.0);
  snap.shear_rate = 1e-3;
  snap.drag = 1.0;
  const auto o = sim::instantaneous_observables<2>(snap);
  BOOST_TEST(o.at("pressure") == 0.0);
  BOOST_TEST(std::isnan(o.at("mu")));
  BOOST_TEST(o.count("viscous_number") == 0u);  // 𝓙 needs p > 0
}

BOOST_AUTO_TEST_CASE(rattlers_are_removed_iteratively) {
  // K4 on {0,1,2,3} (degree 3 each), particle 4 touching 0, 1 and 5, particle 5 touching 4 only.
  // 5 has 1 < 3 contacts: rattler; then 4 has 2: rattler. Backbone: K4, z = 2·6/4 = 3.
  std::vector<sim::Contact<2>> c;
  const std::uint32_t k4[6][2] = {{0, 1}, {0, 2}, {0, 3}, {1, 2}, {1, 3}, {2, 3}};
  for (auto& e : k4) c.push_back(contact(e[0], e[1], 1, 0, 1));
  c.push_back(contact(0, 4, 1, 0, 1));
  c.push_back(contact(1, 4, 1, 0, 1));
  c.push_back(contact(4, 5, 1, 0, 1));
  const auto z = sim::coordination<2>(6, c);
  BOOST_TEST(z.rattler[4]);
  BOOST_TEST(z.rattler[5]);
  BOOST_TEST(!z.rattler[0]);
  BOOST_TEST(z.backbone_contacts == 6u);
  BOOST_TEST(z.z == 3.0);
  BOOST_TEST(z.rattler_fraction == 2.0 / 6.0, tt::tolerance(kRoundOff));
}

BOOST_AUTO_TEST_CASE(decorrelation_crossing_interpolates_linearly) {
  // C = 1, 0.6, 0.2: falls below 1/2 between lags 1 and 2, at 1 + (0.6 − 0.5)/(0.6 − 0.2) = 1.25.
  BOOST_TEST(sim::VelocityCorrelation::crossing({1.0, 0.6, 0.2}, 0.5) == 1.25, tt::tolerance(kRoundOff));
  BOOST_TEST(sim::VelocityCorrelation::crossing({1.0, 0.9, 0.8}, 0.5) < 0.0);
}

BOOST_AUTO_TEST_CASE(lever_rate_histogram_recovers_the_cube_law_and_ignores_collisions) {
  // Segments of dL/dγ = −c L³ exactly, L(γ) = (L0⁻² + 2cγ)^(−1/2), each started by a collision
  // that resets L upward (after_closing = true: the jump itself must not enter). The fitted
  // exponent is 3 up to the finite-difference error of the geometric-mean lever (≪ 0.01 here).
  const double c = 0.05, dg = 1e-4;
  std::vector<sim::LeverTracePoint> trace;
  double g = 0;
  for (int seg = 0; seg < 200; ++seg) {
    const double l0 = 2.0 + 8.0 * ((seg * 37) % 100) / 100.0;  // 2 … 10
    for (int k = 0; k < 300; ++k) {
      const double l = 1.0 / std::sqrt(1.0 / (l0 * l0) + 2 * c * k * dg);
      trace.push_back({g, l, k == 0});
      g += dg;
    }
  }
  sim::LeverRateHistogram h;
  h.add(trace);
  const auto fit = h.exponent();
  BOOST_TEST(fit.bins >= 3u);
  BOOST_TEST(std::abs(fit.exponent - 3.0) < 0.01, fit.exponent);
  // A histogram fed with the jumps counted would see huge negative rates at the collisions.
  for (const auto& b : h.bins()) BOOST_TEST(b.rate > 0.0);
}

BOOST_AUTO_TEST_SUITE_END()
