#pragma once
/// \file verdict.hpp
/// How a measurement becomes a verdict (INTERFACE.md § Verification), as one pure function of the
/// measurement, the prediction and the claim's rule (claims.toml `[claim.rule]`), unit-tested on
/// synthetic campaigns (tests/verdict_test.cpp).
///
/// Claims (kind "claim"):
///   undetermined  no number could be measured (a fit failed, y ≤ 0, no point had an error, …);
///                 the reason says which.
///   unresolved    measured, but σ is too wide to tell the prediction from the rule's named
///                 alternative: resolved means |predicted − alternative| ≥ resolve_sigma · σ (or,
///                 for a claim whose rule names no alternative, σ ≤ the rule's stated
///                 resolution). Also every measurement whose point errors are not converged
///                 (blocking found no plateau: the error is a lower bound), whatever its pull.
///   consistent    resolved and |measured − predicted| ≤ consistent_sigma · σ;
///   tension       resolved and ≤ tension_sigma · σ, or consistent but capped (a size partner or
///                 the hard limit moved by more than consistent_sigma of the difference);
///   inconsistent  resolved and beyond tension_sigma · σ.
/// Checks (kind "check": an exact identity of the engine, not a prediction): pass when every
/// point's |value − expected| ≤ tolerance (+ tolerance_sigma · its error), else fail; a check
/// with no value is a fail (an identity that cannot be evaluated has not been shown).

#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <vector>

namespace jamscale::verification {

enum class Verdict {
  kConsistent,
  kTension,
  kInconsistent,
  kUnresolved,
  kUndetermined,
  kNotRun,
  kPass,
  kFail,
};
const char* verdict_name(Verdict v);

/// The value a resolved measurement must be told apart from: the nearest literature value with
/// another mechanism, or the theory at another θe (mean field, θe = 0).
struct Alternative {
  double value = 0.0;
  std::string name;    ///< what it is, e.g. "frictional suspensions, μ − μ_c ∝ 𝓙^1/2"
  std::string source;  ///< bibliography key or "theory at θe = 0"
};

/// A claim's verdict rule, as data (claims.toml [claim.rule]).
struct VerdictRule {
  double consistent_sigma = 2.0;
  double tension_sigma = 3.0;
  double resolve_sigma = 2.0;
  std::optional<Alternative> alternative;
  /// For a claim without an alternative: the largest σ at which it counts as resolved.
  std::optional<double> resolution;
  std::string resolution_reason;
};

/// What was measured for one row.
struct Measurement {
  std::optional<double> value;  ///< absent: nothing could be measured
  std::optional<double> error;  ///< 1σ
  std::string undetermined_reason;
  bool errors_converged = true;          ///< every point's block error reached its plateau
  std::vector<std::string> unconverged;  ///< which point errors did not (for the reason)
  /// What σ is known to leave out, one phrase each (a point's own fit window not shown to stop
  /// drifting; a profile-likelihood interval open on one side): the row is at most unresolved.
  std::vector<std::string> sigma_incomplete;
  std::vector<std::string> caps;  ///< reasons that cap a consistent verdict at tension
};

struct VerdictResult {
  Verdict verdict = Verdict::kUndetermined;
  nlohmann::json rule;  ///< the rule as applied: thresholds, alternative, pull, resolution
  std::string explanation;
};

/// The verdict of a claim row. Pure: same inputs, same result.
VerdictResult decide_claim(const Measurement& m, double predicted, const VerdictRule& rule);

/// A check's tolerance, as data (claims.toml [claim.check]).
struct CheckRule {
  double expected = 0.0;
  double tolerance = 0.0;        ///< absolute, on each point's value
  double tolerance_sigma = 0.0;  ///< plus this many of the point's own 1σ error
  std::string reason;            ///< why this tolerance
};

struct CheckPoint {
  std::string id;
  std::optional<double> value, error;
};

/// The verdict of a check over its points: pass or fail, with the worst point named.
VerdictResult decide_check(const std::vector<CheckPoint>& points, const CheckRule& rule);

}  // namespace jamscale::verification
