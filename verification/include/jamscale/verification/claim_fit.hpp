#pragma once
/// \file claim_fit.hpp
/// Measuring a claim from a campaign: y against x over the campaign's points (each point's
/// summary.json value and block error), fitted as a power law (jamscale::analysis), the exponent
/// compared with the theory by the claim's rule (verdict.hpp).
///
/// The measurement (measure_claim) is a pure function of the points' summary observables, so it
/// is unit-tested on synthetic campaigns; run_fit_claim runs (or reuses) the campaign first.
///
/// - x and y may each be a product of powers of observables and scene constants (axis.hpp: the
///   exact combinations of the power balance, 𝓛²𝓙/μ, ε_v μ/𝓙, σ/(ρ ε̇² ⟨d⟩²) against 𝓛²/ε_v);
///   the error combines the factors' relative errors in quadrature, as if they were independent
///   (the factors come from one run, so this is an estimate). A compound x adds the prefactor
///   y/x^b at the predicted b at every point (`prefactor`).
/// - The errors of x enter by effective variance, σ_eff² = σ_y² + (dy/dx σ_x)², iterated with the
///   fitted b and x_c (four passes).
/// - σ_fit is the fit's 1σ exponent error (covariance, scaled up by √(χ²/dof) when the fit is
///   worse than the point errors say); σ_win half the spread of the exponent over all contiguous
///   fit windows (systematic); σ = √(σ_fit² + σ_win²).
/// - A `correction` shifts the prediction by factor · d ln(obs)/d ln x fitted over the same points,
///   and its error enters σ.
/// - Hard limit (the same point at half p/k) or a size partner moving by more than
///   consistent_sigma of the difference caps a consistent verdict at tension.
/// - A point whose x or y block error did not converge makes the row at most unresolved.

#include <cmath>

#include "jamscale/verification/report.hpp"

namespace jamscale::verification {

/// One state point as the measurement sees it: its summary.json `observables` object, and
/// where it came from.
struct PointObservables {
  std::string id;
  nlohmann::json observables = nlohmann::json::object();
  double runtime_s = 0.0;
  bool reused = false;
  std::string sim_commit = "unknown";
  std::string scene;  ///< the point's scene file, for the report
  /// summary.json's status: "completed", or an outcome (campaign.hpp: "jammed", "collapsed"),
  /// with the strain it reached and the engine's message. measure_claim leaves such points out
  /// of the fit and lists them in the row's `left_out`.
  std::string status = "completed";
  double strain_done = 0.0;  ///< or the collisions per particle of an unsheared run (`clock`)
  std::string clock = "strain";
  std::string stop_message;
};

/// One observable of a point: its mean and 1σ error (NaN where summary.json has null), whether
/// the error converged, and whether the observable's own fit window was drift-tested. Throws
/// VerificationError naming the point when the point has no such observable.
struct Observed {
  double mean = std::nan(""), error = std::nan("");
  bool converged = true;
  bool window_tested = true;  ///< false: the observable's own fit window was not drift-tested
};
Observed observed(const PointObservables& p, const std::string& name);

/// The row of one measurement of `claim` from its points (every point of the campaign may be
/// given; those of `spec` are used). Pure: no files, no runs.
ReportRow measure_claim(const Claim& claim, const ClaimTierSpec& spec, Tier tier, double theta_e,
                        const std::vector<PointObservables>& points);

/// Runs (or reuses) the campaign, then measure_claim, then the error-against-run-time refits
/// from each point's timeseries.tsv.
ReportRow run_fit_claim(const Claim& claim, const ClaimTierSpec& spec, Tier tier, double theta_e,
                        const VerifyContext& ctx);

}  // namespace jamscale::verification
