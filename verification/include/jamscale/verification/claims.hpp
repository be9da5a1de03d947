#pragma once
/// \file claims.hpp
/// Verification claims as data (verification/claims.toml): each claim is one row of the paper's
/// Table 1 (or Appendix C, or a relation of the text) with the theory keys that predict it, the
/// literature row it is compared with, and what measuring it needs.

#include <filesystem>
#include <map>
#include <stdexcept>
#include <string>
#include <vector>

namespace jamscale::verification {

/// Invalid claims file or option: the message names the file, key and value.
class VerificationError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

enum class Tier { kQuick, kFull };
const char* tier_name(Tier tier);

/// How a claim is measured at one tier: a power-law fit of summary observables over the points of
/// a campaign (campaign.hpp).
struct ClaimTierSpec {
  std::string label;  ///< names the measurement when a tier has several (e.g. "2d-N2048"); may be empty
  std::string size_partner;  ///< label of the same measurement at another N (finite-size check)
  std::string campaign;
  std::vector<std::string> points;      ///< the campaign points fitted
  std::string x, y;                     ///< observable names in the points' summary.json
  std::string model;                    ///< "power-law" (y = A x^b) | "critical-free" (A|x−x_c|^b) | "mean" (y itself is the exponent)
  std::string measure;                  ///< "exponent" (b) | "inverse-exponent" (1/b)
  std::vector<std::string> hard_limit;  ///< [reference point, the same at half p/k], or empty
  std::string band;                     ///< the acceptance rule, with its reason
  std::string note;                     ///< what this tier can and cannot show
};

struct Claim {
  std::string id;
  std::string relation;
  std::string paper_ref;
  std::vector<std::string> predicts;  ///< exponent keys (theory/exponents.hpp)
  std::string literature;             ///< Table1Row id in paper-checks/literature.tsv, or ""
  std::string needs;                  ///< shown as the reason while the claim cannot run
  /// Tiers at which the claim is measured: one spec ([claim.quick]) or several ([[claim.full]],
  /// e.g. two system sizes and a second dimension), each giving one report row.
  std::map<Tier, std::vector<ClaimTierSpec>> tiers;
};

/// Reads and validates a claims file: unknown keys, missing keys, wrong types, duplicate ids and
/// unknown exponent keys are all reported together in one VerificationError.
std::vector<Claim> load_claims(const std::filesystem::path& file);

}  // namespace jamscale::verification
