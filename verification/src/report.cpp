#include "jamscale/verification/report.hpp"

#include <chrono>
#include <cmath>
#include <fstream>
#include <set>
#include <sstream>

#include "cli_support.hpp"
#include "jamscale/theory/exponents.hpp"
#include "jamscale/theory/paper_values.hpp"
#include "jamscale/verification/claim_fit.hpp"
#include "jamscale/verification/convergence.hpp"
#include "jamscale/version.hpp"

namespace jamscale::verification {

namespace th = jamscale::theory;
using nlohmann::json;

namespace {

json literature_for(const std::string& row) {
  json out = json::array();
  for (const auto& l : th::literature_values()) {
    if (l.row != row) continue;
    out.push_back({{"key", l.key}, {"value", l.value * l.sign},
                   {"error", l.error ? json(*l.error) : json(nullptr)}, {"column", l.column},
                   {"source", l.source}});
  }
  return out;
}

std::string fmt(const std::optional<double>& x, int sig = 4) {
  return x ? cli::format_g(*x, sig) : std::string("—");
}

std::string predicted_cell(const json& predicted) {
  std::string s;
  for (const auto& [k, v] : predicted.items()) {
    s += (s.empty() ? "" : ", ") + k + " = " + cli::format_g(v.get<double>(), 4);
  }
  return s;
}

std::string literature_cell(const json& lit) {
  std::string s;
  for (const auto& l : lit) {
    s += (s.empty() ? "" : ", ") + cli::format_g(l["value"].get<double>(), 3);
    if (!l["error"].is_null()) s += "±" + cli::format_g(l["error"].get<double>(), 2);
    s += " [" + l["source"].get<std::string>() + "]";
  }
  return s;
}

bool is_paper_check(const ReportRow& r) {
  return r.extra.is_object() && r.extra.value("check_of", std::string()) == "paper";
}

std::string rule_cell(const json& rule) {
  return rule.is_object() && rule.contains("applied") ? rule["applied"].get<std::string>() : std::string("—");
}

std::string resolution_cell(const json& rule) {
  if (!rule.is_object() || !rule.contains("resolution_sigma_needed")) return "—";
  return "≤ " + cli::format_g(rule["resolution_sigma_needed"].get<double>(), 2);
}

}  // namespace

void finite_size_check(ReportRow& row, const ReportRow& partner, double consistent_sigma) {
  if (!row.measured || !row.error || !partner.measured || !partner.error) return;
  const double shift = *partner.measured - *row.measured;
  const double sigma = std::hypot(*row.error, *partner.error);
  const bool converged = std::abs(shift) <= consistent_sigma * sigma;
  row.extra["finite_size"] = {{"partner", partner.id},          {"partner_measured", *partner.measured},
                              {"partner_error", *partner.error}, {"shift", shift},
                              {"shift_error", sigma},           {"converged", converged}};
  if (!converged && row.verdict == Verdict::kConsistent) {
    row.verdict = Verdict::kTension;
    if (row.verdict_rule.is_object()) row.verdict_rule["applied"] = "consistent, capped at tension (finite size)";
  }
  row.reason += std::string("; finite size ") + (converged ? "converged" : "NOT converged") +
                ": " + partner.id + " gives " + cli::format_g(*partner.measured, 4) + " ± " +
                cli::format_g(*partner.error, 2) + " (shift " + cli::format_g(shift, 3) + " ± " +
                cli::format_g(sigma, 2) + ")";
}

std::vector<ReportRow> evaluate_claim(const Claim& claim, Tier tier, double theta_e,
                                      const VerifyContext& ctx) {
  std::vector<const ClaimTierSpec*> specs;
  if (auto it = claim.tiers.find(tier); it != claim.tiers.end()) {
    for (const auto& s : it->second) specs.push_back(&s);
  }
  if (specs.empty()) specs.push_back(nullptr);
  std::vector<ReportRow> rows;
  for (const ClaimTierSpec* spec : specs) {
    const auto start = std::chrono::steady_clock::now();
    ReportRow row;
    if (spec) {
      try {
        row = run_fit_claim(claim, *spec, tier, theta_e, ctx);
      } catch (const CampaignIncomplete& e) {
        // Points not run yet (--collect, --dry-run, --no-wait): not a failed evaluation.
        row = ReportRow{};
        row.verdict = Verdict::kNotRun;
        row.reason = std::string("not run: ") + e.what();
        row.extra["missing_points"] = e.missing;
        row.extra["missing_campaign"] = e.campaign;
      } catch (const std::exception& e) {
        // The evaluation broke (a run failed, an observable is missing): reported, and
        // jamscale-verify exits 1 so that the claim's ctest fails.
        row = ReportRow{};
        row.verdict = Verdict::kNotRun;
        row.reason = std::string("evaluation failed: ") + e.what();
        row.extra["evaluation_failed"] = true;
      }
      if (!spec->label.empty()) row.extra["label"] = spec->label;
    } else {
      row.verdict = Verdict::kNotRun;
      row.reason = "not implemented at the " + std::string(tier_name(tier)) + " tier: needs " + claim.needs;
    }
    row.id = claim.id + (spec && !spec->label.empty() && specs.size() > 1 ? "@" + spec->label : "");
    row.kind = claim.kind;
    if (claim.kind == "check") row.extra["check_of"] = "engine";
    row.relation = claim.relation;
    row.paper_ref = claim.paper_ref;
    row.predicted = json::object();
    for (const auto& key : claim.predicts) {
      row.predicted[key] = th::find_exponent(key)->value(theta_e);
    }
    if (!claim.literature.empty()) row.literature = literature_for(claim.literature);
    row.extra["wall_time_s"] =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    if (row.runtime_s == 0.0) row.runtime_s = row.extra["wall_time_s"].get<double>();
    rows.push_back(std::move(row));
  }
  for (std::size_t i = 0; i < specs.size(); ++i) {
    if (!specs[i] || specs[i]->size_partner.empty()) continue;
    for (std::size_t j = 0; j < specs.size(); ++j) {
      if (j != i && specs[j]->label == specs[i]->size_partner) {
        finite_size_check(rows[i], rows[j], claim.rule.verdict.consistent_sigma);
      }
    }
  }
  return rows;
}

std::vector<ReportRow> paper_check_rows(double theta_e) {
  std::vector<ReportRow> rows;
  for (const auto& n : th::paper_numbers()) {
    const auto start = std::chrono::steady_clock::now();
    ReportRow r;
    r.id = "paper." + n.id;
    r.kind = "check";
    r.paper_ref = n.provenance;
    const auto* e = th::find_exponent(n.key);
    r.relation = e ? std::string(e->relation) : n.key;
    r.predicted = {{n.key, th::paper_quantity(n.key, theta_e)}};
    r.measured = n.value();
    r.error = n.tolerance();
    std::vector<std::string> agrees;
    json checks = json::array();
    for (const auto& c : th::check_paper_number(n)) {
      if (c.agrees) agrees.push_back(c.theta_name);
      checks.push_back({{"theta_name", c.theta_name}, {"theta_e", c.theta_e},
                        {"theory", c.theory}, {"agrees", c.agrees}});
    }
    r.verdict = agrees.empty() ? Verdict::kFail : Verdict::kPass;
    r.verdict_rule = {{"expected", "the theory module's value at θe = 0.44 (numerics) or 0.42311 (replica)"},
                      {"tolerance", n.tolerance()},
                      {"reason", "half a unit of the printed number's last digit"}};
    std::string at;
    for (const auto& a : agrees) at += (at.empty() ? "" : ", ") + a;
    r.reason = agrees.empty() ? "printed number is not what the formula gives at any named θe" +
                                    (n.note.empty() ? std::string() : ": " + n.note)
                              : "agrees at θe = " + at + (n.note.empty() ? "" : " (" + n.note + ")");
    if (agrees != n.agrees_at) r.reason += " [CHANGED from the recorded agrees_at]";
    // θe itself is the theory's input, not one of its predictions (ctest label theory_input).
    const bool input = n.key.rfind("theta_e.", 0) == 0;
    if (input) r.reason = "the theory's input, not a prediction: " + r.reason;
    r.extra = {{"printed", n.printed}, {"theory_input", input}, {"agrees_at", agrees}, {"checks", checks},
               {"check_of", "paper"}};
    r.runtime_s =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    rows.push_back(std::move(r));
  }
  return rows;
}

// --- our own θe -----------------------------------------------------------------------------------

namespace {

constexpr const char* kThetaEClaim = "packings.theta_e";

std::optional<double> finite_number(const json& row, const char* key) {
  const auto it = row.find(key);
  if (it == row.end() || !it->is_number()) return std::nullopt;
  const double x = it->get<double>();
  return std::isfinite(x) ? std::optional<double>(x) : std::nullopt;
}

// Why a θe row cannot be the measured θe, or "" when it can.
std::string theta_e_row_unusable(const json& row) {
  const std::string verdict = row.value("verdict", std::string());
  if (verdict == "not-run" || verdict == "undetermined") return verdict;
  const auto m = finite_number(row, "measured");
  const auto e = finite_number(row, "error");
  if (!m || !e) return "no finite measured and error";
  if (!(*e > 0.0)) return "error " + cli::format_g(*e) + " is not > 0";
  if (!(*m > -1.0)) return "θe = " + cli::format_g(*m) + " is outside the theory's domain θe > −1";
  return "";
}

std::string prediction_cell(const json& p, std::size_t predicted_keys) {
  if (!p.is_object()) return "—";
  if (p.value("is_the_measurement", false)) return "(the measured θe)";
  const std::string key = predicted_keys > 1 ? p["key"].get<std::string>() + " = " : "";
  return key + cli::format_g(p["value"].get<double>(), 4) + " ± " +
         cli::format_g(p["error"].get<double>(), 2);
}

std::string measured_theta_e_line(const json& report) {
  const json& m = report["measured_theta_e"];
  if (m.is_null()) {
    return "No measured θe (" + report.value("measured_theta_e_reason", std::string()) +
           "): the column *prediction from our θe* is empty.";
  }
  return "Our θe, measured in the packings: " + cli::format_g(m["value"].get<double>(), 4) + " ± " +
         cli::format_g(m["error"].get<double>(), 2) + " (" + m["row"].get<std::string>() +
         "); the column *prediction from our θe* is each θe-dependent prediction at that θe, its "
         "error |d exponent/dθe| σ_θe.";
}

}  // namespace

bool is_theta_e_row(const std::string& id) {
  return id == kThetaEClaim || id.rfind(std::string(kThetaEClaim) + "@", 0) == 0;
}

std::optional<MeasuredThetaE> find_measured_theta_e(const json& rows, std::string* reason) {
  std::string passed_over;
  for (const auto& row : rows) {
    const std::string id = row.value("id", std::string());
    if (!is_theta_e_row(id)) continue;
    const std::string why = theta_e_row_unusable(row);
    if (!why.empty()) {
      passed_over += (passed_over.empty() ? "" : "; ") + id + ": " + why;
      continue;
    }
    MeasuredThetaE m;
    m.value = *finite_number(row, "measured");
    m.error = *finite_number(row, "error");
    m.row = id;
    m.note = "the first " + std::string(kThetaEClaim) +
             " row in report order with a finite measurement, error > 0 and a verdict (not "
             "not-run or undetermined)" +
             (passed_over.empty() ? std::string() : "; passed over: " + passed_over);
    return m;
  }
  if (reason) {
    *reason = passed_over.empty()
                  ? "the report has no " + std::string(kThetaEClaim) + " row"
                  : "no " + std::string(kThetaEClaim) + " row has a usable measurement (" +
                        passed_over + ")";
  }
  return std::nullopt;
}

std::optional<std::string> theta_dependent_compared_key(const json& row) {
  if (row.value("kind", std::string()) != "claim") return std::nullopt;
  std::string key;
  const json compared = row.value("compared_with", json(nullptr));
  const json predicted = row.value("predicted", json(nullptr));
  if (compared.is_object() && compared.contains("key") && compared["key"].is_string()) {
    key = compared["key"].get<std::string>();
  } else if (predicted.is_object() && predicted.size() == 1) {
    key = predicted.begin().key();
  } else {
    return std::nullopt;
  }
  const auto* e = th::find_exponent(key);
  if (!e || !e->closed_form.depends_on_theta()) return std::nullopt;
  return key;
}

json prediction_from_measured_theta_e(const std::string& key, const MeasuredThetaE& m) {
  const auto* e = th::find_exponent(key);
  if (!e) throw VerificationError("prediction from the measured θe: unknown exponent '" + key + "'");
  return {{"key", key},
          {"value", e->value(m.value)},
          {"error", std::abs(e->closed_form.derivative(m.value)) * m.error}};
}

void add_measured_theta_e(json& report) {
  std::string reason;
  const auto m = find_measured_theta_e(report.value("claims", json::array()), &reason);
  if (m) {
    report["measured_theta_e"] = {{"value", m->value}, {"error", m->error}, {"row", m->row},
                                  {"note", m->note}};
    report.erase("measured_theta_e_reason");
  } else {
    report["measured_theta_e"] = nullptr;
    report["measured_theta_e_reason"] = reason;
  }
  if (!report.contains("claims")) return;
  for (auto& row : report["claims"]) {
    const auto key = theta_dependent_compared_key(row);
    if (!key) continue;
    if (!m) {
      row["predicted_from_measured_theta_e"] = nullptr;
      continue;
    }
    json p = prediction_from_measured_theta_e(*key, *m);
    // The row θe was taken from predicts θe itself: the "prediction" is its own measurement.
    if (row.value("id", std::string()) == m->row) p["is_the_measurement"] = true;
    row["predicted_from_measured_theta_e"] = std::move(p);
  }
}

ReportRow row_from_json(const json& j) {
  if (!j.is_object() || !j.contains("id") || !j["id"].is_string()) {
    throw VerificationError("a claim row without an id: " + j.dump().substr(0, 200));
  }
  ReportRow r;
  r.id = j["id"].get<std::string>();
  r.kind = j.value("kind", std::string());
  r.relation = j.value("relation", std::string());
  r.paper_ref = j.value("paper_ref", std::string());
  r.predicted = j.value("predicted", json(nullptr));
  if (j.contains("measured") && j["measured"].is_number()) r.measured = j["measured"].get<double>();
  if (j.contains("error") && j["error"].is_number()) r.error = j["error"].get<double>();
  r.literature = j.value("literature", json::array());
  r.runtime_s = j.value("runtime_s", 0.0);
  const std::string verdict = j.value("verdict", std::string());
  bool known = false;
  for (Verdict v : {Verdict::kConsistent, Verdict::kTension, Verdict::kInconsistent, Verdict::kUnresolved,
                    Verdict::kUndetermined, Verdict::kNotRun, Verdict::kPass, Verdict::kFail}) {
    if (verdict == verdict_name(v)) {
      r.verdict = v;
      known = true;
    }
  }
  if (!known) throw VerificationError("claim row " + r.id + ": unknown verdict '" + verdict + "'");
  r.verdict_rule = j.value("verdict_rule", json(nullptr));
  r.reason = j.value("reason", std::string());
  r.scenes = j.value("scenes", json::array());
  r.fit_window = j.value("fit_window", json(nullptr));
  static const std::set<std::string> named{"id",      "kind",    "relation",     "paper_ref", "predicted",
                                           "measured", "error",   "literature",   "runtime_s", "verdict",
                                           "verdict_rule", "reason", "scenes", "fit_window"};
  for (const auto& [k, v] : j.items()) {
    if (!named.count(k)) r.extra[k] = v;
  }
  return r;
}

json to_json(const Report& report) {
  json claims = json::array();
  for (const auto& r : report.rows) {
    json j{{"id", r.id},
           {"kind", r.kind},
           {"relation", r.relation},
           {"paper_ref", r.paper_ref},
           {"predicted", r.predicted},
           {"measured", r.measured ? json(*r.measured) : json(nullptr)},
           {"error", r.error ? json(*r.error) : json(nullptr)},
           {"literature", r.literature},
           {"runtime_s", r.runtime_s},
           {"verdict", verdict_name(r.verdict)},
           {"verdict_rule", r.verdict_rule},
           {"reason", r.reason},
           {"scenes", r.scenes},
           {"fit_window", r.fit_window}};
    for (const auto& [k, v] : r.extra.items()) j[k] = v;
    claims.push_back(std::move(j));
  }
  json other = json::array();
  for (const auto& r : report.other_tier_rows) {
    other.push_back({{"id", r.id}, {"measured", r.measured ? json(*r.measured) : json(nullptr)},
                     {"error", r.error ? json(*r.error) : json(nullptr)}, {"runtime_s", r.runtime_s},
                     {"verdict", verdict_name(r.verdict)}});
  }
  json figures = json::array();
  for (const auto& f : report.figures) {
    figures.push_back({{"name", f.name}, {"png", f.png.string()}, {"drawn", f.drawn},
                       {"message", f.message}});
  }
  json out{{"tier", tier_name(report.tier)},
           {"theta_e", report.theta_e},
           {"generated_by",
            {{"program", "jamscale-verify"},
             {"version", std::string(version_string())},
             {"git_commit", std::string(git_commit())}}},
           {"claims", claims},
           {"other_tier", other},
           {"convergence", report.convergence},
           {"figures", figures}};
  add_measured_theta_e(out);
  return out;
}

std::string to_markdown(const Report& report) {
  std::ostringstream md;
  md << "# jamscale verification report (" << tier_name(report.tier) << " tier)\n\n"
     << "Generated by jamscale-verify " << version_string() << " (" << git_commit()
     << "). Predictions at θe = " << cli::format_g(report.theta_e) << ".\n\n";
  // The rows as verification.json has them: their predictions from our own θe.
  const json as_json = to_json(report);
  md << measured_theta_e_line(as_json) << "\n\n"
     << "## Table 1 and Appendix C claims\n\n";
  cli::TextTable sim{{"id", "kind", "relation", "paper", "predicted", "prediction from our θe",
                      "measured", "error", "literature", "runtime_s", "verdict", "rule", "σ needed",
                      "reason"},
                     {}};
  cli::TextTable paper{{"id", "relation", "paper", "theory", "printed", "tolerance", "verdict",
                        "note"},
                       {}};
  for (std::size_t i = 0; i < report.rows.size(); ++i) {
    const ReportRow& r = report.rows[i];
    if (!is_paper_check(r)) {
      const json ours =
          as_json["claims"][i].value("predicted_from_measured_theta_e", json(nullptr));
      sim.rows.push_back({r.id, r.kind, r.relation, r.paper_ref, predicted_cell(r.predicted),
                          prediction_cell(ours, r.predicted.size()), fmt(r.measured),
                          fmt(r.error), literature_cell(r.literature),
                          cli::format_fixed(r.runtime_s, 3), verdict_name(r.verdict), rule_cell(r.verdict_rule),
                          resolution_cell(r.verdict_rule), r.reason});
    } else {
      paper.rows.push_back({r.id, r.relation, r.paper_ref, predicted_cell(r.predicted),
                            fmt(r.measured), fmt(r.error, 2), verdict_name(r.verdict), r.reason});
    }
  }
  sim.print_markdown(md);
  md << "\n## The paper's printed numbers against the theory module\n\n"
     << "Theory at θe = " << cli::format_g(report.theta_e)
     << "; a printed number is consistent when it is reproduced, to half a unit of its last "
        "digit, at θe = 0.44 (numerics) or θe = 0.42311 (replica).\n\n";
  paper.print_markdown(md);
  md << "\n## Error against run time\n\n"
     << "Each measured claim fitted again with only the first 25 % and 50 % of every state point's "
        "averaged samples (block errors from timeseries.tsv; fit error only, no window scan): how "
        "the exponent's error shrinks with the simulation time spent. Claims on run-level "
        "observables (ε_v, ℓ_c) and products of observables (𝓛²𝓙/μ) have no per-sample series and are not listed.\n\n";
  cli::TextTable ert{{"id", "tier", "fraction", "runtime_s", "measured", "error (fit)", "status"}, {}};
  for (const auto& r : report.rows) {
    if (!r.extra.contains("error_vs_runtime") || !r.extra["error_vs_runtime"].is_array()) continue;
    for (const auto& e : r.extra["error_vs_runtime"]) {
      auto num = [](const json& v, int sig) { return v.is_number() ? cli::format_g(v.get<double>(), sig) : std::string("—"); };
      ert.rows.push_back({r.id, tier_name(report.tier), num(e["fraction"], 2), num(e["runtime_s"], 4),
                          num(e["measured"], 4), num(e["error_fit"], 2), e["status"].get<std::string>()});
    }
  }
  ert.print_markdown(md);
  if (!report.other_tier_rows.empty()) {
    md << "\n## Error against run time, across tiers\n\n"
       << "The same exponent measured at each tier: the run time is the sum over the state points "
          "fitted (the simulation cost of the measurement), the error the total 1σ (fit and window "
          "spread).\n\n";
    cli::TextTable across{{"id", "tier", "points", "runtime_s", "measured", "error", "verdict"}, {}};
    auto add = [&](const ReportRow& r, Tier t) {
      if (is_paper_check(r) || r.verdict == Verdict::kNotRun) return;
      const std::size_t n = r.extra.contains("points") ? r.extra["points"].size() : 0;
      across.rows.push_back({r.id, tier_name(t), std::to_string(n), cli::format_fixed(r.runtime_s, 0),
                             fmt(r.measured), fmt(r.error, 2), verdict_name(r.verdict)});
    };
    for (const auto& q : report.other_tier_rows) {
      add(q, report.tier == Tier::kFull ? Tier::kQuick : Tier::kFull);
      for (const auto& r : report.rows) {
        if (r.id == q.id || r.id.rfind(q.id + "@", 0) == 0) add(r, report.tier);
      }
    }
    across.print_markdown(md);
  }
  md << convergence_markdown(report.convergence);
  md << "\n## Figures\n\n";
  for (const auto& f : report.figures) {
    if (f.drawn) {
      md << "- **" << f.name << "**: " << f.message << "\n\n  ![" << f.name << "](" << f.png.string()
         << ")\n";
    } else {
      md << "- **" << f.name << "**: not drawn: " << f.message << "\n";
    }
  }
  return md.str();
}

std::string to_text(const Report& report) {
  std::ostringstream out;
  cli::TextTable t{{"id", "kind", "predicted", "measured", "±", "verdict", "runtime_s"}, {}};
  int counts[8] = {0, 0, 0, 0, 0, 0, 0, 0};
  for (const auto& r : report.rows) {
    t.rows.push_back({r.id, r.kind, predicted_cell(r.predicted), fmt(r.measured), fmt(r.error, 2),
                      verdict_name(r.verdict), cli::format_fixed(r.runtime_s, 3)});
    ++counts[static_cast<int>(r.verdict)];
  }
  t.print_text(out);
  out << "\n";
  for (int v = 0; v < 8; ++v) {
    out << (v ? ", " : "") << counts[v] << ' ' << verdict_name(static_cast<Verdict>(v));
  }
  out << "\n";
  json rows = json::array();
  for (const auto& r : report.rows) {
    rows.push_back({{"id", r.id}, {"measured", r.measured ? json(*r.measured) : json(nullptr)},
                    {"error", r.error ? json(*r.error) : json(nullptr)},
                    {"verdict", verdict_name(r.verdict)}});
  }
  if (const auto m = find_measured_theta_e(rows)) {
    out << "our θe: " << cli::format_g(m->value, 4) << " ± " << cli::format_g(m->error, 2) << " ("
        << m->row << ")\n";
  }
  for (const auto& r : report.rows) {
    if (r.verdict == Verdict::kNotRun) out << "  not-run " << r.id << ": " << r.reason << "\n";
  }
  for (const auto& r : report.rows) {
    if (r.verdict == Verdict::kInconsistent || r.verdict == Verdict::kFail) {
      out << "  " << verdict_name(r.verdict) << " " << r.id << ": " << r.reason << "\n";
    }
  }
  return out.str();
}

}  // namespace jamscale::verification
