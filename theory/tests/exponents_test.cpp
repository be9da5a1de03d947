// Exponents: the derivation chain against the paper's closed formulas, the identities the paper
// implies, domains, limits and the inversion behind `infer`.
#include <boost/test/unit_test.hpp>
#include <cmath>
#include <limits>
#include <vector>

#include "jamscale/theory/exponents.hpp"
#include "jamscale/theory/theta.hpp"

namespace th = jamscale::theory;
namespace tt = boost::test_tools;

namespace {

// Relative round-off of a few double operations on O(1) numbers.
constexpr double kRoundOff = 1e-13;

// θe grid: near the pole at −1, the physical window, and large values.
std::vector<double> theta_grid() {
  std::vector<double> g{-0.999, -0.9, -0.5, -0.1, 0.0};
  for (double t = 0.05; t <= 1.0001; t += 0.05) g.push_back(t);
  for (double t : {1.5, 2.0, 5.0, 20.0, 1e3}) g.push_back(t);
  return g;
}

bool close(double a, double b, double rel = kRoundOff) {
  return std::abs(a - b) <= rel * (1.0 + std::abs(a) + std::abs(b));
}

}  // namespace

BOOST_AUTO_TEST_SUITE(exponents)

BOOST_AUTO_TEST_CASE(derived_exponents_equal_their_registered_closed_forms) {
  for (const auto& e : th::exponent_registry()) {
    for (double t : theta_grid()) {
      BOOST_TEST(close(e.value(t), e.closed_form(t)),
                 e.key << " at theta_e = " << t << ": derived " << e.value(t) << ", closed form "
                       << e.closed_form(t));
    }
  }
}

// The closed formulas as the paper prints them (equation labels of the .tex source).
BOOST_AUTO_TEST_CASE(exponents_equal_the_formulas_printed_in_the_paper) {
  for (double t : theta_grid()) {
    const double constitutive = (3 + t) / (8 + 4 * t);  // Sec. I, after Eq. (08)
    BOOST_TEST(close(th::alpha_mu(t), constitutive));
    BOOST_TEST(close(th::alpha_phi(t), constitutive));
    BOOST_TEST(close(th::gamma_mu(t), constitutive));
    BOOST_TEST(close(th::gamma_phi(t), constitutive));
    BOOST_TEST(close(th::gamma_edot(t), (8 + 4 * t) / (3 + t)));
    BOOST_TEST(close(th::alpha_ell(t), (1 + t) / (8 + 4 * t)));
    BOOST_TEST(close(th::gamma_ell(t), (1 + t) / (8 + 4 * t)));
    BOOST_TEST(close(th::lever_vs_dz(t), -(2 + t) / (1 + t)));          // Eq. (001)/(17)
    BOOST_TEST(close(th::dz_vs_dmu(t), (2 + 2 * t) / (3 + t)));         // Eq. (002)
    BOOST_TEST(close(th::lever_vs_dmu(t), -(4 + 2 * t) / (3 + t)));     // Eq. (6)
    BOOST_TEST(close(th::ell_vs_dmu(t), -(1 + t) / (3 + t)));           // Eq. (6bis)
    BOOST_TEST(close(th::alpha_N(t), 0.5 + 1 / (1 + t)));               // Eq. (4bis)
    BOOST_TEST(close(th::y_mu(t), (3 + t) / (2 * (1 + t))));            // Eq. (13)
    BOOST_TEST(close(th::viscosity_vs_dphi(t), -(8 + 4 * t) / (3 + t)));  // Eq. (8bis)
    BOOST_TEST(close(th::gamma_z(t), (1 + t) / (4 + 2 * t)));           // Fig. fdmu caption
    BOOST_TEST(close(th::weak_force_vs_dz(t), 1 / (1 + t)));            // Eq. (16)
  }
  BOOST_TEST(th::lever_vs_J() == -0.5);
  BOOST_TEST(th::lever_vs_I() == -0.5);
  BOOST_TEST(th::eps_v_vs_lever() == -2.0);
  BOOST_TEST(th::dlever_dgamma_power() == 3.0);
  BOOST_TEST(th::eps_v_vs_J() == 1.0);
  BOOST_TEST(th::viscosity_vs_lever() == 2.0);
}

BOOST_AUTO_TEST_CASE(identities_between_exponents_hold_to_round_off) {
  for (double t : theta_grid()) {
    BOOST_TEST(close(th::gamma_z(t), th::dz_vs_dmu(t) * th::gamma_mu(t)));
    BOOST_TEST(close(th::gamma_edot(t), 1 / th::gamma_phi(t)));
    BOOST_TEST(close(th::alpha_ell(t) / th::alpha_mu(t), th::gamma_ell(t) / th::gamma_phi(t)));
    BOOST_TEST(close(th::alpha_N(t), th::y_mu(t)));
    BOOST_TEST(close(th::dz_vs_dphi(t), 1 / th::y_mu(t)));
    BOOST_TEST(close(th::viscosity_vs_dphi(t), -1 / th::gamma_phi(t)));
    BOOST_TEST(close(th::ell_vs_dphi(t), -th::gamma_ell(t) / th::gamma_phi(t)));
    BOOST_TEST(close(th::lever_vs_dmu(t), th::lever_vs_dz(t) * th::dz_vs_dmu(t)));
    BOOST_TEST(close(th::ell_vs_dmu(t), th::ell_vs_dz() * th::dz_vs_dmu(t)));
    // ℓ_c ∼ δz^{−1/2} and δz ∼ 𝓙^{γ_z}: γ_ℓ = γ_z/2.
    BOOST_TEST(close(th::gamma_ell(t), th::gamma_z(t) / 2));
    // Inertial and viscous exponents coincide (𝓛 ∼ 𝓘^{−1/2} and 𝓛 ∼ 𝓙^{−1/2}).
    BOOST_TEST(close(th::alpha_mu(t), th::gamma_mu(t)));
    BOOST_TEST(close(th::alpha_ell(t), th::gamma_ell(t)));
    // η/η0 ∼ 𝓛² and 𝓛 ∼ δφ^x: η ∼ δφ^{2x}; crossover ε̇ ∼ 𝓛^{−2}: γ_ε̇ = −2x.
    BOOST_TEST(close(th::viscosity_vs_dphi(t), -th::gamma_edot(t)));
    // 𝓛 ∼ δμ^{x}, δμ ∼ 𝓙^{γ_μ}, 𝓛 ∼ 𝓙^{−1/2}.
    BOOST_TEST(close(th::lever_vs_dmu(t) * th::gamma_mu(t), th::lever_vs_J()));
    // δμ_N ∼ N^{−α_N}: δf(δμ_N) ∼ δμ_N N^{1/2} equals f_s ∼ N^{−1/(1+θe)}.
    BOOST_TEST(close(-th::alpha_N(t) + th::force_change_vs_N(), th::smallest_force_vs_N(t)));
  }
  // ε_v 𝓛² = const and 𝓛 ∼ 𝓙^{−1/2}: ε_v ∼ 𝓙; 𝓘 ∼ √ε_v/𝓛.
  BOOST_TEST(th::eps_v_vs_lever() * th::lever_vs_J() == th::eps_v_vs_J());
  BOOST_TEST(th::inertial_number_vs_eps_v() * th::eps_v_vs_lever() - 1 == 1 / th::lever_vs_I());
}

BOOST_AUTO_TEST_CASE(marginal_stability_relation_round_trips_and_matches_the_replica_values) {
  for (double t : theta_grid()) {
    BOOST_TEST(close(th::theta_e_from_theta_ell(th::theta_ell_from_theta_e(t)), t, 1e-12));
  }
  // Replica solution: θ_ℓ = 0.17462 (5 decimals printed, so θe = 2θ_ℓ/(1−θ_ℓ) is known to
  // 2/(1−θ_ℓ)² · 5e-6 ≈ 1.5e-5); it must give θe = 0.42311.
  BOOST_TEST(th::theta_e_from_theta_ell(0.17462) == th::kThetaEReplica, tt::tolerance(2e-5 / 0.42311));
  BOOST_CHECK_THROW(th::theta_e_from_theta_ell(1.0), th::TheoryError);
  BOOST_CHECK_THROW(th::theta_e_from_theta_ell(-1.0), th::TheoryError);
}

BOOST_AUTO_TEST_CASE(variational_lever_exponent_is_the_footnote_formula_and_differs) {
  BOOST_TEST(th::lever_vs_dz_variational(0.0) == -1.5);
  BOOST_TEST(close(th::lever_vs_dz_variational(0.2), -(3.2) / (2.4)));
  // The footnote: the variational result does not hold once extended contacts are included.
  const double t = th::kThetaENumerics;
  BOOST_TEST(std::abs(th::lever_vs_dz_variational(th::theta_ell_from_theta_e(t)) -
                      th::lever_vs_dz(t)) > 0.1);
}

BOOST_AUTO_TEST_CASE(theta_e_and_theta_ell_keys_are_the_input_and_the_marginal_stability_relation) {
  const auto* e = th::find_exponent("theta_e");
  const auto* l = th::find_exponent("theta_ell");
  BOOST_REQUIRE(e);
  BOOST_REQUIRE(l);
  for (double t : theta_grid()) {
    BOOST_TEST(e->value(t) == t);  // the identity: no arithmetic, so exact
    BOOST_TEST(close(l->value(t), th::theta_ell_from_theta_e(t)));
  }
  // At the replica θe = 0.42311: θ_ℓ = 0.42311/2.42311 = 0.1746144..., and dθ_ℓ/dθe =
  // 2/(2+θe)² = 2/2.42311².
  BOOST_TEST(l->value(0.42311) == 0.42311 / 2.42311, tt::tolerance(kRoundOff));
  // Against the replica θ_ℓ = 0.17462: half a unit of its 5th decimal (5e-6) plus θe = 0.42311's
  // own rounding carried through the slope (0.34 · 5e-6 = 1.7e-6).
  constexpr double kReplicaRounding = 5e-6 + 1.7e-6;
  BOOST_TEST(std::abs(l->value(0.42311) - 0.17462) <= kReplicaRounding);
  BOOST_TEST(l->closed_form.derivative(0.42311) == 2.0 / (2.42311 * 2.42311),
             tt::tolerance(kRoundOff));
  BOOST_TEST(e->closed_form.derivative(0.3) == 1.0);
  // Inverting θ_ℓ is the footnote's θe = 2θ_ℓ/(1 − θ_ℓ); θ_ℓ's range on θe > −1 is (−1, 1).
  const auto r = th::infer_theta_e("theta_ell", 0.2, 0.01);
  BOOST_TEST(r.theta_e == th::theta_e_from_theta_ell(0.2), tt::tolerance(kRoundOff));
  BOOST_TEST(r.range_low == -1.0);
  BOOST_TEST(r.range_high == 1.0);
  BOOST_TEST(th::infer_theta_e("theta_e", 0.41, 0.05).theta_e_error == 0.05);
  BOOST_CHECK_THROW(e->value(-1.0), th::TheoryError);
  BOOST_CHECK_THROW(l->value(-1.0), th::TheoryError);
}

BOOST_AUTO_TEST_CASE(invalid_theta_e_is_refused_with_the_reason) {
  const double nan = std::numeric_limits<double>::quiet_NaN();
  const double inf = std::numeric_limits<double>::infinity();
  for (double bad : {-1.0, -1.5, -3.0, nan, inf, -inf}) {
    BOOST_CHECK_THROW(th::validate_theta_e(bad), th::TheoryError);
    BOOST_CHECK_THROW(th::gamma_mu(bad), th::TheoryError);
    BOOST_CHECK_THROW(th::lever_vs_dz(bad), th::TheoryError);
  }
  try {
    th::validate_theta_e(-1.0);
    BOOST_FAIL("no throw");
  } catch (const th::TheoryError& e) {
    BOOST_TEST(std::string(e.what()).find("pole") != std::string::npos);
  }
  BOOST_TEST(std::isfinite(th::lever_vs_dz(-0.999)));
}

BOOST_AUTO_TEST_CASE(theta_e_parses_numbers_and_names) {
  BOOST_TEST(th::parse_theta_e("numerics") == 0.44);
  BOOST_TEST(th::parse_theta_e("replica") == 0.42311);
  BOOST_TEST(th::parse_theta_e("0.5") == 0.5);
  BOOST_TEST(th::parse_theta_e("4.4e-1") == 0.44);
  for (const char* bad : {"abc", "", "0.5x", "nan", "inf", "-1", "-2", " 0.4"}) {
    BOOST_CHECK_THROW(th::parse_theta_e(bad), th::TheoryError);
  }
}

BOOST_AUTO_TEST_CASE(closed_forms_have_no_pole_inside_the_domain_and_are_monotone) {
  for (const auto& e : th::exponent_registry()) {
    const auto& f = e.closed_form;
    if (f.c != 0.0) BOOST_TEST(-f.d / f.c <= -1.0, e.key << " has a pole inside theta_e > -1");
    if (!f.depends_on_theta()) continue;
    const double s = f.derivative(0.0) > 0 ? 1.0 : -1.0;
    for (double t : theta_grid()) BOOST_TEST(s * f.derivative(t) > 0.0, e.key << " at " << t);
  }
}

BOOST_AUTO_TEST_CASE(limits_of_the_closed_forms) {
  const auto* g = th::find_exponent("gamma_mu");
  BOOST_REQUIRE(g);
  BOOST_TEST(g->closed_form.limit_at_minus_one() == 0.5);
  BOOST_TEST(g->closed_form.limit_at_infinity() == 0.25);
  const auto* l = th::find_exponent("lever_vs_dz");
  BOOST_TEST(l->closed_form.limit_at_minus_one() == -std::numeric_limits<double>::infinity());
  BOOST_TEST(l->closed_form.limit_at_infinity() == -1.0);
  const auto* a = th::find_exponent("alpha_N");
  BOOST_TEST(a->closed_form.limit_at_minus_one() == std::numeric_limits<double>::infinity());
}

BOOST_AUTO_TEST_CASE(infer_inverts_every_theta_dependent_exponent) {
  int inverted = 0;
  for (const auto& e : th::exponent_registry()) {
    if (!e.closed_form.depends_on_theta()) continue;
    for (double t : {-0.5, 0.0, 0.3, 0.44, 1.0, 3.0}) {
      const auto r = th::infer_theta_e(e.key, e.value(t), 0.01);
      // Inversion of a Möbius map, error amplified by 1/|slope|; 1e-10 absolute is ample.
      BOOST_TEST(std::abs(r.theta_e - t) <= 1e-10, e.key << " at " << t << " -> " << r.theta_e);
      BOOST_TEST(r.theta_e_low <= r.theta_e);
      BOOST_TEST(r.theta_e_high >= r.theta_e);
    }
    ++inverted;
  }
  BOOST_TEST(inverted >= 17);
}

BOOST_AUTO_TEST_CASE(infer_propagates_the_error_through_the_formula) {
  // γ_μ = (3+θ)/(8+4θ): dγ_μ/dθ = −4/(8+4θ)²; at θ = 0.44: −4/9.76².
  const auto r = th::infer_theta_e("gamma_mu", th::gamma_mu(0.44), 0.02);
  const double slope = -4.0 / (9.76 * 9.76);
  BOOST_TEST(r.slope == slope, tt::tolerance(1e-12));
  BOOST_TEST(r.theta_e_error == 0.02 / std::abs(slope), tt::tolerance(1e-12));
  // A wide error bar runs off both ends of the range (0.25, 0.5).
  const auto wide = th::infer_theta_e("gamma_mu", 0.35, 0.2);
  BOOST_TEST(wide.theta_e_low == -1.0);
  BOOST_TEST(std::isinf(wide.theta_e_high));
  BOOST_TEST(wide.range_low == 0.25);
  BOOST_TEST(wide.range_high == 0.5);
}

BOOST_AUTO_TEST_CASE(infer_refuses_what_it_cannot_invert) {
  BOOST_CHECK_THROW(th::infer_theta_e("lever_vs_I", -0.5, 0.01), th::TheoryError);
  BOOST_CHECK_THROW(th::infer_theta_e("no_such_key", 0.3, 0.01), th::TheoryError);
  BOOST_CHECK_THROW(th::infer_theta_e("gamma_mu", 0.6, 0.01), th::TheoryError);
  BOOST_CHECK_THROW(th::infer_theta_e("gamma_mu", 0.2, 0.01), th::TheoryError);
  BOOST_CHECK_THROW(th::infer_theta_e("gamma_mu", 0.3, -0.01), th::TheoryError);
  BOOST_CHECK_THROW(th::infer_theta_e("gamma_mu", std::nan(""), 0.01), th::TheoryError);
  try {
    th::infer_theta_e("gamma_mu", 0.6, 0.01);
  } catch (const th::TheoryError& e) {
    BOOST_TEST(std::string(e.what()).find("(0.25, 0.5)") != std::string::npos, e.what());
  }
}

BOOST_AUTO_TEST_SUITE_END()
