#include "jamscale/analysis/force_distribution.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <string>

#include "jamscale/analysis/bootstrap.hpp"
#include "jamscale/analysis/error.hpp"

namespace jamscale::analysis {
namespace {

/// Evaluation points of the cumulative per fit (see theta_between).
constexpr std::size_t kFitPoints = 16;
/// Fewest forces in the halved window of the window systematic.
constexpr std::size_t kSystematicPoints = 10;

/// The pooled, sorted forces of the packings listed in `which`.
std::vector<double> pooled(std::span<const std::vector<double>> packings,
                           std::span<const std::size_t> which) {
  std::vector<double> all;
  for (std::size_t p : which) all.insert(all.end(), packings[p].begin(), packings[p].end());
  std::sort(all.begin(), all.end());
  return all;
}

/// The least-squares slope of ln C_k against ln x_(k) over the sorted forces in [lo, hi], minus 1.
double theta_between(const std::vector<double>& x, double lo, double hi, std::size_t min_points) {
  const double n = double(x.size());
  const auto first = std::lower_bound(x.begin(), x.end(), lo);
  const auto last = std::upper_bound(x.begin(), x.end(), hi);
  const auto count = last > first ? std::size_t(last - first) : std::size_t(0);
  if (count < min_points || lo <= 0.0) {
    throw AnalysisError("small_force_exponent: " + std::to_string(count) +
                        " forces in the window [" + std::to_string(lo) + ", " + std::to_string(hi) +
                        "], at least " + std::to_string(min_points) +
                        " needed (more packings, or a larger upper_fraction)");
  }
  // kFitPoints evaluation points evenly spaced in ln x: each stretch of ln x weighs the same
  // (the forces themselves crowd the top of the window, where the law bends).
  double su = 0, sv = 0, suu = 0, suv = 0;
  for (std::size_t q = 0; q < kFitPoints; ++q) {
    const double u = std::log(lo) + (std::log(hi) - std::log(lo)) * double(q) / (kFitPoints - 1);
    const auto below = std::upper_bound(x.begin(), x.end(), std::exp(u)) - x.begin();
    const double v = std::log((double(below) - 0.5) / n);
    su += u;
    sv += v;
    suu += u * u;
    suv += u * v;
  }
  const double m = double(kFitPoints);
  const double var = suu - su * su / m;
  if (!(var > 0.0)) throw AnalysisError("small_force_exponent: all forces of the window are equal");
  return (suv - su * sv / m) / var - 1.0;
}

struct Window {
  double lo = 0.0, hi = 0.0;
};

Window window_of(const std::vector<double>& x, const SmallForceOptions& o) {
  const auto k_hi = std::size_t(std::ceil(o.upper_fraction * double(x.size())));
  return {x[o.lowest_count - 1], x[std::min(std::max(k_hi, std::size_t(1)), x.size()) - 1]};
}

/// Fraction of the sorted forces strictly below x.
double cumulative(const std::vector<double>& x, double at) {
  return double(std::lower_bound(x.begin(), x.end(), at) - x.begin()) / double(x.size());
}

double local_theta(const std::vector<double>& x, double at) {
  const double lower = cumulative(x, at / std::sqrt(2.0)),
               upper = cumulative(x, at * std::sqrt(2.0));
  if (!(lower > 0.0)) throw AnalysisError("small_force_exponent: empty local-slope bin");
  return std::log(upper / lower) / std::log(2.0) - 1.0;
}

/// The statistic of one (re)sample: θ, θ_lower − θ_upper, the local θ at each grid point.
std::vector<double> statistic(const std::vector<double>& x, const std::vector<double>& grid,
                              const SmallForceOptions& o, std::size_t min_points) {
  const Window w = window_of(x, o);
  const double mid = std::sqrt(w.lo * w.hi);
  std::vector<double> out{theta_between(x, w.lo, w.hi, min_points),
                          theta_between(x, w.lo, mid, 3) - theta_between(x, mid, w.hi, 3)};
  for (double g : grid) out.push_back(local_theta(x, g));
  return out;
}

void validate(std::span<const std::vector<double>> packings, const SmallForceOptions& o) {
  if (packings.size() < std::max<std::size_t>(o.min_packings, 2)) {
    throw AnalysisError("small_force_exponent: " + std::to_string(packings.size()) +
                        " packings, at least " + std::to_string(o.min_packings) +
                        " needed (the error is a bootstrap over packings)");
  }
  if (o.lowest_count < 1 || !(o.upper_fraction > 0.0 && o.upper_fraction <= 1.0)) {
    throw AnalysisError(
        "small_force_exponent: lowest_count must be ≥ 1 and upper_fraction in (0, 1]");
  }
  for (std::size_t p = 0; p < packings.size(); ++p) {
    for (double x : packings[p]) {
      if (!std::isfinite(x) || x < 0.0) {
        throw AnalysisError("small_force_exponent: packing " + std::to_string(p) +
                                " has the force " + std::to_string(x) + " (need finite, ≥ 0)",
                            p);
      }
    }
  }
}

}  // namespace

SmallForceExponent small_force_exponent(std::span<const std::vector<double>> packings,
                                        const SmallForceOptions& o) {
  validate(packings, o);
  std::vector<std::size_t> all(packings.size());
  for (std::size_t p = 0; p < all.size(); ++p) all[p] = p;
  const std::vector<double> x = pooled(packings, all);

  SmallForceExponent r;
  r.packings = packings.size();
  r.contacts = x.size();
  if (x.size() < std::max(o.min_in_window, o.lowest_count)) {
    throw AnalysisError("small_force_exponent: " + std::to_string(x.size()) +
                        " forces over all packings, at least " +
                        std::to_string(std::max(o.min_in_window, o.lowest_count)) + " needed");
  }
  const Window w = window_of(x, o);
  if (!(w.lo > 0.0)) {
    throw AnalysisError("small_force_exponent: at least " + std::to_string(o.lowest_count) +
                        " forces are zero: no small-force power law to fit");
  }
  r.x_lo = w.lo;
  r.x_hi = w.hi;
  r.in_window = std::size_t(std::upper_bound(x.begin(), x.end(), w.hi) -
                            std::lower_bound(x.begin(), x.end(), w.lo));

  r.theta = theta_between(x, w.lo, w.hi, o.min_in_window);
  if (r.theta > o.max_theta) {
    // No power law to speak of: θ of the window is reported, without errors (they would be the
    // errors of a number that means nothing).
    r.sigma = r.sigma_bootstrap = r.sigma_window = std::numeric_limits<double>::quiet_NaN();
    r.verdict = SmallForceVerdict::kNoPowerLaw;
    r.reason = "theta " + std::to_string(r.theta) + " over the window [" + std::to_string(w.lo) +
               ", " + std::to_string(w.hi) + "] exceeds " + std::to_string(o.max_theta) +
               ": the cumulative rises faster than a small-force power law (a gap?)";
    return r;
  }

  const double first = w.lo * std::sqrt(2.0), last = 2.0 * w.hi;
  std::vector<double> grid;
  for (std::size_t k = 0; k < o.slope_points && last > first; ++k) {
    const double t = o.slope_points > 1 ? double(k) / double(o.slope_points - 1) : 0.0;
    grid.push_back(first * std::pow(last / first, t));
  }

  const std::vector<double> estimate = statistic(x, grid, o, o.min_in_window);
  const double mid = std::sqrt(w.lo * w.hi);
  r.theta_lower_half = theta_between(x, w.lo, mid, 3);
  r.theta_upper_half = theta_between(x, mid, w.hi, 3);
  // The systematic's windows need fewer forces than the estimate's: the halved one holds about
  // 2^{−(1+θ)} of them.
  r.theta_x_hi_half = theta_between(x, w.lo, 0.5 * w.hi, kSystematicPoints);
  r.theta_x_hi_double = theta_between(x, w.lo, 2.0 * w.hi, kSystematicPoints);
  r.sigma_window =
      std::max(std::abs(r.theta_x_hi_half - r.theta), std::abs(r.theta_x_hi_double - r.theta));

  // A resample whose window holds too few points counts as failed (AnalysisError), not fatal;
  // its size limit is 3 points so that only a truly degenerate resample fails.
  const BootstrapResult b = bootstrap(packings.size(),
                                      [&](std::span<const std::size_t> which) {
                                        return statistic(pooled(packings, which), grid, o, 3);
                                      },
                                      {o.resamples, o.seed});
  r.sigma_bootstrap = b.std[0];
  r.sigma_drift = b.std[1];
  r.resamples = b.resamples;
  r.failed = b.failed;
  r.sigma = std::hypot(r.sigma_bootstrap, r.sigma_window);
  for (std::size_t k = 0; k < grid.size(); ++k) {
    const auto below =
        std::size_t(cumulative(x, grid[k] / std::sqrt(2.0)) * double(x.size()) + 0.5);
    r.local.push_back({grid[k], estimate[2 + k], b.std[2 + k], below});
  }

  if (std::abs(estimate[1]) > o.drift_sigmas * r.sigma_drift + o.drift_tolerance) {
    r.verdict = SmallForceVerdict::kNoPowerLaw;
    r.reason = "theta drifts across the window: " + std::to_string(r.theta_lower_half) +
               " (lower half) against " + std::to_string(r.theta_upper_half) +
               " (upper half), bootstrap sigma of the difference " + std::to_string(r.sigma_drift);
  }
  return r;
}

}  // namespace jamscale::analysis
