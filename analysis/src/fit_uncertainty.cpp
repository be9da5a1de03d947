#include "jamscale/analysis/fit_uncertainty.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <string>

#include "fit_points.hpp"
#include "jamscale/analysis/error.hpp"

namespace jamscale::analysis {
namespace {

std::size_t parameters_of(const PowerLawModel& model) {
  return model.critical == CriticalPoint::kFree ? 3 : 2;
}

// The distinct x inside the window, sorted, with the number of points at each.
struct SortedAbscissae {
  std::vector<double> x;
  std::vector<std::size_t> count;
};

SortedAbscissae distinct_abscissae(const detail::FitPoints& p) {
  std::vector<double> xs = p.x;
  std::sort(xs.begin(), xs.end());
  SortedAbscissae s;
  for (double x : xs) {
    if (s.x.empty() || x != s.x.back()) {
      s.x.push_back(x);
      s.count.push_back(0);
    }
    ++s.count.back();
  }
  return s;
}

double median(std::vector<double> v) {
  std::sort(v.begin(), v.end());
  const std::size_t n = v.size();
  return n % 2 ? v[n / 2] : 0.5 * (v[n / 2 - 1] + v[n / 2]);
}

void summarise(WindowScan& scan) {
  std::vector<double> b, errors;
  for (const auto& f : scan.fits) {
    if (!f.converged()) continue;
    b.push_back(f.exponent);
    errors.push_back(f.exponent_error);
  }
  scan.failed = scan.fits.size() - b.size();
  if (b.empty()) throw AnalysisError("window scan: no window's fit converged");
  const auto [lo, hi] = std::minmax_element(b.begin(), b.end());
  scan.exponent_min = *lo;
  scan.exponent_max = *hi;
  scan.spread = *hi - *lo;
  scan.systematic_error = 0.5 * scan.spread;
  scan.median_window_error = median(errors);
  double mean = 0, m2 = 0;
  for (double v : b) mean += v / static_cast<double>(b.size());
  for (double v : b) m2 += (v - mean) * (v - mean);
  scan.exponent_std = b.size() > 1 ? std::sqrt(m2 / static_cast<double>(b.size() - 1)) : 0.0;
}

}  // namespace

WindowScan scan_fit_windows(const FitData& data, const PowerLawModel& model, const FitWindow& outer,
                            const ScanOptions& options) {
  const detail::FitPoints p = detail::select_points(data, outer);
  detail::require_enough_points(p, parameters_of(model), data, outer);
  const SortedAbscissae s = distinct_abscissae(p);
  WindowScan scan;
  scan.min_points = options.min_points != 0
                        ? options.min_points
                        : std::max(parameters_of(model) + 2, (p.size() + 1) / 2);
  const std::size_t needed = parameters_of(model) + (data.sigma_y.empty() ? 1 : 0);
  if (scan.min_points < needed) {
    throw AnalysisError("window scan: a minimum of " + std::to_string(scan.min_points) +
                        " points per window is below the " + std::to_string(needed) +
                        " the fit needs");
  }
  // Windows [x_(i), x_(j)], counted first so that an oversized scan is refused before any work.
  std::vector<std::pair<std::size_t, std::size_t>> windows;
  for (std::size_t i = 0; i < s.x.size(); ++i) {
    std::size_t points = 0;
    for (std::size_t j = i; j < s.x.size(); ++j) {
      points += s.count[j];
      if (points >= scan.min_points && j > i) windows.emplace_back(i, j);
      if (windows.size() > options.max_windows) {
        throw AnalysisError("window scan: more than " + std::to_string(options.max_windows) +
                            " windows of at least " + std::to_string(scan.min_points) +
                            " points among " + std::to_string(p.size()) +
                            "; narrow the window or raise the minimum number of points");
      }
    }
  }
  if (windows.empty()) {
    throw AnalysisError("window scan: no window holds at least " + std::to_string(scan.min_points) +
                        " points (" + std::to_string(p.size()) + " in the fit window)");
  }
  for (const auto& [i, j] : windows) {
    scan.fits.push_back(fit_power_law_model(data, model, FitWindow{s.x[i], s.x[j]}));
  }
  summarise(scan);
  return scan;
}

FitBootstrap bootstrap_power_law(const FitData& data, const PowerLawModel& model,
                                 const FitWindow& window, const BootstrapOptions& options) {
  const PowerLawFit main = fit_power_law_model(data, model, window);
  PowerLawModel resample_model = model;
  if (model.critical == CriticalPoint::kFree) {
    if (!main.converged()) {
      throw AnalysisError("bootstrap: the fit to the full sample did not converge (" +
                          std::string(to_string(main.status)) + ")");
    }
    resample_model.x_c = main.x_c;
  }
  const detail::FitPoints p = detail::select_points(data, window);
  std::vector<double> x = p.x, y(p.size()), sigma;
  for (std::size_t i = 0; i < p.size(); ++i) y[i] = data.y[p.index[i]];
  if (!data.sigma_y.empty()) {
    for (std::size_t i : p.index) sigma.push_back(data.sigma_y[i]);
  }
  const BootstrapStatistic statistic = [&](std::span<const std::size_t> idx) {
    const std::vector<double> rx = resample(x, idx), ry = resample(y, idx),
                              rs = sigma.empty() ? std::vector<double>{} : resample(sigma, idx);
    FitData d{rx, ry, rs, data.x_name, data.y_name, data.sigma_name};
    const PowerLawFit f = fit_power_law_model(d, resample_model);
    if (!f.converged()) throw AnalysisError("resample fit " + std::string(to_string(f.status)));
    return std::vector<double>{f.exponent, f.amplitude, f.x_c};
  };
  const BootstrapResult r = bootstrap(p.size(), statistic, options);
  FitBootstrap out;
  out.exponent_mean = r.mean[0];
  out.exponent_std = r.std[0];
  out.amplitude_mean = r.mean[1];
  out.amplitude_std = r.std[1];
  const bool free = model.critical == CriticalPoint::kFree;
  out.x_c_mean = free ? r.mean[2] : std::numeric_limits<double>::quiet_NaN();
  out.x_c_std = free ? r.std[2] : std::numeric_limits<double>::quiet_NaN();
  out.resamples = r.resamples;
  out.failed = r.failed;
  out.seed = options.seed;
  return out;
}

}  // namespace jamscale::analysis
