#pragma once
/// \file blocking.hpp
/// The error of the mean of a correlated time series by blocking (Flyvbjerg & Petersen, J. Chem.
/// Phys. 91, 461 (1989)). PHYSICS.md §4: never the naive standard error.
///
/// Level k replaces the series by the means of n_k = ⌊n/2^k⌋ consecutive blocks of 2^k samples
/// (the pair average applied k times; a trailing odd sample is dropped at each step). With
/// c0_k = (1/n_k) Σ_i (m_i − m̄)² the variance of the block means, the error of the mean estimated
/// at level k and its own 1σ uncertainty (Gaussian block means) are
///     σ_k = √(c0_k / (n_k − 1)),      δσ_k = σ_k / √(2 (n_k − 1)).
/// σ_k grows with k while the blocks are shorter than the correlation time and is constant (within
/// δσ_k) once they are longer: that plateau is the error of the mean.
///
/// Plateau rule (the "successive errors agree within their errors" rule, one-sided because σ_k
/// can only rise in expectation): among the levels with at least kMinPlateauBlocks blocks, the
/// chosen level is the smallest k whose next kPlateauLevels levels exist and do not rise above it
/// by more than their own uncertainty, σ_{k+i} ≤ σ_k + δσ_{k+i} for i = 1 … kPlateauLevels. If no
/// level qualifies the series is too short for its correlation time: `converged` is false and the
/// error is the largest σ_k over those levels (over all levels when there are fewer than two), a
/// lower bound.
///
/// Measured on AR(1) series (tests/blocking_calibration.cpp, 1000 seeds each; error/analytic as
/// mean ± sd): iid n = 65536, 1.001 ± 0.005; ρ = 0.9 (τ_int = 9.5) n = 65536, 0.985 ± 0.065;
/// ρ = 0.99 n = 131072, 0.97 ± 0.12 (95 % converged); ρ = 0.999 n = 1000 is never converged.
/// Of the rules tried (300 seeds), checking only the next level biased the ρ = 0.9 error 4 % low;
/// requiring every later level to agree picked needlessly deep, noisy levels for iid data (±6 %
/// instead of ±0.5 %).

#include <cstddef>
#include <span>
#include <vector>

namespace jamscale::analysis {

/// Levels with fewer blocks than this are shown in the table but never chosen: their δσ_k/σ_k
/// exceeds 1/√30 ≈ 18 %.
inline constexpr std::size_t kMinPlateauBlocks = 16;
/// How many following levels must agree with the plateau level.
inline constexpr std::size_t kPlateauLevels = 2;

/// One row of the blocking table.
struct BlockLevel {
  int level = 0;               ///< k
  std::size_t block_size = 1;  ///< 2^k samples per block
  std::size_t blocks = 0;      ///< n_k = ⌊n / 2^k⌋ (≥ 2 for every row of the table)
  double error = 0;            ///< σ_k, the error of the mean estimated at this level
  double error_of_error = 0;   ///< δσ_k = σ_k / √(2 (n_k − 1))
};

/// The blocked estimate of the mean of a series. Invariant: `levels` is non-empty, levels[k].level
/// == k, and (level, block_size, error, error_of_error) repeat the chosen row.
struct BlockEstimate {
  double mean = 0;             ///< mean of all n samples (not only those the blocks use)
  double error = 0;            ///< 1σ error of the mean at the chosen level
  double error_of_error = 0;   ///< its 1σ uncertainty
  std::size_t samples = 0;     ///< n
  int level = 0;               ///< the chosen level k
  std::size_t block_size = 1;  ///< 2^k
  bool converged = false;      ///< false: no plateau; `error` is the largest estimate (lower bound)
  std::vector<BlockLevel> levels;  ///< the full table, k = 0, 1, … while n_k ≥ 2

  /// σ_0: the naive standard error, which ignores correlations.
  double naive_error() const { return levels.front().error; }
  /// s = (σ_k/σ_0)², the factor by which correlations inflate the variance of the mean; s ≈ 2 τ_int
  /// (in samples, autocorrelation.hpp). NaN when σ_0 = 0 (a constant series).
  double statistical_inefficiency() const;
};

/// Blocks `x` and picks the plateau (rule in the file comment). Throws AnalysisError if x has fewer
/// than 2 samples or a non-finite sample (the error's element() is its index).
BlockEstimate block_average(std::span<const double> x);

}  // namespace jamscale::analysis
