#include "jamscale/verification/envelopes.hpp"

#include <toml++/toml.h>
#include <algorithm>
#include <cmath>
#include <set>
#include <sstream>

#include "cli_support.hpp"
#include "toml_file.hpp"

namespace jamscale::verification {

using nlohmann::json;

const Envelope* Envelopes::find(const std::string& id, Tier tier) const {
  for (const auto& r : rows) {
    if (r.id == id && r.tier == tier) return &r;
  }
  return nullptr;
}

Envelopes load_envelopes(const std::filesystem::path& file) {
  Envelopes e;
  if (!std::filesystem::exists(file)) return e;
  const toml::table doc = read_toml(file);
  std::vector<std::string> problems;
  for (const auto& [key, value] : doc) {
    if (key.str() != "n_sigma" && key.str() != "envelope")
      problems.push_back("unknown top-level key '" + std::string(key.str()) + "'");
  }
  if (auto n = doc["n_sigma"].value<double>()) e.n_sigma = *n;
  if (!(e.n_sigma > 0)) problems.push_back("n_sigma must be > 0");
  if (const toml::array* list = doc["envelope"].as_array()) {
    const std::set<std::string> known{"id",       "tier",           "measured", "error",
                                      "critical", "critical_error", "verdict",  "points"};
    for (std::size_t i = 0; i < list->size(); ++i) {
      const toml::table* t = list->get(i)->as_table();
      const std::string where = "envelope[" + std::to_string(i) + "]";
      if (!t) {
        problems.push_back(where + " is not a table");
        continue;
      }
      for (const auto& [k, v] : *t) {
        if (!known.count(std::string(k.str())))
          problems.push_back(where + ": unknown key '" + std::string(k.str()) + "'");
      }
      Envelope r;
      r.id = (*t)["id"].value_or(std::string());
      const std::string tier = (*t)["tier"].value_or(std::string());
      if (r.id.empty()) problems.push_back(where + ": 'id' must be a non-empty string");
      if (tier != "quick" && tier != "full")
        problems.push_back(where + " (" + r.id + "): tier '" + tier + "' must be quick or full");
      r.tier = tier == "full" ? Tier::kFull : Tier::kQuick;
      auto num = [&](const char* k) -> std::optional<double> { return (*t)[k].value<double>(); };
      r.measured = num("measured");
      r.error = num("error");
      r.critical = num("critical");
      r.critical_error = num("critical_error");
      r.verdict = (*t)["verdict"].value_or(std::string());
      if (r.measured.has_value() != r.error.has_value())
        problems.push_back(where + " (" + r.id + "): 'measured' and 'error' go together");
      if (r.critical.has_value() != r.critical_error.has_value())
        problems.push_back(where + " (" + r.id + "): 'critical' and 'critical_error' go together");
      if (const toml::array* pts = (*t)["points"].as_array()) {
        for (const auto& pt : *pts) {
          const toml::table* q = pt.as_table();
          PointEnvelope pe;
          auto get = [&](const char* k, double& out) {
            if (auto v = q ? (*q)[k].value<double>() : std::nullopt)
              out = *v;
            else
              problems.push_back(where + " (" + r.id +
                                 "): a point needs numbers id, x, x_error, y, y_error");
          };
          pe.id = q ? (*q)["id"].value_or(std::string()) : std::string();
          get("x", pe.x);
          get("x_error", pe.x_error);
          get("y", pe.y);
          get("y_error", pe.y_error);
          r.points.push_back(pe);
        }
      }
      e.rows.push_back(r);
    }
  }
  if (!problems.empty()) {
    std::string msg = file.string() + ": " + std::to_string(problems.size()) + " problem(s): ";
    for (std::size_t i = 0; i < problems.size(); ++i) msg += (i ? "; " : "") + problems[i];
    throw VerificationError(msg);
  }
  return e;
}

namespace {
std::string number(double x) {
  std::ostringstream s;
  s.precision(17);
  s << x;
  std::string t = s.str();
  if (t.find_first_of(".eEn") == std::string::npos) t += ".0";  // a TOML float, not an integer
  return t;
}
std::string opt(const std::optional<double>& x) {
  return x ? cli::format_g(*x, 5) : std::string("none");
}
}  // namespace

std::string envelopes_toml(const Envelopes& e) {
  std::ostringstream out;
  out << "# Regression envelopes of the verification claims (envelopes.hpp): each claim row's "
         "recorded\n"
         "# measurement. A verification ctest fails when its row leaves the envelope:\n"
         "# |measured - recorded| > n_sigma * sqrt(error^2 + recorded error^2) (likewise the "
         "critical\n"
         "# value), or a number appears or vanishes. Written by\n"
         "#   jamscale-verify --update-envelopes --from DIR\n"
         "# from a report; review the printed changes before committing them.\n\n"
      << "n_sigma = " << number(e.n_sigma) << "\n";
  for (const auto& r : e.rows) {
    out << "\n[[envelope]]\nid = \"" << r.id << "\"\ntier = \"" << tier_name(r.tier) << "\"\n";
    if (r.measured)
      out << "measured = " << number(*r.measured) << "\nerror = " << number(*r.error) << "\n";
    if (r.critical)
      out << "critical = " << number(*r.critical)
          << "\ncritical_error = " << number(*r.critical_error) << "\n";
    if (!r.verdict.empty()) out << "verdict = \"" << r.verdict << "\"\n";
    if (!r.points.empty()) {
      out << "points = [\n";
      for (const auto& p : r.points) {
        out << "  { id = \"" << p.id << "\", x = " << number(p.x)
            << ", x_error = " << number(p.x_error) << ", y = " << number(p.y)
            << ", y_error = " << number(p.y_error) << " },\n";
      }
      out << "]\n";
    }
  }
  return out.str();
}

namespace {
Envelope envelope_of(const json& row, Tier tier) {
  Envelope e;
  e.id = row.value("id", std::string());
  e.tier = tier;
  e.verdict = row.value("verdict", std::string());
  if (row.contains("measured") && row["measured"].is_number() && row.contains("error") &&
      row["error"].is_number()) {
    e.measured = row["measured"].get<double>();
    e.error = row["error"].get<double>();
  }
  // The state points (claim_fit.cpp's "points": id, x, x_error, y, y_error under their names).
  const std::string xn = row.value("x", std::string()), yn = row.value("y", std::string());
  for (const auto& p : row.value("points", json::array())) {
    auto num = [&](const std::string& k) {
      return p.contains(k) && p[k].is_number() ? p[k].get<double>() : NAN;
    };
    const PointEnvelope pe{p.value("id", std::string()), num(xn), num(xn + "_error"), num(yn),
                           num(yn + "_error")};
    if (std::isfinite(pe.x) && std::isfinite(pe.y)) e.points.push_back(pe);
  }
  if (row.contains("critical_value") && row["critical_value"].is_object()) {
    const auto& c = row["critical_value"];
    if (c["value"].is_number() && c["error"].is_number()) {
      e.critical = c["value"].get<double>();
      e.critical_error = c["error"].get<double>();
    }
  }
  return e;
}
bool enveloped(const json& row) {
  return row.value("kind", std::string()) == "claim" &&
         row.value("verdict", std::string()) != "not-run";
}
}  // namespace

std::vector<Envelope> envelopes_from_report(const json& report, Tier tier) {
  std::vector<Envelope> out;
  for (const auto& row : report.value("claims", json::array())) {
    if (enveloped(row)) out.push_back(envelope_of(row, tier));
  }
  return out;
}

std::vector<std::string> envelope_violations(const Envelopes& e, Tier tier,
                                             const json& report_rows) {
  std::vector<std::string> out;
  for (const auto& row : report_rows) {
    if (!enveloped(row)) continue;
    const Envelope now = envelope_of(row, tier);
    const Envelope* rec = e.find(now.id, tier);
    if (!rec) {
      out.push_back(now.id + ": no envelope recorded for the " + std::string(tier_name(tier)) +
                    " tier (record it with jamscale-verify --update-envelopes --from DIR)");
      continue;
    }
    auto compare = [&](const char* what, const std::optional<double>& v,
                       const std::optional<double>& s, const std::optional<double>& rv,
                       const std::optional<double>& rs) {
      if (v.has_value() != rv.has_value()) {
        out.push_back(now.id + ": " + what + " was " + opt(rv) + " and is " + opt(v) + " now");
        return;
      }
      if (!v) return;
      const double sigma = std::hypot(*s, *rs);
      const double dev = std::abs(*v - *rv);
      if (dev > e.n_sigma * sigma) {
        out.push_back(now.id + ": " + what + " " + cli::format_g(*v, 5) + " ± " +
                      cli::format_g(*s, 2) + " left its envelope " + cli::format_g(*rv, 5) + " ± " +
                      cli::format_g(*rs, 2) + " (" + cli::format_g(dev / sigma, 3) +
                      " combined σ > " + cli::format_g(e.n_sigma, 2) + ")");
      }
    };
    compare("measured", now.measured, now.error, rec->measured, rec->error);
    compare("critical value", now.critical, now.critical_error, rec->critical, rec->critical_error);
    for (const auto& p : now.points) {
      const auto r = std::find_if(rec->points.begin(), rec->points.end(),
                                  [&](const PointEnvelope& q) { return q.id == p.id; });
      if (r == rec->points.end()) {
        out.push_back(now.id + ": point " + p.id + " has no recorded envelope");
        continue;
      }
      auto err = [](double v) { return std::isfinite(v) ? v : 0.0; };
      const std::string xn = row.value("x", std::string()), yn = row.value("y", std::string());
      compare((p.id + " " + xn).c_str(), p.x, err(p.x_error), r->x, err(r->x_error));
      compare((p.id + " " + yn).c_str(), p.y, err(p.y_error), r->y, err(r->y_error));
    }
  }
  return out;
}

std::string envelope_diff(const Envelopes& before, const Envelopes& after) {
  std::ostringstream out;
  for (const auto& a : after.rows) {
    const Envelope* b = before.find(a.id, a.tier);
    const std::string now = opt(a.measured) + (a.error ? " ± " + cli::format_g(*a.error, 2) : "") +
                            " (" + a.verdict + ")";
    if (!b) {
      out << "+ " << tier_name(a.tier) << " " << a.id << ": " << now << "\n";
      continue;
    }
    const std::string was = opt(b->measured) +
                            (b->error ? " ± " + cli::format_g(*b->error, 2) : "") + " (" +
                            b->verdict + ")";
    if (was != now || opt(a.critical) != opt(b->critical)) {
      out << "~ " << tier_name(a.tier) << " " << a.id << ": " << was << " -> " << now;
      if (a.critical || b->critical)
        out << "; critical " << opt(b->critical) << " -> " << opt(a.critical);
      out << "\n";
    }
  }
  for (const auto& b : before.rows) {
    if (!after.find(b.id, b.tier)) out << "- " << tier_name(b.tier) << " " << b.id << "\n";
  }
  return out.str();
}

}  // namespace jamscale::verification
