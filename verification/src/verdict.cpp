#include "jamscale/verification/verdict.hpp"

#include <cmath>

#include "cli_support.hpp"

namespace jamscale::verification {

using nlohmann::json;

const char* verdict_name(Verdict v) {
  switch (v) {
    case Verdict::kConsistent:
      return "consistent";
    case Verdict::kTension:
      return "tension";
    case Verdict::kInconsistent:
      return "inconsistent";
    case Verdict::kUnresolved:
      return "unresolved";
    case Verdict::kUndetermined:
      return "undetermined";
    case Verdict::kNotRun:
      return "not-run";
    case Verdict::kPass:
      return "pass";
    case Verdict::kFail:
      return "fail";
  }
  return "?";
}

namespace {

std::string g(double x, int sig = 4) {
  return cli::format_g(x, sig);
}

json rule_json(const VerdictRule& r) {
  json j{{"consistent_sigma", r.consistent_sigma},
         {"tension_sigma", r.tension_sigma},
         {"resolve_sigma", r.resolve_sigma}};
  if (r.alternative) {
    j["alternative"] = {{"value", r.alternative->value},
                        {"name", r.alternative->name},
                        {"source", r.alternative->source}};
  }
  if (r.resolution)
    j["resolution"] = {{"max_sigma", *r.resolution}, {"reason", r.resolution_reason}};
  return j;
}

}  // namespace

VerdictResult decide_claim(const Measurement& m, double predicted, const VerdictRule& rule) {
  VerdictResult out;
  out.rule = rule_json(rule);
  out.rule["predicted"] = predicted;
  if (!m.value || !std::isfinite(*m.value) || !m.error || !std::isfinite(*m.error) ||
      !(*m.error > 0)) {
    out.verdict = Verdict::kUndetermined;
    out.explanation =
        m.undetermined_reason.empty()
            ? std::string("no number could be measured (no finite value with a positive error)")
            : m.undetermined_reason;
    out.rule["applied"] = "undetermined: no measurement";
    return out;
  }
  const double value = *m.value, sigma = *m.error;
  const double pull = std::abs(value - predicted) / sigma;
  out.rule["pull_sigma"] = pull;
  // Resolution: can σ tell the prediction from the named alternative (or meet the stated one)?
  double max_sigma = 0.0;
  std::string against;
  if (rule.alternative) {
    max_sigma = std::abs(predicted - rule.alternative->value) / rule.resolve_sigma;
    against = "the alternative " + g(rule.alternative->value) + " (" + rule.alternative->name +
              ", " + rule.alternative->source + ") lies " +
              g(std::abs(predicted - rule.alternative->value) / sigma, 3) + "σ from the prediction";
  } else if (rule.resolution) {
    max_sigma = *rule.resolution;
    against = "the stated resolution is σ ≤ " + g(*rule.resolution, 3) + " (" +
              rule.resolution_reason + ")";
  }
  const bool resolved = sigma <= max_sigma;
  out.rule["resolved"] = resolved;
  out.rule["resolution_sigma_needed"] = max_sigma;
  const std::string measured =
      g(value) + " ± " + g(sigma, 2) + " against " + g(predicted) + " (" + g(pull, 3) + "σ)";
  if (!m.errors_converged) {
    std::string which;
    for (const auto& u : m.unconverged) which += (which.empty() ? "" : ", ") + u;
    out.verdict = Verdict::kUnresolved;
    out.rule["applied"] = "unresolved: point errors not converged";
    out.explanation = measured + "; unresolved: the block errors of " +
                      (which.empty() ? std::string("some points") : which) +
                      " did not reach a plateau (each is a lower bound), so σ is not trusted";
    return out;
  }
  if (!m.sigma_incomplete.empty()) {
    std::string which;
    for (const auto& u : m.sigma_incomplete) which += "; " + u;
    out.verdict = Verdict::kUnresolved;
    out.rule["applied"] = "unresolved: sigma known to be incomplete";
    out.explanation = measured + "; unresolved, since σ leaves out what follows" + which;
    return out;
  }
  if (!resolved) {
    out.verdict = Verdict::kUnresolved;
    out.rule["applied"] = "unresolved: sigma above the resolution needed";
    out.explanation = measured + "; unresolved: σ = " + g(sigma, 2) + " > " + g(max_sigma, 2) +
                      " needed, since " + against;
    return out;
  }
  if (pull <= rule.consistent_sigma) {
    out.verdict = Verdict::kConsistent;
    out.rule["applied"] = "pull <= consistent_sigma";
  } else if (pull <= rule.tension_sigma) {
    out.verdict = Verdict::kTension;
    out.rule["applied"] = "consistent_sigma < pull <= tension_sigma";
  } else {
    out.verdict = Verdict::kInconsistent;
    out.rule["applied"] = "pull > tension_sigma";
  }
  out.explanation = measured + "; resolved: " + against;
  if (out.verdict == Verdict::kConsistent && !m.caps.empty()) {
    out.verdict = Verdict::kTension;
    out.rule["applied"] = "consistent, capped at tension";
    for (const auto& c : m.caps) out.explanation += "; capped at tension: " + c;
  }
  return out;
}

VerdictResult decide_check(const std::vector<CheckPoint>& points, const CheckRule& rule) {
  VerdictResult out;
  out.rule = {{"expected", rule.expected},
              {"tolerance", rule.tolerance},
              {"tolerance_sigma", rule.tolerance_sigma},
              {"reason", rule.reason}};
  if (points.empty()) {
    out.verdict = Verdict::kFail;
    out.explanation = "no point to check";
    return out;
  }
  double worst = -1.0;
  std::string worst_id, failed;
  for (const auto& p : points) {
    if (!p.value || !std::isfinite(*p.value)) {
      failed += (failed.empty() ? "" : ", ") + p.id + " (no value)";
      continue;
    }
    const double err = p.error && std::isfinite(*p.error) ? *p.error : 0.0;
    const double allowed = rule.tolerance + rule.tolerance_sigma * err;
    const double dev = std::abs(*p.value - rule.expected);
    if (dev > allowed)
      failed += (failed.empty() ? "" : ", ") + p.id + " (off by " + g(dev, 3) + " > " +
                g(allowed, 3) + ")";
    const double ratio = allowed > 0 ? dev / allowed : (dev > 0 ? INFINITY : 0.0);
    if (ratio > worst) {
      worst = ratio;
      worst_id = p.id;
    }
  }
  out.rule["worst_point"] = worst_id;
  out.rule["worst_fraction_of_tolerance"] = worst;
  out.verdict = failed.empty() ? Verdict::kPass : Verdict::kFail;
  out.explanation = failed.empty()
                        ? "every point within " + g(rule.tolerance, 3) +
                              (rule.tolerance_sigma > 0 ? " + " + g(rule.tolerance_sigma, 2) + "σ"
                                                        : std::string()) +
                              " of " + g(rule.expected) + " (worst " + worst_id + " at " +
                              g(worst, 2) + " of its tolerance: " + rule.reason + ")"
                        : "outside the tolerance: " + failed + " (" + rule.reason + ")";
  return out;
}

}  // namespace jamscale::verification
