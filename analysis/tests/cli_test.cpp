// jamscale-analyze as a user runs it: exit codes, one-line errors naming file:line, and results
// that match the library on the same files.
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <boost/test/unit_test.hpp>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>
#include <string>

#include "jamscale/analysis/blocking.hpp"
#include "jamscale/test_support.hpp"
#include "jamscale/analysis/power_law_fit.hpp"
#include "synthetic.hpp"

namespace an = jamscale::analysis;
namespace syn = jamscale::analysis::testing;
namespace fs = std::filesystem;
using nlohmann::json;

namespace {

using Result = jamscale::testing::CommandResult;
using jamscale::testing::slurp;

const fs::path& work_dir() {
  static const fs::path dir = [] {
    fs::path d = fs::temp_directory_path() / ("jamscale_analyze_cli_" + std::to_string(::getpid()));
    fs::create_directories(d);
    return d;
  }();
  return dir;
}

// Runs the binary in the work directory (so file names in messages are short).
Result run(const std::string& args) {
  return jamscale::testing::run_captured(std::string(JAMSCALE_ANALYZE_EXE) + " " + args, work_dir());
}

int lines(const std::string& s) { return jamscale::testing::count_lines(s); }

std::string g17(double x) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.17g", x);
  return buf;
}

// Synthetic data files, written once: a divergence η = 0.05 (0.84 − φ)^−2.8 with 2 % noise
// (split over two files, with comments and a blank line), and an AR(1) time series.
struct Files {
  std::vector<double> phi, eta, err, pressure;
  Files() {
    syn::Gaussian g(3);
    for (int i = 0; i < 20; ++i) {
      phi.push_back(0.70 + 0.13 * i / 19);
      const double y = 0.05 * std::pow(0.84 - phi.back(), -2.8);
      eta.push_back(y * (1 + 0.02 * g()));
      err.push_back(0.02 * y);
    }
    write("flow_a.tsv", 0, 12);
    write("flow_b.tsv", 12, 20);
    write("flow.tsv", 0, 20);
    pressure = syn::ar1(4096, 0.8, 17);
    std::ofstream ts(work_dir() / "ts.tsv");
    ts << "# AR(1), rho = 0.8\nstrain pressure\n";
    for (std::size_t i = 0; i < pressure.size(); ++i) {
      ts << g17(0.01 * double(i)) << ' ' << g17(pressure[i]) << '\n';
    }
    std::ofstream(work_dir() / "bad.tsv") << "phi\teta\n0.7\t1\n0.8\tabc\n";
    std::ofstream(work_dir() / "negative.tsv") << "phi eta\n0.70 1\n0.75 2\n0.80 -3\n0.82 4\n";
  }
  void write(const std::string& name, int from, int to) const {
    std::ofstream f(work_dir() / name);
    f << "# synthetic viscosity divergence\nphi\teta\teta_err\n";
    for (int i = from; i < to; ++i) {
      f << g17(phi[i]) << '\t' << g17(eta[i]) << '\t' << g17(err[i]) << '\n';
      if (i == from + 3) f << "\n# a comment inside\n";
    }
  }
  an::FitData data() const { return {phi, eta, err}; }
};

const Files& files() {
  static const Files f;
  return f;
}

}  // namespace

BOOST_AUTO_TEST_SUITE(analysis_cli)

BOOST_AUTO_TEST_CASE(bad_usage_and_bad_input_exit_2_with_one_line_on_stderr) {
  files();
  const struct {
    const char* args;
    const char* says;
  } cases[] = {
      {"", "subcommand"},
      {"fitt --x a --y b flow.tsv", "did you mean 'fit'"},
      {"fit --x phi --y eta", "FILE is required"},
      {"fit --x phi flow.tsv", "--y"},
      {"fit --x phi --y etta flow.tsv", "flow.tsv: no column 'etta' (did you mean 'eta'?)"},
      {"fit --x phi --y eta missing.tsv", "missing.tsv: cannot open"},
      {"fit --x phi --y eta bad.tsv", "bad.tsv:3: column 2 ('eta'): 'abc' is not a number"},
      {"fit --x phi --y eta negative.tsv", "negative.tsv:4: point 2 (phi = 0.8): eta = -3"},
      {"fit --x phi --y eta --critical 0.75 flow.tsv", "not beyond the phi range"},
      {"fit --x phi --y eta --critical abc flow.tsv", "--critical: 'abc'"},
      {"fit --x phi --y eta --critical-guess 0.9 flow.tsv", "--critical-guess: needs"},
      {"fit --x phi --y eta --xmin 0.8 --xmax 0.7 flow.tsv", "--xmin/--xmax"},
      {"fit --x phi --y eta --xmin 0.829 flow.tsv", "1 points"},
      {"fit --x phi --y eta --bootstrap 3 flow.tsv", "--bootstrap: 3 resamples, accepted [10,"},
      {"fit --x phi --y eta --seed -1 --bootstrap 10 flow.tsv", "--seed: '-1'"},
      {"fit --x phi --y eta --format xml flow.tsv", "--format: 'xml' is not one of"},
      {"fit --x phi --y eta --scan-min-points 5 flow.tsv", "needs --scan"},
      {"fit --x phi --y eta --critical free --scan --scan-min-points 2 flow.tsv", "below the 4"},
      {"block --column pressure", "FILE is required"},
      {"block --column presure ts.tsv", "did you mean 'pressure'"},
      {"autocorr --column pressure --max-lag 0 ts.tsv", "--max-lag: 0 must be in [1, 4095]"},
      {"autocorr --column pressure --window-factor 0 ts.tsv", "--window-factor: 0"},
      {"block --column eta negative.tsv ts.tsv", "ts.tsv"},
  };
  for (const auto& c : cases) {
    const Result r = run(c.args);
    BOOST_TEST(r.exit_code == 2, "'" << c.args << "' exited " << r.exit_code);
    BOOST_TEST(lines(r.err) == 1, "'" << c.args << "' stderr: " << r.err);
    BOOST_TEST(r.err.find(c.says) != std::string::npos, "'" << c.args << "' stderr: " << r.err);
    BOOST_TEST(r.out.empty(), "'" << c.args << "' wrote to stdout: " << r.out);
  }
}

BOOST_AUTO_TEST_CASE(help_and_version_exit_0) {
  const Result help = run("--help");
  BOOST_TEST(help.exit_code == 0);
  BOOST_TEST(help.out.find("Examples") != std::string::npos);
  BOOST_TEST(run("fit --help").exit_code == 0);
  const Result version = run("--version");
  BOOST_TEST(version.exit_code == 0);
  BOOST_TEST(version.out.find("jamscale-analyze 0.") == 0u, version.out);
}

BOOST_AUTO_TEST_CASE(fit_json_matches_the_library_on_the_same_data) {
  const auto& f = files();
  const Result r = run("fit --x phi --y eta --yerr eta_err --critical 0.84 --format json flow.tsv");
  BOOST_REQUIRE_MESSAGE(r.exit_code == 0, r.err);
  const auto j = json::parse(r.out);
  const auto lib = an::fit_power_law_fixed_critical(f.data(), 0.84);
  // The files hold %.17g, which round-trips: identical input, identical arithmetic.
  BOOST_TEST(j["exponent"].get<double>() == lib.exponent);
  BOOST_TEST(j["exponent_error"].get<double>() == lib.exponent_error);
  BOOST_TEST(j["amplitude"].get<double>() == lib.amplitude);
  BOOST_TEST(j["chi2"].get<double>() == lib.chi2);
  BOOST_TEST(j["points"].get<std::size_t>() == 20u);
  BOOST_TEST(j["model"] == "critical_fixed");
  BOOST_TEST(j["status"] == "converged");
  BOOST_TEST(j["window"]["xmin"].is_null());  // unbounded
}

BOOST_AUTO_TEST_CASE(files_are_concatenated_row_wise) {
  const Result split =
      run("fit --x phi --y eta --yerr eta_err --format json flow_a.tsv flow_b.tsv");
  const Result whole = run("fit --x phi --y eta --yerr eta_err --format json flow.tsv");
  BOOST_REQUIRE(split.exit_code == 0);
  BOOST_REQUIRE(whole.exit_code == 0);
  BOOST_TEST(json::parse(split.out)["exponent"] == json::parse(whole.out)["exponent"]);
  BOOST_TEST(json::parse(split.out)["points"] == 20);
}

BOOST_AUTO_TEST_CASE(free_critical_fit_with_scan_and_bootstrap) {
  const auto& f = files();
  const Result r =
      run("fit --x phi --y eta --yerr eta_err --critical free --scan --bootstrap 50 --seed 4 "
          "--format json flow.tsv");
  BOOST_REQUIRE_MESSAGE(r.exit_code == 0, r.err);
  const auto j = json::parse(r.out);
  const auto lib = an::fit_power_law_critical(f.data(), std::nullopt);
  // Same data and start; LM is deterministic: the same iterate to round-off.
  BOOST_TEST(j["x_c"].get<double>() == lib.x_c, boost::test_tools::tolerance(1e-12));
  BOOST_TEST(j["exponent"].get<double>() == lib.exponent, boost::test_tools::tolerance(1e-10));
  BOOST_TEST(j["scan"]["windows"].get<std::size_t>() == j["scan"]["fits"].size());
  BOOST_TEST(j["scan"]["systematic_error"].get<double>() ==
             0.5 * j["scan"]["spread"].get<double>());
  BOOST_TEST(j["bootstrap"]["resamples"] == 50);
  BOOST_TEST(j["bootstrap"]["seed"] == 4);
  // Same seed, same bootstrap.
  const Result again = run(
      "fit --x phi --y eta --yerr eta_err --critical free --bootstrap 50 --seed 4 --format json "
      "flow.tsv");
  BOOST_TEST(json::parse(again.out)["bootstrap"]["exponent_std"] == j["bootstrap"]["exponent_std"]);
  // Text and TSV render the same fit.
  const Result text = run("fit --x phi --y eta --yerr eta_err --critical free --scan flow.tsv");
  BOOST_TEST(text.exit_code == 0);
  BOOST_TEST(text.out.find("(sys, window)") != std::string::npos);
  const Result tsv =
      run("fit --x phi --y eta --yerr eta_err --critical free --format tsv flow.tsv");
  BOOST_TEST(tsv.out.find("\nkind\tx_first\t") != std::string::npos);
}

BOOST_AUTO_TEST_CASE(block_json_matches_the_library) {
  const auto& f = files();
  const Result r = run("block --column pressure --format json ts.tsv");
  BOOST_REQUIRE_MESSAGE(r.exit_code == 0, r.err);
  const auto j = json::parse(r.out);
  const auto lib = an::block_average(f.pressure);
  BOOST_TEST(j["mean"].get<double>() == lib.mean);
  BOOST_TEST(j["error"].get<double>() == lib.error);
  BOOST_TEST(j["converged"].get<bool>() == lib.converged);
  BOOST_TEST(j["levels"].size() == lib.levels.size());
  BOOST_TEST(run("block --column pressure ts.tsv").out.find("mean = ") != std::string::npos);
}

BOOST_AUTO_TEST_CASE(autocorr_writes_a_table_gnuplot_reads) {
  const Result r = run("autocorr --column pressure --max-lag 30 ts.tsv");
  BOOST_REQUIRE_MESSAGE(r.exit_code == 0, r.err);
  std::istringstream in(r.out);
  std::string line;
  int header = 0, data = 0;
  while (std::getline(in, line)) {
    if (line.starts_with("#")) continue;
    if (line == "lag\tacf\ttau_int_partial") {
      ++header;
      continue;
    }
    ++data;
    BOOST_TEST(std::count(line.begin(), line.end(), '\t') == 2);
  }
  BOOST_TEST(header == 1);
  BOOST_TEST(data == 31);  // lags 0 … 30
  BOOST_TEST(r.out.find("# tau_int = ") != std::string::npos);
  const auto j = json::parse(run("autocorr --column pressure --format json ts.tsv").out);
  // Stochastic (seed 17): τ_int = (1 + 0.8)/(2 · 0.2) = 4.5 within 4σ of its Madras–Sokal error.
  BOOST_TEST(std::abs(j["tau_int"].get<double>() - 4.5) < 4 * j["tau_int_error"].get<double>());
}

BOOST_AUTO_TEST_SUITE_END()
