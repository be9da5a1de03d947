#pragma once
/// \file power_law_fit.hpp
/// Weighted power-law fits y = A x^b and y = A |x − x_c|^b, the forms of every scaling relation of
/// the paper (e.g. η/η0 ∼ (φ_c − φ)^{−2.84}, δz ∼ 𝓙^{0.30}; theory/exponents.hpp).
///
/// All fits are least squares in log–log: v_i = ln y_i is fitted by ln A + b ln u_i with
/// u_i = x_i (plain) or u_i = |x_i − x_c| (critical), weights w_i = 1/σ_{v,i}² where
/// σ_{v,i} = σ_{y,i}/y_i (first-order propagation of the 1σ error of y). So every y in the window
/// must be > 0, and the fits minimise χ² = Σ_i w_i (v_i − ln A − b ln u_i)².
///
/// Errors (1σ) are the square roots of the covariance diagonal, scaled by
///     s = max(1, √(χ²/dof))   when σ_y is given (dof > 0): a fit worse than its error bars says
///                             inflates the errors (the PDG scale factor), a better one never
///                             shrinks them;
///     s = √(χ²/dof)           when σ_y is not given: unit weights, and the error comes from the
///                             scatter about the fit (χ² is then the residual sum of squares of
///                             ln y).
/// A's error is A·σ_lnA (linear propagation; ln A's error is reported too).
///
/// The fit window [xmin, xmax] is on x (not on |x − x_c|) and inclusive. Every x must be finite;
/// y and σ_y are checked only inside the window (a y ≤ 0 outside it is legitimate data).

#include <cstddef>
#include <limits>
#include <optional>
#include <span>
#include <string_view>

namespace jamscale::analysis {

/// A closed interval of x; the default is the whole axis.
struct FitWindow {
  double xmin = -std::numeric_limits<double>::infinity();
  double xmax = std::numeric_limits<double>::infinity();
  bool contains(double x) const { return x >= xmin && x <= xmax; }
};

/// The data of a fit, as views. Invariant (checked by every fit): x, y and (when not empty) sigma_y
/// have the same length. The names appear in error messages (a main passes column names).
struct FitData {
  std::span<const double> x, y;
  std::span<const double> sigma_y;  ///< 1σ errors of y; empty: unknown (errors from the scatter)
  std::string_view x_name = "x", y_name = "y", sigma_name = "sigma_y";
};

/// Whether the power law is in x, in |x − x_c| with x_c given, or in |x − x_c| with x_c fitted.
enum class CriticalPoint { kNone, kFixed, kFree };

/// How a fit ended. Only kConverged results are estimates; the others are reported, not thrown,
/// because a window scan or a bootstrap counts them.
enum class FitStatus {
  kConverged,
  kMaxIterations,        ///< the nonlinear solver hit its iteration limit
  kNoProgress,           ///< the solver could not reduce χ² and the gradient test was not met
  kIllConditioned,       ///< the Jacobian is (numerically) rank deficient: parameters undetermined
  kCriticalRunaway,      ///< x_c ran away from the data (see fit_power_law_critical)
  kCriticalUndetermined  ///< σ(x_c) ≥ |x_c − x_edge|: the 1σ interval of x_c reaches the data
};
std::string_view to_string(FitStatus status);

/// How the errors were obtained (see the file comment).
enum class ErrorModel { kGivenSigma, kScatter };

/// The result of one fit. Invariants: points ≥ parameters; dof = points − parameters; x_first ≤
/// x_last are the extreme x used, inside `window`.
struct PowerLawFit {
  static constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

  CriticalPoint critical = CriticalPoint::kNone;
  double amplitude = 0, amplitude_error = 0;          ///< A and A·σ_lnA
  double log_amplitude = 0, log_amplitude_error = 0;  ///< ln A
  double exponent = 0, exponent_error = 0;            ///< b
  double x_c = kNaN;                                  ///< NaN for kNone
  double x_c_error = kNaN;                            ///< 0 when fixed, NaN for kNone
  double exponent_x_c_correlation = kNaN;             ///< kFree only
  double chi2 = 0;
  std::size_t dof = 0;
  double error_scale = 1;  ///< s, already applied to every error above
  ErrorModel error_model = ErrorModel::kGivenSigma;
  FitWindow window;                ///< as requested
  double x_first = 0, x_last = 0;  ///< the extreme x used
  std::size_t points = 0;
  FitStatus status = FitStatus::kConverged;
  std::size_t iterations = 0;  ///< of the nonlinear solver (0 for the linear fits)

  bool converged() const { return status == FitStatus::kConverged; }
  /// χ²/dof, NaN when dof = 0.
  double chi2_per_dof() const;
  /// Number of fitted parameters: 2, or 3 with x_c free.
  std::size_t parameters() const { return critical == CriticalPoint::kFree ? 3 : 2; }
};

/// y = A x^b: weighted linear least squares of ln y on ln x (gsl_fit_wlinear). Needs every x in
/// the window > 0, at least two distinct x, and at least 2 points with σ_y (3 without). Throws
/// AnalysisError naming the point, the value and the requirement otherwise.
PowerLawFit fit_power_law(const FitData& data, const FitWindow& window = {});

/// y = A |x − x_c|^b with x_c given: fit_power_law on u = |x − x_c|. Every x in the window must lie
/// strictly on one side of x_c (one branch of the singularity).
PowerLawFit fit_power_law_fixed_critical(const FitData& data, double x_c,
                                         const FitWindow& window = {});

/// y = A |x − x_c|^b with x_c free: nonlinear least squares in (ln A, b, x_c) by GSL's
/// trust-region Levenberg–Marquardt (gsl_multifit_nlinear). x_c is kept outside the data by the
/// parametrisation x_c = x_edge ± e^s, x_edge the point nearest to x_c, so the side of the
/// singularity is the side of the initial guess. The initial guess is `x_c_guess` or, when absent,
/// profile_critical_guess(); A and b start from the fixed-x_c fit at the guess. σ(x_c) = e^s σ(s)
/// (delta method). Needs at least 3 points with σ_y (4 without). The status is kConverged only if
///   - the solver met its tolerances (a start that is already optimal counts when GSL's
///     convergence test passes there),
///   - the Jacobian's reciprocal condition number is ≥ 1e-12 (else kIllConditioned),
///   - |x_c − x_edge| ≤ 100 (x_last − x_first) (further away |x − x_c|^b is, over the data,
///     indistinguishable from an exponential or a constant: kCriticalRunaway),
///   - σ(x_c) < |x_c − x_edge| (else the data cannot tell x_c from their own edge:
///     kCriticalUndetermined, where fits to structureless data end).
/// Errors are NaN unless the status is kConverged or kCriticalUndetermined (which keeps them: they
/// show why).
PowerLawFit fit_power_law_critical(const FitData& data, std::optional<double> x_c_guess,
                                   const FitWindow& window = {});

/// A starting point for x_c: the x_c minimising χ² of the fixed-x_c fit over a grid on both sides
/// of the data, x_edge ± Δ·10^t with Δ = x_last − x_first and t = −3 … 1 in steps of 0.1 (a
/// profile of χ² over x_c).
double profile_critical_guess(const FitData& data, const FitWindow& window = {});

/// Which of the three fits, with x_c (the value for kFixed, the optional guess for kFree).
struct PowerLawModel {
  CriticalPoint critical = CriticalPoint::kNone;
  std::optional<double> x_c;
};

/// Dispatches to the fit of `model`. Throws AnalysisError if kFixed has no x_c.
PowerLawFit fit_power_law_model(const FitData& data, const PowerLawModel& model,
                                const FitWindow& window = {});

}  // namespace jamscale::analysis
