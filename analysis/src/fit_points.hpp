#pragma once
// The validated points of a fit inside its window, in log–log form; shared by the linear and the
// nonlinear power-law fits.

#include <cstddef>
#include <vector>

#include "jamscale/analysis/power_law_fit.hpp"

namespace jamscale::analysis::detail {

/// Points of `data` inside `window`: x as given, v = ln y and the weight w = 1/σ_v² (σ_v = σ_y/y;
/// w = 1 when σ_y is not given). `index` maps back to the caller's arrays.
struct FitPoints {
  std::vector<double> x, v, w;
  std::vector<std::size_t> index;
  ErrorModel error_model = ErrorModel::kGivenSigma;
  std::size_t size() const { return x.size(); }
};

/// Validates the data (equal lengths; every x finite; inside the window y > 0 and finite, σ_y > 0
/// and finite) and the window, and selects the points. Throws AnalysisError naming the point.
FitPoints select_points(const FitData& data, const FitWindow& window);

/// Throws unless the points suffice for `parameters` parameters (one more without σ_y, whose
/// errors come from the scatter) and have at least two distinct x.
void require_enough_points(const FitPoints& p, std::size_t parameters, const FitData& data,
                           const FitWindow& window);

/// The side of x_c with respect to all points: +1 if every x < x_c, −1 if every x > x_c; throws
/// (naming x_c, the data range and `role`, e.g. "x_c guess") if x_c is not beyond one end.
int side_of_critical(const FitPoints& p, double x_c, const FitData& data, const char* role);

/// The error scale s of power_law_fit.hpp.
double error_scale(double chi2, std::size_t dof, ErrorModel model);

/// Fills the fields of `fit` that describe the points and the window.
void describe_points(PowerLawFit& fit, const FitPoints& p, const FitWindow& window);

}  // namespace jamscale::analysis::detail
