#include "jamscale/verification/claims.hpp"

#include <algorithm>
#include <set>
#include <toml++/toml.h>

#include "cli_support.hpp"
#include "jamscale/verification/axis.hpp"
#include "toml_file.hpp"

#include "jamscale/theory/exponents.hpp"

namespace jamscale::verification {

const char* tier_name(Tier tier) { return tier == Tier::kQuick ? "quick" : "full"; }

namespace {

// An axis written as a string: one observable, or a product of powers (axis.hpp), e.g.
// "lever^2 / velocity_decorrelation_strain"; shown as written.
bool parse_axis_string(const toml::table& tt, const char* key, const std::string& where,
                       std::vector<ObservableTerm>& terms, std::string& name, std::vector<std::string>& problems) {
  auto text = tt[key].value<std::string>();
  if (!text || text->empty()) return false;
  try {
    terms = parse_axis(*text);
    name = *text;
  } catch (const VerificationError& e) {
    problems.push_back(where + ": '" + key + "': " + e.what());
  }
  return true;
}

// y = "name", y = "expression" or y = { name = power, ... } (a product of powers, shown as
// name^power · …).
void parse_y(const toml::table& tt, const std::string& where, ClaimTierSpec& spec,
             std::vector<std::string>& problems) {
  if (parse_axis_string(tt, "y", where, spec.y, spec.y_name, problems)) return;
  if (const toml::table* terms = tt["y"].as_table(); terms && !terms->empty()) {
    for (const auto& [name, power] : *terms) {
      auto p = power.value<double>();
      if (!p || *p == 0.0) {
        problems.push_back(where + ": y." + std::string(name.str()) + " must be a non-zero power");
        continue;
      }
      spec.y.push_back({std::string(name.str()), *p});
      spec.y_name += (spec.y_name.empty() ? "" : "·") + std::string(name.str()) +
                     (*p == 1.0 ? std::string() : "^" + cli::format_g(*p, 3));
    }
    return;
  }
  problems.push_back(where + ": 'y' must be an observable name or a table {name = power, ...}");
}

// [claim.rule] of a claim, [claim.check] of a check.
void parse_rule(const toml::table& t, const std::string& where, Claim& c, std::vector<std::string>& problems) {
  const toml::table* rule = t["rule"].as_table();
  const toml::table* check = t["check"].as_table();
  const bool measured = t["quick"] || t["full"];
  if (c.kind == "check") {
    if (rule) problems.push_back(where + ": a check has [claim.check], not [claim.rule]");
    if (!check) {
      if (measured) problems.push_back(where + ": a check needs [claim.check] {expected, tolerance, reason}");
      return;
    }
    const std::set<std::string> known{"expected", "tolerance", "tolerance_sigma", "reason"};
    for (const auto& [k, v] : *check) {
      if (!known.count(std::string(k.str()))) problems.push_back(where + ".check: unknown key '" + std::string(k.str()) + "'");
    }
    auto e = (*check)["expected"].value<double>();
    auto tol = (*check)["tolerance"].value<double>();
    auto why = (*check)["reason"].value<std::string>();
    if (!e || !tol || !(*tol >= 0) || !why || why->empty()) {
      problems.push_back(where + ".check: needs expected, tolerance >= 0 and a reason");
      return;
    }
    c.check = {*e, *tol, (*check)["tolerance_sigma"].value_or(0.0), *why};
    return;
  }
  if (check) problems.push_back(where + ": [claim.check] belongs to a check (kind = \"check\")");
  if (!rule) {
    if (measured) problems.push_back(where + ": a measured claim needs [claim.rule] (the verdict rule as data)");
    return;
  }
  const std::set<std::string> known{"consistent_sigma", "tension_sigma", "resolve_sigma",
                                    "alternative",      "resolution",    "resolution_reason"};
  for (const auto& [k, v] : *rule) {
    if (!known.count(std::string(k.str()))) problems.push_back(where + ".rule: unknown key '" + std::string(k.str()) + "'");
  }
  VerdictRule& r = c.rule.verdict;
  r.consistent_sigma = (*rule)["consistent_sigma"].value_or(r.consistent_sigma);
  r.tension_sigma = (*rule)["tension_sigma"].value_or(r.tension_sigma);
  r.resolve_sigma = (*rule)["resolve_sigma"].value_or(r.resolve_sigma);
  if (!(r.consistent_sigma > 0 && r.tension_sigma >= r.consistent_sigma && r.resolve_sigma > 0)) {
    problems.push_back(where + ".rule: needs 0 < consistent_sigma <= tension_sigma and resolve_sigma > 0");
  }
  if (const toml::table* alt = (*rule)["alternative"].as_table()) {
    Alternative a;
    a.name = (*alt)["name"].value_or(std::string());
    a.source = (*alt)["source"].value_or(std::string());
    auto value = (*alt)["value"].value<double>();
    auto theta = (*alt)["theta_e"].value<double>();
    if (a.name.empty() || a.source.empty() || (value.has_value() == theta.has_value())) {
      problems.push_back(where + ".rule.alternative: needs name, source and one of value or theta_e");
    }
    if (value) a.value = *value;
    c.rule.alternative_theta_e = theta;
    r.alternative = a;
  }
  if (auto res = (*rule)["resolution"].value<double>()) {
    r.resolution = *res;
    r.resolution_reason = (*rule)["resolution_reason"].value_or(std::string());
    if (!(*res > 0) || r.resolution_reason.empty()) {
      problems.push_back(where + ".rule: 'resolution' must be > 0, with its 'resolution_reason'");
    }
  }
  if (r.alternative.has_value() == r.resolution.has_value()) {
    problems.push_back(where + ".rule: give either 'alternative' (the value a resolved measurement must be told from) or 'resolution' (the largest sigma that counts as resolved, with its reason), not both or neither");
  }
}

}  // namespace

std::vector<Claim> load_claims(const std::filesystem::path& file) {
  const toml::table doc = read_toml(file);
  std::vector<std::string> problems;
  std::vector<Claim> claims;
  const toml::array* list = doc["claim"].as_array();
  if (!list) throw VerificationError(file.string() + ": no [[claim]] tables");
  for (const auto& [key, value] : doc) {
    if (key.str() != "claim" && key.str() != "campaign" && key.str() != "convergence") problems.push_back("unknown top-level key '" + std::string(key.str()) + "'");
  }
  const std::set<std::string> known{"id",    "kind",  "relation", "paper_ref", "predicts", "literature",
                                    "needs", "rule",  "check",    "quick",     "full"};
  const std::set<std::string> known_tier{"label",     "size_partner", "campaign",   "points",
                                         "x",         "y",            "model",      "measure",
                                         "hard_limit", "note",        "compare",    "exponent_map",
                                         "correction", "crossover"};
  std::set<std::string> ids;
  for (std::size_t i = 0; i < list->size(); ++i) {
    const toml::table* t = list->get(i)->as_table();
    const std::string where = "claim[" + std::to_string(i) + "]";
    if (!t) {
      problems.push_back(where + " is not a table");
      continue;
    }
    for (const auto& [key, value] : *t) {
      if (!known.count(std::string(key.str()))) {
        problems.push_back(where + ": unknown key '" + std::string(key.str()) + "'");
      }
    }
    Claim c;
    auto str = [&](const char* key, std::string& out, bool may_be_empty) {
      auto v = (*t)[key].value<std::string>();
      if (!v || (!may_be_empty && v->empty())) {
        problems.push_back(where + ": '" + key + "' must be a" + (may_be_empty ? "" : " non-empty") +
                           " string");
      } else {
        out = *v;
      }
    };
    str("id", c.id, false);
    str("relation", c.relation, false);
    str("paper_ref", c.paper_ref, false);
    str("literature", c.literature, true);
    str("needs", c.needs, false);
    if (auto k = (*t)["kind"].value<std::string>()) c.kind = *k;
    if (c.kind != "claim" && c.kind != "check") {
      problems.push_back(where + " (" + c.id + "): kind '" + c.kind + "' must be claim or check");
    }
    if (const toml::array* p = (*t)["predicts"].as_array()) {
      for (const auto& k : *p) {
        auto s = k.value<std::string>();
        if (!s || !theory::find_exponent(*s)) {
          problems.push_back(where + " (" + c.id + "): 'predicts' names an unknown exponent key");
        } else {
          c.predicts.push_back(*s);
        }
      }
    } else {
      problems.push_back(where + ": 'predicts' must be an array of exponent keys");
    }
    if (c.kind == "claim" && (*t)["predicts"].as_array() && (*t)["predicts"].as_array()->empty()) {
      problems.push_back(where + " (" + c.id + "): 'predicts' is empty: a claim must name the exponent it predicts");
    }
    parse_rule(*t, where + " (" + c.id + ")", c, problems);
    for (const char* tier_key : {"quick", "full"}) {
      // One table ([claim.quick]) or an array of them ([[claim.full]]).
      std::vector<const toml::table*> tables;
      if (const toml::table* one = (*t)[tier_key].as_table()) tables.push_back(one);
      if (const toml::array* many = (*t)[tier_key].as_array()) {
        for (const auto& e : *many) {
          if (const toml::table* et = e.as_table()) tables.push_back(et);
          else problems.push_back(where + "." + tier_key + ": an array must hold tables");
        }
      }
      std::vector<ClaimTierSpec>& specs = c.tiers[std::string(tier_key) == "quick" ? Tier::kQuick : Tier::kFull];
      for (std::size_t m = 0; m < tables.size(); ++m) {
      const toml::table* tt = tables[m];
      const std::string tw = where + "." + tier_key + (tables.size() > 1 ? "[" + std::to_string(m) + "]" : "");
      for (const auto& [key, value] : *tt) {
        if (!known_tier.count(std::string(key.str()))) {
          problems.push_back(tw + ": unknown key '" + std::string(key.str()) + "'");
        }
      }
      ClaimTierSpec spec;
      auto tstr = [&](const char* key, std::string& out, bool may_be_empty) {
        auto v = (*tt)[key].value<std::string>();
        if (!v && may_be_empty) return;
        if (!v || v->empty()) problems.push_back(tw + ": '" + key + "' must be a non-empty string");
        else out = *v;
      };
      auto tlist = [&](const char* key, std::vector<std::string>& out) {
        if (const toml::array* a = (*tt)[key].as_array()) {
          for (const auto& e : *a) {
            if (auto s = e.value<std::string>()) out.push_back(*s);
            else problems.push_back(tw + ": '" + key + "' must be an array of strings");
          }
        }
      };
      tstr("campaign", spec.campaign, false);
      const std::string axis_where = where + " (" + c.id + ")" + tw.substr(where.size());  // names the claim
      if (!parse_axis_string(*tt, "x", axis_where, spec.x_terms, spec.x, problems)) {
        problems.push_back(tw + ": 'x' must be a non-empty string (an observable or a product of powers: axis.hpp)");
      }
      parse_y(*tt, axis_where, spec, problems);
      tstr("model", spec.model, false);
      tstr("measure", spec.measure, false);
      tstr("note", spec.note, true);
      tstr("compare", spec.compare, true);
      if (spec.compare.empty()) {
        if (c.predicts.size() > 1) {
          problems.push_back(tw + ": 'compare' must name which of the claim's " +
                             std::to_string(c.predicts.size()) + " predicts this measurement tests");
        } else if (!c.predicts.empty()) {
          spec.compare = c.predicts.front();
        }
      } else if (std::find(c.predicts.begin(), c.predicts.end(), spec.compare) == c.predicts.end()) {
        problems.push_back(tw + ": 'compare' = '" + spec.compare + "' is not one of the claim's predicts");
      }
      if (const toml::array* em = (*tt)["exponent_map"].as_array()) {
        if (em->size() != 2 || !(*em)[0].is_number() || !(*em)[1].is_number()) {
          problems.push_back(tw + ": 'exponent_map' is [scale, offset] (measured = scale b + offset)");
        } else {
          spec.map_scale = (*em)[0].value<double>().value();
          spec.map_offset = (*em)[1].value<double>().value();
        }
      }
      if (const toml::table* corr = (*tt)["correction"].as_table()) {
        auto o = (*corr)["observable"].value<std::string>();
        auto f = (*corr)["factor"].value<double>();
        if (!o || !f || corr->size() != 2) {
          problems.push_back(tw + ": 'correction' is { observable = NAME, factor = NUMBER }");
        } else {
          spec.correction_observable = *o;
          spec.correction_factor = *f;
        }
      }
      if (const toml::node* cn = tt->get("crossover")) {
        const toml::table* ct = cn->as_table();
        const toml::array* between = ct ? (*ct)["between"].as_array() : nullptr;
        bool ok = between && between->size() == 2;
        if (ct) {
          for (const auto& [k, v] : *ct) {
            const std::string key(k.str());
            if (key == "between") continue;
            if ((key != "rate" && key != "stress") || !v.is_string()) ok = false;
            else (key == "rate" ? spec.crossover.rate : spec.crossover.stress) = *v.value<std::string>();
          }
        }
        for (std::size_t q = 0; ok && q < between->size(); ++q) {
          if (auto b = (*between)[q].value<std::string>(); b && !b->empty()) spec.crossover.between.push_back(*b);
          else ok = false;
        }
        if (!ok) {
          problems.push_back(tw + ": 'crossover' is { between = [FIRST, SECOND], rate = NAME, stress = NAME } "
                             "(rate and stress optional: shear_rate, shear_stress)");
        }
      }
      tstr("label", spec.label, true);
      tstr("size_partner", spec.size_partner, true);
      if (tables.size() > 1 && spec.label.empty() &&
          std::any_of(specs.begin(), specs.end(), [](const ClaimTierSpec& o) { return o.label.empty(); })) {
        problems.push_back(tw + ": 'label' is needed when a tier has several measurements (one may go without: it keeps the claim's id)");
      }
      tlist("points", spec.points);
      tlist("hard_limit", spec.hard_limit);
      // A fit needs a degree of freedom left over: points ≥ parameters + 1 (power law: A, b;
      // critical-free: A, b, x_c; mean: the mean, and a second point for its scatter).
      const std::size_t needed = spec.model == "critical-free" ? 4u
                                 : spec.model == "power-law"   ? 3u
                                 : spec.model == "mean"        ? 2u
                                                               : 1u;
      // A crossover fits one derived point per rate ladder (its y one of the derived
      // observables), and a ladder needs two rates; the number of ladders is known only from the
      // runs' x (too few: the fit refuses at run time).
      static const std::set<std::string> derived{"crossover_rate", "crossover_stress", "asymptote_crossover_rate"};
      if (!spec.crossover.between.empty() &&
          (!spec.hard_limit.empty() || (spec.model != "power-law" && spec.model != "critical-free") ||
           spec.y.size() != 1 || !derived.count(spec.y.front().name) || !is_single_observable(spec.x_terms))) {
        problems.push_back(tw + ": a 'crossover' measurement fits y = crossover_rate, crossover_stress or "
                           "asymptote_crossover_rate against one observable x with model power-law or critical-free, "
                           "and takes no 'hard_limit'");
      }
      if (!spec.crossover.between.empty() && spec.points.size() < 2 * needed) {
        problems.push_back(tw + ": 'points' has " + std::to_string(spec.points.size()) + " for a crossover fit with model " +
                           spec.model + ", which needs at least " + std::to_string(needed) +
                           " ladders of two rates or more (" + std::to_string(2 * needed) + " points)");
      }
      if (spec.points.size() < needed) {
        problems.push_back(tw + ": 'points' has " + std::to_string(spec.points.size()) + " for model " +
                           spec.model + ", which needs at least " + std::to_string(needed) +
                           " (parameters + 1: a zero-dof fit has no error estimate)");
      }
      if (!spec.model.empty() && spec.model != "power-law" && spec.model != "critical-free" &&
          spec.model != "mean" && spec.model != "ratio") {
        problems.push_back(tw + ": model '" + spec.model + "' must be power-law, critical-free, mean or ratio");
      }
      if ((spec.model == "ratio") != (c.kind == "check")) {
        problems.push_back(tw + ": model 'ratio' is the model of a check, and a check has only that model");
      }
      if (!spec.measure.empty() && spec.measure != "exponent" && spec.measure != "inverse-exponent") {
        problems.push_back(tw + ": measure '" + spec.measure + "' must be exponent or inverse-exponent");
      }
      if (!spec.hard_limit.empty() && spec.hard_limit.size() != 2) {
        problems.push_back(tw + ": 'hard_limit' names two points: [reference, half p/k]");
      }
      specs.push_back(std::move(spec));
      }
      for (const auto& spec : specs) {
        if (spec.size_partner.empty()) continue;
        const bool found = std::any_of(specs.begin(), specs.end(), [&](const ClaimTierSpec& o) {
          return o.label == spec.size_partner && &o != &spec;
        });
        if (!found) {
          problems.push_back(where + "." + tier_key + " (" + spec.label + "): 'size_partner' '" +
                             spec.size_partner + "' is not the label of another measurement of the tier");
        }
      }
      if (specs.empty()) c.tiers.erase(std::string(tier_key) == "quick" ? Tier::kQuick : Tier::kFull);
    }
    if (!c.id.empty() && !ids.insert(c.id).second) {
      problems.push_back(where + ": duplicate id '" + c.id + "'");
    }
    claims.push_back(std::move(c));
  }
  if (!problems.empty()) {
    std::string msg = file.string() + ": " + std::to_string(problems.size()) + " problem(s): ";
    for (std::size_t i = 0; i < problems.size(); ++i) msg += (i ? "; " : "") + problems[i];
    throw VerificationError(msg);
  }
  return claims;
}

}  // namespace jamscale::verification
