// jamscale-analyze block and autocorr: the error of the mean and the correlation of one column.

#include <algorithm>
#include <cmath>
#include <nlohmann/json.hpp>
#include <sstream>

#include "column_set.hpp"
#include "commands.hpp"
#include "jamscale/analysis/autocorrelation.hpp"
#include "jamscale/analysis/blocking.hpp"
#include "jamscale/analysis/error.hpp"
#include "output.hpp"

namespace jamscale::analyze {
namespace {

namespace an = analysis;
using cli::format_g;
using nlohmann::json;

// Default number of lags shown: past the Sokal window, so the decay to noise is visible.
constexpr std::size_t kMinDefaultLags = 100;

cli::TextTable level_table(const an::BlockEstimate& e) {
  cli::TextTable t{{"level", "block_size", "blocks", "error", "error_of_error"}, {}};
  for (const auto& l : e.levels) {
    t.rows.push_back({std::to_string(l.level), std::to_string(l.block_size),
                      std::to_string(l.blocks), format_g(l.error, 6),
                      format_g(l.error_of_error, 3)});
  }
  return t;
}

json block_json(const BlockOptions& o, const an::BlockEstimate& e) {
  json levels = json::array();
  for (const auto& l : e.levels) {
    levels.push_back({{"level", l.level},
                      {"block_size", l.block_size},
                      {"blocks", l.blocks},
                      {"error", l.error},
                      {"error_of_error", l.error_of_error}});
  }
  return {{"command", "block"},
          {"file", o.file},
          {"column", o.column},
          {"samples", e.samples},
          {"mean", e.mean},
          {"error", e.error},
          {"error_of_error", e.error_of_error},
          {"level", e.level},
          {"block_size", e.block_size},
          {"converged", e.converged},
          {"naive_error", e.naive_error()},
          {"statistical_inefficiency", number(e.statistical_inefficiency())},
          {"levels", levels}};
}

std::string block_text(const BlockOptions& o, const an::BlockEstimate& e) {
  std::ostringstream out;
  out << "block average of '" << o.column << "' in " << o.file << ": " << e.samples
      << " samples\n  mean = " << format_g(e.mean, 10) << " ± " << format_g(e.error, 3)
      << "  (1σ; level " << e.level << ", blocks of " << e.block_size
      << " samples; error of the error " << format_g(e.error_of_error, 2) << ")\n";
  if (!e.converged) {
    out << "  NOT CONVERGED: no plateau, the series is too short for its correlation time; the "
           "error shown is the largest estimate, a lower bound\n";
  }
  out << "  naive error " << format_g(e.naive_error(), 3)
      << "; statistical inefficiency (σ/σ_naive)² = " << format_g(e.statistical_inefficiency(), 3)
      << " ≈ 2 τ_int\n\n";
  level_table(e).print_text(out);
  return out.str();
}

std::string block_tsv(const BlockOptions& o, const an::BlockEstimate& e) {
  std::ostringstream out;
  const json j = block_json(o, e);
  out << "# jamscale-analyze block: column '" << o.column << "' of " << o.file << '\n';
  for (const char* key : {"samples", "mean", "error", "error_of_error", "level", "block_size",
                          "converged", "naive_error"}) {
    out << "# " << key << " = " << j[key].dump() << '\n';
  }
  level_table(e).print_tsv(out);
  return out.str();
}

// Reads one column of one file; library errors carry the row, hence file:line.
struct Column {
  ColumnSet set;
  std::span<const double> values;
  Column(const std::string& file, const std::string& name)
      : set({file}, {name}), values(set.column(name)) {}
};

cli::TextTable acf_table(std::span<const double> acf) {
  cli::TextTable t{{"lag", "acf", "tau_int_partial"}, {}};
  double tau = 0.5;
  for (std::size_t k = 0; k < acf.size(); ++k) {
    if (k > 0) tau += acf[k];
    t.rows.push_back({std::to_string(k), format_g(acf[k], 8), format_g(tau, 8)});
  }
  return t;
}

std::string tau_line(const an::IntegratedTime& t) {
  return "tau_int = " + format_g(t.tau, 5) + " ± " + format_g(t.error, 2) +
         " samples (Sokal window M = " + std::to_string(t.window) +
         ", c = " + format_g(t.window_factor) + (t.converged ? "" : "; NOT CONVERGED") + ")";
}

}  // namespace

std::string run_block(const BlockOptions& o) {
  const Column c(o.file, o.column);
  an::BlockEstimate e;
  try {
    e = an::block_average(c.values);
  } catch (const an::AnalysisError& err) {
    c.set.rethrow(err, "block: column '" + o.column + "' of " + o.file);
  }
  switch (o.format) {
    case cli::Format::kJson:
      return block_json(o, e).dump(2) + "\n";
    case cli::Format::kTsv:
      return block_tsv(o, e);
    case cli::Format::kText:
      break;
  }
  return block_text(o, e);
}

std::string run_autocorr(const AutocorrOptions& o) {
  if (!(std::isfinite(o.window_factor) && o.window_factor > 0)) {
    throw UsageError("--window-factor: " + format_g(o.window_factor) + " must be finite and > 0");
  }
  const Column c(o.file, o.column);
  const std::string context = "autocorr: column '" + o.column + "' of " + o.file;
  if (c.values.size() < 2) {
    throw UsageError(context + ": " + std::to_string(c.values.size()) +
                     " samples, needs at least 2");
  }
  if (o.max_lag && (*o.max_lag < 1 || *o.max_lag >= c.values.size())) {
    throw UsageError("--max-lag: " + std::to_string(*o.max_lag) + " must be in [1, " +
                     std::to_string(c.values.size() - 1) + "] (" + std::to_string(c.values.size()) +
                     " samples in " + o.file + ")");
  }
  an::IntegratedTime t;
  std::vector<double> acf;
  try {
    // One FFT for both: every lag for the window search, then the lags shown.
    acf = an::autocorrelation(c.values, c.values.size() - 1);
    t = an::sokal_integrated_time(acf, c.values.size(), o.window_factor);
    const std::size_t shown = std::min(acf.size(), 1 + std::max(kMinDefaultLags, 2 * t.window));
    acf.resize(o.max_lag ? *o.max_lag + 1 : shown);
  } catch (const an::AnalysisError& err) {
    c.set.rethrow(err, context);
  }
  std::ostringstream out;
  if (o.format == cli::Format::kJson) {
    out << json{{"command", "autocorr"},
                {"file", o.file},
                {"column", o.column},
                {"samples", t.samples},
                {"tau_int", t.tau},
                {"tau_int_error", t.error},
                {"window", t.window},
                {"window_factor", t.window_factor},
                {"converged", t.converged},
                {"max_lag", acf.size() - 1},
                {"acf", acf}}
               .dump(2)
        << '\n';
  } else if (o.format == cli::Format::kTsv) {
    out << "# jamscale-analyze autocorr: column '" << o.column << "' of " << o.file << ", "
        << t.samples << " samples\n# " << tau_line(t) << '\n';
    acf_table(acf).print_tsv(out);
  } else {
    out << "autocorrelation of '" << o.column << "' in " << o.file << ": " << t.samples
        << " samples\n  " << tau_line(t) << "\n\n";
    acf_table(acf).print_text(out);
  }
  return out.str();
}

}  // namespace jamscale::analyze
