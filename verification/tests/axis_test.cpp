// A fit axis as a product of powers of observables and scene constants (axis.hpp): the parser,
// the delta-method error, the scene constants, and Eq. (4)'s power balance fitted through the
// exact combination on synthetic points.
#include <boost/test/unit_test.hpp>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>

#include "jamscale/verification/axis.hpp"
#include "jamscale/verification/claim_fit.hpp"
#include "jamscale/verification/claims.hpp"

namespace v = jamscale::verification;
namespace fs = std::filesystem;
using nlohmann::json;

namespace {

json obs(double mean, double error) {
  return {{"mean", mean}, {"error", error}, {"error_converged", true}};
}

// The message of the VerificationError that f throws, or "" when it throws none.
template <class F>
std::string error_of(F f) {
  try {
    f();
  } catch (const v::VerificationError& e) {
    return e.what();
  }
  return "";
}

bool contains(const std::string& s, const std::string& part) {
  return s.find(part) != std::string::npos;
}

// Eq. (4)'s row on synthetic points: y = sigma/(rho edot^2 d^2), x = lever^2/eps_v.
v::ClaimTierSpec power_balance_spec(const std::vector<std::string>& ids) {
  v::ClaimTierSpec s;
  s.campaign = "synthetic";
  s.points = ids;
  s.x = "lever^2 / velocity_decorrelation_strain";
  s.x_terms = v::parse_axis(s.x);
  s.y_name = "shear_stress / (density * shear_rate^2 * mean_diameter^2)";
  s.y = v::parse_axis(s.y_name);
  s.model = "power-law";
  s.measure = "exponent";
  s.map_scale = 0.5;  // x of I ~ (eps_v/L^2)^x from the fitted b
  s.compare = "inertial_number_vs_eps_v";
  return s;
}

v::Claim power_balance_claim() {
  v::Claim c;
  c.id = "synthetic.power_balance";
  c.relation = "test";
  c.paper_ref = "test";
  c.predicts = {"inertial_number_vs_eps_v"};
  c.needs = "nothing";
  c.rule.verdict.alternative = v::Alternative{0.375, "kinetic theory", "test"};
  return c;
}

}  // namespace

BOOST_AUTO_TEST_SUITE(axis)

BOOST_AUTO_TEST_CASE(an_expression_is_read_as_a_product_of_powers) {
  const auto y = v::parse_axis("shear_stress / (density * shear_rate^2 * mean_diameter^2)");
  BOOST_TEST_REQUIRE(y.size() == 4u);
  BOOST_TEST(y[0].name == "shear_stress");
  BOOST_TEST(y[0].power == 1.0);
  BOOST_TEST(y[1].name == "density");
  BOOST_TEST(y[1].power == -1.0);
  BOOST_TEST(y[2].name == "shear_rate");
  BOOST_TEST(y[2].power == -2.0);
  BOOST_TEST(y[3].name == "mean_diameter");
  BOOST_TEST(y[3].power == -2.0);
  const auto x = v::parse_axis(" lever^2/velocity_decorrelation_strain ");
  BOOST_TEST_REQUIRE(x.size() == 2u);
  BOOST_TEST(x[0].power == 2.0);
  BOOST_TEST(x[1].power == -1.0);
  // A name twice adds its powers; a divided group flips every power in it; the constant 1.
  const auto n = v::parse_axis("(a / (b / c))^2 * a^-0.5");
  BOOST_TEST_REQUIRE(n.size() == 3u);
  BOOST_TEST(n[0].power == 1.5);
  BOOST_TEST(n[1].power == -2.0);
  BOOST_TEST(n[2].power == 2.0);
  const auto inv = v::parse_axis("1 / inertial_number^2");
  BOOST_TEST_REQUIRE(inv.size() == 1u);
  BOOST_TEST(inv[0].power == -2.0);
  BOOST_TEST(v::is_single_observable(v::parse_axis("lever")));
  BOOST_TEST(!v::is_single_observable(inv));
}

BOOST_AUTO_TEST_CASE(a_bad_expression_is_refused_naming_the_token) {
  BOOST_TEST(contains(error_of([] { v::parse_axis("mu + p"); }),
                      "'+' where '*', '/' or the end was expected at character 4"));
  BOOST_TEST(contains(error_of([] { v::parse_axis("mu *"); }),
                      "the end where a name or '(' was expected"));
  BOOST_TEST(
      contains(error_of([] { v::parse_axis("lever^two"); }), "a power that is not a number"));
  BOOST_TEST(contains(error_of([] { v::parse_axis("(lever / mu"); }), "a '(' without its ')'"));
  BOOST_TEST(
      contains(error_of([] { v::parse_axis("2 * mu"); }), "'2' where a name or '(' was expected"));
  BOOST_TEST(contains(error_of([] { v::parse_axis("mu / mu"); }), "the powers of 'mu' cancel"));
  BOOST_TEST(contains(error_of([] { v::parse_axis("  "); }), "an empty expression"));
  BOOST_TEST(contains(error_of([] { v::parse_axis("1"); }), "no observable"));
  // A non-ASCII name: the whole character in the message (a lone byte of it would be invalid
  // UTF-8, which nlohmann::json refuses when the report is written), counted as one character.
  const std::string greek = error_of([] { v::parse_axis("σ / shear_rate"); });
  BOOST_TEST(contains(greek, "'σ' where a name or '(' was expected at character 1"), greek);
  BOOST_TEST(contains(error_of([] { v::parse_axis("shear_rate / σ"); }), "at character 14"));
  BOOST_CHECK_NO_THROW(nlohmann::json(greek).dump());
  // Powers are plain decimals: no hexadecimal (strtod would take 0x1p1 as 2), and the end of the
  // text is named as such.
  BOOST_TEST(contains(error_of([] { v::parse_axis("a^0x1p1"); }), "'x' where '*', '/'"));
  BOOST_TEST(contains(error_of([] { v::parse_axis("mu *"); }), "at the end"));
}

BOOST_AUTO_TEST_CASE(a_bad_axis_in_the_claims_file_names_the_claim_key_and_token) {
  const fs::path file = fs::temp_directory_path() / "jamscale_axis_claims.toml";
  std::ofstream(file)
      << "[[claim]]\nid = \"a.b\"\nrelation = \"r\"\npaper_ref = \"p\"\n"
         "predicts = [\"inertial_number_vs_eps_v\"]\nliterature = \"\"\nneeds = \"n\"\n"
         "[claim.rule]\nresolution = 0.1\nresolution_reason = \"r\"\n"
         "[claim.quick]\ncampaign = \"c\"\npoints = [\"p1\", \"p2\", \"p3\"]\n"
         "x = \"lever^2 % velocity_decorrelation_strain\"\ny = \"shear_stress\"\n"
         "model = \"power-law\"\nmeasure = \"exponent\"\n";
  const std::string msg = error_of([&] { v::load_claims(file); });
  fs::remove(file);
  BOOST_TEST(
      contains(msg, "(a.b).quick: 'x': axis 'lever^2 % velocity_decorrelation_strain': '%' where"),
      msg);
}

BOOST_AUTO_TEST_CASE(the_error_of_a_product_is_the_delta_method_against_finite_differences) {
  // f = s · L² / (rho · g² · d² · e) with 2 % to 7 % errors on each factor (taken independent).
  v::PointObservables p;
  p.id = "p";
  const std::vector<std::pair<std::string, std::pair<double, double>>> factors{
      {"s", {0.37, 0.02 * 0.37}}, {"L", {42.0, 0.03 * 42.0}}, {"rho", {2.0, 0.0}},
      {"g", {0.05, 0.04 * 0.05}}, {"d", {1.2, 0.0}},          {"e", {0.003, 0.07 * 0.003}}};
  for (const auto& [name, me] : factors) p.observables[name] = obs(me.first, me.second);
  const auto terms = v::parse_axis("s * L^2 / (rho * g^2 * d^2 * e)");
  const v::Observed o = v::observed_axis(p, terms);
  auto f = [&](const std::string& which, double h) {
    double r = 1.0;
    for (const auto& t : terms) {
      const double m = p.observables[t.name]["mean"].get<double>();
      r *= std::pow(t.name == which ? m + h : m, t.power);
    }
    return r;
  };
  const double value = 0.37 * 42.0 * 42.0 / (2.0 * 0.05 * 0.05 * 1.2 * 1.2 * 0.003);
  BOOST_TEST(o.mean == value, boost::test_tools::tolerance(1e-13));
  double var = 0.0;
  for (const auto& [name, me] : factors) {
    const double h = 1e-6 * me.first;
    const double derivative = (f(name, h) - f(name, -h)) / (2 * h);
    var += std::pow(derivative * me.second, 2);
  }
  // Central differences of a smooth function: 1e-6 relative is far above their h² error. By
  // hand: √(0.02² + (2 · 0.03)² + (2 · 0.04)² + 0.07²) = 0.1249 relative.
  BOOST_TEST(o.error == std::sqrt(var), boost::test_tools::tolerance(1e-6));
  BOOST_TEST(o.error / o.mean == std::sqrt(0.0004 + 0.0036 + 0.0064 + 0.0049),
             boost::test_tools::tolerance(1e-12));
  // An unconverged factor makes the product unconverged; a missing one is named.
  p.observables["e"]["error_converged"] = false;
  BOOST_TEST(!v::observed_axis(p, terms).converged);
  BOOST_TEST(contains(error_of([&] { v::observed_axis(p, v::parse_axis("s / q")); }),
                      "no observable 'q'"));
  // A factor without an error makes the product's error unknown (not converged, never exact); a
  // factor ≤ 0 has no real power: refused naming the point and the factor.
  p.observables["e"]["error_converged"] = true;
  BOOST_TEST_REQUIRE(v::observed_axis(p, terms).converged);
  p.observables["e"]["error"] = nullptr;
  BOOST_TEST(!v::observed_axis(p, terms).converged);
  p.observables["e"] = obs(0.0, 0.1);
  BOOST_TEST(contains(error_of([&] { v::observed_axis(p, terms); }),
                      "the factor 'e' of a product axis is 0"));
}

BOOST_AUTO_TEST_CASE(the_scene_constants_are_those_the_engine_resolves) {
  // inertial-2d-pressure's scene: N = 256 bidisperse 1 : 1.4, I = 0.02 at p_t = 1, rho = 1.
  json summary = {
      {"scene",
       {{"system",
         {{"dimension", 2},
          {"particles", 256},
          {"dispersity", "bidisperse"},
          {"size_ratio", 1.4},
          {"initial", "random"}}},
        {"model", {{"density", 1.0}}},
        {"drive", {{"control", "pressure"}, {"pressure", 1.0}, {"inertial_number", 0.02}}}}}};
  json o = json::object();
  v::add_scene_constants(summary, o);
  BOOST_TEST(o["density"]["mean"].get<double>() == 1.0);
  BOOST_TEST(o["mean_diameter"]["mean"].get<double>() == 1.2, boost::test_tools::tolerance(1e-15));
  BOOST_TEST(o["mean_diameter"]["error"].get<double>() == 0.0);
  // ε̇ = I √(p_t/ρ)/⟨d⟩, so ρ ε̇² ⟨d⟩² = p_t I² exactly (the run took 72 time units for 1.2 of
  // strain).
  BOOST_TEST(o["shear_rate"]["mean"].get<double>() == 0.02 / 1.2,
             boost::test_tools::tolerance(1e-15));
  // An odd N: 128 small of 257. A given rate is taken as it is; an observable is not overwritten.
  summary["scene"]["system"]["particles"] = 257;
  summary["scene"]["drive"] = {{"control", "volume"}, {"shear_rate", 0.5}};
  json o2 = {{"density", obs(7.0, 0.1)}};
  v::add_scene_constants(summary, o2);
  BOOST_TEST(o2["mean_diameter"]["mean"].get<double>() == (128 + 129 * 1.4) / 257,
             boost::test_tools::tolerance(1e-15));
  BOOST_TEST(o2["shear_rate"]["mean"].get<double>() == 0.5);
  BOOST_TEST(o2["density"]["mean"].get<double>() == 7.0);
  // Polydisperse: the mean of N uniform diameters, with the spread of that mean.
  summary["scene"]["system"]["dispersity"] = "polydisperse";
  summary["scene"]["system"]["particles"] = 300;
  json o3 = json::object();
  v::add_scene_constants(summary, o3);
  BOOST_TEST(o3["mean_diameter"]["mean"].get<double>() == 1.2, boost::test_tools::tolerance(1e-15));
  BOOST_TEST(o3["mean_diameter"]["error"].get<double>() == 0.4 / std::sqrt(12.0 * 300),
             boost::test_tools::tolerance(1e-15));
  // A snapshot start: its diameters are not in the summary, so no mean diameter (and no rate
  // resolved from it).
  summary["scene"]["system"]["initial"] = "start.tsv";
  summary["scene"]["drive"] = {
      {"control", "pressure"}, {"pressure", 1.0}, {"inertial_number", 0.02}};
  json o4 = json::object();
  v::add_scene_constants(summary, o4);
  BOOST_TEST(!o4.contains("mean_diameter"));
  BOOST_TEST(!o4.contains("shear_rate"));
}

BOOST_AUTO_TEST_CASE(the_power_balance_through_the_exact_combination_recovers_its_exponent) {
  // sigma = A rho edot^2 d^2 L^2/eps_v exactly, with eps_v NOT a power of L (so only the exact
  // combination is a power law), 2 % on sigma, 1 % on L, 3 % on eps_v.
  const double rho = 2.0, rate = 0.5, d = 1.2, a = 0.3;
  const std::vector<double> lever{10, 20, 40, 80, 160}, eps_v{0.05, 0.011, 0.004, 0.0007, 0.0002};
  std::vector<v::PointObservables> pts;
  std::vector<std::string> ids;
  double mean_ln = 0.0;
  std::vector<double> ln_x;
  for (std::size_t k = 0; k < lever.size(); ++k) {
    v::PointObservables p;
    p.id = "p" + std::to_string(k);
    p.runtime_s = 2.0;
    const double x = lever[k] * lever[k] / eps_v[k];
    const double sigma = a * rho * rate * rate * d * d * x;
    p.observables = {{"shear_stress", obs(sigma, 0.02 * sigma)},
                     {"lever", obs(lever[k], 0.01 * lever[k])},
                     {"velocity_decorrelation_strain", obs(eps_v[k], 0.03 * eps_v[k])},
                     {"density", obs(rho, 0.0)},
                     {"shear_rate", obs(rate, 0.0)},
                     {"mean_diameter", obs(d, 0.0)}};
    pts.push_back(p);
    ids.push_back(p.id);
    ln_x.push_back(std::log(x));
    mean_ln += std::log(x) / double(lever.size());
  }
  const v::ReportRow row =
      v::measure_claim(power_balance_claim(), power_balance_spec(ids), v::Tier::kQuick, 0.44, pts);
  BOOST_TEST_REQUIRE(row.measured.has_value());
  BOOST_TEST(row.extra["fit"]["exponent"].get<double>() == 1.0, boost::test_tools::tolerance(1e-9));
  BOOST_TEST(*row.measured == 0.5, boost::test_tools::tolerance(1e-9));  // b/2
  // By hand: relative errors r_y = 0.02 and r_x = √((2 · 0.01)² + 0.03²) enter the effective
  // variance with b = 1, r² = 0.0004 + 0.0004 + 0.0009; the exponent's error of a weighted
  // power-law fit to exact data is r/√Σ(ln x − ⟨ln x⟩)², the measured one half of it; exact data:
  // no χ² scaling, every window gives b = 1 (no window systematic).
  double sxx = 0.0;
  for (double l : ln_x) sxx += (l - mean_ln) * (l - mean_ln);
  const double hand = 0.5 * std::sqrt(0.0017 / sxx);
  BOOST_TEST(row.extra["error_fit"].get<double>() == hand, boost::test_tools::tolerance(1e-6));
  BOOST_TEST(row.extra["error_window"].get<double>() < 1e-9);
  BOOST_TEST(*row.error == hand, boost::test_tools::tolerance(1e-6));
  // The prefactor y/x at the predicted b = 1 is A at both ends of the window.
  BOOST_TEST(row.extra["prefactor"]["exponent"].get<double>() == 1.0);
  BOOST_TEST(row.extra["prefactor"]["points"][0]["value"].get<double>() == a,
             boost::test_tools::tolerance(1e-12));
  BOOST_TEST(row.extra["prefactor"]["points"][4]["value"].get<double>() == a,
             boost::test_tools::tolerance(1e-12));
  BOOST_TEST(contains(row.reason, "y/x^1 = 0.3"), row.reason);
  BOOST_TEST(v::verdict_name(row.verdict) == std::string("consistent"));
  // An axis naming what a point does not have: the claim, the key and the token are named.
  v::ClaimTierSpec bad = power_balance_spec(ids);
  bad.x = "lever^2 / eps_v";
  bad.x_terms = v::parse_axis(bad.x);
  const std::string msg =
      error_of([&] { v::measure_claim(power_balance_claim(), bad, v::Tier::kQuick, 0.44, pts); });
  BOOST_TEST(
      contains(
          msg,
          "claim 'synthetic.power_balance' (quick tier): 'x' = 'lever^2 / eps_v' names 'eps_v': "
          "point 'p0' has no observable 'eps_v'"),
      msg);
}

BOOST_AUTO_TEST_SUITE_END()
