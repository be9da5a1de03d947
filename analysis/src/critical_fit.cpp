// y = A |x − x_c|^b with x_c free (power_law_fit.hpp): trust-region Levenberg–Marquardt in
// (ln A, b, s), x_c = x_edge + side·e^s.

#include <gsl/gsl_blas.h>
#include <gsl/gsl_matrix.h>
#include <gsl/gsl_multifit_nlinear.h>
#include <gsl/gsl_vector.h>

#include <algorithm>
#include <cmath>
#include <memory>

#include "fit_points.hpp"
#include "gsl_support.hpp"
#include "jamscale/analysis/power_law_fit.hpp"

namespace jamscale::analysis {
namespace {

constexpr std::size_t kParameters = 3;  // ln A, b, s
constexpr std::size_t kMaxIterations = 500;
constexpr double kStepTolerance = 1e-10;      // xtol: relative parameter change
constexpr double kGradientTolerance = 1e-10;  // gtol: scaled gradient
constexpr double kMinReciprocalCondition = 1e-12;
constexpr double kRunawayFactor = 100;  // |x_c − x_edge| beyond this × the data span: runaway

// The problem as the residual callbacks see it.
struct Problem {
  const detail::FitPoints* points;
  double edge;  // x_edge, the point nearest to x_c
  double side;  // +1: x_c above the data, −1: below
  // |x_i − x_c| = side (x_c − x_i) = side (x_edge − x_i) + e^s ≥ e^s > 0.
  double distance(std::size_t i, double e_s) const { return side * (edge - points->x[i]) + e_s; }
};

int residuals(const gsl_vector* par, void* data, gsl_vector* f) {
  const auto& pr = *static_cast<const Problem*>(data);
  const double log_a = gsl_vector_get(par, 0), b = gsl_vector_get(par, 1);
  const double e_s = std::exp(gsl_vector_get(par, 2));
  for (std::size_t i = 0; i < pr.points->size(); ++i) {
    const double model = log_a + b * std::log(pr.distance(i, e_s));
    const double r = std::sqrt(pr.points->w[i]) * (pr.points->v[i] - model);
    if (!std::isfinite(r)) return GSL_EDOM;
    gsl_vector_set(f, i, r);
  }
  return GSL_SUCCESS;
}

int jacobian(const gsl_vector* par, void* data, gsl_matrix* jac) {
  const auto& pr = *static_cast<const Problem*>(data);
  const double b = gsl_vector_get(par, 1);
  const double e_s = std::exp(gsl_vector_get(par, 2));
  for (std::size_t i = 0; i < pr.points->size(); ++i) {
    const double sw = std::sqrt(pr.points->w[i]);
    const double d = pr.distance(i, e_s);
    gsl_matrix_set(jac, i, 0, -sw);
    gsl_matrix_set(jac, i, 1, -sw * std::log(d));
    gsl_matrix_set(jac, i, 2, -sw * b * e_s / d);
  }
  return GSL_SUCCESS;
}

struct WorkspaceFree {
  void operator()(gsl_multifit_nlinear_workspace* w) const { gsl_multifit_nlinear_free(w); }
};
struct VectorFree {
  void operator()(gsl_vector* v) const { gsl_vector_free(v); }
};
struct MatrixFree {
  void operator()(gsl_matrix* m) const { gsl_matrix_free(m); }
};

FitStatus status_of_driver(int status) {
  switch (status) {
    case GSL_SUCCESS:
      return FitStatus::kConverged;
    case GSL_EMAXITER:
      return FitStatus::kMaxIterations;
    default:
      return FitStatus::kNoProgress;  // GSL_ENOPROG, or residuals became non-finite
  }
}

// Covariance-based errors and the b–x_c correlation at the solution.
void set_errors(PowerLawFit& fit, const gsl_matrix* jac, double side, double e_s) {
  std::unique_ptr<gsl_matrix, MatrixFree> cov(
      detail::check_alloc(gsl_matrix_alloc(kParameters, kParameters), "critical fit covariance"));
  detail::check_gsl(gsl_multifit_nlinear_covar(jac, 0.0, cov.get()), "critical fit covariance");
  const double s = fit.error_scale;
  const auto var = [&](std::size_t i) { return gsl_matrix_get(cov.get(), i, i); };
  fit.log_amplitude_error = s * std::sqrt(var(0));
  fit.amplitude_error = fit.amplitude * fit.log_amplitude_error;
  fit.exponent_error = s * std::sqrt(var(1));
  fit.x_c_error = e_s * s * std::sqrt(var(2));  // delta method, dx_c/ds = side·e^s
  fit.exponent_x_c_correlation =
      side * gsl_matrix_get(cov.get(), 1, 2) / std::sqrt(var(1) * var(2));
}

// Runs trust-region LM from `start` (ln A, b, s); returns the workspace and the driver status.
struct Solution {
  std::unique_ptr<gsl_multifit_nlinear_workspace, WorkspaceFree> work;
  int driver_status = GSL_SUCCESS;
};

// The residual callbacks of `problem`. The workspace keeps a pointer to this struct: it must
// outlive every use of the workspace.
gsl_multifit_nlinear_fdf callbacks(Problem& problem) {
  gsl_multifit_nlinear_fdf fdf{};
  fdf.f = residuals;
  fdf.df = jacobian;
  fdf.n = problem.points->size();
  fdf.p = kParameters;
  fdf.params = &problem;
  return fdf;
}

Solution solve(gsl_multifit_nlinear_fdf& fdf, const Problem& problem, const PowerLawFit& start,
               double guess) {
  std::unique_ptr<gsl_vector, VectorFree> par(
      detail::check_alloc(gsl_vector_alloc(kParameters), "critical fit parameters"));
  gsl_vector_set(par.get(), 0, start.log_amplitude);
  gsl_vector_set(par.get(), 1, start.exponent);
  gsl_vector_set(par.get(), 2, std::log(std::abs(guess - problem.edge)));
  const gsl_multifit_nlinear_parameters params = gsl_multifit_nlinear_default_parameters();
  Solution sol;
  sol.work.reset(detail::check_alloc(
      gsl_multifit_nlinear_alloc(gsl_multifit_nlinear_trust, &params, fdf.n, fdf.p),
      "critical fit workspace"));
  detail::check_gsl(gsl_multifit_nlinear_init(par.get(), &fdf, sol.work.get()),
                    "critical fit: initial point");
  int info = 0;
  sol.driver_status =
      gsl_multifit_nlinear_driver(kMaxIterations, kStepTolerance, kGradientTolerance, 0.0, nullptr,
                                  nullptr, &info, sol.work.get());
  // GSL's driver reports a start that is already optimal (no step lowers χ², e.g. exact data and
  // an exact guess) as EMAXITER; the convergence test at the final point tells the two apart.
  if (sol.driver_status != GSL_SUCCESS &&
      gsl_multifit_nlinear_test(kStepTolerance, kGradientTolerance, 0.0, &info, sol.work.get()) ==
          GSL_SUCCESS) {
    sol.driver_status = GSL_SUCCESS;
  }
  return sol;
}

// Parameters, χ² and status of the solution, before the checks on the result.
void read_solution(PowerLawFit& fit, const Solution& sol, const Problem& problem) {
  const gsl_vector* x = gsl_multifit_nlinear_position(sol.work.get());
  fit.iterations = gsl_multifit_nlinear_niter(sol.work.get());
  fit.status = status_of_driver(sol.driver_status);
  fit.log_amplitude = gsl_vector_get(x, 0);
  fit.amplitude = std::exp(fit.log_amplitude);
  fit.exponent = gsl_vector_get(x, 1);
  fit.x_c = problem.edge + problem.side * std::exp(gsl_vector_get(x, 2));
  const gsl_vector* f = gsl_multifit_nlinear_residual(sol.work.get());
  detail::check_gsl(gsl_blas_ddot(f, f, &fit.chi2), "critical fit: chi2");
  fit.error_scale = detail::error_scale(fit.chi2, fit.dof, fit.error_model);
}

void clear_errors(PowerLawFit& fit) {
  fit.amplitude_error = fit.log_amplitude_error = fit.exponent_error = fit.x_c_error =
      fit.exponent_x_c_correlation = PowerLawFit::kNaN;
}

// The checks of power_law_fit.hpp on a solution the solver accepted, then its errors.
void check_and_set_errors(PowerLawFit& fit, const Solution& sol, const Problem& problem) {
  const double e_s = std::exp(gsl_vector_get(gsl_multifit_nlinear_position(sol.work.get()), 2));
  double rcond = 0;
  detail::check_gsl(gsl_multifit_nlinear_rcond(&rcond, sol.work.get()), "critical fit: condition");
  if (!(rcond >= kMinReciprocalCondition)) {
    fit.status = FitStatus::kIllConditioned;
  } else if (e_s > kRunawayFactor * (fit.x_last - fit.x_first)) {
    fit.status = FitStatus::kCriticalRunaway;
  } else {
    set_errors(fit, gsl_multifit_nlinear_jac(sol.work.get()), problem.side, e_s);
    if (!(fit.x_c_error < e_s)) fit.status = FitStatus::kCriticalUndetermined;
    return;
  }
  clear_errors(fit);
}

}  // namespace

PowerLawFit fit_power_law_critical(const FitData& data, std::optional<double> x_c_guess,
                                   const FitWindow& window) {
  detail::use_gsl_without_abort();
  const detail::FitPoints p = detail::select_points(data, window);
  detail::require_enough_points(p, kParameters, data, window);
  const double guess = x_c_guess ? *x_c_guess : profile_critical_guess(data, window);
  const int side = detail::side_of_critical(p, guess, data, "x_c guess");
  const auto [lo, hi] = std::minmax_element(p.x.begin(), p.x.end());
  Problem problem{&p, side > 0 ? *hi : *lo, static_cast<double>(side)};
  gsl_multifit_nlinear_fdf fdf = callbacks(problem);
  const Solution sol =
      solve(fdf, problem, fit_power_law_fixed_critical(data, guess, window), guess);

  PowerLawFit fit;
  fit.critical = CriticalPoint::kFree;
  detail::describe_points(fit, p, window);
  read_solution(fit, sol, problem);
  if (fit.converged()) {
    check_and_set_errors(fit, sol, problem);
  } else {
    clear_errors(fit);
  }
  return fit;
}

}  // namespace jamscale::analysis
