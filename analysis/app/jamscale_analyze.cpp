// jamscale-analyze: statistics of jamscale output (gnuplot-style TSV files): power-law fits with an
// optional critical point, fit-window scans and bootstraps, block-averaged errors of the mean,
// autocorrelation functions. Exit 0 on success, 2 on bad usage or invalid input (one line on
// stderr naming the file, line, column or option, the value and the accepted range).
//
// JSON output (--format json), stable keys:
//   fit:      command ("fit"), files, x, y, yerr (null if none), model ("power_law" |
//             "critical_fixed" | "critical_free"), form, and the fit's own keys: amplitude,
//             amplitude_error, log_amplitude, log_amplitude_error, exponent, exponent_error, x_c,
//             x_c_error, exponent_x_c_correlation, chi2, dof, chi2_per_dof, error_scale,
//             error_model ("given_sigma" | "scatter"), window {xmin, xmax} (as requested; null =
//             unbounded), x_first, x_last (the extreme x used), points, status, iterations.
//             With --scan: scan {min_points, windows, failed, exponent_min, exponent_max, spread,
//             exponent_std, systematic_error, median_window_error, fits: [the fit's own keys per
//             window]}.
//             With --bootstrap: bootstrap {resamples, seed, failed, exponent_mean, exponent_std,
//             amplitude_mean, amplitude_std, x_c_mean, x_c_std}.
//   block:    command, file, column, samples, mean, error, error_of_error, level, block_size,
//             converged, naive_error, statistical_inefficiency, levels: [{level, block_size,
//             blocks, error, error_of_error}].
//   lammps:   command ("lammps"), dir, dimension, particles, frames, averaged_samples, transient,
//             every, stress_mismatch, observables {NAME: {mean, error, samples, error_converged,
//             estimator}} (names and estimators as summary.json's).
//   autocorr: command, file, column, samples, tau_int, tau_int_error, window, window_factor,
//             converged, max_lag, acf: [ρ(0), ρ(1), …].
// Every error is 1σ. NaN and infinite values are written as null.

#include <CLI/CLI.hpp>
#include <algorithm>
#include <cctype>
#include <charconv>
#include <cstdint>
#include <iostream>
#include <map>
#include <string>
#include <vector>

#include "cli_support.hpp"
#include "commands.hpp"
#include "jamscale/analysis/error.hpp"
#include "jamscale/version.hpp"

namespace an = jamscale::analysis;
using jamscale::analyze::UsageError;
using jamscale::cli::Format;

namespace {

const std::map<std::string, Format> kFormats{
    {"text", Format::kText}, {"json", Format::kJson}, {"tsv", Format::kTsv}};

// Case-insensitive, as in jamscale-theory.
Format parse_format(std::string text) {
  std::transform(text.begin(), text.end(), text.begin(),
                 [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
  const auto it = kFormats.find(text);
  if (it == kFormats.end()) {
    throw UsageError("--format: '" + text + "' is not one of text, json, tsv");
  }
  return it->second;
}

std::uint64_t parse_seed(const std::string& text) {
  std::uint64_t seed = 0;
  const auto [end, ec] = std::from_chars(text.data(), text.data() + text.size(), seed);
  if (ec != std::errc() || end != text.data() + text.size()) {
    throw UsageError("--seed: '" + text + "' must be an integer in [0, 2^64 − 1]");
  }
  return seed;
}

// Optional values are parsed into plain variables and copied when given (CLI11 2.1).
struct Optionals {
  std::string fit_format = "text", block_format = "text", autocorr_format = "tsv", seed = "1";
  double critical_guess = 0, xmin = 0, xmax = 0;
  std::size_t scan_min_points = 0, bootstrap = 0, max_lag = 0;
  CLI::Option *o_guess, *o_xmin, *o_xmax, *o_scan_min, *o_boot, *o_lag;
};

// An unknown first word is a mistyped subcommand: say so (CLI11 would call it an extra argument).
void check_subcommand(const CLI::App& app, int argc, char** argv) {
  if (argc < 2 || argv[1][0] == '-') return;
  std::vector<std::string> names;
  for (const auto* s : app.get_subcommands({})) names.push_back(s->get_name());
  if (std::find(names.begin(), names.end(), argv[1]) != names.end()) return;
  std::string msg = std::string("unknown subcommand '") + argv[1] + "'";
  const std::string near = jamscale::cli::closest_match(argv[1], names);
  if (!near.empty()) msg += " (did you mean '" + near + "'?)";
  msg += "; known:";
  for (const auto& n : names) msg += " " + n;
  throw UsageError(msg);
}

int run(int argc, char** argv) {
  CLI::App app{
      "jamscale-analyze: statistics of jamscale TSV output (lines starting with '#' are "
      "comments,\nthe first other line names the columns, rows are tab- or space-separated "
      "numbers).\n\n"
      "Examples:\n"
      "  jamscale-analyze fit --x viscous_number --y coordination_deficit --yerr dz_err "
      "runs.tsv\n"
      "  jamscale-analyze fit --x phi --y eta --yerr eta_err --critical free --scan "
      "--bootstrap 1000 flow.tsv\n"
      "  jamscale-analyze fit --x phi --y eta --critical 0.8433 --xmin 0.80 --format json "
      "a.tsv b.tsv\n"
      "  jamscale-analyze block --column pressure run/timeseries.tsv\n"
      "  jamscale-analyze autocorr --column lever --max-lag 200 run/timeseries.tsv > acf.tsv\n"
      "  jamscale-analyze lammps lammps-run --format json",
      "jamscale-analyze"};
  app.set_version_flag("--version", std::string("jamscale-analyze ") +
                                        std::string(jamscale::version_string()) + " (" +
                                        std::string(jamscale::git_commit()) + ")");
  app.require_subcommand(1);
  Optionals opt;

  jamscale::analyze::FitOptions fit;
  auto* fit_cmd =
      app.add_subcommand("fit", "weighted power-law fit y = A x^b or y = A |x − x_c|^b in log–log");
  fit_cmd->add_option("FILE", fit.files, "TSV files, concatenated row-wise")->required();
  fit_cmd->add_option("--x", fit.x, "column of the control variable x")->required();
  fit_cmd->add_option("--y", fit.y, "column of y (> 0 inside the window)")->required();
  fit_cmd->add_option("--yerr", fit.yerr, "column of the 1σ error of y (default: from scatter)");
  fit_cmd->add_option("--critical", fit.critical,
                      "'free' (fit x_c) or a value x_c (power law in |x − x_c|)");
  opt.o_guess = fit_cmd->add_option("--critical-guess", opt.critical_guess,
                                    "start for --critical free (default: χ² profile over x_c)");
  opt.o_xmin = fit_cmd->add_option("--xmin", opt.xmin, "fit window: smallest x (inclusive)");
  opt.o_xmax = fit_cmd->add_option("--xmax", opt.xmax, "fit window: largest x (inclusive)");
  fit_cmd->add_flag("--scan", fit.scan, "fit every contiguous sub-window: systematic error");
  opt.o_scan_min = fit_cmd->add_option("--scan-min-points", opt.scan_min_points,
                                       "points per scanned window (default max(p + 2, ⌈n/2⌉))");
  opt.o_boot = fit_cmd->add_option("--bootstrap", opt.bootstrap,
                                   "resamples of the points for a bootstrap error, in [10, 1e6]");
  fit_cmd->add_option("--seed", opt.seed, "bootstrap seed, an integer ≥ 0")->capture_default_str();
  fit_cmd->add_option("--format", opt.fit_format, "text | json | tsv")->capture_default_str();

  jamscale::analyze::BlockOptions block;
  auto* block_cmd = app.add_subcommand(
      "block", "mean and 1σ error of a correlated series by blocking (Flyvbjerg–Petersen)");
  block_cmd->add_option("FILE", block.file, "TSV file")->required();
  block_cmd->add_option("--column", block.column, "column of the series")->required();
  block_cmd->add_option("--format", opt.block_format, "text | json | tsv")->capture_default_str();

  jamscale::analyze::AutocorrOptions ac;
  auto* ac_cmd = app.add_subcommand(
      "autocorr", "autocorrelation function and integrated time (Sokal's window)");
  ac_cmd->add_option("FILE", ac.file, "TSV file")->required();
  ac_cmd->add_option("--column", ac.column, "column of the series")->required();
  opt.o_lag = ac_cmd->add_option("--max-lag", opt.max_lag,
                                 "largest lag shown (default max(100, 2M), M the window)");
  ac_cmd->add_option("--window-factor", ac.window_factor, "c in Sokal's criterion M ≥ c τ_int")
      ->capture_default_str();
  ac_cmd->add_option("--format", opt.autocorr_format, "text | json | tsv (gnuplot reads tsv)")
      ->capture_default_str();

  jamscale::analyze::LammpsOptions lammps;
  std::string lammps_format = "text";
  auto* lammps_cmd = app.add_subcommand(
      "lammps",
      "μ, φ, p, z, 𝓛 of a LAMMPS run of jamscale-sim export --to lammps, with block errors");
  lammps_cmd->add_option("DIR", lammps.dir, "the export directory LAMMPS ran in")->required();
  lammps_cmd->add_option("--format", lammps_format, "text | json")->capture_default_str();

  check_subcommand(app, argc, argv);
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    if (e.get_exit_code() == 0) return app.exit(e);  // --help, --version
    throw UsageError(e.what());
  }

  std::string output;
  if (*fit_cmd) {
    if (*opt.o_guess) fit.critical_guess = opt.critical_guess;
    if (*opt.o_xmin) fit.xmin = opt.xmin;
    if (*opt.o_xmax) fit.xmax = opt.xmax;
    if (*opt.o_scan_min) fit.scan_min_points = opt.scan_min_points;
    if (*opt.o_boot) fit.bootstrap = opt.bootstrap;
    fit.seed = parse_seed(opt.seed);
    fit.format = parse_format(opt.fit_format);
    output = jamscale::analyze::run_fit(fit);
  }
  if (*block_cmd) {
    block.format = parse_format(opt.block_format);
    output = jamscale::analyze::run_block(block);
  }
  if (*ac_cmd) {
    ac.format = parse_format(opt.autocorr_format);
    if (*opt.o_lag) ac.max_lag = opt.max_lag;
    output = jamscale::analyze::run_autocorr(ac);
  }
  if (*lammps_cmd) {
    lammps.format = parse_format(lammps_format);
    if (lammps.format == Format::kTsv)
      throw UsageError("lammps --format: 'tsv' (accepted: text, json)");
    output = jamscale::analyze::run_lammps(lammps);
  }
  std::cout << output;
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  try {
    return run(argc, argv);
  } catch (const UsageError& e) {
    std::cerr << "jamscale-analyze: error: " << e.what() << '\n';
    return 2;
  } catch (const an::AnalysisError& e) {
    std::cerr << "jamscale-analyze: error: " << e.what() << '\n';
    return 2;
  } catch (const std::exception& e) {
    std::cerr << "jamscale-analyze: internal error: " << e.what() << '\n';
    return 1;
  }
}
