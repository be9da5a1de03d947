#pragma once
/// \file report.hpp
/// The verification report: one row per claim (simulation claims and paper checks), written as
/// build/report/verification.md (for people) and verification.json (INTERFACE.md § Verification).

#include <filesystem>
#include <functional>
#include <map>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <vector>

#include "cli_support.hpp"
#include "jamscale/verification/campaign.hpp"
#include "jamscale/verification/claims.hpp"

namespace jamscale::verification {

struct ReportRow {
  std::string id;
  /// "claim" (a prediction of the paper, measured) or "check" (an exact identity of an engine, or
  /// a number the paper prints recomputed by the theory: `check_of` in extra says which).
  std::string kind;
  std::string relation;
  std::string paper_ref;
  nlohmann::json predicted;  ///< {key: value at θe}
  std::optional<double> measured;
  std::optional<double> error;
  nlohmann::json literature = nlohmann::json::array();
  double runtime_s = 0.0;
  Verdict verdict = Verdict::kNotRun;
  std::string reason;  ///< why not run, or how the verdict was reached
  nlohmann::json verdict_rule = nullptr;  ///< the rule that gave the verdict, as applied (verdict.hpp)
  nlohmann::json scenes = nlohmann::json::array();
  nlohmann::json fit_window = nullptr;
  nlohmann::json extra = nlohmann::json::object();
};

struct Figure {
  std::string name;
  std::filesystem::path png;  ///< relative to the report directory
  bool drawn = false;
  std::string message;  ///< caption, or why it was not drawn
};

struct Report {
  Tier tier = Tier::kQuick;
  double theta_e = 0.0;
  std::vector<ReportRow> rows;
  /// Full tier only: the quick-tier rows of the same claims, for the error-against-run-time
  /// comparison across tiers (the quick runs are reused, or run if missing).
  std::vector<ReportRow> other_tier_rows;
  /// Hard-limit convergence tables (convergence.hpp), one JSON object each.
  nlohmann::json convergence = nlohmann::json::array();
  std::vector<Figure> figures;
};

/// What running claims needs: the campaigns of the claims file, where runs live, jamscale-sim.
struct VerifyContext {
  std::map<std::string, Campaign> campaigns;
  std::filesystem::path runs_dir;
  std::filesystem::path sim_exe;
};

/// The rows for a claim: one per measurement the claim has at `tier` (claim_fit.hpp; the id gets
/// "@label" when there are several, except for the one measurement without a label), else one not-run row with `needs` as the reason. Rows whose
/// measurements are size partners are compared (finite_size_check). Times each evaluation.
std::vector<ReportRow> evaluate_claim(const Claim& claim, Tier tier, double theta_e,
                                      const VerifyContext& ctx);
/// The finite-size check between two measurements of one exponent at different N: the shift of
/// the measured value and its 1σ error are recorded in `row.extra["finite_size"]`; a shift beyond
/// `consistent_sigma` of the difference caps a consistent verdict at tension and says so. Rows
/// without a measurement are left alone.
void finite_size_check(ReportRow& row, const ReportRow& partner, double consistent_sigma = 2.0);
/// One row per printed number of the paper (paper-checks/paper_numbers.tsv).
std::vector<ReportRow> paper_check_rows(double theta_e);

/// Our own θe: the θe measured in the verification's packings (claim `packings.theta_e`, one row
/// per estimator and size, `packings.theta_e@<label>`), against which every θe-dependent
/// prediction is recomputed beside the one at the tier's θe (the named value, report.theta_e).
struct MeasuredThetaE {
  double value = 0.0;
  double error = 0.0;  ///< 1σ, > 0
  std::string row;     ///< the id of the row it was taken from
  std::string note;    ///< how it was chosen, and which θe rows were passed over and why
};

/// Whether a row id is a measurement of θe: "packings.theta_e" or "packings.theta_e@<label>".
bool is_theta_e_row(const std::string& id);

/// The measured θe of report rows in their verification.json form (the `claims` list), in
/// report order: the first θe row (is_theta_e_row) with `measured` and `error` finite numbers,
/// error > 0, measured inside the theory's domain θe > −1, and a verdict other than not-run and
/// undetermined. None: nullopt, and `reason` (if given) says why.
std::optional<MeasuredThetaE> find_measured_theta_e(const nlohmann::json& rows,
                                                    std::string* reason = nullptr);

/// The exponent key a claim row (verification.json form) is compared with: `compared_with.key`
/// (claim_fit), else the only key of `predicted` (a not-run row); nullopt for a check, for a row
/// with several predicted keys and none compared, or when the key does not depend on θe.
std::optional<std::string> theta_dependent_compared_key(const nlohmann::json& row);

/// {key, value, error} of `key` at the measured θe: value = the exponent at m.value, error =
/// |d exponent/dθe| · m.error (ClosedForm::derivative at m.value: linear propagation).
nlohmann::json prediction_from_measured_theta_e(const std::string& key, const MeasuredThetaE& m);

/// Adds to a report object (verification.json form) `measured_theta_e` ({value, error, row,
/// note}, or null and `measured_theta_e_reason`) and, to every claim row with a θe-dependent
/// compared key, `predicted_from_measured_theta_e` ({key, value, error}, or null without a
/// measured θe). Recomputed from the rows, so a merged report (the results page) gets it too.
void add_measured_theta_e(nlohmann::json& report);

/// verification.json (INTERFACE.md § Verification), with add_measured_theta_e applied.
nlohmann::json to_json(const Report& report);
/// A claim row of verification.json read back (the inverse of to_json's row: the named fields,
/// every other key into `extra`), so that figures can be redrawn from a report file. Throws
/// VerificationError on a row without an id or with an unknown verdict.
ReportRow row_from_json(const nlohmann::json& row);
std::string to_markdown(const Report& report);
/// The table printed on stdout by jamscale-verify.
std::string to_text(const Report& report);

/// Atomic writes: cli::write_atomic (cli/cli_support.hpp).
using cli::write_atomic;

}  // namespace jamscale::verification
