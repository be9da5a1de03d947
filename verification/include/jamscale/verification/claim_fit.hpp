#pragma once
/// \file claim_fit.hpp
/// Measuring a claim from a campaign: y against x over the campaign's points (the mean and block
/// error of each point's summary.json), fitted as a power law (jamscale::analysis), the exponent
/// compared with the theory.
///
/// The errors of x enter by effective variance, σ_eff² = σ_y² + (dy/dx σ_x)², iterated with the
/// fitted b and x_c (four passes).
///
/// Errors and verdict (documented in README § Verification):
///   σ_fit  the fit's 1σ exponent error (covariance, scaled up by √(χ²/dof) when the fit is worse
///          than the point errors say);
///   σ_win  half the spread of the exponent over all contiguous fit windows (systematic);
///   σ = √(σ_fit² + σ_win²). |measured − predicted| ≤ 2σ: consistent; ≤ 3σ: tension; beyond:
///   inconsistent. A fit that does not converge gives no measurement: tension, with the reason.
///   When the hard limit is checked (the same point at half p/k), a y that moves by more than 2σ
///   of the difference means the soft value is not converged: the verdict is at most tension.

#include "jamscale/verification/report.hpp"

namespace jamscale::verification {

ReportRow run_fit_claim(const Claim& claim, const ClaimTierSpec& spec, Tier tier, double theta_e,
                        const VerifyContext& ctx);

}  // namespace jamscale::verification
