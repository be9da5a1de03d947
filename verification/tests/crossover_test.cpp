// The viscous → inertial crossover of rate ladders (crossover.hpp): the rate where the two
// dissipated powers are equal, its error, the asymptotes, and the fit over the ladders.
#include <boost/test/unit_test.hpp>
#include <cmath>

#include "jamscale/theory/exponents.hpp"
#include "jamscale/verification/claim_fit.hpp"
#include "jamscale/verification/crossover.hpp"

namespace v = jamscale::verification;
using nlohmann::json;

namespace {

json obs(double mean, double error) { return {{"mean", mean}, {"error", error}, {"error_converged", true}}; }

// A ladder at packing fraction phi whose drag/dashpot ratio is (c/rate)^0.8 exactly (so ln R is
// linear in ln rate and the interpolation is exact), with 5 % errors on both powers, and a flow
// curve sigma = eta rate (1 + rate/c): viscous below c, Bagnold above.
void ladder(std::vector<v::PointObservables>& pts, std::vector<std::string>& ids, double phi, double c,
            const std::vector<double>& multiples, double eta = 10.0) {
  int k = 0;
  for (double m : multiples) {
    const double rate = c * m;
    v::PointObservables p;
    p.id = "phi" + std::to_string(phi) + "-r" + std::to_string(k++);
    p.runtime_s = 1.0;
    const double drag = 1.0, contacts = std::pow(rate / c, 0.8);
    p.observables["packing_fraction"] = obs(phi, 0.0);
    p.observables["shear_rate"] = obs(rate, 0.0);
    p.observables["power_dissipated_drag"] = obs(drag, 0.05 * drag);
    p.observables["power_dissipated_contacts"] = obs(contacts, 0.05 * contacts);
    p.observables["shear_stress"] = obs(eta * rate * (1 + rate / c), 0.02 * eta * rate * (1 + rate / c));
    ids.push_back(p.id);
    pts.push_back(p);
  }
}

v::ClaimTierSpec crossover_spec(const std::vector<std::string>& ids) {
  v::ClaimTierSpec s;
  s.campaign = "synthetic";
  s.points = ids;
  s.x = "packing_fraction";
  s.y = {{"crossover_rate", 1.0}};
  s.y_name = "crossover_rate";
  s.model = "critical-free";
  s.measure = "exponent";
  s.compare = "gamma_edot";
  s.crossover.between = {"power_dissipated_drag", "power_dissipated_contacts"};
  return s;
}

// Multiples of the crossover rate: no rung at it (R = 1 exactly would make the interpolation
// trivial), the crossover between the second and third.
const std::vector<double> kLadder{0.13, 0.4, 1.2, 3.6, 10.8};

}  // namespace

BOOST_AUTO_TEST_SUITE(crossover)

BOOST_AUTO_TEST_CASE(the_crossover_rate_is_where_the_two_powers_are_equal) {
  std::vector<v::PointObservables> pts;
  std::vector<std::string> ids;
  ladder(pts, ids, 0.8, 0.07, {0.2, 0.5, 1.7, 4.0});  // R = 1 between the second and third rung
  const auto cp = v::crossover_points(crossover_spec(ids), pts);
  BOOST_TEST_REQUIRE(cp.ids.size() == 1u);
  BOOST_TEST(cp.unbracketed.empty());
  const json& o = cp.points[0].observables;
  // ln R is linear in ln rate here, so the interpolation is exact to round-off.
  BOOST_TEST(o["crossover_rate"]["mean"].get<double>() == 0.07, boost::test_tools::tolerance(1e-12));
  BOOST_TEST(o["packing_fraction"]["mean"].get<double>() == 0.8);
  // The delta-method error against a finite difference of the interpolation in each R: with
  // a = ln R_slow, b = ln R_fast, both with σ = √2 · 0.05, span Δ = ln(1.7/0.5).
  const double a = 0.8 * std::log(1 / 0.5), b = 0.8 * std::log(1 / 1.7), s = std::sqrt(2.0) * 0.05;
  const double span = std::log(1.7 / 0.5);
  auto ln_star = [&](double aa, double bb) { return std::log(0.07 * 0.5) + aa / (aa - bb) * span; };
  const double h = 1e-6;
  const double da = (ln_star(a + h, b) - ln_star(a - h, b)) / (2 * h);
  const double db = (ln_star(a, b + h) - ln_star(a, b - h)) / (2 * h);
  const double expected = 0.07 * std::hypot(da * s, db * s);
  // Central differences of a smooth function: 1e-6 relative is far above their h² error.
  BOOST_TEST(o["crossover_rate"]["error"].get<double>() == expected, boost::test_tools::tolerance(1e-6));
  // The stress at the crossover: ln sigma interpolated linearly in ln rate between the bracketing
  // rungs (sigma itself is 10 c (1 + 1) = 1.4 there; the chord of the bent flow curve is above it).
  auto sigma = [](double r) { return 10.0 * r * (1 + r / 0.07); };
  const double t = std::log(1 / 0.5) / span;
  const double chord = std::exp(std::log(sigma(0.035)) + t * std::log(sigma(0.119) / sigma(0.035)));
  BOOST_TEST(o["crossover_stress"]["mean"].get<double>() == chord, boost::test_tools::tolerance(1e-12));
  // The asymptotes from the ends: eta_v = eta (1 + 0.2), B = eta/c (1 + 1/4) → rate_x = c 1.2/1.25.
  BOOST_TEST(o["asymptote_crossover_rate"]["mean"].get<double>() == 0.07 * 1.2 / 1.25,
             boost::test_tools::tolerance(1e-12));
  BOOST_TEST(cp.detail[0]["crossover"]["bracket"][0].get<std::string>() == ids[1]);
}

BOOST_AUTO_TEST_CASE(a_ladder_that_does_not_bracket_the_crossover_gives_no_point_and_says_why) {
  std::vector<v::PointObservables> pts;
  std::vector<std::string> ids;
  ladder(pts, ids, 0.8, 0.07, {2.0, 4.0, 8.0});  // all inertial: R < 1 everywhere
  ladder(pts, ids, 0.81, 0.05, kLadder);
  const auto cp = v::crossover_points(crossover_spec(ids), pts);
  BOOST_TEST(cp.ids.size() == 1u);
  BOOST_TEST_REQUIRE(cp.unbracketed.size() == 1u);
  BOOST_TEST(cp.unbracketed[0].find("not bracketed") != std::string::npos);
  BOOST_TEST(cp.unbracketed[0].find("packing_fraction=0.8 ") != std::string::npos);
}

BOOST_AUTO_TEST_CASE(duplicated_rates_missing_errors_and_a_rising_ratio_leave_a_ladder_out_with_the_reason) {
  std::vector<v::PointObservables> pts;
  std::vector<std::string> ids;
  ladder(pts, ids, 0.80, 0.07, {0.5, 0.5, 2.0});  // two rungs at one rate
  ladder(pts, ids, 0.81, 0.05, kLadder);
  pts[3 + 2].observables["power_dissipated_drag"]["error"] = nullptr;  // 0.81 (points 3 … 7): a bracketing rung
  ladder(pts, ids, 0.82, 0.04, kLadder);
  for (std::size_t k = 8; k < 13; ++k) {  // 0.82 (points 8 … 12): R rises with the rate
    auto& o = pts[k].observables;
    std::swap(o["power_dissipated_drag"], o["power_dissipated_contacts"]);
  }
  ladder(pts, ids, 0.83, 0.03, kLadder);
  const auto cp = v::crossover_points(crossover_spec(ids), pts);
  BOOST_TEST_REQUIRE(cp.ids.size() == 1u);
  BOOST_TEST(cp.ids[0] == "packing_fraction=0.83");
  BOOST_TEST_REQUIRE(cp.unbracketed.size() == 3u);
  BOOST_TEST(cp.unbracketed[0].find("same rate") != std::string::npos, cp.unbracketed[0]);
  BOOST_TEST(cp.unbracketed[1].find("errors") != std::string::npos, cp.unbracketed[1]);
  BOOST_TEST(cp.unbracketed[2].find("rises") != std::string::npos, cp.unbracketed[2]);
  BOOST_TEST(cp.detail[2]["crossings"]["rising"].get<int>() == 1);
}

BOOST_AUTO_TEST_CASE(a_missing_power_is_an_error_naming_the_point) {
  std::vector<v::PointObservables> pts;
  std::vector<std::string> ids;
  ladder(pts, ids, 0.8, 0.07, kLadder);
  pts[2].observables.erase("power_dissipated_drag");
  BOOST_CHECK_EXCEPTION(v::crossover_points(crossover_spec(ids), pts), v::VerificationError,
                        [&](const v::VerificationError& e) {
                          return std::string(e.what()).find(ids[2]) != std::string::npos &&
                                 std::string(e.what()).find("power_dissipated_drag") != std::string::npos;
                        });
}

BOOST_AUTO_TEST_CASE(the_fit_over_the_ladders_recovers_the_crossover_exponent) {
  // c(phi) = 2 (0.8436 − phi)^2.84 at six packing fractions: the fit of the crossover points
  // gives the exponent back and the row compares it with gamma_edot.
  std::vector<v::PointObservables> pts;
  std::vector<std::string> ids;
  for (double phi : {0.79, 0.80, 0.81, 0.82, 0.83, 0.835}) {
    ladder(pts, ids, phi, 2.0 * std::pow(0.8436 - phi, 2.84), kLadder);
  }
  v::Claim claim;
  claim.id = "synthetic.gamma_edot";
  claim.relation = "test";
  claim.paper_ref = "test";
  claim.predicts = {"gamma_edot"};
  claim.needs = "nothing";
  claim.rule.verdict.alternative = v::Alternative{1.0, "frictional", "test"};
  const v::ReportRow row = v::measure_claim(claim, crossover_spec(ids), v::Tier::kQuick, 0.44, pts);
  BOOST_TEST_REQUIRE(row.measured.has_value());
  // The crossover points are exact (ln R linear in ln rate) and carry σ ≈ 10 % each (5 % on
  // each power, amplified by the interpolation), so the fit returns 2.84 within its own error,
  // which is below 0.5 (resolved from the alternative 1.0).
  BOOST_TEST(std::abs(*row.measured - 2.84) < 2 * *row.error);
  BOOST_TEST(*row.error < 0.5);
  BOOST_TEST(row.extra["crossover"].size() == 6u);
  BOOST_TEST(row.runtime_s == 30.0);  // every rung's run time counts
  BOOST_TEST(v::verdict_name(row.verdict) == std::string("consistent"));
}

BOOST_AUTO_TEST_SUITE_END()
