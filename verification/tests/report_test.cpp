// jamscale-verify end to end: the report files, their fields, the figures, the exit codes.
#include <sys/wait.h>

#include <boost/test/unit_test.hpp>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <optional>
#include <sstream>
#include <stdexcept>
#include <string>
#include <vector>

#include "jamscale/test_support.hpp"
#include "jamscale/theory/exponents.hpp"
#include "jamscale/theory/paper_values.hpp"
#include "jamscale/verification/figures.hpp"
#include "jamscale/verification/point_curves.hpp"
#include "jamscale/verification/report.hpp"

namespace fs = std::filesystem;
namespace v = jamscale::verification;
using nlohmann::json;

namespace {

using jamscale::testing::slurp;

int run_verify(const std::string& args) {
  return jamscale::testing::shell(std::string(JAMSCALE_VERIFY_EXE) + " " + args + " > /dev/null 2>&1");
}

int data_rows(const fs::path& tsv) {
  std::ifstream in(tsv);
  std::string line;
  int n = 0;
  bool header = false;
  while (std::getline(in, line)) {
    if (line.empty() || line[0] == '#') continue;
    if (!header) {
      header = true;
      continue;
    }
    ++n;
  }
  return n;
}

// A claims file with one claim that cannot run and one measured on a tiny campaign (N = 24, three
// short state points, seconds): exercises campaign, reuse, fit, verdict and figure end to end.
fs::path write_test_claims(const fs::path& dir) {
  fs::create_directories(dir);
  const fs::path p = dir / "claims.toml";
  std::ofstream(p) << R"toml([[campaign]]
id = "tiny"
[campaign.quick]
scene = """
[system]
particles = 24
seed = 2
[model]
engine = "overdamped-soft"
[drive]
control = "pressure"
pressure = 1e-2
viscous_number = {J}
strain = 0.4
transient = 0.1
[measure]
every = 0.01
observables = ["stress", "lever"]
"""
points = [ { id = "a", J = 0.2 }, { id = "b", J = 0.1 }, { id = "c", J = 0.05 } ]

[[claim]]
id = "cannot.run"
relation = "x ∼ y"
paper_ref = "Table 1"
predicts = ["gamma_mu"]
literature = "viscous.gamma_mu"
needs = "an engine that does not exist"

[[claim]]
id = "tiny.lever"
relation = "𝓛 ∼ 𝓙^−1/2"
paper_ref = "Eq. (2)"
predicts = ["lever_vs_J"]
literature = ""
needs = "x"
[claim.rule]
resolution = 1.0
resolution_reason = "machinery only"
[claim.quick]
campaign = "tiny"
points = ["a", "b", "c"]
x = "viscous_number"
y = "lever"
model = "power-law"
measure = "exponent"

[[campaign]]
id = "tinyhard"
[campaign.quick]
scene = """
[system]
particles = 64
seed = 2
[model]
engine = "overdamped-hard"
[drive]
control = "volume"
packing_fraction = {phi}
shear_rate = 1.0
strain = 2.0
transient = 0.05
[measure]
every = 0.01
observables = ["stress", "lever", "lever_rate_exponent"]
"""
points = [ { id = "p1", phi = 0.80 }, { id = "p2", phi = 0.805 } ]

[[claim]]
id = "tiny.lever_rate"
relation = "d𝓛/dγ ∼ −𝓛^3"
paper_ref = "Eq. (20)"
predicts = ["dlever_dgamma_power"]
literature = ""
needs = "x"
[claim.rule]
resolution = 1.0
resolution_reason = "machinery only"
[claim.quick]
campaign = "tinyhard"
points = ["p1", "p2"]
x = "viscous_number"
y = "lever_rate_exponent"
model = "mean"
measure = "exponent"

[[convergence]]
id = "tiny_limit"
description = "machinery only: a soft run against a hard one"
observables = ["mu"]
reference = { campaign = "tinyhard", point = "p1" }
approach = [ { campaign = "tiny", point = "a", p_over_k = 1e-2 } ]
)toml";
  return p;
}

// A claim row as claim_fit writes it: measured against the theory at θe = 0.44 for `key`.
v::ReportRow claim_row(const std::string& id, const std::string& key, std::optional<double> measured,
                       std::optional<double> error, v::Verdict verdict) {
  v::ReportRow r;
  r.id = id;
  r.kind = "claim";
  r.relation = "x ∼ y";
  r.paper_ref = "Table 1";
  r.predicted = {{key, jamscale::theory::find_exponent(key)->value(0.44)}};
  r.measured = measured;
  r.error = error;
  r.verdict = verdict;
  if (verdict != v::Verdict::kNotRun) r.extra["compared_with"] = {{"key", key}};
  return r;
}

// Claims of several kinds around the θe rows, which `theta_e_rows` puts first (report order).
v::Report report_with_theta_e_rows(std::vector<v::ReportRow> theta_e_rows) {
  v::Report report;
  report.theta_e = 0.44;
  report.rows = std::move(theta_e_rows);
  report.rows.push_back(claim_row("inertial.alpha_N", "alpha_N", 1.02, 0.18, v::Verdict::kUnresolved));
  report.rows.push_back(claim_row("viscous.lever_vs_J", "lever_vs_J", -0.49, 0.02, v::Verdict::kConsistent));
  report.rows.push_back(claim_row("viscous.gamma_mu", "gamma_mu", std::nullopt, std::nullopt, v::Verdict::kNotRun));
  v::ReportRow check = claim_row("viscous.power_balance", "gamma_mu", 1.0, 1e-3, v::Verdict::kPass);
  check.kind = "check";
  report.rows.push_back(check);
  return report;
}

const json& row_of(const json& report, const std::string& id) {
  for (const auto& r : report["claims"]) {
    if (r["id"] == id) return r;
  }
  throw std::runtime_error("no row " + id);
}

struct ReportDir {
  fs::path dir = fs::temp_directory_path() / ("jamscale_report_test_" + std::to_string(::getpid()));
  ReportDir() { fs::remove_all(dir); }
  ~ReportDir() { fs::remove_all(dir); }
};

}  // namespace

BOOST_AUTO_TEST_SUITE(report)

BOOST_AUTO_TEST_CASE(quick_tier_writes_the_report_with_every_interface_field) {
  ReportDir d;
  const fs::path claims = write_test_claims(d.dir / "in");
  // The test's own (absent) envelopes file: the repository's records the real claims.
  const std::string common = " --claims " + claims.string() + " --runs " + (d.dir / "runs").string() +
                             " --envelopes " + (d.dir / "envelopes.toml").string();
  BOOST_REQUIRE(run_verify("--tier quick --out " + d.dir.string() + common) == 0);
  const json j = json::parse(slurp(d.dir / "verification.json"));
  BOOST_TEST(j["tier"] == "quick");
  BOOST_TEST(j["generated_by"]["version"].is_string());
  BOOST_TEST(j["generated_by"]["git_commit"].is_string());
  int paper = 0;
  for (const auto& c : j["claims"]) {
    for (const char* field : {"id", "relation", "paper_ref", "predicted", "measured", "error",
                              "literature", "runtime_s", "kind", "verdict", "verdict_rule", "scenes",
                              "fit_window"}) {
      BOOST_TEST(c.contains(field), c["id"] << " lacks " << field);
    }
    const std::string verdict = c["verdict"];
    const std::string kind = c["kind"];
    BOOST_TEST((kind == "claim" || kind == "check"));
    if (kind == "claim") {
      BOOST_TEST((verdict == "consistent" || verdict == "tension" || verdict == "inconsistent" ||
                  verdict == "unresolved" || verdict == "undetermined" || verdict == "not-run"));
    } else {
      BOOST_TEST((verdict == "pass" || verdict == "fail"));
    }
    // A comparison's verdict comes with the rule that made it.
    if (verdict != "not-run") BOOST_TEST(c["verdict_rule"].is_object(), c["id"]);
    if (c["id"] == "cannot.run") {
      BOOST_TEST(verdict == "not-run");
      BOOST_TEST(c["reason"].get<std::string>().find("needs an engine that does not exist") != std::string::npos);
      BOOST_TEST(c["measured"].is_null());
    } else if (c["id"] == "tiny.lever") {
      BOOST_TEST(verdict != "not-run");
      BOOST_TEST(c["measured"].is_number());
      BOOST_TEST(c["error"].get<double>() > 0.0);
      BOOST_TEST(c["scenes"].size() == 3u);
      BOOST_TEST(c["runtime_s"].get<double>() > 0.0);
      BOOST_TEST(c["fit_window"]["points"] == 3);
    } else if (c["id"] == "tiny.lever_rate") {
      // A mean of the per-run slopes of −d𝓛/dγ against 𝓛 (hard engine, constant volume).
      BOOST_TEST(c["measured"].is_number(), c["reason"]);
      BOOST_TEST(c["points_used"] == 2);
    } else {
      ++paper;
      const auto* n = jamscale::theory::find_paper_number(c["id"].get<std::string>().substr(6));
      BOOST_REQUIRE(n);
      BOOST_TEST((verdict == "fail") == n->agrees_at.empty(), c["id"]);
    }
  }
  BOOST_TEST(paper == static_cast<int>(jamscale::theory::paper_numbers().size()));
  const std::string md = slurp(d.dir / "verification.md");
  BOOST_TEST(md.find("not-run") != std::string::npos);
  BOOST_TEST(md.find("](figures/theory_exponents.png)") != std::string::npos);
  BOOST_TEST(md.find("](figures/claim_tiny.lever.png)") != std::string::npos);
  BOOST_TEST(slurp(d.dir / "figures/claim_tiny.lever.png").substr(1, 3) == "PNG");
  // The claim's figure plots the three state points of its data file.
  BOOST_TEST(data_rows(d.dir / "figures/data/claim_tiny.lever.tsv") == 3);
  // The same report as one HTML file, beside it, with the claim's figure inside.
  const std::string html = slurp(d.dir / "verification.html");
  BOOST_TEST(html.find("data-id=\"tiny.lever\"") != std::string::npos);
  BOOST_TEST(html.find("data-id=\"cannot.run\"") != std::string::npos);
  BOOST_TEST(html.find("<details id=\"fig-tiny.lever\"") != std::string::npos);
  BOOST_TEST(html.find("src=\"data:image/png;base64,iVBORw0KGgo") != std::string::npos);
  // The convergence table and its error-against-run-time figure, from the two runs' summaries.
  BOOST_TEST(md.find("### tiny_limit") != std::string::npos);
  BOOST_TEST(j["convergence"].size() == 1u);
  BOOST_TEST(slurp(d.dir / "figures/convergence_tiny_limit.png").substr(1, 3) == "PNG");
  {
    // The figure's data: one row per run (hard, then soft), no header line.
    std::ifstream in(d.dir / "figures/data/convergence_tiny_limit.tsv");
    int rows = 0;
    for (std::string line; std::getline(in, line);) rows += !line.empty() && line[0] != '#';
    BOOST_TEST(rows == 2);
  }
  // The lever-rate claim (a mean of per-run slopes) draws the binned rates of its runs.
  BOOST_TEST(slurp(d.dir / "figures/claim_tiny.lever_rate.png").substr(1, 3) == "PNG");
  BOOST_TEST(data_rows(d.dir / "figures/data/claim_tiny.lever_rate.tsv") >= 3);
  // A second call reuses the finished runs.
  BOOST_REQUIRE(run_verify("--tier quick --only tiny.lever --out " + d.dir.string() + common) == 0);
  const json again = json::parse(slurp(d.dir / "claim-tiny.lever.json"));
  for (const auto& p : again["claims"][0]["points"]) BOOST_TEST(p["reused"].get<bool>());
}

BOOST_AUTO_TEST_CASE(figures_are_redrawn_from_a_report_and_refused_without_one) {
  ReportDir d;
  // Nothing to draw from: refused (exit 2), nothing written.
  BOOST_TEST(run_verify("--figures-only --out " + d.dir.string()) == 2);
  BOOST_TEST(!fs::exists(d.dir / "figures"));
  // From a report (here one without claim rows): the theory's figures, and the paper's listed.
  fs::create_directories(d.dir);
  std::ofstream(d.dir / "verification.json") << json{{"tier", "quick"}, {"theta_e", 0.44}, {"claims", json::array()}}.dump();
  BOOST_REQUIRE(run_verify("--figures-only --out " + d.dir.string()) == 0);
  BOOST_TEST(slurp(d.dir / "figures/paper/index.tsv").find("fig5a_mu_vs_J\tno\t") != std::string::npos);
  for (const char* name : {"theory_exponents", "crossover"}) {
    const std::string png = slurp(d.dir / "figures" / (std::string(name) + ".png"));
    BOOST_TEST(png.size() > 10000u, name << ".png has " << png.size() << " bytes");
    BOOST_TEST(png.substr(1, 3) == "PNG", name);
  }
  BOOST_TEST(data_rows(d.dir / "figures/data/exponents_vs_theta_e.tsv") == 201);
  BOOST_TEST(data_rows(d.dir / "figures/data/paper_printed.tsv") > 5);
  // No temporary file is left behind.
  for (const auto& e : fs::recursive_directory_iterator(d.dir)) {
    BOOST_TEST(e.path().filename().string().find(".tmp") == std::string::npos, e.path());
  }
}

BOOST_AUTO_TEST_CASE(a_measurement_that_leaves_its_recorded_envelope_fails_its_claim) {
  ReportDir d;
  const fs::path claims = write_test_claims(d.dir / "in");
  const fs::path env = d.dir / "envelopes.toml";
  const std::string common = " --claims " + claims.string() + " --runs " + (d.dir / "runs").string() +
                             " --envelopes " + env.string();
  BOOST_REQUIRE(run_verify("--tier quick --only tiny.lever --out " + d.dir.string() + common) == 0);
  // Recorded from the run itself: the same runs stay inside it.
  BOOST_REQUIRE(run_verify("--update-envelopes --from " + d.dir.string() + common) == 0);
  BOOST_TEST(slurp(env).find("id = \"tiny.lever\"") != std::string::npos);
  BOOST_TEST(run_verify("--tier quick --only tiny.lever --out " + d.dir.string() + common) == 0);
  // The same file with the recorded exponent moved far away: the claim now fails.
  std::string text = slurp(env);
  const auto at = text.find("measured = ");
  BOOST_REQUIRE(at != std::string::npos);
  text.replace(at, text.find('\n', at) - at, "measured = 25.0");
  std::ofstream(env) << text;
  BOOST_TEST(run_verify("--tier quick --only tiny.lever --out " + d.dir.string() + common) == 1);
}

BOOST_AUTO_TEST_CASE(the_correlation_collapse_scales_each_lag_by_its_lever_squared) {
  // Two state points with C = exp(−lag 𝓛²) and 𝓛 = 2 and 4: in the figure's data the third
  // column is lag·𝓛², so both series reach C = e⁻¹ at lag·𝓛² = 1, and the caption gives the
  // spread of ε_v 𝓛² (0.9 and 1.1 here, from the summaries).
  ReportDir d;
  v::ReportRow row;
  row.id = "tiny.eps_v";
  row.relation = "ε_v ∼ 𝓛^x";
  row.extra = {{"x", "lever"}, {"y", "velocity_decorrelation_strain"}};
  const double levers[] = {2.0, 4.0}, eps_l2[] = {0.9, 1.1};
  for (int k = 0; k < 2; ++k) {
    const fs::path run = d.dir / "runs" / ("P" + std::to_string(k));
    fs::create_directories(run);
    std::ofstream c(run / "velocity_correlation.tsv");
    c.precision(17);
    c << "# C\nlag_strain\tC\n";
    for (int i = 0; i <= 20; ++i) {
      const double lag = 0.1 * i / (levers[k] * levers[k]);
      c << lag << '\t' << std::exp(-lag * levers[k] * levers[k]) << '\n';
    }
    c.close();
    const json summary = {{"observables",
                           {{"lever", {{"mean", levers[k]}, {"error", 0.1}}},
                            {"velocity_decorrelation_strain", {{"mean", eps_l2[k] / (levers[k] * levers[k])}}}}},
                          {"scene", {{"measure", {{"decorrelation_fraction", std::exp(-1.0)}}}}}};
    row.extra["curves"].push_back(v::velocity_correlation_curve(run, "P" + std::to_string(k), summary));
  }
  const auto fig = v::draw_correlation_collapse_figure(d.dir, row);
  BOOST_REQUIRE(fig.has_value());
  BOOST_TEST(fig->drawn, fig->message);
  BOOST_TEST(slurp(d.dir / fig->png).substr(1, 3) == "PNG");
  BOOST_TEST(fig->message.find("0.9 … 1.1") != std::string::npos, fig->message);
  std::ifstream in(d.dir / "figures/data/collapse_tiny.eps_v.tsv");
  int rows = 0;
  for (std::string line; std::getline(in, line);) {
    if (line.empty() || line[0] == '#') continue;
    std::istringstream ls(line);
    double lag, c, scaled;
    BOOST_REQUIRE(bool(ls >> lag >> c >> scaled));
    BOOST_TEST(c == std::exp(-scaled), boost::test_tools::tolerance(1e-9));
    ++rows;
  }
  BOOST_TEST(rows == 42);
  // One state point is no collapse.
  row.extra["curves"].erase(0);
  BOOST_TEST(!v::draw_correlation_collapse_figure(d.dir, row).has_value());
}

BOOST_AUTO_TEST_CASE(the_flow_curves_are_drawn_without_a_fitted_critical_point_and_collapsed_with_one) {
  // Two ladders of two rungs (σ = ε̇ and 4ε̇², crossovers at ε̇ = 0.1 and 0.05). Without a fitted φ_c
  // (an undetermined row) the flow curves are drawn and the collapse's columns are "?"; with
  // φ_c = 0.85 the fourth column is (σ/ε̇) δφ^{1/γ_φ}, here with 1/γ_φ = 2.
  ReportDir d;
  v::ReportRow row;
  row.id = "tiny.gamma_edot";
  row.extra = {{"x", "packing_fraction"}};
  const double phis[] = {0.80, 0.82}, crossovers[] = {0.1, 0.05};
  for (int k = 0; k < 2; ++k) {
    json g = {{"packing_fraction", phis[k]},
              {"crossover", {{"rate", crossovers[k]}, {"stress", 2 * crossovers[k]}}},
              {"rungs", json::array()}};
    for (const double rate : {0.01, 1.0}) g["rungs"].push_back({{"rate", rate}, {"stress", rate + 4 * rate * rate}});
    row.extra["crossover"].push_back(g);
  }
  const auto columns = [&](int wanted) {
    std::ifstream in(d.dir / "figures/data/flow_curves_tiny.gamma_edot.tsv");
    std::vector<std::vector<std::string>> rows;
    for (std::string line; std::getline(in, line);) {
      if (line.empty() || line[0] == '#') continue;
      std::istringstream ls(line);
      std::vector<std::string> cells;
      for (std::string c; ls >> c;) cells.push_back(c);
      if (static_cast<int>(cells.size()) == wanted) rows.push_back(cells);
    }
    return rows;
  };
  auto fig = v::draw_flow_curve_collapse_figure(d.dir, row, 2.0);
  BOOST_REQUIRE(fig.has_value());
  BOOST_TEST(fig->drawn, fig->message);
  BOOST_TEST(slurp(d.dir / fig->png).substr(1, 3) == "PNG");
  BOOST_TEST(fig->message.find("not drawn") != std::string::npos, fig->message);
  auto rows = columns(4);
  BOOST_REQUIRE(rows.size() == 4u);
  for (const auto& r : rows) BOOST_TEST((r[2] == "?" && r[3] == "?"));
  BOOST_TEST(columns(2).size() == 2u);  // the two crossovers' marks
  // With φ_c = 0.85: δφ = 0.05 and 0.03; the ladder at φ = 0.80, rate 1: σ/ε̇ = 5, 5 × 0.05².
  row.extra["fit"] = {{"x_c", 0.85}};
  fig = v::draw_flow_curve_collapse_figure(d.dir, row, 2.0);
  BOOST_REQUIRE(fig.has_value());
  BOOST_TEST(fig->drawn, fig->message);
  rows = columns(4);
  BOOST_REQUIRE(rows.size() == 4u);
  // Relative 1e-9: the data file carries 12 significant digits (start_claim_data).
  BOOST_TEST(std::stod(rows[1][2]) == 1.0 / 0.1, boost::test_tools::tolerance(1e-9));
  BOOST_TEST(std::stod(rows[1][3]) == 5.0 * 0.05 * 0.05, boost::test_tools::tolerance(1e-9));
  BOOST_TEST(std::stod(rows[3][3]) == 5.0 * 0.03 * 0.03, boost::test_tools::tolerance(1e-9));
  // A φ_c below a ladder leaves that ladder out of the collapse; one ladder is no figure.
  row.extra["fit"] = {{"x_c", 0.81}};
  BOOST_TEST(!v::draw_flow_curve_collapse_figure(d.dir, row, 2.0).has_value());
}

BOOST_AUTO_TEST_CASE(a_campaign_runs_alone_as_a_sweep_and_collect_names_what_is_missing) {
  ReportDir d;
  const fs::path claims = write_test_claims(d.dir / "in");
  const std::string verify = std::string(JAMSCALE_VERIFY_EXE) + " --claims " + claims.string() + " --runs " +
                             (d.dir / "runs").string() + " --tier quick --campaign tiny";
  const auto first = jamscale::testing::run_captured(verify, d.dir / "cwd");
  BOOST_REQUIRE_MESSAGE(first.exit_code == 0, first.err);
  // The header and one row per point, each completed and made now.
  BOOST_TEST(jamscale::testing::count_lines(first.out) == 4, first.out);
  BOOST_TEST(first.out.find("a\tcompleted\t") != std::string::npos, first.out);
  BOOST_TEST(first.out.find("\tno\t") != std::string::npos);
  BOOST_TEST(first.err.find("points of campaign") == std::string::npos, first.err);  // a log: no progress
  // --collect runs nothing: every point reused; with one folder gone, exit 1 naming it.
  const auto again = jamscale::testing::run_captured(verify + " --collect", d.dir / "cwd");
  BOOST_TEST(again.exit_code == 0, again.err);
  BOOST_TEST(again.out.find("\tno\t") == std::string::npos, again.out);
  fs::remove_all(d.dir / "runs" / "quick" / "tiny" / "b");
  const auto missing = jamscale::testing::run_captured(verify + " --collect", d.dir / "cwd");
  BOOST_TEST(missing.exit_code == 1);
  BOOST_TEST(missing.err.find("b") != std::string::npos, missing.err);
  BOOST_TEST(!fs::exists(d.dir / "runs" / "quick" / "tiny" / "b"));
  // On a terminal (script(1)), the campaign's progress line counts the points it runs (a and b).
  if (jamscale::testing::shell("command -v script > /dev/null") == 0) {
    fs::remove_all(d.dir / "runs" / "quick" / "tiny" / "a");
    const fs::path tty = d.dir / "tty";
    BOOST_REQUIRE(jamscale::testing::shell("script -qec '" + verify + "' " + tty.string() + " > /dev/null") == 0);
    BOOST_TEST(slurp(tty).find("points of campaign tiny (quick) 2 / 2 (100%)") != std::string::npos, slurp(tty));
  }
  // An unknown campaign is bad usage, with the nearest name.
  const auto unknown = jamscale::testing::run_captured(
      std::string(JAMSCALE_VERIFY_EXE) + " --claims " + claims.string() + " --campaign tinyy", d.dir / "cwd");
  BOOST_TEST(unknown.exit_code == 2);
  BOOST_TEST(unknown.err.find("did you mean 'tiny'") != std::string::npos, unknown.err);
}

BOOST_AUTO_TEST_CASE(list_campaigns_names_each_claims_campaigns_at_the_tier) {
  // The verification ctests' campaign fixtures come from these lines
  // (verification/cmake/add_claim_ctests.cmake): a claim without a measurement at the tier has none.
  ReportDir d;
  const fs::path claims = write_test_claims(d.dir / "in");
  const auto quick = jamscale::testing::run_captured(
      std::string(JAMSCALE_VERIFY_EXE) + " --claims " + claims.string() + " --tier quick --list-campaigns", d.dir);
  BOOST_REQUIRE_MESSAGE(quick.exit_code == 0, quick.err);
  BOOST_TEST(quick.out == "cannot.run\t\ntiny.lever\ttiny\ntiny.lever_rate\ttinyhard\n");
  const auto full = jamscale::testing::run_captured(
      std::string(JAMSCALE_VERIFY_EXE) + " --claims " + claims.string() + " --tier full --list-campaigns", d.dir);
  BOOST_REQUIRE_MESSAGE(full.exit_code == 0, full.err);
  BOOST_TEST(full.out == "cannot.run\t\ntiny.lever\t\ntiny.lever_rate\t\n");
}

BOOST_AUTO_TEST_CASE(exit_codes_say_what_happened) {
  ReportDir d;
  const std::string claims = " --claims " + write_test_claims(d.dir / "in").string();
  BOOST_TEST(run_verify("--only cannot.run --out " + d.dir.string() + claims) == 77);  // not-run
  BOOST_TEST(run_verify("--only viscous.gama_mu --out " + d.dir.string()) == 2);
  BOOST_TEST(run_verify("--tier medium --out " + d.dir.string()) == 2);
  BOOST_TEST(run_verify("--theta-e -3 --out " + d.dir.string()) == 2);
  BOOST_TEST(run_verify("--claims /no/such/file.toml --out " + d.dir.string()) == 2);
  BOOST_TEST(run_verify("--version") == 0);
  // A claim whose evaluation breaks (here: an observable no run records) exits 1, and the report
  // says why.
  std::string broken = slurp(write_test_claims(d.dir / "in2"));
  const std::string good_y = "y = \"lever\"";
  broken.replace(broken.find(good_y), good_y.size(), "y = \"lebber\"");
  std::ofstream(d.dir / "in2/claims.toml") << broken;
  BOOST_TEST(run_verify("--only tiny.lever --out " + d.dir.string() + " --claims " +
                        (d.dir / "in2/claims.toml").string() + " --runs " +
                        (d.dir / "runs").string() + " --envelopes " + (d.dir / "none.toml").string()) == 1);
  const json j = json::parse(slurp(d.dir / "claim-tiny.lever.json"));
  BOOST_TEST(j["claims"][0]["reason"].get<std::string>().find("no observable 'lebber'") !=
             std::string::npos);
}

BOOST_AUTO_TEST_CASE(predictions_from_our_theta_e_use_the_first_usable_theta_e_row) {
  // The undetermined row comes first in report order and carries numbers: its verdict alone
  // excludes it. The second θe row is measured (0.40 ± 0.05) and is ours; the third is not used.
  const v::Report report = report_with_theta_e_rows(
      {claim_row("packings.theta_e@response-N128", "theta_e", 0.9, 0.1, v::Verdict::kUndetermined),
       claim_row("packings.theta_e@response-N256", "theta_e", 0.40, 0.05, v::Verdict::kConsistent),
       claim_row("packings.theta_e@buckler-N256", "theta_e", 0.50, 0.04, v::Verdict::kTension)});
  const json j = v::to_json(report);
  const json& m = j["measured_theta_e"];
  BOOST_REQUIRE(m.is_object());
  BOOST_TEST(m["value"].get<double>() == 0.40);
  BOOST_TEST(m["error"].get<double>() == 0.05);
  BOOST_TEST(m["row"] == "packings.theta_e@response-N256");
  BOOST_TEST(m["note"].get<std::string>().find("packings.theta_e@response-N128: undetermined") !=
             std::string::npos, m["note"]);
  // α_N = 1/2 + 1/(1+θe) (Eq. (4bis)): at θe = 0.40, 1/2 + 1/1.4 = 1.2142857...; dα_N/dθe =
  // −1/(1+θe)² = −1/1.96, so σ = 0.05/1.96 = 0.0255102...
  const json& alpha = row_of(j, "inertial.alpha_N")["predicted_from_measured_theta_e"];
  BOOST_REQUIRE(alpha.is_object());
  BOOST_TEST(alpha["key"] == "alpha_N");
  // Two Möbius evaluations against the hand arithmetic: round-off only.
  constexpr double kRoundOff = 1e-13;
  BOOST_TEST(alpha["value"].get<double>() == 0.5 + 1.0 / 1.4, boost::test_tools::tolerance(kRoundOff));
  BOOST_TEST(alpha["error"].get<double>() == 0.05 / 1.96, boost::test_tools::tolerance(kRoundOff));
  // A not-run row predicts too (its one predicted key): γ_μ = (3+θe)/(8+4θe) = 3.4/9.6, dγ_μ/dθe =
  // −4/(8+4θe)² = −4/9.6².
  const json& gamma = row_of(j, "viscous.gamma_mu")["predicted_from_measured_theta_e"];
  BOOST_REQUIRE(gamma.is_object());
  BOOST_TEST(gamma["value"].get<double>() == 3.4 / 9.6, boost::test_tools::tolerance(kRoundOff));
  BOOST_TEST(gamma["error"].get<double>() == 0.05 * 4.0 / (9.6 * 9.6),
             boost::test_tools::tolerance(kRoundOff));
  // The other θe row is compared with ours; the row ours came from is marked as such.
  const json& buckler = row_of(j, "packings.theta_e@buckler-N256")["predicted_from_measured_theta_e"];
  BOOST_TEST(buckler["value"].get<double>() == 0.40);
  BOOST_TEST(buckler["error"].get<double>() == 0.05);
  BOOST_TEST(row_of(j, "packings.theta_e@response-N256")["predicted_from_measured_theta_e"]
                 ["is_the_measurement"]
                     .get<bool>());
  // θe-independent exponents and checks have nothing to recompute.
  BOOST_TEST(!row_of(j, "viscous.lever_vs_J").contains("predicted_from_measured_theta_e"));
  BOOST_TEST(!row_of(j, "viscous.power_balance").contains("predicted_from_measured_theta_e"));
  // The markdown column, beside the prediction at the tier's θe (α_N(0.44) = 1.194).
  const std::string md = v::to_markdown(report);
  BOOST_TEST(md.find("| predicted | prediction from our θe | measured |") != std::string::npos, md);
  BOOST_TEST(md.find("| inertial.alpha_N | claim | x ∼ y | Table 1 | alpha_N = 1.194 | 1.214 ± 0.026 | 1.02 |") !=
             std::string::npos, md);
  BOOST_TEST(md.find("| viscous.lever_vs_J | claim | x ∼ y | Table 1 | lever_vs_J = -0.5 | — |") !=
             std::string::npos, md);
  BOOST_TEST(md.find("Our θe, measured in the packings: 0.4 ± 0.05 (packings.theta_e@response-N256)") !=
             std::string::npos, md);
  BOOST_TEST(v::to_text(report).find("our θe: 0.4 ± 0.05 (packings.theta_e@response-N256)") !=
             std::string::npos);
}

BOOST_AUTO_TEST_CASE(without_a_theta_e_row_our_theta_e_is_null_with_the_reason) {
  const v::Report report = report_with_theta_e_rows({});
  const json j = v::to_json(report);
  BOOST_TEST(j["measured_theta_e"].is_null());
  BOOST_TEST(j["measured_theta_e_reason"] == "the report has no packings.theta_e row");
  const json& alpha = row_of(j, "inertial.alpha_N");
  BOOST_REQUIRE(alpha.contains("predicted_from_measured_theta_e"));
  BOOST_TEST(alpha["predicted_from_measured_theta_e"].is_null());
  const std::string md = v::to_markdown(report);
  BOOST_TEST(md.find("| inertial.alpha_N | claim | x ∼ y | Table 1 | alpha_N = 1.194 | — | 1.02 |") !=
             std::string::npos, md);
  BOOST_TEST(md.find("No measured θe (the report has no packings.theta_e row)") != std::string::npos, md);
}

BOOST_AUTO_TEST_CASE(an_undetermined_or_unmeasured_theta_e_row_is_passed_over) {
  // The unlabelled id counts as a θe row too; a not-run row and a zero error are passed over;
  // packings.theta_ell is not θe.
  const v::Report report = report_with_theta_e_rows(
      {claim_row("packings.theta_e", "theta_e", std::nullopt, std::nullopt, v::Verdict::kUndetermined),
       claim_row("packings.theta_e@buckler-N256", "theta_e", 0.4, 0.0, v::Verdict::kConsistent),
       claim_row("packings.theta_ell", "theta_ell", 0.17, 0.01, v::Verdict::kConsistent)});
  const json j = v::to_json(report);
  BOOST_TEST(j["measured_theta_e"].is_null());
  const std::string reason = j["measured_theta_e_reason"];
  BOOST_TEST(reason.find("packings.theta_e: undetermined") != std::string::npos, reason);
  BOOST_TEST(reason.find("packings.theta_e@buckler-N256: error 0 is not > 0") != std::string::npos, reason);
  BOOST_TEST(reason.find("theta_ell") == std::string::npos, reason);
  BOOST_TEST(row_of(j, "inertial.alpha_N")["predicted_from_measured_theta_e"].is_null());
  BOOST_TEST(v::is_theta_e_row("packings.theta_e@response-N256"));
  BOOST_TEST(!v::is_theta_e_row("packings.theta_ell"));
  BOOST_TEST(!v::is_theta_e_row("packings.theta_e_other"));
}

BOOST_AUTO_TEST_SUITE_END()
