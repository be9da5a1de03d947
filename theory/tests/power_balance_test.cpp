// The power balance of Sec. V: two independent routes to every output, and its scaling with δφ.
#include <boost/test/unit_test.hpp>
#include <cmath>
#include <numbers>

#include "jamscale/theory/exponents.hpp"
#include "jamscale/theory/power_balance.hpp"
#include "jamscale/theory/theta.hpp"

namespace th = jamscale::theory;
namespace tt = boost::test_tools;

namespace {
// Relative round-off of a handful of multiplications, divisions and pow().
constexpr double kRoundOff = 1e-12;

th::PowerBalanceParams params3d() {
  th::PowerBalanceParams p;
  p.dimension = 3;
  p.eta0 = 2.5;
  p.diameter = 1.7;
  p.density = 0.8;
  p.c1 = 1.3;
  p.c2 = 0.6;
  p.packing_fraction = 0.6;
  return p;
}
}  // namespace

BOOST_AUTO_TEST_SUITE(power_balance)

BOOST_AUTO_TEST_CASE(particle_volumes_are_disks_and_spheres) {
  BOOST_TEST(th::particle_volume(2, 2.0) == std::numbers::pi, tt::tolerance(kRoundOff));
  BOOST_TEST(th::particle_volume(3, 2.0) == 8 * std::numbers::pi / 6, tt::tolerance(kRoundOff));
  BOOST_CHECK_THROW(th::particle_volume(4, 1.0), th::TheoryError);
}

BOOST_AUTO_TEST_CASE(both_channels_dissipate_equally_at_the_crossover_rate) {
  for (int d : {2, 3}) {
    auto p = params3d();
    p.dimension = d;
    const th::PowerBalance pb(p, 37.0);
    const auto diss = pb.dissipation(pb.crossover_rate());
    BOOST_TEST(diss.viscous == diss.collisional, tt::tolerance(kRoundOff));
    // Eq. (co) by hand: C1 η0 D^{d−2} / (C2 M 𝓛²), M = ρ v_d D^d.
    const double mass = p.density * th::particle_volume(d, p.diameter);
    BOOST_TEST(pb.crossover_rate() ==
                   p.c1 * p.eta0 * std::pow(p.diameter, d - 2) / (p.c2 * mass * 37.0 * 37.0),
               tt::tolerance(kRoundOff));
  }
}

BOOST_AUTO_TEST_CASE(a_given_mass_overrides_the_one_from_the_density) {
  auto p = params3d();
  p.mass = 5.0;
  const th::PowerBalance pb(p, 10.0);
  BOOST_TEST(pb.mass() == 5.0);
  BOOST_TEST(pb.crossover_rate() == p.c1 * p.eta0 * p.diameter / (p.c2 * 5.0 * 100.0),
             tt::tolerance(kRoundOff));
  p.mass = -1.0;
  BOOST_CHECK_THROW(th::PowerBalance(p, 10.0), th::TheoryError);
}

BOOST_AUTO_TEST_CASE(viscosity_from_the_power_balance_is_plateau_times_one_plus_x) {
  const th::PowerBalance pb(params3d(), 12.0);
  for (double x : {1e-6, 1e-2, 0.5, 1.0, 3.0, 1e4}) {
    const double rate = x * pb.crossover_rate();
    BOOST_TEST(pb.viscosity_ratio(rate) == pb.viscous_plateau() * th::PowerBalance::scaling_function(x),
               tt::tolerance(kRoundOff));
  }
  // f → 1 as x → 0 and f/x → 1 as x → ∞ (viscous plateau, Bagnold branch).
  const double r0 = pb.crossover_rate();
  BOOST_TEST(pb.viscosity_ratio(1e-9 * r0) / pb.viscous_plateau() - 1 < 2e-9);
  BOOST_TEST(pb.viscosity_ratio(1e9 * r0) / (pb.viscous_plateau() * 1e9) - 1 < 2e-9);
}

BOOST_AUTO_TEST_CASE(crossover_stress_is_independent_of_the_lever) {
  const auto p = params3d();
  const double mass = p.density * th::particle_volume(3, p.diameter);
  const double n = p.packing_fraction / th::particle_volume(3, p.diameter);
  const double expected = 2 * n * p.c1 * p.c1 * p.eta0 * p.eta0 * std::pow(p.diameter, 4) /
                          (p.c2 * mass);  // 2 n C1² η0² D^{2d−2}/(C2 M)
  for (double lever : {3.0, 30.0, 3000.0}) {
    BOOST_TEST(th::PowerBalance(p, lever).crossover_stress() == expected,
               tt::tolerance(kRoundOff));
  }
}

BOOST_AUTO_TEST_CASE(crossover_rate_and_plateau_scale_with_delta_phi_as_predicted) {
  const double t = th::kThetaENumerics;
  th::PowerBalanceParams p;
  auto at = [&](double dphi) { return th::PowerBalance(p, th::lever_from_delta_phi(t, dphi)); };
  const double d1 = 1e-3, d2 = 2e-2;
  const double slope_rate =
      std::log(at(d2).crossover_rate() / at(d1).crossover_rate()) / std::log(d2 / d1);
  const double slope_eta =
      std::log(at(d2).viscous_plateau() / at(d1).viscous_plateau()) / std::log(d2 / d1);
  BOOST_TEST(slope_rate == th::gamma_edot(t), tt::tolerance(1e-10));
  BOOST_TEST(slope_eta == th::viscosity_vs_dphi(t), tt::tolerance(1e-10));
}

BOOST_AUTO_TEST_CASE(invalid_inputs_are_refused) {
  auto p = params3d();
  p.dimension = 4;
  BOOST_CHECK_THROW(th::PowerBalance(p, 10.0), th::TheoryError);
  p = params3d();
  p.eta0 = 0.0;
  BOOST_CHECK_THROW(th::PowerBalance(p, 10.0), th::TheoryError);
  p = params3d();
  p.density = std::nan("");
  BOOST_CHECK_THROW(th::PowerBalance(p, 10.0), th::TheoryError);
  p = params3d();
  p.packing_fraction = 1.2;
  BOOST_CHECK_THROW(th::PowerBalance(p, 10.0), th::TheoryError);
  BOOST_CHECK_THROW(th::PowerBalance(params3d(), -1.0), th::TheoryError);
  BOOST_CHECK_THROW(th::PowerBalance(params3d(), 5.0).dissipation(-1.0), th::TheoryError);
  BOOST_CHECK_THROW(th::lever_from_delta_phi(0.44, 0.0), th::TheoryError);
  BOOST_CHECK_THROW(th::lever_from_delta_phi(0.44, 1.0), th::TheoryError);
  BOOST_CHECK_THROW(th::lever_from_delta_phi(-1.0, 0.1), th::TheoryError);
  BOOST_CHECK_THROW(th::PowerBalance::scaling_function(-1.0), th::TheoryError);
}

BOOST_AUTO_TEST_SUITE_END()
