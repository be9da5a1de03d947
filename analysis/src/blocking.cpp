#include "jamscale/analysis/blocking.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <numeric>
#include <optional>

#include "validation.hpp"

namespace jamscale::analysis {
namespace {

double mean_of(std::span<const double> x) {
  return std::accumulate(x.begin(), x.end(), 0.0) / static_cast<double>(x.size());
}

// σ_k and δσ_k of one level from its block means m (Flyvbjerg–Petersen Eqs. (27)–(28)).
BlockLevel level_row(int level, std::span<const double> m) {
  const double mbar = mean_of(m);
  double c0 = 0;
  for (double v : m) c0 += (v - mbar) * (v - mbar);
  const auto n = static_cast<double>(m.size());
  c0 /= n;
  const double error = std::sqrt(c0 / (n - 1));
  return {level, std::size_t{1} << level, m.size(), error, error / std::sqrt(2 * (n - 1))};
}

std::vector<BlockLevel> blocking_table(std::span<const double> x) {
  std::vector<double> m(x.begin(), x.end());
  std::vector<BlockLevel> rows;
  for (int level = 0; m.size() >= 2; ++level) {
    rows.push_back(level_row(level, m));
    for (std::size_t i = 0; i < m.size() / 2; ++i) m[i] = 0.5 * (m[2 * i] + m[2 * i + 1]);
    m.resize(m.size() / 2);
  }
  return rows;
}

// The plateau rule of blocking.hpp over rows [0, usable): the smallest k whose next
// kPlateauLevels rows exist and satisfy σ_{k+i} ≤ σ_k + δσ_{k+i}.
std::optional<std::size_t> plateau(std::span<const BlockLevel> rows, std::size_t usable) {
  for (std::size_t k = 0; k + kPlateauLevels < usable; ++k) {
    bool flat = true;
    for (std::size_t j = k + 1; j <= k + kPlateauLevels; ++j) {
      flat = flat && rows[j].error <= rows[k].error + rows[j].error_of_error;
    }
    if (flat) return k;
  }
  return std::nullopt;
}

std::size_t largest_error(std::span<const BlockLevel> rows, std::size_t usable) {
  const auto it = std::max_element(rows.begin(), rows.begin() + static_cast<std::ptrdiff_t>(usable),
                                   [](const auto& a, const auto& b) { return a.error < b.error; });
  return static_cast<std::size_t>(it - rows.begin());
}

}  // namespace

double BlockEstimate::statistical_inefficiency() const {
  const double s0 = naive_error();
  if (s0 == 0) return std::numeric_limits<double>::quiet_NaN();
  return (error / s0) * (error / s0);
}

BlockEstimate block_average(std::span<const double> x) {
  detail::require_samples(x.size(), 2, "block average");
  detail::require_finite(x, "sample");
  BlockEstimate e;
  e.samples = x.size();
  e.mean = mean_of(x);
  e.levels = blocking_table(x);
  // Levels are ordered by decreasing block count, so the usable ones are a prefix.
  const auto usable = static_cast<std::size_t>(
      std::count_if(e.levels.begin(), e.levels.end(),
                    [](const BlockLevel& r) { return r.blocks >= kMinPlateauBlocks; }));
  const auto chosen = plateau(e.levels, usable);
  e.converged = chosen.has_value();
  const std::size_t k =
      chosen ? *chosen : largest_error(e.levels, usable >= 2 ? usable : e.levels.size());
  const BlockLevel& row = e.levels[k];
  e.level = row.level;
  e.block_size = row.block_size;
  e.error = row.error;
  e.error_of_error = row.error_of_error;
  return e;
}

}  // namespace jamscale::analysis
