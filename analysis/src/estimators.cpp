#include "jamscale/analysis/estimators.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <numeric>
#include <string>
#include <vector>

#include "jamscale/analysis/blocking.hpp"
#include "jamscale/analysis/error.hpp"
#include "validation.hpp"

namespace jamscale::analysis {
namespace {

void require_same_length(std::span<const double> a, std::span<const double> b, const char* what) {
  if (a.size() != b.size()) {
    throw AnalysisError(std::string(what) + ": numerator has " + std::to_string(a.size()) +
                        " samples, denominator " + std::to_string(b.size()));
  }
}

// The sum of each block of `block_size` consecutive samples, over the first `blocks` blocks.
std::vector<double> block_sums(std::span<const double> x, std::size_t block_size,
                               std::size_t blocks) {
  std::vector<double> s(blocks, 0.0);
  for (std::size_t j = 0; j < blocks; ++j) {
    const auto first = x.begin() + static_cast<std::ptrdiff_t>(j * block_size);
    s[j] = std::accumulate(first, first + static_cast<std::ptrdiff_t>(block_size), 0.0);
  }
  return s;
}

}  // namespace

RunEstimate rms_estimate(std::span<const double> x) {
  detail::require_samples(x.size(), 2, "rms estimate");
  detail::require_finite(x, "sample");
  std::vector<double> squares(x.size());
  std::transform(x.begin(), x.end(), squares.begin(), [](double v) { return v * v; });
  const BlockEstimate b = block_average(squares);
  RunEstimate e;
  e.samples = b.samples;
  e.value = std::sqrt(b.mean);
  // x ≡ 0 is the one series with m = 0: its mean square is exact, so is its root.
  const double scale = b.mean > 0 ? 1.0 / (2.0 * e.value) : 0.0;
  e.error = b.error * scale;
  e.error_of_error = b.error_of_error * scale;
  e.block_size = b.block_size;
  e.blocks = b.levels[static_cast<std::size_t>(b.level)].blocks;
  e.converged = b.converged;
  return e;
}

double ratio_jackknife_error(std::span<const double> a, std::span<const double> b,
                             std::size_t block_size) {
  require_same_length(a, b, "ratio jackknife");
  if (block_size == 0) throw AnalysisError("ratio jackknife: block size 0, needs at least 1");
  const std::size_t blocks = a.size() / block_size;
  if (blocks < 2) {
    throw AnalysisError("ratio jackknife: " + std::to_string(a.size()) + " samples make " +
                        std::to_string(blocks) + " block(s) of " + std::to_string(block_size) +
                        ", needs at least 2");
  }
  const std::vector<double> sa = block_sums(a, block_size, blocks);
  const std::vector<double> sb = block_sums(b, block_size, blocks);
  const double total_a = std::accumulate(sa.begin(), sa.end(), 0.0);
  const double total_b = std::accumulate(sb.begin(), sb.end(), 0.0);
  std::vector<double> leave_one_out(blocks);
  for (std::size_t j = 0; j < blocks; ++j) {
    const double denominator = total_b - sb[j];
    if (denominator == 0) return std::numeric_limits<double>::quiet_NaN();
    leave_one_out[j] = (total_a - sa[j]) / denominator;
  }
  const double nb = static_cast<double>(blocks);
  const double mean = std::accumulate(leave_one_out.begin(), leave_one_out.end(), 0.0) / nb;
  double sum_sq = 0;
  for (double r : leave_one_out) sum_sq += (r - mean) * (r - mean);
  return std::sqrt((nb - 1) / nb * sum_sq);
}

RunEstimate ratio_of_means(std::span<const double> a, std::span<const double> b) {
  require_same_length(a, b, "ratio of means");
  detail::require_samples(a.size(), 2, "ratio of means");
  detail::require_finite(a, "numerator sample");
  detail::require_finite(b, "denominator sample");
  const BlockEstimate ba = block_average(a);
  const BlockEstimate bb = block_average(b);
  if (bb.mean == 0) throw AnalysisError("ratio of means: the mean of the denominator is 0");
  RunEstimate e;
  e.samples = a.size();
  e.value = ba.mean / bb.mean;
  e.block_size = std::max(ba.block_size, bb.block_size);
  e.blocks = a.size() / e.block_size;
  e.error = ratio_jackknife_error(a, b, e.block_size);
  e.error_of_error = e.error / std::sqrt(2.0 * (static_cast<double>(e.blocks) - 1));
  e.converged =
      ba.converged && bb.converged && e.blocks >= kMinPlateauBlocks && std::isfinite(e.error);
  return e;
}

}  // namespace jamscale::analysis
