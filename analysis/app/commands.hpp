#pragma once
// The subcommands of jamscale-analyze. Each run_* validates its options, computes everything and
// only then returns the whole output text, so that invalid input leaves no partial output.

#include <cstdint>
#include <optional>
#include <stdexcept>
#include <string>
#include <vector>

#include "cli_support.hpp"
#include "jamscale/analysis/power_law_fit.hpp"

namespace jamscale::analyze {

/// Bad usage or invalid input: main prints it as one line on stderr and exits 2.
struct UsageError : std::runtime_error {
  using std::runtime_error::runtime_error;
};

struct FitOptions {
  std::vector<std::string> files;
  std::string x, y, yerr;  // yerr empty: no errors (from the scatter)
  std::string critical;    // "", "free" or a number
  std::optional<double> critical_guess, xmin, xmax;
  bool scan = false;
  std::optional<std::size_t> scan_min_points;
  std::optional<std::size_t> bootstrap;
  std::uint64_t seed = 1;
  cli::Format format = cli::Format::kText;
};

struct BlockOptions {
  std::string file, column;
  cli::Format format = cli::Format::kText;
};

struct AutocorrOptions {
  std::string file, column;
  std::optional<std::size_t> max_lag;
  double window_factor = 5.0;
  cli::Format format = cli::Format::kTsv;
};

struct LammpsOptions {
  std::string dir;  ///< the export directory LAMMPS ran in
  cli::Format format = cli::Format::kText;
};

std::string run_fit(const FitOptions& o);
std::string run_block(const BlockOptions& o);
std::string run_autocorr(const AutocorrOptions& o);
/// Throws UsageError for a directory or dump that cannot be read (the message names the file).
std::string run_lammps(const LammpsOptions& o);

}  // namespace jamscale::analyze
