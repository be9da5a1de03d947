#pragma once
/// \file claims.hpp
/// Verification claims as data (verification/claims.toml): each claim is one row of the paper's
/// Table 1 (or Appendix C, or a relation of the text) with the theory keys that predict it, the
/// literature row it is compared with, and what measuring it needs.

#include <filesystem>
#include <map>
#include <optional>
#include <stdexcept>
#include <string>
#include <vector>

#include "jamscale/verification/verdict.hpp"

namespace jamscale::verification {

/// Invalid claims file or option: the message names the file, key and value.
class VerificationError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

enum class Tier { kQuick, kFull };
const char* tier_name(Tier tier);

/// One factor of a derived observable: the summary observable `name` raised to `power`.
struct ObservableTerm {
  std::string name;
  double power = 1.0;
};

/// How a claim is measured at one tier: a power-law fit of summary observables over the points of
/// a campaign (campaign.hpp), or, for a check, each point's value against the expected one.
struct ClaimTierSpec {
  std::string label;  ///< names the measurement when a tier has several (e.g. "2d-N2048"); may be empty
  std::string size_partner;  ///< label of the same measurement at another N (finite-size check)
  std::string campaign;
  std::vector<std::string> points;      ///< the campaign points fitted
  /// x as written: an observable of the points' summary.json, or a product of powers of
  /// observables and scene constants (axis.hpp), e.g. "lever^2 / velocity_decorrelation_strain";
  /// `x_terms` its factors.
  std::string x;
  std::vector<ObservableTerm> x_terms;
  /// y: one observable, or a product of powers of several (e.g. 𝓛² 𝓙 / μ, the exact combination
  /// of the power balance), as an expression (axis.hpp) or a table {name = power}; `y_name` is
  /// how it is shown.
  std::vector<ObservableTerm> y;
  std::string y_name;
  std::string model;                    ///< "power-law" (y = A x^b) | "critical-free" (A|x−x_c|^b) | "mean" (y itself is the exponent) | "ratio" (a check: y/x at each point)
  std::string measure;                  ///< "exponent" (b) | "inverse-exponent" (1/b)
  /// The claim's exponent from the fitted b: measured = scale · b + offset (default 1, 0), e.g.
  /// 𝓛 ∼ 𝓙^{(b−1)/2} when b is the exponent of 𝓛² 𝓙/μ.
  double map_scale = 1.0, map_offset = 0.0;
  /// The leading correction made explicit: the prediction at these points is
  /// predicted + factor · d ln(observable)/d ln x, the slope fitted over the same points
  /// (e.g. 𝓛 ∼ 𝓙^{−1/2 + (1/2) d ln μ/d ln 𝓙} by power balance).
  std::string correction_observable;
  double correction_factor = 0.0;
  std::string compare;                  ///< the exponent key compared (one of the claim's predicts)
  std::vector<std::string> hard_limit;  ///< [reference point, the same at half p/k], or empty
  /// A flow-curve crossover (crossover.hpp): the points are rate ladders grouped by x, and the
  /// fit is over one derived point per group. `between` = [first, second]: the crossover is where
  /// first = second (e.g. power_dissipated_drag, power_dissipated_contacts); empty: no crossover.
  struct Crossover {
    std::vector<std::string> between;
    std::string rate = "shear_rate";
    std::string stress = "shear_stress";
  } crossover;
  std::string note;                     ///< what this tier can and cannot show
};

/// A claim's rule as written: VerdictRule, with an alternative that may be the theory itself at
/// another θe (the value is computed for the compared key when the claim is evaluated).
struct ClaimRule {
  VerdictRule verdict;
  std::optional<double> alternative_theta_e;
};

struct Claim {
  std::string id;
  std::string kind = "claim";         ///< "claim" (a prediction) or "check" (an exact identity)
  std::string relation;
  std::string paper_ref;
  std::vector<std::string> predicts;  ///< exponent keys (theory/exponents.hpp); empty for a check
  std::string literature;             ///< Table1Row id in paper-checks/literature.tsv, or ""
  std::string needs;                  ///< shown as the reason while the claim cannot run
  ClaimRule rule;                     ///< kind "claim": [claim.rule]
  CheckRule check;                    ///< kind "check": [claim.check]
  /// Tiers at which the claim is measured: one spec ([claim.quick]) or several ([[claim.full]],
  /// e.g. two system sizes and a second dimension), each giving one report row.
  std::map<Tier, std::vector<ClaimTierSpec>> tiers;
};

/// Reads and validates a claims file: unknown keys, missing keys, wrong types, duplicate ids,
/// unknown exponent keys, fits with fewer points than parameters + 1 (no degree of freedom left),
/// an empty `predicts`, several `predicts` without the tier's `compare`, and a measured claim
/// without a rule are all reported together in one VerificationError.
std::vector<Claim> load_claims(const std::filesystem::path& file);

}  // namespace jamscale::verification
