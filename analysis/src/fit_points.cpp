#include "fit_points.hpp"

#include <algorithm>
#include <cmath>
#include <string>

#include "jamscale/analysis/error.hpp"
#include "validation.hpp"

namespace jamscale::analysis::detail {
namespace {

std::string point_name(const FitData& d, std::size_t i) {
  return "point " + std::to_string(i) + " (" + std::string(d.x_name) + " = " + show(d.x[i]) + ")";
}

std::string window_text(const FitWindow& w) {
  return "[" + show(w.xmin) + ", " + show(w.xmax) + "]";
}

void validate_shape(const FitData& d, const FitWindow& window) {
  if (d.y.size() != d.x.size() || (!d.sigma_y.empty() && d.sigma_y.size() != d.x.size())) {
    throw AnalysisError("fit: " + std::string(d.x_name) + ", " + std::string(d.y_name) +
                        (d.sigma_y.empty() ? "" : ", " + std::string(d.sigma_name)) +
                        " have different lengths (" + std::to_string(d.x.size()) + ", " +
                        std::to_string(d.y.size()) +
                        (d.sigma_y.empty() ? "" : ", " + std::to_string(d.sigma_y.size())) + ")");
  }
  if (std::isnan(window.xmin) || std::isnan(window.xmax) || !(window.xmin < window.xmax)) {
    throw AnalysisError("fit window " + window_text(window) + ": needs xmin < xmax");
  }
}

}  // namespace

FitPoints select_points(const FitData& d, const FitWindow& window) {
  validate_shape(d, window);
  require_finite(d.x, d.x_name);
  FitPoints p;
  p.error_model = d.sigma_y.empty() ? ErrorModel::kScatter : ErrorModel::kGivenSigma;
  for (std::size_t i = 0; i < d.x.size(); ++i) {
    if (!window.contains(d.x[i])) continue;
    const double y = d.y[i];
    if (!(std::isfinite(y) && y > 0)) {
      throw AnalysisError(point_name(d, i) + ": " + std::string(d.y_name) + " = " + show(y) +
                              " must be finite and > 0 (log–log fit)",
                          i);
    }
    double w = 1;
    if (!d.sigma_y.empty()) {
      const double s = d.sigma_y[i];
      if (!(std::isfinite(s) && s > 0)) {
        throw AnalysisError(point_name(d, i) + ": " + std::string(d.sigma_name) + " = " + show(s) +
                                " must be finite and > 0",
                            i);
      }
      w = (y / s) * (y / s);  // 1/σ_v² with σ_v = σ_y/y
    }
    p.x.push_back(d.x[i]);
    p.v.push_back(std::log(y));
    p.w.push_back(w);
    p.index.push_back(i);
  }
  return p;
}

void require_enough_points(const FitPoints& p, std::size_t parameters, const FitData& d,
                           const FitWindow& window) {
  const bool scatter = p.error_model == ErrorModel::kScatter;
  const std::size_t needed = parameters + (scatter ? 1 : 0);
  bool distinct = false;
  if (p.size() >= 2) {
    const auto [lo, hi] = std::minmax_element(p.x.begin(), p.x.end());
    distinct = *lo < *hi;
  }
  if (p.size() < needed || !distinct) {
    throw AnalysisError(
        "fit of " + std::string(d.y_name) + " against " + std::string(d.x_name) + " in window " +
        window_text(window) + ": " + std::to_string(p.size()) + " points" +
        (distinct || p.size() < 2 ? "" : " with a single x") + ", needs at least " +
        std::to_string(needed) + " with distinct x (" + std::to_string(parameters) + " parameters" +
        (scatter ? ", plus one: without errors of y they come from the scatter" : "") + ")");
  }
}

int side_of_critical(const FitPoints& p, double x_c, const FitData& d, const char* role) {
  const auto [lo, hi] = std::minmax_element(p.x.begin(), p.x.end());
  if (std::isfinite(x_c) && x_c > *hi) return +1;
  if (std::isfinite(x_c) && x_c < *lo) return -1;
  throw AnalysisError(
      std::string(role) + " " + show(x_c) + " is not beyond the " + std::string(d.x_name) +
      " range [" + show(*lo) + ", " + show(*hi) +
      "] of the fit window: every point must lie on one side of the critical point");
}

double error_scale(double chi2, std::size_t dof, ErrorModel model) {
  if (dof == 0) return 1;
  const double r = std::sqrt(chi2 / static_cast<double>(dof));
  return model == ErrorModel::kScatter ? r : std::max(1.0, r);
}

void describe_points(PowerLawFit& fit, const FitPoints& p, const FitWindow& window) {
  const auto [lo, hi] = std::minmax_element(p.x.begin(), p.x.end());
  fit.window = window;
  fit.x_first = *lo;
  fit.x_last = *hi;
  fit.points = p.size();
  fit.error_model = p.error_model;
  fit.dof = p.size() - fit.parameters();
}

}  // namespace jamscale::analysis::detail
