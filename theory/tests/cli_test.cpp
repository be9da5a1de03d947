// jamscale-theory as a user runs it: exit codes, one-line errors, and output that matches the
// library.
#include <sys/wait.h>

#include <boost/test/unit_test.hpp>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>
#include <string>

#include "jamscale/test_support.hpp"
#include "jamscale/theory/exponents.hpp"
#include "jamscale/theory/paper_values.hpp"
#include "jamscale/theory/theta.hpp"

namespace th = jamscale::theory;
namespace fs = std::filesystem;

namespace {

using Result = jamscale::testing::CommandResult;
using jamscale::testing::count_lines;

// The directory the calculator runs in (its current directory).
const fs::path& run_dir() {
  static const fs::path dir = fs::temp_directory_path() / ("jamscale_cli_test_" + std::to_string(::getpid()));
  return dir;
}

Result run(const std::string& args) {
  return jamscale::testing::run_captured(std::string(JAMSCALE_THEORY_EXE) + " " + args, run_dir());
}

// A verification.json (relative to run_dir()) with `measured` as its measured_theta_e member
// (absent when `measured` is a discarded value).
void write_report(const fs::path& relative, const nlohmann::json& measured,
                  const std::string& reason = "") {
  nlohmann::json report{{"tier", "quick"}, {"theta_e", 0.44}, {"claims", nlohmann::json::array()}};
  if (!measured.is_discarded()) report["measured_theta_e"] = measured;
  if (!reason.empty()) report["measured_theta_e_reason"] = reason;
  const fs::path file = run_dir() / relative;
  fs::create_directories(file.parent_path());
  std::ofstream(file) << report.dump(2);
}

const nlohmann::json kMeasuredThetaE{{"value", 0.41},
                                     {"error", 0.05},
                                     {"row", "packings.theta_e@response-N256"},
                                     {"note", "synthetic"}};

int lines(const std::string& s) { return count_lines(s); }

// Keys INTERFACE.md § Theory calculator requires of `exponents --format json`.
const char* const kInterfaceKeys[] = {
    "theta_e",        "alpha_mu",          "alpha_phi",   "gamma_mu",          "gamma_phi",
    "gamma_edot",     "alpha_ell",         "gamma_ell",   "y_mu",              "alpha_N",
    "gamma_z",        "lever_vs_dz",       "dz_vs_dmu",   "lever_vs_dmu",      "ell_vs_dmu",
    "ell_vs_dphi",    "dz_vs_dphi",        "viscosity_vs_dphi", "lever_vs_I", "eps_v_vs_lever",
    "dlever_dgamma_power"};

// A command line the calculator must refuse, and what its one line on stderr must say.
struct UsageCase {
  const char* args;
  const char* says;
};

// Each case exits 2 with one line on stderr that says `says`, and writes nothing to stdout.
template <std::size_t N>
void expect_usage_errors(const UsageCase (&cases)[N]) {
  for (const auto& c : cases) {
    const Result r = run(c.args);
    BOOST_TEST(r.exit_code == 2, "'" << c.args << "' exited " << r.exit_code);
    BOOST_TEST(lines(r.err) == 1, "'" << c.args << "' stderr: " << r.err);
    BOOST_TEST(r.err.find(c.says) != std::string::npos, "'" << c.args << "' stderr: " << r.err);
    BOOST_TEST(r.out.empty(), "'" << c.args << "' wrote to stdout: " << r.out);
  }
}

}  // namespace

BOOST_AUTO_TEST_SUITE(theory_cli)

BOOST_AUTO_TEST_CASE(bad_usage_exits_2_with_one_line_on_stderr) {
  const UsageCase cases[] = {
      {"", "subcommand"},
      {"frobnicate", "unknown subcommand 'frobnicate'"},
      {"exponent", "did you mean 'exponents'"},
      {"exponents --theta-e abc", "'abc'"},
      {"exponents --theta-e nan", "not finite"},
      {"exponents --theta-e inf", "not finite"},
      {"exponents --theta-e -1", "<= -1"},
      {"exponents --format xml", "--format"},
      {"exponents --no-such-flag", "no-such-flag"},
      {"predict --relation gama_mu --value 0.1", "did you mean 'gamma_mu'"},
      {"predict --relation gamma_mu --value -1", "--value"},
      {"predict --relation gamma_mu --value abc", "abc"},
      {"predict --value 0.1", "--relation"},
      {"infer --exponent lever_vs_I --value -0.5 --error 0.01", "does not depend on theta_e"},
      {"infer --exponent gamma_mu --value 0.7 --error 0.01", "outside the range"},
      {"infer --exponent gamma_mu --value 0.3 --error -1", "error"},
      {"infer --exponent gamma_mu --value nan --error 0.01", "not finite"},
      {"crossover", "exactly one of --delta-phi and --lever"},
      {"crossover --delta-phi 0.1 --lever 3", "exactly one"},
      {"crossover --delta-phi 1.5", "delta_phi"},
      {"crossover --lever 10 --dimension 4", "dimension"},
      {"crossover --lever 10 --points 1", "--points"},
  };
  expect_usage_errors(cases);
}

BOOST_AUTO_TEST_CASE(help_and_version_exit_0) {
  const Result help = run("--help");
  BOOST_TEST(help.exit_code == 0);
  BOOST_TEST(help.out.find("Examples") != std::string::npos);
  const Result version = run("--version");
  BOOST_TEST(version.exit_code == 0);
  BOOST_TEST(version.out.find("jamscale-theory 0.") == 0u, version.out);
}

BOOST_AUTO_TEST_CASE(exponents_json_has_every_interface_key_with_the_library_value) {
  const Result r = run("exponents --theta-e 0.44 --format json");
  BOOST_REQUIRE(r.exit_code == 0);
  const auto j = nlohmann::json::parse(r.out);
  for (const char* key : kInterfaceKeys) BOOST_TEST(j.contains(key), key);
  BOOST_TEST(j["theta_e"].get<double>() == 0.44);
  for (const auto& e : th::exponent_registry()) {
    BOOST_TEST(j[std::string(e.key)].get<double>() == e.value(0.44), e.key);
  }
  BOOST_TEST(run("exponents --theta-e replica --format json").exit_code == 0);
  BOOST_TEST(run("exponents --format tsv").out.find("gamma_mu\t0.352459") != std::string::npos);
}

BOOST_AUTO_TEST_CASE(infer_json_round_trips_through_the_formula) {
  const double value = th::gamma_z(0.3);
  std::ostringstream args;
  args.precision(17);
  args << "infer --exponent gamma_z --value " << value << " --error 0.01 --format json";
  const Result r = run(args.str());
  BOOST_REQUIRE(r.exit_code == 0);
  const auto j = nlohmann::json::parse(r.out);
  BOOST_TEST(std::abs(j["theta_e"].get<double>() - 0.3) < 1e-12);
  BOOST_TEST(j["theta_e_error"].get<double>() ==
                 th::infer_theta_e("gamma_z", value, 0.01).theta_e_error,
             boost::test_tools::tolerance(1e-12));
}

BOOST_AUTO_TEST_CASE(predict_evaluates_the_power_law) {
  const Result r = run("predict --relation lever_vs_J --value 1e-4 --prefactor 2 --format json");
  BOOST_REQUIRE(r.exit_code == 0);
  const auto j = nlohmann::json::parse(r.out);
  BOOST_TEST(j["points"][0]["prediction"].get<double>() == 200.0,
             boost::test_tools::tolerance(1e-12));  // 2 · (1e-4)^(−1/2)
}

BOOST_AUTO_TEST_CASE(crossover_tsv_is_a_table_gnuplot_reads) {
  const Result r = run("crossover --delta-phi 0.02 --points 11 --format tsv");
  BOOST_REQUIRE(r.exit_code == 0);
  std::istringstream in(r.out);
  std::string line;
  int data = 0, header = 0;
  while (std::getline(in, line)) {
    if (line.starts_with("#")) continue;
    if (line.starts_with("strain_rate\t")) {
      ++header;
      continue;
    }
    ++data;
    BOOST_TEST(std::count(line.begin(), line.end(), '\t') == 8);
  }
  BOOST_TEST(header == 1);
  BOOST_TEST(data == 11);
}

BOOST_AUTO_TEST_CASE(theta_e_measured_is_read_from_the_report_in_the_current_directory) {
  write_report("build/report/verification.json", kMeasuredThetaE);
  const Result j = run("exponents --theta-e measured --format json");
  BOOST_REQUIRE(j.exit_code == 0);
  const auto out = nlohmann::json::parse(j.out);
  BOOST_TEST(out["theta_e"].get<double>() == 0.41);
  BOOST_TEST(out["gamma_mu"].get<double>() == th::gamma_mu(0.41));
  BOOST_TEST(out["theta_ell"].get<double>() == th::theta_ell_from_theta_e(0.41));
  BOOST_TEST(out["theta_e_source"]["report"] == "build/report/verification.json");
  BOOST_TEST(out["theta_e_source"]["row"] == "packings.theta_e@response-N256");
  BOOST_TEST(out["theta_e_source"]["error"].get<double>() == 0.05);
  const Result text = run("exponents --theta-e measured");
  BOOST_REQUIRE(text.exit_code == 0);
  BOOST_TEST(text.out.find("θe = 0.41 ± 0.05 measured: packings.theta_e@response-N256, "
                           "build/report/verification.json\n") == 0u,
             text.out);
  // A number or a name gives no source.
  BOOST_TEST(!nlohmann::json::parse(run("exponents --format json").out).contains("theta_e_source"));
  // --report names another file; predict and crossover take it too.
  write_report("other/v.json", {{"value", 0.3}, {"error", 0.02}, {"row", "packings.theta_e"}});
  const Result p =
      run("predict --relation gamma_z --value 0.01 --theta-e measured --report other/v.json "
          "--format json");
  BOOST_REQUIRE(p.exit_code == 0);
  const auto pj = nlohmann::json::parse(p.out);
  BOOST_TEST(pj["exponent"].get<double>() == th::gamma_z(0.3));
  BOOST_TEST(pj["theta_e_source"]["report"] == "other/v.json");
  const Result tsv =
      run("crossover --lever 10 --points 3 --theta-e measured --report other/v.json --format tsv");
  BOOST_REQUIRE(tsv.exit_code == 0);
  BOOST_TEST(tsv.out.find("# θe = 0.3 ± 0.02 measured: packings.theta_e, other/v.json\n") !=
                 std::string::npos,
             tsv.out);
}

BOOST_AUTO_TEST_CASE(
    theta_e_measured_without_a_measurement_exits_2_naming_the_file_and_what_is_missing) {
  write_report("absent/v.json", nlohmann::json(nlohmann::json::value_t::discarded));
  write_report("null/v.json", nullptr, "no packings.theta_e row with a finite measurement");
  write_report("novalue/v.json",
               {{"value", nullptr}, {"error", 0.05}, {"row", "packings.theta_e"}});
  write_report("noerror/v.json", {{"value", 0.41}, {"row", "packings.theta_e"}});
  write_report("outside/v.json", {{"value", -1.5}, {"error", 0.05}, {"row", "packings.theta_e"}});
  fs::create_directories(run_dir() / "broken");
  std::ofstream(run_dir() / "broken/v.json") << "{ not json";
  const UsageCase cases[] = {
      {"exponents --theta-e measured --report no/such.json", "no/such.json cannot be read"},
      {"exponents --theta-e measured --report broken/v.json", "broken/v.json is not JSON"},
      {"exponents --theta-e measured --report absent/v.json",
       "absent/v.json has no measured_theta_e"},
      {"exponents --theta-e measured --report null/v.json",
       "null/v.json has measured_theta_e = null: no packings.theta_e row"},
      {"exponents --theta-e measured --report novalue/v.json", "measured_theta_e.value is missing"},
      {"exponents --theta-e measured --report noerror/v.json", "measured_theta_e.error is missing"},
      {"exponents --theta-e measured --report outside/v.json", "<= -1"},
      {"exponents --theta-e 0.44 --report null/v.json",
       "--report: read only with --theta-e measured"},
  };
  expect_usage_errors(cases);
}

BOOST_AUTO_TEST_CASE(infer_inverts_theta_ell_by_the_marginal_stability_relation) {
  const Result r = run("infer --exponent theta_ell --value 0.2 --error 0.01 --format json");
  BOOST_REQUIRE(r.exit_code == 0);
  const auto j = nlohmann::json::parse(r.out);
  // θe = 2θ_ℓ/(1 − θ_ℓ) = 0.4/0.8; the inversion of a Möbius map is exact to round-off.
  BOOST_TEST(j["theta_e"].get<double>() == 0.5, boost::test_tools::tolerance(1e-12));
}

BOOST_AUTO_TEST_CASE(table1_lists_the_eleven_rows) {
  const Result r = run("table1 --format json");
  BOOST_REQUIRE(r.exit_code == 0);
  BOOST_TEST(nlohmann::json::parse(r.out)["rows"].size() == 11u);
  BOOST_TEST(run("table1").exit_code == 0);
  BOOST_TEST(run("paper-checks").exit_code == 0);
}

BOOST_AUTO_TEST_SUITE_END()
