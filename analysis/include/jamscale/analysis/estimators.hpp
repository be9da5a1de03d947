#pragma once
/// \file estimators.hpp
/// Run averages as the theory takes them, with errors for correlated series (PHYSICS.md §4): the
/// root of a mean square, √⟨x²⟩, and the ratio of two means, ⟨a⟩/⟨b⟩. The paper's power balance
/// (DeGiuli et al. 2015, Eqs. (1)–(2)) is an identity between run means of squares (𝓛² ∝ μ/(φ𝓙)),
/// and μ = ⟨σ⟩/⟨p⟩ is a ratio of run means; the time mean of an instantaneous √(x²) or a/b is a
/// different number wherever the series fluctuates (Jensen's inequality).
///
/// Root mean square. value = √m with m = ⟨x²⟩ over all n samples. The error of m comes from
/// blocking the series x² (blocking.hpp, its plateau rule); the delta method carries it to √m:
///     σ(√m) = σ(m) / (2√m),      δσ(√m) = δσ(m) / (2√m),
/// first order in σ(m)/m (m = 0 only for x ≡ 0, whose error is 0). converged is the blocking's
/// flag.
///
/// Ratio of means. value R = ⟨a⟩/⟨b⟩ over all n samples. Its error is a jackknife over blocks of
/// L consecutive samples, L the larger of the plateau block sizes of a and of b
/// (block_average(a).block_size, block_average(b).block_size), so that the correlations of both
/// series, and between them, stay inside the blocks. With n_b = ⌊n/L⌋ blocks (the first n_b·L
/// samples; a trailing partial block is left out of the error, not of the value), A and B the
/// sums over those samples and A_j, B_j the sums over block j,
///     R_(j) = (A − A_j)/(B − B_j),   R̄ = (1/n_b) Σ_j R_(j),
///     σ(R)² = ((n_b − 1)/n_b) Σ_j (R_(j) − R̄)²,       δσ(R) = σ(R)/√(2 (n_b − 1)),
/// which equals the delta-method error (σ_ā² − 2R σ_āb̄ + R² σ_b̄²)/⟨b⟩² to first order and needs no
/// covariance estimate of its own. converged only if both blockings converged and n_b ≥
/// kMinPlateauBlocks: with fewer blocks the jackknife's own error exceeds 18 % (as a blocking
/// level's). A leave-one-block-out denominator B − B_j = 0 (all of b inside one block) leaves the
/// error undefined: NaN, not converged.
///
/// Measured on pairs of correlated series of known delta-method error (tests/
/// estimators_calibration.cpp, 1000 seed pairs each; error/analytic as mean ± sd): iid n = 65536,
/// 1.001 ± 0.005; AR(1) ρ = 0.9 n = 131072, 0.985 ± 0.048 (99.5 % converged); ρ = 0.9 n = 8192,
/// 0.96 ± 0.11 (87 %); ρ = 0.99 n = 131072, 0.96 ± 0.10 (94 %). The naive jackknife (blocks of one
/// sample) gives 0.23 and 0.07 of the error for ρ = 0.9 and 0.99: √((1−ρ)/(1+ρ)), as expected.

#include <cstddef>
#include <span>

namespace jamscale::analysis {

/// A run estimate and its 1σ error.
struct RunEstimate {
  double value = 0;            ///< √⟨x²⟩ or ⟨a⟩/⟨b⟩ over all samples
  double error = 0;            ///< 1σ error of value (NaN when undefined, see the file comment)
  double error_of_error = 0;   ///< its own 1σ uncertainty
  std::size_t samples = 0;     ///< n
  std::size_t block_size = 1;  ///< samples per block of the error estimate
  std::size_t blocks = 0;      ///< blocks the error estimate used
  bool converged = false;      ///< false: the error is a lower bound (series too short)
};

/// √⟨x²⟩ with its blocked, delta-method error (file comment). Throws AnalysisError if x has
/// fewer than 2 samples or a non-finite sample (element() is its index).
RunEstimate rms_estimate(std::span<const double> x);

/// ⟨a⟩/⟨b⟩ with its block-jackknife error (file comment). Throws AnalysisError if the series
/// differ in length, have fewer than 2 samples or a non-finite sample, or ⟨b⟩ = 0.
RunEstimate ratio_of_means(std::span<const double> a, std::span<const double> b);

/// The jackknife error of ⟨a⟩/⟨b⟩ over ⌊n/block_size⌋ blocks of block_size samples (the
/// formula of the file comment with L = block_size): the building block of ratio_of_means,
/// public so that a caller can see what a shorter block gives (block_size = 1 is the naive
/// jackknife, which ignores correlations). NaN when a leave-one-out denominator is 0. Throws
/// AnalysisError if the series differ in length, block_size is 0, or there are fewer than two
/// blocks.
double ratio_jackknife_error(std::span<const double> a, std::span<const double> b,
                             std::size_t block_size);

}  // namespace jamscale::analysis
