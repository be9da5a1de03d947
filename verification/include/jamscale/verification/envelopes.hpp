#pragma once
/// \file envelopes.hpp
/// Regression envelopes (verification/envelopes.toml): the recorded measurement of every claim
/// row of a tier, so that a verification ctest fails when a physics change moves a measured value
/// out of its envelope. A row leaves its envelope when
///     |measured − recorded| > n_sigma · √(σ² + σ_recorded²)
/// (the same for the fitted critical value μ_c or φ_c when the row has one, and for each state
/// point's x and y, so that a change that leaves exponents alone, e.g. a constant rescaled in one
/// engine, still shows), when it had a number
/// and has none now or the other way round, or when it has no recorded envelope at all. With the
/// same seed and build a measurement repeats exactly; across builds and machines the trajectories
/// part and two measurements of one quantity are independent, so their difference has the
/// combined σ: n_sigma = 4 makes a false alarm a 6e-5 event per row.
/// `jamscale-verify --update-envelopes --from DIR` rewrites the file from a report and prints the
/// changes.

#include <filesystem>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <vector>

#include "jamscale/verification/claims.hpp"

namespace jamscale::verification {

/// One state point of a row: its x and y with their 1σ errors.
struct PointEnvelope {
  std::string id;
  double x = 0, x_error = 0, y = 0, y_error = 0;
};

struct Envelope {
  std::string id;  ///< the report row id (claim id, or id@label)
  Tier tier = Tier::kQuick;
  std::optional<double> measured, error;
  std::optional<double> critical, critical_error;  ///< the fit's x_c when it has one
  std::string verdict;                             ///< recorded for the diff, not checked
  std::vector<PointEnvelope> points;
};

struct Envelopes {
  double n_sigma = 4.0;
  std::vector<Envelope> rows;
  const Envelope* find(const std::string& id, Tier tier) const;
};

/// Reads the file; a missing file is an empty set (every row then lacks its envelope). Throws
/// VerificationError naming the file, key and value for a malformed one.
Envelopes load_envelopes(const std::filesystem::path& file);
/// The file's text (rows in the given order).
std::string envelopes_toml(const Envelopes& e);

/// The envelope of each claim row of a report (its JSON, verification.json or the merged
/// per-claim reports): rows of kind "claim" that were run.
std::vector<Envelope> envelopes_from_report(const nlohmann::json& report, Tier tier);

/// The rows of `report_rows` (a report's claims JSON) that leave their envelope, each with why.
std::vector<std::string> envelope_violations(const Envelopes& e, Tier tier,
                                             const nlohmann::json& report_rows);

/// What replacing `before` by `after` changes, one line per row ("" when nothing).
std::string envelope_diff(const Envelopes& before, const Envelopes& after);

}  // namespace jamscale::verification
