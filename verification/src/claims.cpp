#include "jamscale/verification/claims.hpp"

#include <algorithm>
#include <set>
#include <toml++/toml.h>

#include "toml_file.hpp"

#include "jamscale/theory/exponents.hpp"

namespace jamscale::verification {

const char* tier_name(Tier tier) { return tier == Tier::kQuick ? "quick" : "full"; }

std::vector<Claim> load_claims(const std::filesystem::path& file) {
  const toml::table doc = read_toml(file);
  std::vector<std::string> problems;
  std::vector<Claim> claims;
  const toml::array* list = doc["claim"].as_array();
  if (!list) throw VerificationError(file.string() + ": no [[claim]] tables");
  for (const auto& [key, value] : doc) {
    if (key.str() != "claim" && key.str() != "campaign" && key.str() != "convergence") problems.push_back("unknown top-level key '" + std::string(key.str()) + "'");
  }
  const std::set<std::string> known{"id",         "relation", "paper_ref", "predicts",
                                    "literature", "needs",    "quick",     "full"};
  const std::set<std::string> known_tier{"label",   "size_partner", "campaign", "points",
                                         "x",       "y",            "model",    "measure",
                                         "hard_limit", "band",      "note"};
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
      tstr("x", spec.x, false);
      tstr("y", spec.y, false);
      tstr("model", spec.model, false);
      tstr("measure", spec.measure, false);
      tstr("band", spec.band, false);
      tstr("note", spec.note, true);
      tstr("label", spec.label, true);
      tstr("size_partner", spec.size_partner, true);
      if (tables.size() > 1 && spec.label.empty() &&
          std::any_of(specs.begin(), specs.end(), [](const ClaimTierSpec& o) { return o.label.empty(); })) {
        problems.push_back(tw + ": 'label' is needed when a tier has several measurements (one may go without: it keeps the claim's id)");
      }
      tlist("points", spec.points);
      tlist("hard_limit", spec.hard_limit);
      if (spec.points.size() < (spec.model == "mean" ? 1u : 3u)) {
        problems.push_back(tw + ": 'points' needs at least 3 state points (1 for model = mean)");
      }
      if (!spec.model.empty() && spec.model != "power-law" && spec.model != "critical-free" && spec.model != "mean") {
        problems.push_back(tw + ": model '" + spec.model + "' must be power-law, critical-free or mean");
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
