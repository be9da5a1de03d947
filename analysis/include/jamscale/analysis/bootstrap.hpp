#pragma once
/// \file bootstrap.hpp
/// The nonparametric bootstrap (Efron & Tibshirani, "An Introduction to the Bootstrap", 1993):
/// resample n independent units (runs, seeds, blocks of a time series, points of a fit) with
/// replacement, recompute a statistic on each resample, and take the spread of the results as its
/// 1σ error. The units must be independent: resample blocks longer than the correlation time, not
/// the samples of a correlated series.
///
/// Deterministic: resample r draws its indices from a SplitMix64 stream (Steele, Lea & Flood,
/// OOPSLA 2014) seeded with `seed`; unbiased bounded integers by rejection. Same seed, same result,
/// on every platform.

#include <cstddef>
#include <cstdint>
#include <functional>
#include <span>
#include <vector>

namespace jamscale::analysis {

/// A statistic of a resample: gets the indices (into the caller's units, with repetitions) and
/// returns one or more numbers, the same count every time. It may throw AnalysisError for a
/// degenerate resample (e.g. a fit with all points equal); that resample is counted as failed.
using BootstrapStatistic = std::function<std::vector<double>(std::span<const std::size_t>)>;

struct BootstrapOptions {
  std::size_t resamples = 1000;  ///< B ≥ 2
  std::uint64_t seed = 1;
};

/// Invariant: estimate, mean and std have the statistic's length; resamples − failed ≥ 2.
struct BootstrapResult {
  std::vector<double> estimate;  ///< the statistic on the original sample (indices 0 … n−1)
  std::vector<double> mean;      ///< over the successful resamples
  std::vector<double> std;       ///< their standard deviation (1/(B'−1)): the bootstrap 1σ error
  std::size_t resamples = 0;     ///< B
  std::size_t failed = 0;        ///< resamples whose statistic threw AnalysisError (excluded)
};

/// Bootstraps `statistic` over `units` independent units. Throws AnalysisError if units < 2,
/// resamples < 2, the statistic on the original sample throws or returns nothing, the output
/// length changes, or fewer than 2 resamples succeed.
BootstrapResult bootstrap(std::size_t units, const BootstrapStatistic& statistic,
                          const BootstrapOptions& options = {});

/// values[indices[0]], values[indices[1]], …: the resampled array.
std::vector<double> resample(std::span<const double> values, std::span<const std::size_t> indices);

}  // namespace jamscale::analysis
