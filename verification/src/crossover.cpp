#include "jamscale/verification/crossover.hpp"

#include <algorithm>
#include <cmath>
#include <map>

#include "cli_support.hpp"

namespace jamscale::verification {

using nlohmann::json;

namespace {

json observable(double mean, double error, bool converged, const std::string& estimator) {
  return {{"mean", std::isfinite(mean) ? json(mean) : json(nullptr)},
          {"error", std::isfinite(error) ? json(error) : json(nullptr)},
          {"error_converged", converged},
          {"estimator", estimator}};
}

struct Rung {
  std::string id;
  double rate, ln_r, sigma_ln_r, ln_stress, sigma_ln_stress;
  bool powers_converged, stress_converged;
};

}  // namespace

CrossoverPoints crossover_points(const ClaimTierSpec& spec, const std::vector<PointObservables>& points) {
  const auto& c = spec.crossover;
  if (c.between.size() != 2) throw VerificationError("crossover: 'between' must name two observables");
  // Group by x: fixed-volume packing fractions are the scenes' values up to round-off through the
  // run's box, so points within 1e-9 (relative) of a group's first x belong to it.
  std::vector<std::pair<double, std::vector<const PointObservables*>>> groups;
  for (const auto& id : spec.points) {
    const auto it = std::find_if(points.begin(), points.end(), [&](const PointObservables& p) { return p.id == id; });
    if (it == points.end()) throw VerificationError("claims file names point '" + id + "', which its campaign does not have");
    const double x = observed(*it, spec.x).mean;
    if (!std::isfinite(x)) throw VerificationError("crossover: point '" + id + "' has no finite " + spec.x);
    auto g = std::find_if(groups.begin(), groups.end(),
                          [&](const auto& e) { return std::abs(e.first - x) <= 1e-9 * std::abs(x); });
    if (g == groups.end()) groups.push_back({x, {}}), g = groups.end() - 1;
    g->second.push_back(&*it);
  }
  std::stable_sort(groups.begin(), groups.end(), [](const auto& l, const auto& r) { return l.first < r.first; });
  CrossoverPoints out;
  for (auto& [x, members] : groups) {
    const std::string name = spec.x + "=" + cli::format_g(x, 6);
    std::vector<Rung> ladder;
    double runtime = 0.0;
    for (const PointObservables* p : members) {
      const Observed a = observed(*p, c.between[0]), b = observed(*p, c.between[1]);
      const Observed rate = observed(*p, c.rate), stress = observed(*p, c.stress);
      if (!(a.mean > 0) || !(b.mean > 0) || !(rate.mean > 0) || !(stress.mean > 0)) {
        throw VerificationError("crossover: point '" + p->id + "' needs positive " + c.between[0] + ", " +
                                c.between[1] + ", " + c.rate + " and " + c.stress);
      }
      const double rel = std::hypot(a.error / a.mean, b.error / b.mean);
      ladder.push_back({p->id, rate.mean, std::log(a.mean / b.mean), rel, std::log(stress.mean),
                        stress.error / stress.mean, a.converged && b.converged, stress.converged});
      runtime += p->runtime_s;
    }
    std::stable_sort(ladder.begin(), ladder.end(), [](const Rung& l, const Rung& r) { return l.rate < r.rate; });
    json g = {{spec.x, x}, {"ratio", c.between[0] + "/" + c.between[1]}, {"rungs", json::array()}};
    for (const auto& r : ladder) {
      g["rungs"].push_back({{"id", r.id}, {"rate", r.rate}, {"ratio", std::exp(r.ln_r)},
                            {"ratio_error", std::exp(r.ln_r) * r.sigma_ln_r},
                            {"stress", std::exp(r.ln_stress)}, {"errors_converged", r.powers_converged && r.stress_converged}});
    }
    // Where R crosses 1 between neighbouring rungs: falling (drag dominates the slower flow, as
    // it must) or rising (which the model excludes: said so).
    std::vector<std::size_t> falling;
    int rising = 0;
    for (std::size_t k = 0; k + 1 < ladder.size(); ++k) {
      if (ladder[k].ln_r > 0.0 && ladder[k + 1].ln_r <= 0.0) falling.push_back(k);
      if (ladder[k].ln_r <= 0.0 && ladder[k + 1].ln_r > 0.0) ++rising;
    }
    g["crossings"] = {{"falling", falling.size()}, {"rising", rising}};
    auto leave_out = [&](const std::string& why) {
      out.unbracketed.push_back(name + " (" + why + ")");
      g["crossover"] = nullptr;
      g["reason"] = why;
      out.detail.push_back(g);
    };
    bool duplicate = false;
    for (std::size_t k = 0; k + 1 < ladder.size(); ++k) duplicate = duplicate || ladder[k].rate == ladder[k + 1].rate;
    if (duplicate) {
      leave_out("two rungs at the same rate: a ladder needs distinct rates");
      continue;
    }
    if (falling.empty()) {
      double lo = INFINITY, hi = -INFINITY;
      for (const auto& r : ladder) lo = std::min(lo, std::exp(r.ln_r)), hi = std::max(hi, std::exp(r.ln_r));
      leave_out(std::to_string(ladder.size()) + " rates, R from " + cli::format_g(lo, 3) + " to " +
                cli::format_g(hi, 3) + (rising ? ": R rises through 1 with the rate, which the model excludes"
                                               : ": R = 1 not bracketed"));
      continue;
    }
    // The first falling crossing from the slow end; more than one (noise) is recorded above.
    const std::size_t k = falling.front();
    const Rung& s = ladder[k];
    const Rung& f = ladder[k + 1];
    const double span = std::log(f.rate) - std::log(s.rate);
    const double t = s.ln_r / (s.ln_r - f.ln_r);  // in (0, 1]
    const double ln_rate = std::log(s.rate) + t * span;
    // δ ln ε̇* = Δ/(a − b)² (−b δa + a δb), a = ln R_slow, b = ln R_fast.
    const double d2 = (s.ln_r - f.ln_r) * (s.ln_r - f.ln_r);
    const double sigma_ln_rate = span / d2 * std::hypot(f.ln_r * s.sigma_ln_r, s.ln_r * f.sigma_ln_r);
    const double slope = (f.ln_stress - s.ln_stress) / span;  // d ln σ/d ln ε̇ between the two
    const double ln_stress = s.ln_stress + t * (f.ln_stress - s.ln_stress);
    const double sigma_ln_stress = std::sqrt(std::pow((1 - t) * s.sigma_ln_stress, 2) +
                                             std::pow(t * f.sigma_ln_stress, 2) +
                                             std::pow(slope * sigma_ln_rate, 2));
    // The asymptotes from the ends of the ladder.
    const Rung& slow = ladder.front();
    const Rung& fast = ladder.back();
    const double eta_v = std::exp(slow.ln_stress) / slow.rate;
    const double bagnold = std::exp(fast.ln_stress) / (fast.rate * fast.rate);
    const double asymptote_rate = eta_v / bagnold;
    const double sigma_ln_asymptote = std::hypot(slow.sigma_ln_stress, fast.sigma_ln_stress);
    if (!(sigma_ln_rate > 0) || !std::isfinite(sigma_ln_rate)) {
      leave_out("the errors of " + c.between[0] + " or " + c.between[1] + " at the bracketing rungs are missing or zero");
      continue;
    }
    const bool converged = s.powers_converged && f.powers_converged;
    const bool stress_converged = converged && s.stress_converged && f.stress_converged;
    const double rate = std::exp(ln_rate);
    g["crossover"] = {{"rate", rate}, {"rate_error", rate * sigma_ln_rate},
                      {"stress", std::exp(ln_stress)}, {"stress_error", std::exp(ln_stress) * sigma_ln_stress},
                      {"bracket", {s.id, f.id}}, {"errors_converged", converged}};
    g["asymptotes"] = {{"viscous_eta", eta_v}, {"bagnold_coefficient", bagnold}, {"rate", asymptote_rate},
                       {"rate_error", asymptote_rate * sigma_ln_asymptote},
                       {"ratio_to_crossover", asymptote_rate / rate},
                       {"ratio_at_slowest", std::exp(slow.ln_r)}, {"ratio_at_fastest", std::exp(fast.ln_r)}};
    out.detail.push_back(g);
    PointObservables d;
    d.id = name;
    d.runtime_s = runtime;
    d.reused = std::all_of(members.begin(), members.end(), [](const PointObservables* p) { return p->reused; });
    d.sim_commit = members.front()->sim_commit;
    const Observed vx = observed(*members.front(), spec.x);
    d.observables[spec.x] = observable(x, std::isfinite(vx.error) ? vx.error : 0.0, vx.converged, "the group's x");
    d.observables["crossover_rate"] =
        observable(rate, rate * sigma_ln_rate, converged,
                   "ln R interpolated in ln rate between the rates bracketing R = 1, R = " +
                       c.between[0] + "/" + c.between[1] + "; error by the delta method");
    d.observables["crossover_stress"] =
        observable(std::exp(ln_stress), std::exp(ln_stress) * sigma_ln_stress, stress_converged,
                   "ln " + c.stress + " interpolated at the crossover rate");
    d.observables["asymptote_crossover_rate"] =
        observable(asymptote_rate, asymptote_rate * sigma_ln_asymptote, slow.stress_converged && fast.stress_converged,
                   "intersection of the viscous and Bagnold asymptotes from the slowest and fastest rates");
    out.points.push_back(std::move(d));
    out.ids.push_back(name);
  }
  return out;
}

}  // namespace jamscale::verification
