// The results page (docs/results.md) from a report: merging per-claim reports, the missing-claim
// check, and the cells the page prints.
#include <unistd.h>

#include <boost/test/unit_test.hpp>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>

#include "jamscale/verification/results_page.hpp"

namespace fs = std::filesystem;
namespace v = jamscale::verification;
using nlohmann::json;

namespace {

json report_with(const std::string& tier, double theta_e, const std::string& commit, json rows) {
  return {{"tier", tier},
          {"theta_e", theta_e},
          {"generated_by", {{"program", "jamscale-verify"}, {"version", "0.1.0"}, {"git_commit", commit}}},
          {"claims", std::move(rows)}};
}

json claim_row(const std::string& id, const std::string& verdict, json measured, json error) {
  json rule = verdict == "not-run" ? json(nullptr)
                                   : json{{"applied", "pull <= consistent_sigma"}, {"resolution_sigma_needed", 0.0225}};
  return {{"id", id},           {"kind", "claim"}, {"relation", "δz ∼ 𝓙^γz"},
          {"paper_ref", "Table 1"}, {"predicted", {{"gamma_z", 0.295082}}},
          {"measured", measured}, {"error", error},       {"runtime_s", 44.0},
          {"verdict", verdict},   {"verdict_rule", rule}, {"reason", "fit over 6 points"}};
}

struct TempDir {
  fs::path path = fs::temp_directory_path() / ("jamscale-results-page-" + std::to_string(::getpid()));
  TempDir() { fs::create_directories(path); }
  ~TempDir() { fs::remove_all(path); }
};

void write(const fs::path& file, const json& j) {
  fs::create_directories(file.parent_path());
  std::ofstream(file) << j.dump(2);
}

}  // namespace

BOOST_AUTO_TEST_CASE(per_claim_reports_of_the_ctests_merge_into_one_page_source) {
  TempDir dir;
  write(dir.path / "viscous.gamma_z" / "claim-viscous.gamma_z.json",
        report_with("quick", 0.44, "aaaa", json::array({claim_row("viscous.gamma_z", "tension", 0.3, 0.1),
                                                         claim_row("viscous.gamma_z@hard", "consistent", 0.43, 0.08)})));
  write(dir.path / "inertial.alpha_mu" / "claim-inertial.alpha_mu.json",
        report_with("quick", 0.44, "bbbb", json::array({claim_row("inertial.alpha_mu", "not-run", nullptr, nullptr)})));
  const v::ResultsSource src = v::read_results_source(dir.path);
  BOOST_TEST(src.files == 2u);
  BOOST_TEST(src.report["claims"].size() == 3u);
  BOOST_TEST(src.generators.size() == 2u);  // two builds wrote the two files
  // Merged in path order: inertial.alpha_mu first; each row keeps the build that wrote it.
  BOOST_TEST(src.report["claims"][0]["id"] == "inertial.alpha_mu");
  BOOST_TEST(src.report["claims"][0]["generated_by"]["git_commit"] == "bbbb");
  BOOST_TEST(src.report["claims"][2]["generated_by"]["git_commit"] == "aaaa");
}

BOOST_AUTO_TEST_CASE(a_whole_report_is_read_from_its_directory) {
  TempDir dir;
  write(dir.path / "verification.json",
        report_with("full", 0.44, "cccc", json::array({claim_row("viscous.gamma_z", "tension", 0.3, 0.1)})));
  const v::ResultsSource src = v::read_results_source(dir.path);
  BOOST_TEST(src.files == 1u);
  BOOST_TEST(src.report["tier"] == "full");
  BOOST_TEST(src.description.find("verification.json") != std::string::npos);
}

BOOST_AUTO_TEST_CASE(per_claim_reports_of_two_tiers_are_refused) {
  TempDir dir;
  write(dir.path / "a" / "claim-a.json", report_with("quick", 0.44, "x", json::array({claim_row("a", "tension", 1.0, 0.1)})));
  write(dir.path / "b" / "claim-b.json", report_with("full", 0.44, "x", json::array({claim_row("b", "tension", 1.0, 0.1)})));
  BOOST_CHECK_THROW(v::read_results_source(dir.path), v::VerificationError);
}

BOOST_AUTO_TEST_CASE(a_directory_without_a_report_is_refused_by_name) {
  TempDir dir;
  try {
    v::read_results_source(dir.path);
    BOOST_FAIL("no report, yet no error");
  } catch (const v::VerificationError& e) {
    BOOST_TEST(std::string(e.what()).find(dir.path.string()) != std::string::npos);
  }
}

BOOST_AUTO_TEST_CASE(a_claim_counts_as_present_by_its_id_or_its_labelled_rows) {
  const json report = report_with("quick", 0.44, "x",
                                   json::array({claim_row("viscous.gamma_z@hard", "consistent", 0.43, 0.08),
                                                claim_row("general.eps_v", "tension", -2.2, 0.1)}));
  const auto missing = v::missing_claims(report, {"viscous.gamma_z", "general.eps_v", "general.eps_v_vs_J",
                                                  "viscous.gamma"});
  // general.eps_v_vs_J is not a row of general.eps_v; viscous.gamma is no prefix of viscous.gamma_z@hard.
  BOOST_TEST(missing == (std::vector<std::string>{"general.eps_v_vs_J", "viscous.gamma"}),
             boost::test_tools::per_element());
}

BOOST_AUTO_TEST_CASE(the_page_prints_each_row_with_its_measurement_verdict_tier_and_build) {
  v::ResultsSource src;
  src.report = report_with("quick", 0.44, "0123456789abcdef",
                           json::array({claim_row("viscous.gamma_z@hard", "consistent", 0.4312, 0.0812),
                                        claim_row("inertial.alpha_mu", "not-run", nullptr, nullptr)}));
  for (auto& row : src.report["claims"]) row["generated_by"] = src.report["generated_by"];
  src.generators = {"0.1.0 (0123456789abcdef)"};
  src.description = "test";
  const std::string page = v::results_markdown(src, {"2026-01-01 00:00 UTC", "cmd", "writer", "runs made beside two builds"});
  BOOST_TEST(page.find("| viscous.gamma_z@hard | claim | δz ∼ 𝓙^γz | Table 1 | gamma_z = 0.2951 | — | 0.4312 ± 0.081 | "
                       "consistent | pull <= consistent_sigma | ≤ 0.022 | 44 | quick | 0123456789abcdef |") !=
             std::string::npos, page);
  // A not-run row's run time is only the time taken to say so: shown as "—".
  BOOST_TEST(page.find("| inertial.alpha_mu | claim | δz ∼ 𝓙^γz | Table 1 | gamma_z = 0.2951 | — | — | not-run | — | — | — | quick |") !=
             std::string::npos);
  BOOST_TEST(page.find("2026-01-01 00:00 UTC") != std::string::npos);
  BOOST_TEST(page.find("- **Note**: runs made beside two builds") != std::string::npos);
  BOOST_TEST(page.find("quick tier") != std::string::npos);
}

BOOST_AUTO_TEST_CASE(the_page_recomputes_our_theta_e_from_the_merged_per_claim_reports) {
  // The ctests write one file per claim: only the packings.theta_e file has the θe row, so the
  // page finds it among the merged rows and fills the column for the other claims' rows.
  TempDir dir;
  json theta = claim_row("packings.theta_e@response-N256", "consistent", 0.40, 0.05);
  theta["predicted"] = {{"theta_e", 0.44}};
  write(dir.path / "packings.theta_e" / "claim-packings.theta_e.json",
        report_with("quick", 0.44, "aaaa", json::array({theta})));
  write(dir.path / "viscous.gamma_z" / "claim-viscous.gamma_z.json",
        report_with("quick", 0.44, "aaaa", json::array({claim_row("viscous.gamma_z", "tension", 0.3, 0.1)})));
  v::ResultsSource src = v::read_results_source(dir.path);
  const std::string page = v::results_markdown(src, {"2026-01-01 00:00 UTC", "cmd", "writer", ""});
  // γ_z = (1+θe)/(4+2θe): at θe = 0.40, 1.4/4.8 = 0.29167; dγ_z/dθe = 2/(4+2θe)² = 2/23.04, so
  // σ = 0.05 · 2/23.04 = 0.0043.
  BOOST_TEST(page.find("| viscous.gamma_z | claim | δz ∼ 𝓙^γz | Table 1 | gamma_z = 0.2951 | 0.2917 ± 0.0043 | 0.3 ± 0.1 |") !=
             std::string::npos, page);
  BOOST_TEST(page.find("| theta_e = 0.44 | (the measured θe) |") != std::string::npos, page);
  BOOST_TEST(page.find("- **Our θe** (measured in the packings): 0.4 ± 0.05 (packings.theta_e@response-N256)") !=
             std::string::npos, page);
  // Without the θe file: "—" and the reason in the header.
  fs::remove_all(dir.path / "packings.theta_e");
  const std::string without = v::results_markdown(v::read_results_source(dir.path), {"d", "cmd", "writer", ""});
  BOOST_TEST(without.find("| gamma_z = 0.2951 | — | 0.3 ± 0.1 |") != std::string::npos, without);
  BOOST_TEST(without.find("- **Our θe**: none (the report has no packings.theta_e row).") != std::string::npos,
             without);
}

BOOST_AUTO_TEST_CASE(rows_are_put_in_claims_file_order_with_each_claims_rows_together) {
  json report = report_with("quick", 0.44, "x",
                            json::array({claim_row("b.two", "tension", 1.0, 0.1), claim_row("paper.p1", "consistent", 1.0, 0.1),
                                         claim_row("a.one@hard", "tension", 1.0, 0.1), claim_row("b.two@hard", "tension", 1.0, 0.1),
                                         claim_row("a.one", "tension", 1.0, 0.1)}));
  v::order_rows_by_claims(report, {"a.one", "b.two"});
  std::vector<std::string> ids;
  for (const auto& row : report["claims"]) ids.push_back(row["id"]);
  // Within a claim the rows keep the order they came in; rows of no listed claim go last.
  BOOST_TEST(ids == (std::vector<std::string>{"a.one@hard", "a.one", "b.two", "b.two@hard", "paper.p1"}),
             boost::test_tools::per_element());
}

BOOST_AUTO_TEST_CASE(base64_gives_the_rfc_4648_test_vectors) {
  BOOST_TEST(v::base64("") == "");
  BOOST_TEST(v::base64("f") == "Zg==");
  BOOST_TEST(v::base64("fo") == "Zm8=");
  BOOST_TEST(v::base64("foo") == "Zm9v");
  BOOST_TEST(v::base64("foob") == "Zm9vYg==");
  BOOST_TEST(v::base64("fooba") == "Zm9vYmE=");
  BOOST_TEST(v::base64("foobar") == "Zm9vYmFy");
  BOOST_TEST(v::base64(std::string("\xff\x00\x80", 3)) == "/wCA");  // bytes above 127 and zero
}

// The HTML page: every row with its verdict for the filters, text escaped, each claim's figure
// and the paper's figures embedded (the browser test html_report_browser.sh runs its script).
BOOST_AUTO_TEST_CASE(the_html_page_has_every_row_escaped_with_its_verdict_and_embeds_the_figures) {
  TempDir dir;
  json bad = claim_row("viscous.gamma_z@hard", "inconsistent", 0.43, 0.08);
  bad["reason"] = "a <b>reason</b> & more";
  write(dir.path / "viscous.gamma_z" / "claim-viscous.gamma_z.json",
        report_with("quick", 0.44, "aaaa",
                    json::array({claim_row("viscous.gamma_z", "consistent", 0.3, 0.01), bad})));
  const v::ResultsSource src = v::read_results_source(dir.path);
  const v::ResultsPageInfo info{"2026-12-24 07:00 UTC", "cmd", "writer", ""};
  const fs::path figures = dir.path / "figures";
  const std::string without = v::results_html(src, info, figures);
  BOOST_TEST(without.find("none (no figures directory") != std::string::npos);
  BOOST_TEST(without.find("<img") == std::string::npos);

  fs::create_directories(figures / "paper");
  const std::string png("\x89PNG\r\n\x1a\n-not-a-real-image", 26);
  std::ofstream(figures / "claim_viscous.gamma_z.png", std::ios::binary) << png;
  std::ofstream(figures / "paper" / "fig5c_dz_vs_J.svg") << "<svg/>";
  const std::string page = v::results_html(src, info, figures);
  BOOST_TEST(page.rfind("<!DOCTYPE html>", 0) == 0u);
  BOOST_TEST(page.find("<tr data-verdict=\"consistent\" data-id=\"viscous.gamma_z\">") !=
             std::string::npos);
  BOOST_TEST(page.find("<tr data-verdict=\"inconsistent\" data-id=\"viscous.gamma_z@hard\">") !=
             std::string::npos);
  BOOST_TEST(page.find("a &lt;b&gt;reason&lt;/b&gt; &amp; more") != std::string::npos);
  BOOST_TEST(page.find("<b>reason</b>") == std::string::npos);
  // Filters with the counts of the verdicts present, and only those.
  BOOST_TEST(page.find("value=\"consistent\" checked> consistent (1)") != std::string::npos);
  BOOST_TEST(page.find("value=\"inconsistent\" checked> inconsistent (1)") != std::string::npos);
  BOOST_TEST(page.find("value=\"tension\"") == std::string::npos);
  // The claim's figure under its id (the row without a figure file has none), the paper's SVG.
  BOOST_TEST(page.find("<details id=\"fig-viscous.gamma_z\" data-verdict=\"consistent\"") !=
             std::string::npos);
  BOOST_TEST(page.find("id=\"fig-viscous.gamma_z@hard\"") == std::string::npos);
  BOOST_TEST(page.find("src=\"data:image/png;base64," + v::base64(png) + "\"") != std::string::npos);
  BOOST_TEST(page.find("src=\"data:image/svg+xml;base64," + v::base64("<svg/>") + "\"") !=
             std::string::npos);
  BOOST_TEST(page.find("fig5c_dz_vs_J.svg") != std::string::npos);
}
