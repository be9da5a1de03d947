// Regression envelopes (envelopes.hpp): what leaves an envelope, and the file's round trip.
#include <boost/test/unit_test.hpp>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>

#include "jamscale/verification/envelopes.hpp"

namespace v = jamscale::verification;
namespace fs = std::filesystem;
using nlohmann::json;

namespace {

json row(double measured, double error, double point_y = 2.0) {
  return {{"id", "a.claim@hard"},
          {"kind", "claim"},
          {"verdict", "consistent"},
          {"measured", measured},
          {"error", error},
          {"x", "viscous_number"},
          {"y", "viscosity"},
          {"critical_value", {{"name", "mu_c"}, {"value", 0.1}, {"error", 0.01}}},
          {"points", json::array({{{"id", "J1e-2"},
                                   {"viscous_number", 0.01},
                                   {"viscous_number_error", 1e-6},
                                   {"viscosity", point_y},
                                   {"viscosity_error", 0.1}}})}};
}

v::Envelopes recorded() {
  v::Envelopes e;
  e.rows = v::envelopes_from_report({{"claims", json::array({row(2.0, 0.1)})}}, v::Tier::kQuick);
  return e;
}

}  // namespace

BOOST_AUTO_TEST_SUITE(envelopes)

BOOST_AUTO_TEST_CASE(a_value_within_four_combined_sigma_stays_and_one_beyond_leaves) {
  const auto e = recorded();
  // Combined σ = √2 · 0.1: 4 of them is 0.566.
  BOOST_TEST(v::envelope_violations(e, v::Tier::kQuick, json::array({row(2.5, 0.1)})).empty());
  const auto out = v::envelope_violations(e, v::Tier::kQuick, json::array({row(2.6, 0.1)}));
  BOOST_REQUIRE(out.size() == 1u);
  BOOST_TEST(out[0].find("left its envelope") != std::string::npos, out[0]);
}

BOOST_AUTO_TEST_CASE(a_state_point_that_moves_leaves_even_when_the_exponent_stays) {
  const auto out =
      v::envelope_violations(recorded(), v::Tier::kQuick, json::array({row(2.0, 0.1, 1.0)}));
  BOOST_REQUIRE(out.size() == 1u);
  BOOST_TEST(out[0].find("J1e-2 viscosity") != std::string::npos, out[0]);
}

BOOST_AUTO_TEST_CASE(a_vanished_number_and_a_missing_envelope_are_violations) {
  json gone = row(2.0, 0.1);
  gone["measured"] = nullptr;
  gone["error"] = nullptr;
  gone["verdict"] = "undetermined";
  BOOST_TEST(v::envelope_violations(recorded(), v::Tier::kQuick, json::array({gone})).size() == 1u);
  json other = row(2.0, 0.1);
  other["id"] = "b.claim";
  const auto out = v::envelope_violations(recorded(), v::Tier::kQuick, json::array({other}));
  BOOST_REQUIRE(out.size() == 1u);
  BOOST_TEST(out[0].find("no envelope recorded") != std::string::npos, out[0]);
  // The other tier's envelopes do not count.
  BOOST_TEST(
      v::envelope_violations(recorded(), v::Tier::kFull, json::array({row(2.0, 0.1)})).size() ==
      1u);
}

BOOST_AUTO_TEST_CASE(checks_and_not_run_rows_have_no_envelope) {
  json check = row(1.0, 1e-8);
  check["kind"] = "check";
  json not_run = row(1.0, 0.1);
  not_run["verdict"] = "not-run";
  BOOST_TEST(v::envelope_violations(v::Envelopes{}, v::Tier::kQuick, json::array({check, not_run}))
                 .empty());
}

BOOST_AUTO_TEST_CASE(the_file_round_trips_and_the_diff_names_what_changed) {
  const auto e = recorded();
  const fs::path file = fs::temp_directory_path() / "jamscale_envelopes_test.toml";
  std::ofstream(file) << v::envelopes_toml(e);
  const auto back = v::load_envelopes(file);
  BOOST_REQUIRE(back.rows.size() == 1u);
  BOOST_TEST(*back.rows[0].measured == 2.0);
  BOOST_TEST(*back.rows[0].critical == 0.1);
  BOOST_TEST(back.rows[0].points.size() == 1u);
  BOOST_TEST(back.n_sigma == 4.0);
  BOOST_TEST(v::envelope_diff(e, back) == "");
  v::Envelopes moved;
  moved.rows =
      v::envelopes_from_report({{"claims", json::array({row(2.3, 0.1)})}}, v::Tier::kQuick);
  BOOST_TEST(v::envelope_diff(e, moved).find(
                 "~ quick a.claim@hard: 2 ± 0.1 (consistent) -> 2.3 ± 0.1") != std::string::npos,
             v::envelope_diff(e, moved));
  std::ofstream(file)
      << "n_sigma = 4.0\n[[envelope]]\nid = \"x\"\ntier = \"slow\"\nmeasured = 1.0\n";
  BOOST_CHECK_THROW(v::load_envelopes(file), v::VerificationError);
  fs::remove(file);
}

BOOST_AUTO_TEST_SUITE_END()
