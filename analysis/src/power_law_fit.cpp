#include "jamscale/analysis/power_law_fit.hpp"

#include <gsl/gsl_fit.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <string>

#include "fit_points.hpp"
#include "gsl_support.hpp"
#include "jamscale/analysis/error.hpp"
#include "validation.hpp"

namespace jamscale::analysis {
namespace {

// ln A + b ln u fitted to v with weights w (gsl_fit_wlinear); the errors scaled as documented.
PowerLawFit log_linear_fit(const detail::FitPoints& p, std::span<const double> u,
                           CriticalPoint critical, const FitWindow& window) {
  detail::use_gsl_without_abort();
  std::vector<double> log_u(u.size());
  for (std::size_t i = 0; i < u.size(); ++i) log_u[i] = std::log(u[i]);
  double c0, c1, cov00, cov01, cov11, chi2;
  detail::check_gsl(gsl_fit_wlinear(log_u.data(), 1, p.w.data(), 1, p.v.data(), 1, p.size(), &c0,
                                    &c1, &cov00, &cov01, &cov11, &chi2),
                    "power-law fit (gsl_fit_wlinear)");
  PowerLawFit fit;
  fit.critical = critical;
  detail::describe_points(fit, p, window);
  fit.chi2 = chi2;
  fit.error_scale = detail::error_scale(chi2, fit.dof, p.error_model);
  fit.log_amplitude = c0;
  fit.log_amplitude_error = fit.error_scale * std::sqrt(cov00);
  fit.amplitude = std::exp(c0);
  fit.amplitude_error = fit.amplitude * fit.log_amplitude_error;
  fit.exponent = c1;
  fit.exponent_error = fit.error_scale * std::sqrt(cov11);
  return fit;
}

}  // namespace

double PowerLawFit::chi2_per_dof() const {
  return dof == 0 ? std::numeric_limits<double>::quiet_NaN() : chi2 / static_cast<double>(dof);
}

std::string_view to_string(FitStatus status) {
  switch (status) {
    case FitStatus::kConverged:
      return "converged";
    case FitStatus::kMaxIterations:
      return "max-iterations";
    case FitStatus::kNoProgress:
      return "no-progress";
    case FitStatus::kIllConditioned:
      return "ill-conditioned";
    case FitStatus::kCriticalRunaway:
      return "critical-runaway";
    case FitStatus::kCriticalUndetermined:
      return "critical-undetermined";
  }
  return "unknown";
}

PowerLawFit fit_power_law(const FitData& data, const FitWindow& window) {
  const detail::FitPoints p = detail::select_points(data, window);
  detail::require_enough_points(p, 2, data, window);
  for (std::size_t i = 0; i < p.size(); ++i) {
    if (!(p.x[i] > 0)) {
      throw AnalysisError("point " + std::to_string(p.index[i]) + ": " + std::string(data.x_name) +
                              " = " + detail::show(p.x[i]) +
                              " must be > 0 for y = A x^b (log–log fit); give a critical value "
                              "for y = A |x − x_c|^b",
                          p.index[i]);
    }
  }
  return log_linear_fit(p, p.x, CriticalPoint::kNone, window);
}

PowerLawFit fit_power_law_fixed_critical(const FitData& data, double x_c, const FitWindow& window) {
  const detail::FitPoints p = detail::select_points(data, window);
  detail::require_enough_points(p, 2, data, window);
  detail::side_of_critical(p, x_c, data, "critical value x_c =");
  std::vector<double> u(p.size());
  for (std::size_t i = 0; i < p.size(); ++i) u[i] = std::abs(p.x[i] - x_c);
  PowerLawFit fit = log_linear_fit(p, u, CriticalPoint::kFixed, window);
  fit.x_c = x_c;
  fit.x_c_error = 0;
  return fit;
}

double profile_critical_guess(const FitData& data, const FitWindow& window) {
  const detail::FitPoints p = detail::select_points(data, window);
  detail::require_enough_points(p, 2, data, window);
  const auto [lo, hi] = std::minmax_element(p.x.begin(), p.x.end());
  const double span = *hi - *lo;
  double best = std::numeric_limits<double>::quiet_NaN();
  double best_chi2 = std::numeric_limits<double>::infinity();
  std::vector<double> u(p.size());
  for (const double side : {-1.0, 1.0}) {
    const double edge = side > 0 ? *hi : *lo;
    for (int step = -30; step <= 10; ++step) {
      const double x_c = edge + side * span * std::pow(10.0, 0.1 * step);
      for (std::size_t i = 0; i < p.size(); ++i) u[i] = std::abs(p.x[i] - x_c);
      const double chi2 = log_linear_fit(p, u, CriticalPoint::kFixed, window).chi2;
      if (chi2 < best_chi2) {
        best_chi2 = chi2;
        best = x_c;
      }
    }
  }
  return best;
}

PowerLawFit fit_power_law_model(const FitData& data, const PowerLawModel& model,
                                const FitWindow& window) {
  switch (model.critical) {
    case CriticalPoint::kNone:
      return fit_power_law(data, window);
    case CriticalPoint::kFixed:
      if (!model.x_c) throw AnalysisError("fit with a fixed critical point: no x_c given");
      return fit_power_law_fixed_critical(data, *model.x_c, window);
    case CriticalPoint::kFree:
      return fit_power_law_critical(data, model.x_c, window);
  }
  throw AnalysisError("fit: unknown model");
}

}  // namespace jamscale::analysis
