#include "jamscale/verification/convergence.hpp"

#include <cmath>
#include <set>
#include <sstream>
#include <toml++/toml.h>

#include "cli_support.hpp"
#include "toml_file.hpp"

namespace jamscale::verification {

using nlohmann::json;

std::vector<ConvergenceSpec> load_convergence(const std::filesystem::path& file) {
  const toml::table doc = read_toml(file);
  std::vector<ConvergenceSpec> out;
  const toml::array* list = doc["convergence"].as_array();
  if (!list) return out;
  std::vector<std::string> problems;
  const std::set<std::string> known{"id", "description", "tier", "observables", "reference", "approach"};
  auto run_of = [&](const toml::table* t, const std::string& where, bool soft) {
    ConvergenceRun r;
    if (!t) {
      problems.push_back(where + " must be a table {campaign, point" + (soft ? ", p_over_k}" : "}"));
      return r;
    }
    r.campaign = (*t)["campaign"].value_or(std::string());
    r.point = (*t)["point"].value_or(std::string());
    if (r.campaign.empty() || r.point.empty()) problems.push_back(where + ": 'campaign' and 'point' are required");
    if (soft) {
      r.p_over_k = (*t)["p_over_k"].value_or(0.0);
      if (!(r.p_over_k > 0)) problems.push_back(where + ": 'p_over_k' must be > 0");
    }
    return r;
  };
  for (std::size_t i = 0; i < list->size(); ++i) {
    const toml::table* t = list->get(i)->as_table();
    const std::string where = "convergence[" + std::to_string(i) + "]";
    if (!t) {
      problems.push_back(where + " is not a table");
      continue;
    }
    for (const auto& [k, v] : *t) {
      if (!known.count(std::string(k.str()))) problems.push_back(where + ": unknown key '" + std::string(k.str()) + "'");
    }
    ConvergenceSpec c;
    c.id = (*t)["id"].value_or(std::string());
    c.description = (*t)["description"].value_or(std::string());
    if (c.id.empty()) problems.push_back(where + ": 'id' is required");
    const std::string tier = (*t)["tier"].value_or(std::string("quick"));
    if (tier != "quick" && tier != "full") problems.push_back(where + ": tier '" + tier + "' must be quick or full");
    c.tier = tier == "full" ? Tier::kFull : Tier::kQuick;
    if (const toml::array* obs = (*t)["observables"].as_array()) {
      for (const auto& o : *obs) c.observables.push_back(o.value_or(std::string()));
    }
    if (c.observables.empty()) problems.push_back(where + ": 'observables' must list observable names");
    c.reference = run_of((*t)["reference"].as_table(), where + ".reference", false);
    if (const toml::array* a = (*t)["approach"].as_array()) {
      for (std::size_t k = 0; k < a->size(); ++k) {
        c.approach.push_back(run_of(a->get(k)->as_table(), where + ".approach[" + std::to_string(k) + "]", true));
      }
    }
    if (c.approach.empty()) problems.push_back(where + ": 'approach' must list the soft runs");
    out.push_back(std::move(c));
  }
  if (!problems.empty()) {
    std::string msg = file.string() + ": " + std::to_string(problems.size()) + " problem(s): ";
    for (std::size_t i = 0; i < problems.size(); ++i) msg += (i ? "; " : "") + problems[i];
    throw VerificationError(msg);
  }
  return out;
}

namespace {

const PointResult& point_of(const ConvergenceRun& r, Tier tier, const VerifyContext& ctx,
                            std::map<std::string, std::vector<PointResult>>& cache) {
  auto it = cache.find(r.campaign);
  if (it == cache.end()) {
    const auto c = ctx.campaigns.find(r.campaign);
    if (c == ctx.campaigns.end()) throw VerificationError("convergence names campaign '" + r.campaign + "', which is not defined");
    it = cache.emplace(r.campaign, run_campaign(c->second, tier, ctx.runs_dir, ctx.sim_exe)).first;
  }
  for (const auto& p : it->second) {
    if (p.id == r.point) return p;
  }
  throw VerificationError("convergence names point '" + r.point + "', which campaign '" + r.campaign + "' does not have");
}

}  // namespace

json evaluate_convergence(const ConvergenceSpec& spec, const VerifyContext& ctx) {
  std::map<std::string, std::vector<PointResult>> cache;
  const PointResult& ref = point_of(spec.reference, spec.tier, ctx, cache);
  json rows = json::array();
  auto obs = [](const PointResult& p, const std::string& name) {
    const auto& o = p.summary["observables"].at(name);
    return std::pair<double, double>{o["mean"].get<double>(), o["error"].is_number() ? o["error"].get<double>() : 0.0};
  };
  for (const std::string& name : spec.observables) {
    const auto [h, he] = obs(ref, name);
    rows.push_back({{"observable", name}, {"engine", ref.summary["scene"]["model"]["engine"]},
                    {"point", spec.reference.campaign + "/" + spec.reference.point}, {"p_over_k", 0.0},
                    {"mean", h}, {"error", he}, {"deviation", 0.0}, {"deviation_sigma", 0.0},
                    {"total_error", he}, {"runtime_s", ref.summary.value("runtime_s", 0.0)},
                    {"strain", ref.summary.value("strain_done", 0.0)}});
    for (const auto& r : spec.approach) {
      const PointResult& p = point_of(r, spec.tier, ctx, cache);
      const auto [m, e] = obs(p, name);
      const double dev = m - h;
      const double sig = std::hypot(e, he);
      rows.push_back({{"observable", name}, {"engine", p.summary["scene"]["model"]["engine"]},
                      {"point", r.campaign + "/" + r.point}, {"p_over_k", r.p_over_k},
                      {"mean", m}, {"error", e}, {"deviation", dev},
                      {"deviation_sigma", sig > 0 ? std::abs(dev) / sig : 0.0},
                      {"total_error", std::hypot(e, dev)}, {"runtime_s", p.summary.value("runtime_s", 0.0)},
                      {"strain", p.summary.value("strain_done", 0.0)}});
    }
  }
  return {{"id", spec.id}, {"description", spec.description}, {"tier", tier_name(spec.tier)}, {"rows", rows}};
}

std::string convergence_markdown(const json& tables) {
  std::ostringstream md;
  if (tables.empty()) return {};
  md << "\n## Hard-limit convergence: soft engine against the hard engine\n\n"
     << "At a shared state point, each soft run's mean ± 1σ block error, its deviation from the "
        "hard-particle value (and that in units of the combined error), its total error "
        "√(σ² + Δ²) — the error a soft run carries as an estimate of the hard-particle value — "
        "and its run time. A deviation that shrinks as p/k halves is the approach to the hard "
        "limit; one that stays within 2σ at the smallest p/k is converged.\n";
  for (const auto& t : tables) {
    md << "\n### " << t["id"].get<std::string>() << "\n\n" << t["description"].get<std::string>() << "\n\n";
    if (t.contains("error")) {
      md << "not evaluated: " << t["error"].get<std::string>() << "\n";
      continue;
    }
    cli::TextTable tt{{"observable", "engine", "p/k", "mean", "error", "deviation", "dev/σ", "total error", "strain", "runtime_s"}, {}};
    for (const auto& r : t["rows"]) {
      const bool hard = r["p_over_k"].get<double>() == 0.0;
      tt.rows.push_back({r["observable"].get<std::string>(), r["engine"].get<std::string>(),
                         hard ? std::string("0 (hard)") : cli::format_g(r["p_over_k"].get<double>(), 3),
                         cli::format_g(r["mean"].get<double>(), 5), cli::format_g(r["error"].get<double>(), 2),
                         hard ? std::string("—") : cli::format_g(r["deviation"].get<double>(), 3),
                         hard ? std::string("—") : cli::format_fixed(r["deviation_sigma"].get<double>(), 1),
                         cli::format_g(r["total_error"].get<double>(), 2), cli::format_g(r["strain"].get<double>(), 3),
                         cli::format_fixed(r["runtime_s"].get<double>(), 0)});
    }
    tt.print_markdown(md);
  }
  return md.str();
}

}  // namespace jamscale::verification
