#include "jamscale/verification/claim_fit.hpp"

#include "jamscale/verification/axis.hpp"

#include "jamscale/verification/crossover.hpp"
#include "jamscale/verification/packing_forces.hpp"
#include "jamscale/verification/point_curves.hpp"
#include "jamscale/verification/references.hpp"

#include <algorithm>
#include <cmath>
#include <iomanip>
#include <sstream>
#include <string>

#include "cli_support.hpp"

#include "jamscale/analysis/blocking.hpp"
#include "jamscale/analysis/error.hpp"
#include "jamscale/analysis/tsv_table.hpp"
#include "jamscale/analysis/fit_uncertainty.hpp"
#include "jamscale/analysis/power_law_fit.hpp"
#include "jamscale/analysis/profile_likelihood.hpp"
#include "jamscale/theory/exponents.hpp"
#include "jamscale/theory/theta.hpp"

namespace jamscale::verification {

namespace an = jamscale::analysis;
using nlohmann::json;

Observed observed(const PointObservables& p, const std::string& name) {
  if (!p.observables.contains(name)) {
    throw VerificationError("point '" + p.id + "' has no observable '" + name + "'");
  }
  const auto& o = p.observables[name];
  Observed r;
  if (o.contains("mean") && o["mean"].is_number()) r.mean = o["mean"].get<double>();
  if (o.contains("error") && o["error"].is_number()) r.error = o["error"].get<double>();
  r.converged = o.value("error_converged", true);
  r.window_tested = o.value("drift_tested", true);
  return r;
}

namespace {

// The factors of x (a spec built in code may set `x` alone: one observable).
std::vector<ObservableTerm> x_axis(const ClaimTierSpec& spec) {
  return spec.x_terms.empty() ? std::vector<ObservableTerm>{{spec.x, 1.0}} : spec.x_terms;
}

const PointObservables& find_point(const std::vector<PointObservables>& points, const std::string& id) {
  for (const auto& p : points) {
    if (p.id == id) return p;
  }
  throw VerificationError("claims file names point '" + id + "', which its campaign does not have");
}

// Every name of x and y is an observable or a scene constant at every point of the spec: else a
// VerificationError naming the claim, the key and the token.
void check_axis_names(const Claim& claim, const ClaimTierSpec& spec, Tier tier,
                      const std::vector<PointObservables>& points) {
  std::vector<std::string> ids = spec.points;
  ids.insert(ids.end(), spec.hard_limit.begin(), spec.hard_limit.end());
  const auto check = [&](const char* key, const std::string& text, const std::vector<ObservableTerm>& terms) {
    for (const auto& id : ids) {
      const PointObservables& p = find_point(points, id);
      for (const auto& t : terms) {
        if (p.observables.contains(t.name)) continue;
        throw VerificationError("claim '" + claim.id + "' (" + tier_name(tier) + " tier" +
                                (spec.label.empty() ? "" : ", " + spec.label) + "): '" + key + "' = '" + text +
                                "' names '" + t.name + "': point '" + id + "' has no observable '" + t.name +
                                "' and it is not a scene constant the point's scene fixes (" + kSceneConstants + ")");
      }
    }
  };
  check("x", spec.x, x_axis(spec));
  check("y", spec.y_name, spec.y);
}

// The fit with the errors of x entering by effective variance (Orear, Am. J. Phys. 50, 912
// (1982)): σ_eff² = σ_y² + (b y σ_x / |x − x_c|)², with b and x_c from the previous pass. This
// matters for the inverse fits (y = 𝓙, known to 1e-4, against x = μ or φ with real error bars).
// Throws AnalysisError when the fit cannot be made.
struct XErrorFit {
  an::PowerLawFit fit;
  std::vector<double> sigma_eff;
};
XErrorFit fit_with_x_errors(const std::vector<double>& x, const std::vector<double>& y,
                            const std::vector<double>& sx, const std::vector<double>& sy,
                            const std::string& x_name, const std::string& y_name,
                            const an::PowerLawModel& model) {
  constexpr int kPasses = 4;  // the effective variance settles in two or three
  XErrorFit r{{}, sy};
  const std::string sigma_name = y_name + "_error";  // FitData holds views: the name must outlive it
  for (int pass = 0; pass < kPasses; ++pass) {
    const an::FitData d{x, y, r.sigma_eff, x_name, y_name, sigma_name};
    const std::optional<double> guess =
        pass > 0 && r.fit.converged() ? std::optional<double>(r.fit.x_c) : std::nullopt;
    r.fit = an::fit_power_law_model(d, {model.critical, guess});
    if (!r.fit.converged()) break;
    const double xc = model.critical == an::CriticalPoint::kFree ? r.fit.x_c : 0.0;
    for (std::size_t k = 0; k < x.size(); ++k) {
      const double slope = r.fit.exponent * y[k] / std::abs(x[k] - xc);  // |dy/dx|
      r.sigma_eff[k] = std::hypot(sy[k], slope * sx[k]);
    }
  }
  return r;
}

// The measured quantity and its error from the fitted exponent b (b itself, or 1/b).
std::pair<double, double> measured_from(const ClaimTierSpec& spec, double b, double error) {
  if (spec.measure == "inverse-exponent") {
    b = 1.0 / b;
    error = error * b * b;
  }
  return {spec.map_scale * b + spec.map_offset, std::abs(spec.map_scale) * error};
}

// One row of an error-against-run-time table: the claim's fit on a reduced sample (status,
// measured, error_fit; null when the fit fails or does not converge).
void add_refit(json& row, const ClaimTierSpec& spec, const std::vector<double>& x, const std::vector<double>& y,
               const std::vector<double>& sx, const std::vector<double>& sy, const an::PowerLawModel& model) {
  try {
    const an::PowerLawFit fit = fit_with_x_errors(x, y, sx, sy, spec.x, spec.y_name, model).fit;
    row["status"] = std::string(an::to_string(fit.status));
    const auto [b, e] = measured_from(spec, fit.exponent, fit.exponent_error);
    row["measured"] = fit.converged() ? json(b) : json(nullptr);
    row["error_fit"] = fit.converged() ? json(e) : json(nullptr);
  } catch (const an::AnalysisError& err) {
    row["status"] = err.what();
    row["measured"] = nullptr;
    row["error_fit"] = nullptr;
  }
}

// Error against run time: the same fit using only the first `fraction` of every point's averaged
// samples (block mean and error of x and y from timeseries.tsv), so the exponent's error can be
// read against the simulation time it cost. Only for observables with a column in timeseries.tsv.
json error_vs_runtime(const ClaimTierSpec& spec, const std::vector<PointResult>& points,
                      const an::PowerLawModel& model, const std::vector<double>& fractions) {
  json out = json::array();
  std::vector<an::TsvTable> tables;
  std::vector<double> transients, runtimes;
  // A product has no column.
  if (!is_single_observable(spec.y) || !is_single_observable(x_axis(spec))) return out;
  const std::string y_col = spec.y[0].name;
  for (const auto& id : spec.points) {
    const auto it = std::find_if(points.begin(), points.end(), [&](const PointResult& p) { return p.id == id; });
    if (it == points.end()) return out;
    const PointResult& p = *it;
    tables.push_back(an::TsvTable::read(p.dir / "timeseries.tsv"));
    if (!tables.back().has_column(spec.x) || !tables.back().has_column(y_col)) return out;
    transients.push_back(p.summary["scene"]["drive"]["transient"].get<double>());
    runtimes.push_back(p.summary.value("runtime_s", 0.0));
  }
  for (double f : fractions) {
    std::vector<double> x, y, sx, sy;
    double runtime = 0.0;
    for (std::size_t k = 0; k < tables.size(); ++k) {
      const auto strain = tables[k].column("strain");
      const auto cx = tables[k].column(spec.x), cy = tables[k].column(y_col);
      std::vector<double> vx, vy;
      for (std::size_t r = 0; r < strain.size(); ++r) {
        if (strain[r] > transients[k] + 1e-12) {
          vx.push_back(cx[r]);
          vy.push_back(cy[r]);
        }
      }
      const auto n = static_cast<std::size_t>(std::ceil(f * double(vx.size())));
      if (n < 4) return out;
      vx.resize(n);
      vy.resize(n);
      const auto bx = an::block_average(vx), by = an::block_average(vy);
      x.push_back(bx.mean);
      sx.push_back(bx.error);
      y.push_back(by.mean);
      sy.push_back(by.error);
      runtime += f * runtimes[k];  // the averaged part dominates; the transient is counted pro rata
    }
    json row{{"fraction", f}, {"runtime_s", runtime}};
    add_refit(row, spec, x, y, sx, sy, model);
    out.push_back(row);
  }
  return out;
}

// The column of packings.tsv behind a packing ensemble's observable (network_summary.hpp's
// packing_observables).
std::string packing_column(const std::string& observable) {
  if (observable == "particles") return "non_rattlers";
  if (observable == "delta_mu_N_plus") return "delta_mu_plus";
  if (observable == "delta_mu_N_minus") return "delta_mu_minus";
  return observable;
}

// Error against run time for a packing campaign: the fit refitted with the first fraction f of
// each point's packings (packings.tsv, in seed order), each point's mean and σ/√M over the
// packings that have a finite value, the run time the sum of those packings' seconds.
json error_vs_packings(const ClaimTierSpec& spec, const std::vector<PointResult>& points,
                       const an::PowerLawModel& model, const std::vector<double>& fractions) {
  json out = json::array();
  // A product has no column.
  if (!is_single_observable(spec.y) || !is_single_observable(x_axis(spec))) return out;
  const std::string x_col = packing_column(spec.x), y_col = packing_column(spec.y[0].name);
  std::vector<an::TsvTable> tables;
  for (const auto& id : spec.points) {
    const auto it = std::find_if(points.begin(), points.end(), [&](const PointResult& p) { return p.id == id; });
    if (it == points.end()) return out;
    tables.push_back(an::TsvTable::read(it->dir / "packings.tsv"));
    if (!tables.back().has_column(x_col) || !tables.back().has_column(y_col) || !tables.back().has_column("seconds")) {
      return out;
    }
  }
  const auto mean_error = [](std::span<const double> v, std::size_t n) {
    double m = 0, m2 = 0;
    std::size_t k = 0;
    for (std::size_t r = 0; r < n; ++r) {
      if (!std::isfinite(v[r])) continue;
      m += v[r];
      m2 += v[r] * v[r];
      ++k;
    }
    if (k < 3) return std::pair{std::nan(""), std::nan("")};
    m /= double(k);
    const double var = std::max(0.0, (m2 - double(k) * m * m) / double(k - 1));
    return std::pair{m, std::sqrt(var / double(k))};
  };
  for (double f : fractions) {
    std::vector<double> x, y, sx, sy;
    double runtime = 0.0;
    std::size_t packings = 0;
    for (const auto& t : tables) {
      const auto n = static_cast<std::size_t>(std::ceil(f * double(t.rows())));
      const auto [mx, ex] = mean_error(t.column(x_col), n);
      const auto [my, ey] = mean_error(t.column(y_col), n);
      x.push_back(mx);
      sx.push_back(ex);
      y.push_back(my);
      sy.push_back(ey);
      const auto sec = t.column("seconds");
      for (std::size_t r = 0; r < n; ++r) runtime += sec[r];
      packings += n;
    }
    json row{{"fraction", f}, {"runtime_s", runtime}, {"packings", packings}};
    add_refit(row, spec, x, y, sx, sy, model);
    out.push_back(row);
  }
  return out;
}

// The prediction compared with: the theory at θe for the spec's key; and the rule with its
// alternative's value filled in when the alternative is the theory at another θe.
VerdictRule rule_for(const Claim& claim, const ClaimTierSpec& spec) {
  VerdictRule r = claim.rule.verdict;
  if (claim.rule.alternative_theta_e && r.alternative) {
    r.alternative->value = theory::find_exponent(spec.compare)->value(*claim.rule.alternative_theta_e);
  }
  return r;
}

// The row's verdict from its measurement (verdict.hpp), recorded in the row.
void apply_verdict(ReportRow& row, const Measurement& m, double predicted, const VerdictRule& rule) {
  VerdictResult v = decide_claim(m, predicted, rule);
  row.verdict = v.verdict;
  row.verdict_rule = std::move(v.rule);
  row.reason = v.explanation + (row.reason.empty() ? "" : "; " + row.reason);
}

}  // namespace

ReportRow measure_claim(const Claim& claim, const ClaimTierSpec& spec, Tier tier, double theta_e,
                        const std::vector<PointObservables>& points) {
  // Points whose run ended in an outcome (jammed, collapsed) have no steady state to fit: the row
  // is measured on the others and lists them, with their status and strain.
  json left_out = json::array();
  ClaimTierSpec kept = spec;
  kept.points.clear();
  for (const auto& id : spec.points) {
    const PointObservables& p = find_point(points, id);
    if (p.status == "completed") {
      kept.points.push_back(id);
    } else {
      left_out.push_back({{"id", id}, {"status", p.status}, {p.clock + "_done", p.strain_done},
                          {"clock", p.clock}, {"message", p.stop_message}});
    }
  }
  if (!left_out.empty()) {
    std::string which;
    for (const auto& l : left_out) {
      std::ostringstream at;
      const std::string clock = l["clock"].get<std::string>();
      at << std::setprecision(3) << l[clock + "_done"].get<double>();
      which += (which.empty() ? "" : "; ") + l["id"].get<std::string>() + " " +
               l["status"].get<std::string>() + " at " +
               (clock == "strain" ? "strain " : "collisions per particle ") + at.str();
    }
    const std::size_t needed = claim.kind == "check"              ? 1u
                               : spec.model == "critical-free"    ? 4u
                               : spec.model == "power-law"        ? 3u
                               : spec.model == "mean"             ? 2u
                                                                  : 1u;
    ReportRow row;
    if (kept.points.size() >= needed || !spec.crossover.between.empty()) {
      row = measure_claim(claim, kept, tier, theta_e, points);
    } else {
      row.runtime_s = 0.0;
      Measurement m;
      m.undetermined_reason = "too few points ran to a steady state (" + std::to_string(kept.points.size()) +
                              " of " + std::to_string(spec.points.size()) + ", the fit needs " +
                              std::to_string(needed) + ")";
      if (claim.kind == "check") {
        row.verdict = Verdict::kFail;  // an identity that could not be tested does not pass
        row.reason = m.undetermined_reason;
      } else {
        const double predicted = theory::find_exponent(spec.compare)->value(theta_e);
        row.extra["compared_with"] = {{"key", spec.compare}, {"value", predicted}};
        apply_verdict(row, m, predicted, rule_for(claim, spec));
      }
    }
    row.extra["left_out"] = left_out;
    row.reason += "; points left out (no steady state): " + which;
    for (const auto& id : spec.points) {
      if (std::find(kept.points.begin(), kept.points.end(), id) != kept.points.end()) continue;
      const PointObservables& p = find_point(points, id);
      row.runtime_s += p.runtime_s;
      if (!p.scene.empty()) row.scenes.push_back(p.scene);
    }
    return row;
  }
  if (!spec.crossover.between.empty()) {
    // Rate ladders: the fit is over one crossover point per ladder (crossover.hpp).
    const CrossoverPoints cp = crossover_points(spec, points);
    ClaimTierSpec derived = spec;
    derived.crossover = {};
    derived.points = cp.ids;
    ReportRow row = cp.ids.empty() ? ReportRow{} : measure_claim(claim, derived, tier, theta_e, cp.points);
    row.extra["crossover"] = cp.detail;
    std::string missing;
    for (const auto& u : cp.unbracketed) missing += (missing.empty() ? "" : "; ") + u;
    if (cp.ids.empty()) {
      Measurement m;
      m.undetermined_reason = "no rate ladder brackets the crossover: " + missing;
      row.extra["compared_with"] = {{"key", spec.compare},
                                    {"value", theory::find_exponent(spec.compare)->value(theta_e)}};
      apply_verdict(row, m, theory::find_exponent(spec.compare)->value(theta_e), rule_for(claim, spec));
    } else if (!missing.empty()) {
      row.reason += "; ladders left out: " + missing;
    }
    // Every rung of the spec ran for this row, ladders left out included.
    row.runtime_s = 0.0;
    row.scenes.clear();
    for (const auto& id : spec.points) {
      const PointObservables& p = find_point(points, id);
      row.runtime_s += p.runtime_s;
      if (!p.scene.empty()) row.scenes.push_back(p.scene);
    }
    return row;
  }
  ReportRow row;
  std::vector<double> x, y, sy, sx;
  std::vector<std::string> unconverged;
  std::vector<std::size_t> x_unconverged;  // indices of points whose x error did not converge
  std::vector<std::string> untested_windows;  // points whose own fit window was not drift-tested
  json point_rows = json::array();
  double runtime = 0.0;
  check_axis_names(claim, spec, tier, points);
  const std::vector<ObservableTerm> x_terms = x_axis(spec);
  for (const auto& id : spec.points) {
    const PointObservables& p = find_point(points, id);
    const Observed ox = observed_axis(p, x_terms), oy = observed_axis(p, spec.y);
    x.push_back(ox.mean);
    y.push_back(oy.mean);
    sy.push_back(oy.error);
    sx.push_back(std::isfinite(ox.error) ? ox.error : 0.0);
    // A "mean" claim averages y alone (x only labels the points): only y's errors count. For a
    // fit, an unconverged x error counts unless it is negligible (decided after the fit).
    if (!ox.converged && spec.model != "mean") x_unconverged.push_back(x.size() - 1);
    if (!oy.converged) unconverged.push_back(id + " (" + spec.y_name + ")");
    if (!oy.window_tested) untested_windows.push_back(id + " (" + spec.y_name + ")");
    runtime += p.runtime_s;
    point_rows.push_back({{"id", id}, {spec.x, ox.mean}, {spec.x + "_error", ox.error},
                          {spec.y_name, oy.mean}, {spec.y_name + "_error", oy.error},
                          {"errors_converged", ox.converged && oy.converged},
                          {"runtime_s", p.runtime_s}, {"reused", p.reused}, {"sim_commit", p.sim_commit}});
    if (!p.scene.empty()) row.scenes.push_back(p.scene);
  }
  row.runtime_s = runtime;
  row.extra["points"] = point_rows;
  row.extra["x"] = spec.x;
  row.extra["y"] = spec.y_name;
  row.extra["model"] = spec.model;
  row.extra["measure"] = spec.measure;
  if (spec.map_scale != 1.0 || spec.map_offset != 0.0) {
    row.extra["exponent_map"] = {{"scale", spec.map_scale}, {"offset", spec.map_offset}};
  }
  if (!spec.note.empty()) row.extra["tier_note"] = spec.note;

  if (claim.kind == "check") {
    // Each point's y/x against the expected value (an identity of the engine).
    std::vector<CheckPoint> cps;
    json values = json::array();
    for (std::size_t k = 0; k < x.size(); ++k) {
      const double r = y[k] / x[k];
      const double e = std::abs(r) * std::hypot(sy[k] / y[k], sx[k] / x[k]);
      cps.push_back({spec.points[k], r, e});
      values.push_back({{"id", spec.points[k]}, {"value", r}, {"error", e}});
    }
    VerdictResult v = decide_check(cps, claim.check);
    row.verdict = v.verdict;
    row.verdict_rule = std::move(v.rule);
    row.reason = v.explanation;
    row.extra["check_values"] = values;
    double worst = claim.check.expected;
    for (const auto& c : cps) {
      if (c.value && std::abs(*c.value - claim.check.expected) >= std::abs(worst - claim.check.expected)) worst = *c.value;
    }
    row.measured = worst;  // the point furthest from the expected value
    row.error = claim.check.tolerance;
    return row;
  }

  const VerdictRule rule = rule_for(claim, spec);
  const double predicted = theory::find_exponent(spec.compare)->value(theta_e);
  row.extra["compared_with"] = {{"key", spec.compare}, {"value", predicted}};
  Measurement m;
  m.errors_converged = unconverged.empty();
  m.unconverged = unconverged;
  if (!untested_windows.empty()) {
    std::string which;
    for (const auto& u : untested_windows) which += (which.empty() ? "" : ", ") + u;
    m.sigma_incomplete.push_back("the fit window of " + which +
                                 " is the highest one that could be fitted, so it was not compared "
                                 "with a higher one: the local exponent may still drift");
  }

  if (spec.model == "mean") {
    // Each point measured the exponent itself (e.g. lever_rate_exponent, fitted within the run):
    // their weighted mean, the error scaled up by √(χ²/dof) when the points scatter more than
    // their errors say.
    double sw = 0, swy = 0;
    std::size_t used = 0;
    for (std::size_t k = 0; k < y.size(); ++k) {
      if (!std::isfinite(y[k]) || !(sy[k] > 0)) continue;
      sw += 1.0 / (sy[k] * sy[k]);
      swy += y[k] / (sy[k] * sy[k]);
      ++used;
    }
    if (used == 0) {
      m.undetermined_reason = "no point has a finite " + spec.y_name + " with an error";
      // An observable that could not be measured says why (e.g. packing_forces.hpp's fits).
      for (const auto& id : spec.points) {
        for (const auto& t : spec.y) {
          const json& obs = find_point(points, id).observables;
          if (!obs.contains(t.name)) continue;
          const json& o = obs[t.name];
          if (o.contains("reason") && o["reason"].is_string()) {
            m.undetermined_reason += "; " + id + ": " + o["reason"].get<std::string>();
          }
        }
      }
      apply_verdict(row, m, predicted, rule);
      return row;
    }
    const double mean = swy / sw;
    double chi2 = 0;
    for (std::size_t k = 0; k < y.size(); ++k) {
      if (std::isfinite(y[k]) && sy[k] > 0) chi2 += std::pow((y[k] - mean) / sy[k], 2);
    }
    const double scale = used > 1 ? std::max(1.0, std::sqrt(chi2 / double(used - 1))) : 1.0;
    const double sigma = scale / std::sqrt(sw);
    row.measured = mean;
    row.error = sigma;
    row.extra["error_scale"] = scale;
    row.extra["points_used"] = used;
    m.value = mean;
    m.error = sigma;
    row.reason = "weighted mean of " + std::to_string(used) + " points (scatter scale " + cli::format_g(scale, 3) + ")";
    apply_verdict(row, m, predicted, rule);
    return row;
  }
  // A log–log fit needs y > 0; say which points are not (a finding, e.g. δz < 0 when soft
  // contacts are compressed beyond the isostatic count).
  std::string nonpositive;
  for (std::size_t k = 0; k < y.size(); ++k) {
    if (!(y[k] > 0.0)) {
      nonpositive += (nonpositive.empty() ? "" : ", ") + spec.points[k] + " (" + spec.y_name + " = " +
                     cli::format_g(y[k], 4) + " ± " + cli::format_g(sy[k], 2) + ")";
    }
  }
  if (!nonpositive.empty()) {
    m.undetermined_reason = spec.y_name + " is not positive at " + nonpositive +
                            ", so it is not a power law of " + spec.x + " over these points";
    apply_verdict(row, m, predicted, rule);
    return row;
  }
  const an::PowerLawModel model{spec.model == "critical-free" ? an::CriticalPoint::kFree
                                                              : an::CriticalPoint::kNone,
                                std::nullopt};
  an::PowerLawFit fit;
  std::vector<double> s_eff;
  try {
    auto r = fit_with_x_errors(x, y, sx, sy, spec.x, spec.y_name, model);
    fit = r.fit;
    s_eff = std::move(r.sigma_eff);
  } catch (const an::AnalysisError& e) {
    m.undetermined_reason = std::string("the fit could not be made: ") + e.what();
    apply_verdict(row, m, predicted, rule);
    return row;
  }
  row.extra["effective_y_errors"] = s_eff;
  // An unconverged error is a lower bound. x's enters σ_eff² as (dy/dx σ_x)²; when even ten times
  // that term (σ_x three times larger) stays below σ_y² it cannot move the fit, so it does not
  // cap the verdict (𝓙 under pressure control: p held to 1 % gives σ_𝓙/𝓙 ~ 1e-4).
  {
    const double xc = fit.converged() && model.critical == an::CriticalPoint::kFree ? fit.x_c : 0.0;
    json negligible = json::array();
    for (std::size_t k : x_unconverged) {
      const double term = fit.converged() ? std::abs(fit.exponent * y[k] / (x[k] - xc)) * sx[k] : INFINITY;
      if (std::sqrt(10.0) * term < sy[k]) {
        negligible.push_back(spec.points[k]);
      } else {
        m.unconverged.push_back(spec.points[k] + " (" + spec.x + ")");
      }
    }
    m.errors_converged = m.unconverged.empty();
    if (!negligible.empty()) row.extra["unconverged_but_negligible_x_errors"] = negligible;
  }
  const bool free_xc = model.critical == an::CriticalPoint::kFree;
  row.fit_window = {{"x", spec.x}, {"x_first", fit.x_first}, {"x_last", fit.x_last},
                    {"points", fit.points}};
  row.extra["fit"] = {{"status", std::string(an::to_string(fit.status))},
                      {"exponent", fit.exponent}, {"exponent_error", fit.exponent_error},
                      {"amplitude", fit.amplitude}, {"x_c", fit.converged() && free_xc ? json(fit.x_c) : json(nullptr)},
                      {"x_c_error", fit.converged() && free_xc ? json(fit.x_c_error) : json(nullptr)},
                      {"chi2_per_dof", std::isfinite(fit.chi2_per_dof()) ? json(fit.chi2_per_dof()) : json(nullptr)},
                      {"error_scale", fit.error_scale}};
  if (!fit.converged()) {
    m.undetermined_reason = "the fit did not converge (" + std::string(an::to_string(fit.status)) +
                            "): the " + tier_name(tier) + "-tier points do not determine the exponent" +
                            (free_xc ? " (nor the critical value " + spec.x + "_c)" : "");
    apply_verdict(row, m, predicted, rule);
    return row;
  }
  if (free_xc) row.extra["critical_value"] = {{"name", spec.x + "_c"}, {"value", fit.x_c}, {"error", fit.x_c_error}};
  const std::string sigma_name = spec.y_name + "_error";  // FitData holds views: it must outlive data
  const an::FitData data{x, y, s_eff, spec.x, spec.y_name, sigma_name};
  // Systematic: the exponent's spread over fit windows.
  double window_sigma = 0.0;
  std::string window_note;
  try {
    const an::WindowScan scan = an::scan_fit_windows(data, model);
    window_sigma = scan.systematic_error;
    if (scan.fits.size() - scan.failed < 2) {
      window_note = " (one usable fit window only: no window systematic could be estimated)";
    }
    row.extra["window_scan"] = {{"windows", scan.fits.size()}, {"failed", scan.failed},
                                {"min_points", scan.min_points}, {"exponent_min", scan.exponent_min},
                                {"exponent_max", scan.exponent_max},
                                {"systematic_error", scan.systematic_error}};
  } catch (const an::AnalysisError& e) {
    row.extra["window_scan"] = {{"error", e.what()}};
    window_note = " (window scan failed: no window systematic)";
  }
  auto [measured, sigma_fit] = measured_from(spec, fit.exponent, fit.exponent_error);
  if (free_xc) {
    // Over the few decades a campaign spans, b and x_c trade off and χ² is not quadratic in them:
    // the fit error is the larger of the covariance error and the half width of the profile-
    // likelihood interval (profile_likelihood.hpp); an interval open on one side means the
    // points bound the exponent on that side only.
    try {
      const an::ProfileInterval pb = an::profile_exponent(data, fit);
      const an::ProfileInterval pc = an::profile_critical_value(data, fit);
      const bool crosses_zero = spec.measure == "inverse-exponent" && pb.lo * pb.hi <= 0.0;
      const double m_lo = measured_from(spec, pb.lo, 0.0).first, m_hi = measured_from(spec, pb.hi, 0.0).first;
      const bool closed = pb.bounded() && !crosses_zero;
      row.extra["profile"] = {
          {"delta_chi2", pb.delta_chi2},
          {"exponent_fitted", {{"lo", pb.lo}, {"hi", pb.hi}, {"lo_bounded", pb.lo_bounded}, {"hi_bounded", pb.hi_bounded}}},
          {"measured", {{"lo", std::min(m_lo, m_hi)}, {"hi", std::max(m_lo, m_hi)}, {"closed", closed}}},
          {"critical_value", {{"lo", pc.lo}, {"hi", pc.hi}, {"lo_bounded", pc.lo_bounded}, {"hi_bounded", pc.hi_bounded}}}};
      if (closed) {
        sigma_fit = std::max(sigma_fit, 0.5 * std::abs(m_hi - m_lo));
      } else {
        m.sigma_incomplete.push_back(
            "the profile-likelihood interval of the exponent is open (the points bound it on one side "
            "only: fitted exponent in [" + cli::format_g(pb.lo, 3) + (pb.lo_bounded ? "" : " (open)") +
            ", " + cli::format_g(pb.hi, 3) + (pb.hi_bounded ? "" : " (open)") + "])");
      }
      if (pc.bounded()) {
        // The critical value's error likewise: the larger of covariance and profile.
        row.extra["critical_value"]["error_covariance"] = fit.x_c_error;
        row.extra["critical_value"]["error"] = std::max(fit.x_c_error, pc.half_width());
      }
    } catch (const an::AnalysisError& e) {
      row.extra["profile"] = {{"error", e.what()}};
      m.sigma_incomplete.push_back(std::string("the profile likelihood could not be computed: ") + e.what());
    }
  }
  const double sigma_win = std::abs(measured_from(spec, fit.exponent, window_sigma).second);
  double sigma = std::hypot(sigma_fit, sigma_win);
  row.measured = measured;
  row.error = sigma;
  row.extra["error_fit"] = sigma_fit;
  row.extra["error_window"] = sigma_win;
  row.reason = "fit error " + cli::format_g(sigma_fit, 2) + ", window " + cli::format_g(sigma_win, 2) + window_note;

  double predicted_here = predicted;
  if (!spec.correction_observable.empty()) {
    // The leading correction: factor · d ln(obs)/d ln x over the same points.
    std::vector<double> c, sc;
    for (const auto& id : spec.points) {
      const Observed o = observed(find_point(points, id), spec.correction_observable);
      c.push_back(o.mean);
      sc.push_back(o.error);
      if (!o.converged) m.unconverged.push_back(id + " (" + spec.correction_observable + ")");
    }
    m.errors_converged = m.unconverged.empty();
    try {
      const an::PowerLawFit cf = an::fit_power_law_model(
          an::FitData{x, c, sc, spec.x, spec.correction_observable, spec.correction_observable + "_error"},
          {an::CriticalPoint::kNone, std::nullopt});
      if (!cf.converged()) throw an::AnalysisError("the fit did not converge");
      const double shift = spec.correction_factor * cf.exponent;
      const double shift_error = std::abs(spec.correction_factor) * cf.exponent_error;
      predicted_here = predicted + shift;
      sigma = std::hypot(sigma, shift_error);
      row.extra["correction"] = {{"observable", spec.correction_observable}, {"factor", spec.correction_factor},
                                 {"slope", cf.exponent}, {"slope_error", cf.exponent_error},
                                 {"predicted_asymptotic", predicted}, {"predicted_here", predicted_here},
                                 {"shift", shift}, {"shift_error", shift_error}};
      row.reason += "; leading correction " + cli::format_g(spec.correction_factor, 2) + " · d ln " +
                    spec.correction_observable + "/d ln " + spec.x + " = " + cli::format_g(shift, 3) +
                    " ± " + cli::format_g(shift_error, 2) + " moves the prediction from " +
                    cli::format_g(predicted, 4) + " to " + cli::format_g(predicted_here, 4);
    } catch (const an::AnalysisError& e) {
      m.undetermined_reason = "the leading correction d ln " + spec.correction_observable + "/d ln " + spec.x +
                              " could not be fitted: " + e.what();
      row.measured.reset();
      apply_verdict(row, m, predicted, rule);
      return row;
    }
  }
  if (!is_single_observable(x_terms) && spec.measure == "exponent" && spec.map_scale != 0.0) {
    // A compound x (an exact combination such as 𝓛²/ε_v): the prefactor y/x^b at the predicted
    // exponent b, which the prediction says is flat; its drift over the window is the leading
    // correction the fit absorbs.
    const double b = (predicted_here - spec.map_offset) / spec.map_scale;
    json pre = json::array();
    for (std::size_t k = 0; k < x.size(); ++k) {
      const double v = y[k] / std::pow(x[k], b);
      pre.push_back({{"id", spec.points[k]}, {"value", v}, {"error", v * std::hypot(sy[k] / y[k], b * sx[k] / x[k])}});
    }
    row.extra["prefactor"] = {{"exponent", b}, {"points", pre}};
    const json &lo = pre.front(), &hi = pre.back();
    row.reason += "; y/x^" + cli::format_g(b, 3) + " = " + cli::format_g(lo["value"].get<double>(), 3) + " ± " +
                  cli::format_g(lo["error"].get<double>(), 2) + " at " + spec.points.front() + ", " +
                  cli::format_g(hi["value"].get<double>(), 3) + " ± " + cli::format_g(hi["error"].get<double>(), 2) +
                  " at " + spec.points.back();
  }
  m.value = measured;
  m.error = sigma;

  if (spec.hard_limit.size() == 2) {
    // The hard limit: x and y of the reference point against the same point at half p/k.
    const PointObservables& ref = find_point(points, spec.hard_limit[0]);
    const PointObservables& half = find_point(points, spec.hard_limit[1]);
    json checks = json::array();
    bool converged = true;
    std::string moves;
    auto check = [&](const std::string& name, const Observed& a, const Observed& b) {
      const double shift = b.mean - a.mean;
      const double shift_sigma = std::hypot(a.error, b.error);
      const bool ok = std::abs(shift) <= rule.consistent_sigma * shift_sigma;
      converged = converged && ok;
      moves += (moves.empty() ? "" : ", ") + name + " moves by " + cli::format_g(shift, 3) + " ± " +
               cli::format_g(shift_sigma, 2) + (ok ? "" : " (beyond consistent_sigma)");
      checks.push_back({{"observable", name}, {"value", a.mean}, {"value_at_half_p_over_k", b.mean},
                        {"shift", shift}, {"shift_error", shift_sigma},
                        {"relative_shift", shift / a.mean}, {"converged", ok}});
    };
    check(spec.x, observed_axis(ref, x_terms), observed_axis(half, x_terms));
    check(spec.y_name, observed_axis(ref, spec.y), observed_axis(half, spec.y));
    row.extra["hard_limit"] = {{"reference", spec.hard_limit[0]},
                               {"half_p_over_k", spec.hard_limit[1]},
                               {"checks", checks},
                               {"converged", converged}};
    const std::string what = "hard limit at " + spec.hard_limit[0] + " when p/k is halved: " + moves;
    if (!converged) m.caps.push_back(what);
    row.reason += std::string("; hard limit ") + (converged ? "converged" : "NOT converged") + ": " + moves;
  }
  apply_verdict(row, m, predicted_here, rule);
  return row;
}

ReportRow run_fit_claim(const Claim& claim, const ClaimTierSpec& spec, Tier tier, double theta_e,
                        const VerifyContext& ctx) {
  const auto campaign = ctx.campaigns.find(spec.campaign);
  if (campaign == ctx.campaigns.end()) {
    throw VerificationError("claim '" + claim.id + "' names campaign '" + spec.campaign + "', which is not defined");
  }
  const auto results = run_campaign(campaign->second, tier, ctx.runs_dir, ctx.sim_exe);
  // The small-force exponents are fits over an ensemble's pooled forces, not means the packing
  // runner writes (packing_forces.hpp): made here, for the claims that read them.
  const bool wants_force_exponents = std::any_of(spec.y.begin(), spec.y.end(), [](const ObservableTerm& t) {
    return t.name.starts_with("theta_e_") || t.name.starts_with("theta_ell_");
  });
  std::vector<PointObservables> points;
  json cumulative = nullptr;  // the P(f) figure's data: the last (largest) point of the spec
  for (const auto& p : results) {
    json observables = p.summary.value("observables", json::object());
    // A rate ladder's rate is the scene's (exact: no error), for the crossover (crossover.hpp).
    if (!spec.crossover.between.empty() && !observables.contains(spec.crossover.rate)) {
      const json& drive = p.summary.value("scene", json::object()).value("drive", json::object());
      if (drive.contains(spec.crossover.rate) && drive[spec.crossover.rate].is_number()) {
        observables[spec.crossover.rate] = {{"mean", drive[spec.crossover.rate]}, {"error", 0.0},
                                            {"error_converged", true}, {"estimator", "the scene's value"}};
      }
    }
    // Independent references for the checks (references.hpp), from the point's scene and inputs.
    add_reference_observables(p.summary, p.dir, observables);
    // The scene constants an axis may name (axis.hpp: density, shear_rate, mean_diameter).
    add_scene_constants(p.summary, observables);
    if (wants_force_exponents && p.summary.value("kind", "") == "packing" &&
        std::find(spec.points.begin(), spec.points.end(), p.id) != spec.points.end()) {
      const std::vector<PackingForces> forces = read_ensemble_forces(p.dir);
      const json exponents = force_exponent_observables(forces);
      observables.update(exponents);
      if (p.id == spec.points.back()) {
        const std::string& y = spec.y.front().name;
        const std::string rule = y.substr(y.rfind('_') + 1);
        if (rule == "buckler" || rule == "response") {
          cumulative = {{"point", p.id}, {"rule", rule}, {"curves", cumulative_curves(forces, rule)}};
          for (const char* cls : {"extended", "localized"}) {
            const json& o = exponents[std::string(cls) == "extended" ? "theta_e_" + rule : "theta_ell_" + rule];
            cumulative["fits"][cls] = {{"theta", o.value("mean", json(nullptr))},
                                       {"error", o.value("error", json(nullptr))},
                                       {"window", o.value("window", json(nullptr))}};
          }
          cumulative["theory"] = {{"theta_e", theta_e},
                                  {"theta_ell", theory::theta_ell_from_theta_e(theta_e)}};
        }
      }
    }
    points.push_back({p.id, observables, p.summary.value("runtime_s", 0.0),
                      p.reused, p.summary["generated_by"].value("git_commit", "unknown"),
                      (p.dir.parent_path() / (p.id + ".toml")).string(),
                      p.summary.value("status", std::string("completed")),
                      p.summary.contains("collisions_per_particle_done")
                          ? p.summary.value("collisions_per_particle_done", 0.0)
                          : p.summary.value("strain_done", 0.0),
                      p.summary.value("error", std::string()),
                      p.summary.contains("collisions_per_particle_done")
                          ? std::string("collisions_per_particle")
                          : std::string("strain")});
  }
  ReportRow row = measure_claim(claim, spec, tier, theta_e, points);
  if (!cumulative.is_null()) row.extra["force_cumulative"] = cumulative;
  // The per-point curves the paper's Fig. 6b–d draw (point_curves.hpp), carried by the report.
  json curves = json::array();
  for (const auto& p : results) {
    if (std::find(spec.points.begin(), spec.points.end(), p.id) == spec.points.end()) continue;
    json c = nullptr;
    if (spec.y_name == "lever_rate_exponent") c = lever_rate_curve(p.dir, p.id);
    if (spec.y_name == "velocity_decorrelation_strain" && spec.x == "lever") {
      c = velocity_correlation_curve(p.dir, p.id, p.summary);
    }
    if (!c.is_null()) curves.push_back(std::move(c));
  }
  if (!curves.empty()) row.extra["curves"] = curves;
  if (!spec.crossover.between.empty()) {
    row.extra["error_vs_runtime"] = {{"error", "not computed for a crossover fit (each point is a ladder of runs)"}};
  } else if (row.fit_window.is_object() && claim.kind == "claim") {
    const an::PowerLawModel model{spec.model == "critical-free" ? an::CriticalPoint::kFree
                                                                : an::CriticalPoint::kNone,
                                  std::nullopt};
    try {
      const bool packings = !results.empty() && results.front().summary.value("kind", "") == "packing";
      row.extra["error_vs_runtime"] = packings ? error_vs_packings(spec, results, model, {0.25, 0.5, 1.0})
                                               : error_vs_runtime(spec, results, model, {0.25, 0.5, 1.0});
    } catch (const an::AnalysisError& e) {
      row.extra["error_vs_runtime"] = {{"error", e.what()}};
    }
  }
  return row;
}

}  // namespace jamscale::verification
