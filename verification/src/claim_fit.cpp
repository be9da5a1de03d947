#include "jamscale/verification/claim_fit.hpp"

#include <cmath>
#include <string>

#include "jamscale/analysis/blocking.hpp"
#include "jamscale/analysis/error.hpp"
#include "jamscale/analysis/tsv_table.hpp"
#include "jamscale/analysis/fit_uncertainty.hpp"
#include "jamscale/analysis/power_law_fit.hpp"
#include "jamscale/theory/exponents.hpp"

namespace jamscale::verification {

namespace an = jamscale::analysis;
using nlohmann::json;

namespace {

// Multiples of σ that separate the verdicts (claim_fit.hpp).
constexpr double kConsistentSigma = 2.0;
constexpr double kTensionSigma = 3.0;

// The verdict of a measurement |measured − predicted| / σ = pull, recorded in the row.
void set_verdict(ReportRow& row, double pull) {
  row.extra["pull_sigma"] = pull;
  row.verdict = pull <= kConsistentSigma ? Verdict::kConsistent
                : pull <= kTensionSigma  ? Verdict::kTension
                                         : Verdict::kInconsistent;
}

struct Observed {
  double mean, error;
};

Observed observed(const PointResult& p, const std::string& name) {
  const json& obs = p.summary["observables"];
  if (!obs.contains(name)) {
    throw VerificationError("point '" + p.id + "' (" + p.dir.string() + ") has no observable '" + name + "'");
  }
  const auto& o = obs[name];
  const double mean = o["mean"].is_number() ? o["mean"].get<double>() : std::nan("");
  const double err = o["error"].is_number() ? o["error"].get<double>() : std::nan("");
  return {mean, err};
}

const PointResult& find_point(const std::vector<PointResult>& points, const std::string& id) {
  for (const auto& p : points) {
    if (p.id == id) return p;
  }
  throw VerificationError("claims file names point '" + id + "', which its campaign does not have");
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
                            const ClaimTierSpec& spec, const an::PowerLawModel& model) {
  constexpr int kPasses = 4;  // the effective variance settles in two or three
  XErrorFit r{{}, sy};
  for (int pass = 0; pass < kPasses; ++pass) {
    const an::FitData d{x, y, r.sigma_eff, spec.x, spec.y, spec.y + "_error"};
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
  if (spec.measure == "inverse-exponent") return {1.0 / b, error / (b * b)};
  return {b, error};
}

// Error against run time: the same fit using only the first `fraction` of every point's averaged
// samples (block mean and error of x and y from timeseries.tsv), so the exponent's error can be
// read against the simulation time it cost. Only for observables with a column in timeseries.tsv.
json error_vs_runtime(const ClaimTierSpec& spec, const std::vector<PointResult>& points,
                      const an::PowerLawModel& model, const std::vector<double>& fractions) {
  json out = json::array();
  std::vector<an::TsvTable> tables;
  std::vector<double> transients, runtimes;
  for (const auto& id : spec.points) {
    const PointResult& p = find_point(points, id);
    tables.push_back(an::TsvTable::read(p.dir / "timeseries.tsv"));
    if (!tables.back().has_column(spec.x) || !tables.back().has_column(spec.y)) return out;
    transients.push_back(p.summary["scene"]["drive"]["transient"].get<double>());
    runtimes.push_back(p.summary.value("runtime_s", 0.0));
  }
  for (double f : fractions) {
    std::vector<double> x, y, sx, sy;
    double runtime = 0.0;
    for (std::size_t k = 0; k < tables.size(); ++k) {
      const auto strain = tables[k].column("strain");
      const auto cx = tables[k].column(spec.x), cy = tables[k].column(spec.y);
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
    try {
      const an::PowerLawFit fit = fit_with_x_errors(x, y, sx, sy, spec, model).fit;
      row["status"] = std::string(an::to_string(fit.status));
      const auto [b, e] = measured_from(spec, fit.exponent, fit.exponent_error);
      row["measured"] = fit.converged() ? json(b) : json(nullptr);
      row["error_fit"] = fit.converged() ? json(e) : json(nullptr);
    } catch (const an::AnalysisError& err) {
      row["status"] = err.what();
      row["measured"] = nullptr;
      row["error_fit"] = nullptr;
    }
    out.push_back(row);
  }
  return out;
}

}  // namespace

ReportRow run_fit_claim(const Claim& claim, const ClaimTierSpec& spec, Tier tier, double theta_e,
                        const VerifyContext& ctx) {
  ReportRow row;
  const auto campaign = ctx.campaigns.find(spec.campaign);
  if (campaign == ctx.campaigns.end()) {
    throw VerificationError("claim '" + claim.id + "' names campaign '" + spec.campaign + "', which is not defined");
  }
  const auto points = run_campaign(campaign->second, tier, ctx.runs_dir, ctx.sim_exe);

  std::vector<double> x, y, sy, sx;
  json point_rows = json::array();
  double runtime = 0.0;
  for (const auto& id : spec.points) {
    const PointResult& p = find_point(points, id);
    const Observed ox = observed(p, spec.x), oy = observed(p, spec.y);
    x.push_back(ox.mean);
    y.push_back(oy.mean);
    sy.push_back(oy.error);
    sx.push_back(std::isfinite(ox.error) ? ox.error : 0.0);
    runtime += p.summary.value("runtime_s", 0.0);
    point_rows.push_back({{"id", id}, {spec.x, ox.mean}, {spec.x + "_error", ox.error},
                          {spec.y, oy.mean}, {spec.y + "_error", oy.error},
                          {"runtime_s", p.summary.value("runtime_s", 0.0)}, {"reused", p.reused},
                          {"sim_commit", p.summary["generated_by"].value("git_commit", "unknown")}});
    row.scenes.push_back((p.dir.parent_path() / (id + ".toml")).string());
  }
  row.runtime_s = runtime;
  row.extra["points"] = point_rows;
  row.extra["x"] = spec.x;
  row.extra["y"] = spec.y;
  row.extra["model"] = spec.model;
  row.extra["measure"] = spec.measure;
  row.extra["band"] = spec.band;
  if (!spec.note.empty()) row.extra["tier_note"] = spec.note;

  if (spec.model == "mean") {
    // Each point measured the exponent itself (e.g. lever_rate_exponent, fitted within the run):
    // their weighted mean, the error scaled up by √(χ²/dof) when the points scatter more than
    // their errors say.
    const double predicted = theory::find_exponent(claim.predicts.front())->value(theta_e);
    row.extra["compared_with"] = {{"key", claim.predicts.front()}, {"value", predicted}};
    double sw = 0, swy = 0;
    std::size_t used = 0;
    for (std::size_t k = 0; k < y.size(); ++k) {
      if (!std::isfinite(y[k]) || !(sy[k] > 0)) continue;
      sw += 1.0 / (sy[k] * sy[k]);
      swy += y[k] / (sy[k] * sy[k]);
      ++used;
    }
    if (used == 0) {
      row.verdict = Verdict::kTension;
      row.reason = "no measurement: no point has a finite " + spec.y + " with an error";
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
    const double pull = std::abs(mean - predicted) / sigma;
    set_verdict(row, pull);
    row.reason = "weighted mean of " + std::to_string(used) + " points: " + std::to_string(mean) +
                 " ± " + std::to_string(sigma) + " (scatter scale " + std::to_string(scale) +
                 ") vs predicted " + std::to_string(predicted) + ": " + std::to_string(pull) + "σ";
    return row;
  }
  // A log–log fit needs y > 0; say which points are not (a finding, e.g. δz < 0 when soft
  // contacts are compressed beyond the isostatic count).
  std::string nonpositive;
  for (std::size_t k = 0; k < y.size(); ++k) {
    if (!(y[k] > 0.0)) {
      nonpositive += (nonpositive.empty() ? "" : ", ") + spec.points[k] + " (" + spec.y + " = " +
                     std::to_string(y[k]) + " ± " + std::to_string(sy[k]) + ")";
    }
  }
  if (!nonpositive.empty()) {
    row.verdict = Verdict::kTension;
    row.reason = "no measurement: " + spec.y + " is not positive at " + nonpositive +
                 ", so it is not a power law of " + spec.x + " over these points";
    return row;
  }
  const an::PowerLawModel model{spec.model == "critical-free" ? an::CriticalPoint::kFree
                                                              : an::CriticalPoint::kNone,
                                std::nullopt};
  const double predicted = theory::find_exponent(claim.predicts.front())->value(theta_e);
  row.extra["compared_with"] = {{"key", claim.predicts.front()}, {"value", predicted}};
  an::PowerLawFit fit;
  std::vector<double> s_eff;
  try {
    auto r = fit_with_x_errors(x, y, sx, sy, spec, model);
    fit = r.fit;
    s_eff = std::move(r.sigma_eff);
  } catch (const an::AnalysisError& e) {
    row.verdict = Verdict::kTension;
    row.reason = std::string("no measurement: the fit could not be made: ") + e.what();
    return row;
  }
  row.extra["effective_y_errors"] = s_eff;
  row.fit_window = {{"x", spec.x}, {"x_first", fit.x_first}, {"x_last", fit.x_last},
                    {"points", fit.points}};
  row.extra["fit"] = {{"status", std::string(an::to_string(fit.status))},
                      {"exponent", fit.exponent}, {"exponent_error", fit.exponent_error},
                      {"amplitude", fit.amplitude}, {"x_c", fit.converged() && model.critical == an::CriticalPoint::kFree ? json(fit.x_c) : json(nullptr)},
                      {"x_c_error", fit.converged() && model.critical == an::CriticalPoint::kFree ? json(fit.x_c_error) : json(nullptr)},
                      {"chi2_per_dof", std::isfinite(fit.chi2_per_dof()) ? json(fit.chi2_per_dof()) : json(nullptr)},
                      {"error_scale", fit.error_scale}};
  if (!fit.converged()) {
    row.verdict = Verdict::kTension;
    row.reason = "no measurement: the fit did not converge (" + std::string(an::to_string(fit.status)) +
                 "): the " + tier_name(tier) + "-tier points do not determine the exponent";
    return row;
  }
  try {
    row.extra["error_vs_runtime"] = error_vs_runtime(spec, points, model, {0.25, 0.5, 1.0});
  } catch (const an::AnalysisError& e) {
    row.extra["error_vs_runtime"] = {{"error", e.what()}};
  }
  const an::FitData data{x, y, s_eff, spec.x, spec.y, spec.y + "_error"};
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
  const auto [measured, sigma_fit] = measured_from(spec, fit.exponent, fit.exponent_error);
  const double sigma_win = measured_from(spec, fit.exponent, window_sigma).second;
  const double sigma = std::hypot(sigma_fit, sigma_win);
  row.measured = measured;
  row.error = sigma;
  row.extra["error_fit"] = sigma_fit;
  row.extra["error_window"] = sigma_win;
  const double pull = std::abs(measured - predicted) / sigma;
  set_verdict(row, pull);
  row.reason = "measured " + std::to_string(measured) + " ± " + std::to_string(sigma) +
               " (fit " + std::to_string(sigma_fit) + ", window " + std::to_string(sigma_win) +
               ")" + window_note + " vs predicted " + std::to_string(predicted) + ": " +
               std::to_string(pull) + "σ";

  if (spec.hard_limit.size() == 2) {
    // The hard limit: x and y of the reference point against the same point at half p/k.
    const PointResult& ref = find_point(points, spec.hard_limit[0]);
    const PointResult& half = find_point(points, spec.hard_limit[1]);
    json checks = json::array();
    bool converged = true;
    std::string moves;
    for (const std::string& name : {spec.x, spec.y}) {
      const Observed a = observed(ref, name), b = observed(half, name);
      const double shift = b.mean - a.mean;
      const double shift_sigma = std::hypot(a.error, b.error);
      const bool ok = std::abs(shift) <= kConsistentSigma * shift_sigma;
      converged = converged && ok;
      moves += (moves.empty() ? "" : ", ") + name + " moves by " + std::to_string(shift) + " ± " +
               std::to_string(shift_sigma) + (ok ? "" : " (more than 2σ)");
      checks.push_back({{"observable", name}, {"value", a.mean}, {"value_at_half_p_over_k", b.mean},
                        {"shift", shift}, {"shift_error", shift_sigma},
                        {"relative_shift", shift / a.mean}, {"converged", ok}});
    }
    row.extra["hard_limit"] = {{"reference", spec.hard_limit[0]},
                               {"half_p_over_k", spec.hard_limit[1]},
                               {"checks", checks},
                               {"converged", converged}};
    if (!converged && row.verdict == Verdict::kConsistent) row.verdict = Verdict::kTension;
    row.reason += std::string("; hard limit ") + (converged ? "converged" : "NOT converged") +
                  " at " + spec.hard_limit[0] + " when p/k is halved: " + moves;
  }
  return row;
}

}  // namespace jamscale::verification
