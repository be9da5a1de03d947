// The paper's figures (paper_figures.hpp) from a synthetic report: every figure's data file holds
// the report's own numbers (recomputed here from the JSON rows, independently of the drawing
// code), each drawn figure has its PNG, SVG and script, the script redraws it, and a figure
// without its rows is listed as not drawn with the reason.
#include <boost/test/unit_test.hpp>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>
#include <string>
#include <vector>

#include "jamscale/test_support.hpp"
#include "jamscale/theory/exponents.hpp"
#include "jamscale/verification/paper_figures.hpp"
#include "jamscale/verification/point_curves.hpp"

namespace fs = std::filesystem;
namespace v = jamscale::verification;
using jamscale::testing::slurp;
using nlohmann::json;

namespace {

struct TempDir {
  fs::path dir =
      fs::temp_directory_path() / ("jamscale_paper_figures_test_" + std::to_string(::getpid()));
  TempDir() { fs::remove_all(dir); }
  ~TempDir() { fs::remove_all(dir); }
};

// The numeric rows of each data block of a figure's TSV (blocks end at two blank lines).
std::vector<std::vector<std::vector<double>>> blocks_of(const fs::path& tsv) {
  std::ifstream in(tsv);
  BOOST_REQUIRE_MESSAGE(in, "no data file " << tsv);
  std::vector<std::vector<std::vector<double>>> blocks(1);
  int blank = 0;
  for (std::string line; std::getline(in, line);) {
    if (line.empty()) {
      if (++blank == 2 && !blocks.back().empty()) blocks.emplace_back();
      continue;
    }
    blank = 0;
    if (line[0] == '#') continue;
    std::istringstream ls(line);
    std::vector<double> row;
    for (std::string cell; std::getline(ls, cell, '\t');) {
      try {
        row.push_back(std::stod(cell));
      } catch (const std::exception&) {
        break;  // a label column
      }
    }
    blocks.back().push_back(row);
  }
  if (blocks.back().empty()) blocks.pop_back();
  return blocks;
}

// A measured row as claim_fit writes it (verification.json form), with points (x, y).
json scaling_row(const std::string& id, const std::string& x, const std::string& y,
                 const std::string& model, const std::string& measure, double compared,
                 const std::vector<std::pair<double, double>>& xy, json fit) {
  json points = json::array();
  for (const auto& [px, py] : xy) {
    points.push_back({{"id", "P" + std::to_string(points.size())},
                      {x, px},
                      {x + "_error", 0.01 * px},
                      {y, py},
                      {y + "_error", 0.05 * py}});
  }
  return {{"id", id},
          {"kind", "claim"},
          {"verdict", "unresolved"},
          {"measured", 0.3},
          {"error", 0.05},
          {"x", x},
          {"y", y},
          {"model", model},
          {"measure", measure},
          {"points", points},
          {"fit", fit},
          {"compared_with", {{"key", "k"}, {"value", compared}}},
          {"fit_window", {{"x", x}, {"x_first", xy.front().first}, {"x_last", xy.back().first}}},
          {"literature",
           json::array({{{"key", "k"}, {"value", compared + 0.1}, {"source", "Someone09"}}})}};
}

json synthetic_report(const fs::path& runs) {
  json claims = json::array();
  // Fig. 5a: 𝓙 = A (μ − μ_c)^b with μ_c = 0.1, b = 1/0.35 (critical fit, inverse exponent).
  std::vector<std::pair<double, double>> mu_j;
  for (double j : {1e-3, 3e-3, 1e-2, 3e-2}) mu_j.push_back({0.1 + 0.5 * std::pow(j, 0.35), j});
  claims.push_back(scaling_row("viscous.gamma_mu", "mu", "viscous_number", "critical-free",
                               "inverse-exponent", 0.35, mu_j,
                               {{"status", "converged"},
                                {"x_c", 0.1},
                                {"amplitude", std::pow(2.0, 1 / 0.35)},
                                {"exponent", 1 / 0.35}}));
  // Its hard variant without a critical value: left out of the figure, with the reason.
  claims.push_back(scaling_row("viscous.gamma_mu@hard", "mu", "viscous_number", "critical-free",
                               "inverse-exponent", 0.35, mu_j,
                               {{"status", "not-converged"}, {"x_c", nullptr}}));
  // Fig. 6a: 𝓛 = 𝓙^−1/2, and an @exact row of another y that must not enter it.
  std::vector<std::pair<double, double>> jl;
  for (double j : {1e-3, 1e-2, 1e-1}) jl.push_back({j, std::pow(j, -0.5)});
  claims.push_back(scaling_row(
      "viscous.lever_vs_J", "viscous_number", "lever", "power-law", "exponent", -0.5, jl,
      {{"status", "converged"}, {"x_c", nullptr}, {"amplitude", 1.0}, {"exponent", -0.5}}));
  claims.push_back(scaling_row("viscous.lever_vs_J@exact", "viscous_number", "lever^2·mu^-1",
                               "power-law", "exponent", -0.5, jl,
                               {{"status", "converged"}, {"x_c", nullptr}}));
  // Fig. 6b, c, d: curves as point_curves writes them, from two run folders.
  json lever_rate = {{"id", "general.dlever_dgamma"},
                     {"kind", "claim"},
                     {"verdict", "unresolved"},
                     {"measured", 3.1},
                     {"error", 0.1},
                     {"x", "viscous_number"},
                     {"y", "lever_rate_exponent"},
                     {"compared_with", {{"key", "dlever_dgamma_power"}, {"value", 3.0}}}};
  json eps_v = {{"id", "general.eps_v@hard"},
                {"kind", "claim"},
                {"verdict", "unresolved"},
                {"x", "lever"},
                {"y", "velocity_decorrelation_strain"}};
  for (int k = 0; k < 2; ++k) {
    const fs::path run = runs / ("P" + std::to_string(k));
    fs::create_directories(run);
    std::ofstream(run / "lever_rate.tsv") << "# binned\nlever\trate\trate_error\tcount\tfitted\n"
                                          << 3 + k << "\t" << 27 * (1 + k) << "\t1\t40\t1\n"
                                          << 5 + k << "\t" << 125 * (1 + k) << "\t2\t30\t1\n"
                                          << 9 << "\t700\t9\t3\t0\n";  // not fitted: left out
    std::ofstream c(run / "velocity_correlation.tsv");
    c.precision(17);
    c << "# C\nlag_strain\tC\n";
    const double lever = 2.0 * (k + 1);
    for (int i = 0; i <= 10; ++i)
      c << 0.1 * i / (lever * lever) << '\t' << std::exp(-0.1 * i) << '\n';
    c.close();
    const json summary = {{"observables",
                           {{"lever", {{"mean", lever}}},
                            {"velocity_decorrelation_strain", {{"mean", 1 / (lever * lever)}}}}}};
    lever_rate["curves"].push_back(v::lever_rate_curve(run, "P" + std::to_string(k)));
    eps_v["curves"].push_back(v::velocity_correlation_curve(run, "P" + std::to_string(k), summary));
  }
  claims.push_back(lever_rate);
  claims.push_back(eps_v);
  claims.push_back({{"id", "viscous.power_identity"},
                    {"kind", "check"},
                    {"verdict", "pass"},
                    {"measured", 1.0}});
  return {{"tier", "quick"}, {"theta_e", 0.44}, {"claims", claims}, {"other_tier", json::array()}};
}

const json& row(const json& report, const std::string& id) {
  for (const auto& r : report["claims"]) {
    if (r["id"] == id) return r;
  }
  throw std::runtime_error("no row " + id);
}

const v::Figure& figure(const std::vector<v::Figure>& figures, const std::string& name) {
  for (const auto& f : figures) {
    if (f.name == name) return f;
  }
  throw std::runtime_error("no figure " + name);
}

}  // namespace

BOOST_AUTO_TEST_SUITE(paper_figures)

BOOST_AUTO_TEST_CASE(each_figure_holds_the_reports_own_numbers_and_is_drawn_as_png_and_svg) {
  TempDir d;
  const json report = synthetic_report(d.dir / "runs");
  const auto figures = v::draw_paper_figures(report, d.dir / "report");
  const fs::path dir = d.dir / "report" / "figures" / "paper";

  // Fig. 5a: 𝓙 across and δμ = μ − μ_c up, from the row's points and its fitted μ_c.
  const auto f5a = blocks_of(dir / "fig5a_mu_vs_J.tsv");
  BOOST_REQUIRE_EQUAL(f5a.size(), 1u);  // the @hard row has no μ_c: left out
  const json& mu = row(report, "viscous.gamma_mu");
  for (std::size_t i = 0; i < mu["points"].size(); ++i) {
    const json& p = mu["points"][i];
    BOOST_TEST(f5a[0][i][0] == p["viscous_number"].get<double>(),
               boost::test_tools::tolerance(1e-10));
    BOOST_TEST(f5a[0][i][1] == p["mu"].get<double>() - 0.1, boost::test_tools::tolerance(1e-10));
    BOOST_TEST(f5a[0][i][2] == p["viscous_number_error"].get<double>(),
               boost::test_tools::tolerance(1e-10));
    BOOST_TEST(f5a[0][i][3] == p["mu_error"].get<double>(), boost::test_tools::tolerance(1e-10));
  }
  BOOST_TEST(
      figure(figures, "fig5a_mu_vs_J").message.find("viscous.gamma_mu@hard (no critical value") !=
      std::string::npos);
  // Its script carries the theory slope γ_μ = 0.35 in this orientation, and the fit's inverse.
  const std::string gp = slurp(dir / "fig5a_mu_vs_J.gp");
  BOOST_TEST(gp.find(")**(0.35)") != std::string::npos);
  BOOST_TEST(gp.find("theory slope 0.35") != std::string::npos);

  // Fig. 6a: the lever row only (the @exact row has another y).
  const auto f6a = blocks_of(dir / "fig6a_lever_vs_J.tsv");
  BOOST_REQUIRE_EQUAL(f6a.size(), 1u);
  const json& lv = row(report, "viscous.lever_vs_J");
  for (std::size_t i = 0; i < lv["points"].size(); ++i) {
    BOOST_TEST(f6a[0][i][0] == lv["points"][i]["viscous_number"].get<double>(),
               boost::test_tools::tolerance(1e-10));
    BOOST_TEST(f6a[0][i][1] == lv["points"][i]["lever"].get<double>(),
               boost::test_tools::tolerance(1e-10));
  }

  // Fig. 6b: the fitted bins of each point (the unfitted one is not in the curve).
  const auto f6b = blocks_of(dir / "fig6b_dlever_dgamma_vs_lever.tsv");
  BOOST_REQUIRE_EQUAL(f6b.size(), 2u);
  for (int k = 0; k < 2; ++k) {
    BOOST_REQUIRE_EQUAL(f6b[k].size(), 2u);
    BOOST_TEST(f6b[k][0][0] == 3.0 + k);
    BOOST_TEST(f6b[k][1][1] == 125.0 * (1 + k));
  }

  // Fig. 6c, d of the @hard row: lag·𝓛² in the third column, so C = exp(−lag 𝓛² · 0.1/0.1).
  const auto f6d = blocks_of(dir / "fig6d_velocity_correlation_collapse_hard.tsv");
  BOOST_REQUIRE_EQUAL(f6d.size(), 2u);
  for (const auto& b : f6d) {
    BOOST_REQUIRE_EQUAL(b.size(), 10u);  // lag 0 is not on the log axis
    for (const auto& r : b) BOOST_TEST(r[1] == std::exp(-r[2]), boost::test_tools::tolerance(1e-9));
  }
  BOOST_TEST(figure(figures, "fig6c_velocity_correlation_hard").drawn);

  // Table 1: measured − predicted of each measured claim row with a comparison (checks out).
  const auto t1 = blocks_of(dir / "table1_exponents.tsv");
  BOOST_REQUIRE_EQUAL(t1.size(), 2u);
  BOOST_TEST(t1[0].size() == 5u);  // gamma_mu, @hard, lever_vs_J, @exact, dlever_dgamma
  BOOST_TEST(t1[0][0][1] == 0.3 - 0.35, boost::test_tools::tolerance(1e-10));
  BOOST_TEST(t1[1][0][1] == 0.1,
             boost::test_tools::tolerance(1e-10));  // the literature value − prediction
  BOOST_TEST(slurp(dir / "table1_exponents.tsv").find("viscous.power_identity") ==
             std::string::npos);

  // Every drawn figure: PNG, SVG, data and script; no temporary file left.
  int drawn = 0;
  for (const auto& f : figures) {
    if (!f.drawn) continue;
    ++drawn;
    BOOST_TEST(slurp(d.dir / "report" / f.png).substr(1, 3) == "PNG", f.name);
    const std::string svg = slurp(dir / (f.name + ".svg"));
    BOOST_TEST(svg.find("<svg") != std::string::npos, f.name);
    BOOST_TEST(fs::exists(dir / (f.name + ".tsv")));
    BOOST_TEST(fs::exists(dir / (f.name + ".gp")));
  }
  BOOST_TEST(drawn == 6);  // 5a, 6a, 6b, 6c and 6d of the @hard row, table1_exponents
  for (const auto& e : fs::directory_iterator(dir)) {
    BOOST_TEST(e.path().filename().string().find(".tmp") == std::string::npos, e.path());
  }
  // Figures without their rows: listed, not drawn, the claim named.
  const v::Figure& f5b = figure(figures, "fig5b_phi_vs_J");
  BOOST_TEST(!f5b.drawn);
  BOOST_TEST(f5b.message.find("viscous.gamma_phi") != std::string::npos, f5b.message);
  BOOST_TEST(!fs::exists(dir / "fig5b_phi_vs_J.png"));
  // The index lists every figure by name.
  const std::string index = slurp(dir / "index.tsv");
  for (const auto& name : v::paper_figure_names()) {
    BOOST_TEST(index.find("\n" + name) != std::string::npos, name);
  }
}

BOOST_AUTO_TEST_CASE(a_figures_script_redraws_it_where_it_lies) {
  TempDir d;
  v::draw_paper_figures(synthetic_report(d.dir / "runs"), d.dir);
  const fs::path dir = d.dir / "figures" / "paper";
  fs::remove(dir / "fig6a_lever_vs_J.png");
  fs::remove(dir / "fig6a_lever_vs_J.svg");
  BOOST_REQUIRE(jamscale::testing::shell("cd '" + dir.string() +
                                         "' && gnuplot fig6a_lever_vs_J.gp 2>/dev/null") == 0);
  BOOST_TEST(slurp(dir / "fig6a_lever_vs_J.png").substr(1, 3) == "PNG");
  BOOST_TEST(slurp(dir / "fig6a_lever_vs_J.svg").find("<svg") != std::string::npos);
}

BOOST_AUTO_TEST_CASE(the_point_curves_keep_only_the_fitted_bins_and_need_their_files) {
  TempDir d;
  fs::create_directories(d.dir);
  BOOST_TEST(v::lever_rate_curve(d.dir, "P").is_null());
  BOOST_TEST(v::velocity_correlation_curve(d.dir, "P", json::object()).is_null());
  std::ofstream(d.dir / "lever_rate.tsv")
      << "lever\trate\trate_error\tcount\tfitted\n2\t8\t1\t50\t0\n";
  BOOST_TEST(v::lever_rate_curve(d.dir, "P").is_null());  // no bin fitted
}

BOOST_AUTO_TEST_SUITE_END()
