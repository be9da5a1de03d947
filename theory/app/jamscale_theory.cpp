// jamscale-theory: the scaling theory of DeGiuli, Düring, Lerner & Wyart (PRE 91, 062206, 2015) as a
// calculator. Links the theory library only. Exit 0 on success, 2 on bad usage or invalid input
// (one line on stderr naming the option, the value and the accepted range).

#include <CLI/CLI.hpp>
#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <limits>
#include <map>
#include <nlohmann/json.hpp>
#include <optional>
#include <sstream>
#include <string>
#include <vector>

#include "cli_support.hpp"
#include "jamscale/theory/exponents.hpp"
#include "jamscale/theory/paper_values.hpp"
#include "jamscale/theory/power_balance.hpp"
#include "jamscale/theory/theta.hpp"
#include "jamscale/version.hpp"

namespace th = jamscale::theory;
using jamscale::cli::format_fixed;
using jamscale::cli::format_g;
using jamscale::cli::Format;
using jamscale::cli::TextTable;
using nlohmann::json;

namespace {

/// Bad usage found after parsing: reported like a parse error (exit 2).
struct UsageError : std::runtime_error {
  using std::runtime_error::runtime_error;
};

const std::map<std::string, Format> kFormats{
    {"text", Format::kText}, {"json", Format::kJson}, {"tsv", Format::kTsv}};

// JSON has no infinity: an unbounded value is written as null.
json finite_or_null(double x) { return std::isfinite(x) ? json(x) : json(nullptr); }

std::vector<std::string> exponent_keys() {
  std::vector<std::string> keys;
  for (const auto& e : th::exponent_registry()) keys.emplace_back(e.key);
  return keys;
}

const th::ExponentInfo& lookup_exponent(const std::string& option, const std::string& key) {
  if (const auto* e = th::find_exponent(key)) return *e;
  const auto keys = exponent_keys();
  std::string msg = option + ": unknown relation '" + key + "'";
  const std::string near = jamscale::cli::closest_match(key, keys);
  if (!near.empty()) msg += " (did you mean '" + near + "'?)";
  msg += "; `jamscale-theory exponents` lists the " + std::to_string(keys.size()) + " known keys";
  throw UsageError(msg);
}

// `--theta-e measured`: θe read from a verification report (jamscale-verify's verification.json,
// its `measured_theta_e`). Read here, in the app: the theory library reads no files.
constexpr const char* kMeasured = "measured";
constexpr const char* kDefaultReport = "build/report/verification.json";

/// Where a measured θe came from (absent for a number or a named value).
struct ThetaSource {
  std::string report;  ///< the verification.json read
  std::string row;     ///< the report row that measured it (packings.theta_e@<label>)
  double error = 0.0;  ///< its 1σ error
};

struct Theta {
  double value = 0.0;
  std::optional<ThetaSource> source;
};

// The report's measured_theta_e, or a UsageError naming the file and what is missing.
Theta theta_from_report(const std::string& path) {
  const std::string where = "--theta-e measured: " + path;
  std::ifstream in(path);
  if (!in) {
    throw UsageError(where +
                     " cannot be read (run `scripts/jamscale verify` from the repository "
                     "root first, or give the report with --report PATH)");
  }
  json report;
  try {
    report = json::parse(in);
  } catch (const json::parse_error& e) {
    throw UsageError(where + " is not JSON: " + e.what());
  }
  if (!report.is_object() || !report.contains("measured_theta_e")) {
    throw UsageError(where +
                     " has no measured_theta_e (a report of jamscale-verify that predates "
                     "it, or not a verification report)");
  }
  const json& m = report["measured_theta_e"];
  if (m.is_null()) {
    const json reason = report.value("measured_theta_e_reason", json(nullptr));
    throw UsageError(where + " has measured_theta_e = null" +
                     (reason.is_string() ? ": " + reason.get<std::string>() : std::string()));
  }
  if (!m.is_object() || !m.contains("value") || !m["value"].is_number()) {
    throw UsageError(where + ": measured_theta_e.value is missing or not a number");
  }
  Theta t;
  try {
    t.value = th::validate_theta_e(m["value"].get<double>());
  } catch (const th::TheoryError& e) {
    throw UsageError(where + ": measured_theta_e.value: " + e.what());
  }
  ThetaSource src;
  src.report = path;
  src.row = m.value("row", std::string("?"));
  const json err = m.value("error", json(nullptr));
  if (!err.is_number() || !std::isfinite(err.get<double>()) || err.get<double>() < 0.0) {
    throw UsageError(where + ": measured_theta_e.error is missing or not a finite number >= 0");
  }
  src.error = err.get<double>();
  t.source = src;
  return t;
}

Theta theta_from_option(const std::string& text, const std::string& report) {
  if (text == kMeasured) return theta_from_report(report);
  try {
    return {th::parse_theta_e(text), std::nullopt};
  } catch (const th::TheoryError& e) {
    throw UsageError(std::string("--theta-e: ") + e.what() + ", or '" + kMeasured +
                     "' (from --report)");
  }
}

std::string theta_help() {
  std::string s = "theta_e: a number > -1, a name (";
  bool first = true;
  for (const auto& n : th::named_theta_e_values()) {
    s += (first ? "" : ", ") + std::string(n.name) + " = " + format_g(n.value);
    first = false;
  }
  return s + "), or '" + kMeasured + "': measured_theta_e of the report --report";
}

// The measured θe's provenance: one line of text, a `# ` line of TSV, a JSON member.
void print_source_line(const Theta& t, const char* prefix) {
  if (!t.source) return;
  std::cout << prefix << "θe = " << format_g(t.value) << " ± " << format_g(t.source->error, 2)
            << " measured: " << t.source->row << ", " << t.source->report << '\n';
}

void add_source(json& j, const Theta& t) {
  if (!t.source) return;
  j["theta_e_source"] = {
      {"report", t.source->report}, {"row", t.source->row}, {"error", t.source->error}};
}

// --- exponents ----------------------------------------------------------------------------------

void run_exponents(const Theta& t, Format format) {
  const double theta = t.value;
  if (format == Format::kJson) {
    json j;
    // theta_e and theta_ell are registry keys too (the same values).
    j["theta_e"] = theta;
    j["theta_ell"] = th::theta_ell_from_theta_e(theta);
    for (const auto& e : th::exponent_registry()) j[std::string(e.key)] = e.value(theta);
    add_source(j, t);
    std::cout << j.dump(2) << '\n';
    return;
  }
  TextTable table{{"key", "value", "relation", "paper"}, {}};
  for (const auto& e : th::exponent_registry()) {
    table.rows.push_back({std::string(e.key), format_g(e.value(theta), 6), std::string(e.relation),
                          std::string(e.paper_ref)});
  }
  if (format == Format::kTsv) {
    std::cout << "# theta_e = " << format_g(theta, 17) << '\n';
    print_source_line(t, "# ");
    table.print_tsv(std::cout);
    return;
  }
  print_source_line(t, "");
  std::cout << "θe = " << format_g(theta) << "   (θ_ℓ = θe/(2+θe) = "
            << format_g(th::theta_ell_from_theta_e(theta)) << ")\n\n";
  table.print_text(std::cout);
}

// --- predict ------------------------------------------------------------------------------------

void run_predict(const Theta& th_choice, const std::string& relation,
                 const std::vector<double>& values, double prefactor, Format format) {
  const double theta = th_choice.value;
  const auto& e = lookup_exponent("--relation", relation);
  if (!std::isfinite(prefactor)) {
    throw UsageError("--prefactor: " + format_g(prefactor) + " must be finite");
  }
  const double x = e.value(theta);
  std::vector<std::pair<double, double>> points;
  for (double v : values) {
    if (!std::isfinite(v) || v <= 0.0) {
      throw UsageError("--value: " + format_g(v) + " must be finite and > 0 (it is raised to " +
                       format_g(x) + ")");
    }
    points.emplace_back(v, prefactor * std::pow(v, x));
  }
  if (format == Format::kJson) {
    json j{{"relation", relation}, {"theta_e", theta},       {"exponent", x},
           {"prefactor", prefactor}, {"form", std::string(e.relation)}, {"points", json::array()}};
    for (auto [v, y] : points) j["points"].push_back({{"value", v}, {"prediction", y}});
    add_source(j, th_choice);
    std::cout << j.dump(2) << '\n';
    return;
  }
  TextTable t{{"value", "prediction"}, {}};
  for (auto [v, y] : points) t.rows.push_back({format_g(v, 10), format_g(y, 10)});
  if (format == Format::kTsv) {
    std::cout << "# relation " << relation << " (" << e.relation << "), exponent x = "
              << format_g(x, 17) << ", prefactor " << format_g(prefactor, 17) << ", theta_e "
              << format_g(theta, 17) << '\n';
    print_source_line(th_choice, "# ");
    t.print_tsv(std::cout);
    return;
  }
  print_source_line(th_choice, "");
  std::cout << relation << ": " << e.relation << " with x = " << format_g(x) << " (θe = "
            << format_g(theta) << ", " << e.paper_ref << "); prediction = "
            << format_g(prefactor) << " · value^x\n\n";
  t.print_text(std::cout);
}

// --- crossover ----------------------------------------------------------------------------------

struct CrossoverOptions {
  th::PowerBalanceParams params;
  std::optional<double> delta_phi, lever;
  double lever_amplitude = 1.0;
  std::optional<double> rate_min, rate_max;
  int points = 41;
};

void run_crossover(const Theta& th_choice, const CrossoverOptions& o, Format format) {
  const double theta = th_choice.value;
  if (o.delta_phi.has_value() == o.lever.has_value()) {
    throw UsageError("crossover: give exactly one of --delta-phi and --lever");
  }
  if (o.points < 2 || o.points > 100000) {
    throw UsageError("--points: " + std::to_string(o.points) + " must be in [2, 100000]");
  }
  double lever = 0.0;
  try {
    lever = o.lever ? *o.lever : th::lever_from_delta_phi(theta, *o.delta_phi, o.lever_amplitude);
  } catch (const th::TheoryError& e) {
    throw UsageError(std::string(o.lever ? "--lever: " : "--delta-phi: ") + e.what());
  }
  std::optional<th::PowerBalance> pb;
  try {
    pb.emplace(o.params, lever);
  } catch (const th::TheoryError& e) {
    throw UsageError(std::string("crossover: ") + e.what());
  }
  const double rate_vi = pb->crossover_rate();
  const double lo = o.rate_min.value_or(1e-3 * rate_vi);
  const double hi = o.rate_max.value_or(1e3 * rate_vi);
  if (!(std::isfinite(lo) && std::isfinite(hi) && lo > 0.0 && hi > lo)) {
    throw UsageError("--rate-min/--rate-max: need 0 < rate-min < rate-max, got " + format_g(lo) +
                     ", " + format_g(hi));
  }
  TextTable t{{"strain_rate", "x", "eta_over_eta0", "f", "shear_stress", "power_viscous",
               "power_collisional", "viscous_number", "inertial_number"},
              {}};
  json curve = json::array();
  for (int k = 0; k < o.points; ++k) {
    const double rate = lo * std::pow(hi / lo, double(k) / (o.points - 1));
    const double x = rate / rate_vi;
    const double eta = pb->viscosity_ratio(rate);
    const double f = eta / pb->viscous_plateau();
    const double sigma = pb->shear_stress(rate);
    const auto diss = pb->dissipation(rate);
    // 𝓙 and 𝓘 with σ in place of p (the paper exchanges them freely near jamming, Sec. I).
    const double J = o.params.eta0 * rate / sigma;
    const double I = rate * o.params.diameter * std::sqrt(o.params.density / sigma);
    t.rows.push_back({format_g(rate, 8), format_g(x, 8), format_g(eta, 8), format_g(f, 8),
                      format_g(sigma, 8), format_g(diss.viscous, 8), format_g(diss.collisional, 8),
                      format_g(J, 8), format_g(I, 8)});
    curve.push_back({{"strain_rate", rate}, {"x", x}, {"eta_over_eta0", eta}, {"f", f},
                     {"shear_stress", sigma}, {"power_viscous", diss.viscous},
                     {"power_collisional", diss.collisional}, {"viscous_number", J},
                     {"inertial_number", I}});
  }
  const json scalars{{"theta_e", theta},
                     {"dimension", o.params.dimension},
                     {"eta0", o.params.eta0},
                     {"diameter", o.params.diameter},
                     {"density", o.params.density},
                     {"c1", o.params.c1},
                     {"c2", o.params.c2},
                     {"packing_fraction", o.params.packing_fraction},
                     {"delta_phi", o.delta_phi ? json(*o.delta_phi) : json(nullptr)},
                     {"lever", lever},
                     {"mass", pb->mass()},
                     {"number_density", pb->number_density()},
                     {"crossover_rate", rate_vi},
                     {"crossover_stress", pb->crossover_stress()},
                     {"viscous_plateau", pb->viscous_plateau()},
                     {"gamma_edot", th::gamma_edot(theta)}};
  if (format == Format::kJson) {
    json j = scalars;
    j["curve"] = curve;
    add_source(j, th_choice);
    std::cout << j.dump(2) << '\n';
    return;
  }
  if (format == Format::kTsv) {
    std::cout << "# power balance of Sec. V (Eqs. (p), (co), (vis)); f(x) = 1 + x\n";
    for (const auto& [k, v] : scalars.items()) std::cout << "# " << k << " = " << v.dump() << '\n';
    print_source_line(th_choice, "# ");
    t.print_tsv(std::cout);
    return;
  }
  print_source_line(th_choice, "");
  std::cout << "Power balance (Sec. V): P/N = C1 η0 D^d 𝓛² ε̇² + C2 M D² 𝓛⁴ ε̇³\n"
            << "  𝓛 = " << format_g(lever)
            << (o.delta_phi ? " (from δφ = " + format_g(*o.delta_phi) + ")" : std::string())
            << ", M = " << format_g(pb->mass()) << ", n = " << format_g(pb->number_density())
            << '\n'
            << "  crossover rate   ε̇_{v→i} = " << format_g(rate_vi) << "   (∝ δφ^"
            << format_g(th::gamma_edot(theta), 4) << ")\n"
            << "  crossover stress σ_{v→i} = " << format_g(pb->crossover_stress())
            << "   (independent of φ)\n"
            << "  viscous plateau  η/η0    = " << format_g(pb->viscous_plateau()) << "\n\n";
  t.print_text(std::cout);
}

// --- infer --------------------------------------------------------------------------------------

void run_infer(const std::string& key, double value, double error, Format format) {
  lookup_exponent("--exponent", key);
  th::ThetaInference r{};
  try {
    r = th::infer_theta_e(key, value, error);
  } catch (const th::TheoryError& e) {
    throw UsageError(std::string("infer: ") + e.what());
  }
  if (format == Format::kJson) {
    json j{{"exponent", key},
           {"value", value},
           {"error", error},
           {"theta_e", r.theta_e},
           {"theta_e_error", r.theta_e_error},
           {"theta_e_low", finite_or_null(r.theta_e_low)},
           {"theta_e_high", finite_or_null(r.theta_e_high)},
           {"slope", r.slope},
           {"range", {finite_or_null(r.range_low), finite_or_null(r.range_high)}}};
    std::cout << j.dump(2) << '\n';
    return;
  }
  TextTable t{{"exponent", "value", "error", "theta_e", "theta_e_error", "theta_e_low",
               "theta_e_high"},
              {{key, format_g(value), format_g(error), format_g(r.theta_e, 6),
                format_g(r.theta_e_error, 3), format_g(r.theta_e_low, 6),
                format_g(r.theta_e_high, 6)}}};
  if (format == Format::kTsv) {
    t.print_tsv(std::cout);
    return;
  }
  std::cout << key << " = " << format_g(value) << " ± " << format_g(error) << "  →  θe = "
            << format_g(r.theta_e, 4) << " ± " << format_g(r.theta_e_error, 3)
            << "  (1σ, linear propagation, d" << key << "/dθe = " << format_g(r.slope, 4)
            << ")\n  inverting value ∓ error: θe ∈ [" << format_g(r.theta_e_low, 4) << ", "
            << format_g(r.theta_e_high, 4) << "]\n";
}

// --- table1 and paper-checks --------------------------------------------------------------------

std::string literature_cell(const std::string& row, const std::string& column) {
  std::string s;
  for (const auto& l : th::literature_values()) {
    if (l.row != row || l.column != column) continue;
    if (!s.empty()) s += ", ";
    s += format_g(l.value);
    if (l.error) s += "±" + format_g(*l.error);
    s += " [" + l.source + "]";
  }
  return s;
}

void run_table1(const Theta& th_choice, Format format) {
  const double theta = th_choice.value;
  TextTable t{{"regime", "relation", "printed", "theory", "experiment", "frictionless sim",
               "frictional sim"},
              {}};
  json rows = json::array();
  for (const auto& row : th::table1_rows()) {
    std::string theory;
    json numbers = json::array();
    for (const auto& id : row.numbers) {
      const auto* n = th::find_paper_number(id);
      // Shown in the printed convention: value × sign (so 1/γ_φ is positive as in the table).
      const double v = th::paper_quantity(n->key, theta) * n->sign;
      theory += (theory.empty() ? "" : ", ") + format_fixed(v, 4);
      numbers.push_back({{"id", id}, {"key", n->key}, {"printed", n->printed},
                         {"theory", th::paper_quantity(n->key, theta)}, {"sign", n->sign}});
    }
    t.rows.push_back({row.regime, row.relation, row.prediction, theory,
                      literature_cell(row.id, "experiment"), literature_cell(row.id, "frictionless"),
                      literature_cell(row.id, "frictional")});
    json lit = json::array();
    for (const auto& l : th::literature_values()) {
      if (l.row != row.id) continue;
      lit.push_back({{"column", l.column}, {"key", l.key}, {"value", l.value * l.sign},
                     {"error", l.error ? json(*l.error) : json(nullptr)}, {"source", l.source},
                     {"note", l.note}});
    }
    rows.push_back({{"id", row.id}, {"regime", row.regime}, {"relation", row.relation},
                    {"prediction", row.prediction}, {"numbers", numbers}, {"literature", lit}});
  }
  if (format == Format::kJson) {
    json j{{"theta_e", theta}, {"rows", rows}};
    add_source(j, th_choice);
    std::cout << j.dump(2) << '\n';
  } else if (format == Format::kTsv) {
    std::cout << "# theta_e = " << format_g(theta, 17) << '\n';
    print_source_line(th_choice, "# ");
    t.print_tsv(std::cout);
  } else {
    print_source_line(th_choice, "");
    std::cout << "Table 1 of the paper; 'theory' computed at θe = " << format_g(theta)
              << " (literature values as the paper prints them)\n\n";
    t.print_text(std::cout);
  }
}

void run_paper_checks(Format format) {
  TextTable t{{"id", "key", "printed", "theory@numerics", "theory@replica", "agrees at",
               "expected", "status"},
              {}};
  json rows = json::array();
  for (const auto& n : th::paper_numbers()) {
    const auto checks = th::check_paper_number(n);
    std::vector<std::string> agrees;
    for (const auto& c : checks) {
      if (c.agrees) agrees.push_back(c.theta_name);
    }
    auto join = [](const std::vector<std::string>& v) {
      std::string s;
      for (const auto& x : v) s += (s.empty() ? "" : ",") + x;
      return s.empty() ? std::string("none") : s;
    };
    const bool as_recorded = agrees == n.agrees_at;
    const std::string status = !as_recorded ? "CHANGED" : agrees.empty() ? "discrepancy" : "ok";
    t.rows.push_back({n.id, n.key, n.printed, format_fixed(checks[0].theory * n.sign, 4),
                      format_fixed(checks[1].theory * n.sign, 4), join(agrees), join(n.agrees_at),
                      status});
    json jc = json::array();
    for (const auto& c : checks) {
      jc.push_back({{"theta_name", c.theta_name}, {"theta_e", c.theta_e}, {"theory", c.theory},
                    {"agrees", c.agrees}});
    }
    rows.push_back({{"id", n.id}, {"key", n.key}, {"printed", n.printed}, {"value", n.value()},
                    {"tolerance", n.tolerance()}, {"provenance", n.provenance},
                    {"agrees_at", agrees}, {"recorded_agrees_at", n.agrees_at},
                    {"status", status}, {"note", n.note}, {"checks", jc}});
  }
  if (format == Format::kJson) {
    std::cout << rows.dump(2) << '\n';
  } else if (format == Format::kTsv) {
    t.print_tsv(std::cout);
  } else {
    std::cout << "Every number the paper prints that the theory determines (theory shown in the "
                 "printed sign convention)\n\n";
    t.print_text(std::cout);
  }
}

int run(int argc, char** argv) {
  CLI::App app{
      "jamscale-theory: exponents and scaling relations of DeGiuli, Düring, Lerner & Wyart,\n"
      "PRE 91, 062206 (2015), as functions of θe.\n\n"
      "Examples:\n"
      "  jamscale-theory exponents --theta-e 0.44 --format json\n"
      "  jamscale-theory predict --relation lever_vs_dz --value 0.01 --value 0.001\n"
      "  jamscale-theory crossover --delta-phi 0.02 --format tsv > flow_curve.tsv\n"
      "  jamscale-theory infer --exponent gamma_mu --value 0.32 --error 0.02\n"
      "  jamscale-theory exponents --theta-e measured   # θe of build/report/verification.json\n"
      "  jamscale-theory table1 --theta-e replica\n"
      "  jamscale-theory paper-checks",
      "jamscale-theory"};
  app.set_version_flag("--version", std::string("jamscale-theory ") +
                                        std::string(jamscale::version_string()) + " (" +
                                        std::string(jamscale::git_commit()) + ")");
  app.require_subcommand(1);

  std::string theta_text = "numerics";
  std::string report_path = kDefaultReport;
  std::vector<CLI::Option*> report_options;
  Format format = Format::kText;
  auto add_common = [&](CLI::App* sub, bool with_theta) {
    if (with_theta) {
      sub->add_option("--theta-e", theta_text, theta_help())->capture_default_str();
      report_options.push_back(
          sub->add_option("--report", report_path,
                          "with --theta-e measured: the verification.json to read (relative to the "
                          "current directory)"));
      report_options.back()->capture_default_str();
    }
    sub->add_option("--format", format, "text | json | tsv")
        ->transform(CLI::CheckedTransformer(kFormats, CLI::ignore_case));
  };

  auto* exponents = app.add_subcommand("exponents", "every exponent as a function of θe");
  add_common(exponents, true);

  std::string relation;
  std::vector<double> values;
  double prefactor = 1.0;
  auto* predict = app.add_subcommand(
      "predict", "evaluate one relation: prediction = prefactor · value^exponent");
  add_common(predict, true);
  predict->add_option("--relation", relation, "an exponent key (see `exponents`)")->required();
  predict->add_option("--value", values, "control value(s), > 0; repeat for a table")->required();
  predict->add_option("--prefactor", prefactor, "amplitude of the power law")->capture_default_str();

  CrossoverOptions co;
  double delta_phi = 0, lever = 0, rate_min = 0, rate_max = 0;
  auto* crossover = app.add_subcommand(
      "crossover", "viscous → inertial power balance (Sec. V): ε̇_{v→i}, σ_{v→i}, η(ε̇)/η0");
  add_common(crossover, true);
  crossover->add_option("--dimension", co.params.dimension, "2 or 3")->capture_default_str();
  crossover->add_option("--eta0", co.params.eta0, "solvent viscosity η0")->capture_default_str();
  crossover->add_option("--diameter", co.params.diameter, "particle diameter D")
      ->capture_default_str();
  crossover->add_option("--density", co.params.density, "particle mass density ρ")
      ->capture_default_str();
  crossover->add_option("--c1", co.params.c1, "viscous dissipation constant C1 (unknown O(1))")
      ->capture_default_str();
  crossover->add_option("--c2", co.params.c2, "collisional dissipation constant C2 (unknown O(1))")
      ->capture_default_str();
  crossover->add_option("--phi", co.params.packing_fraction,
                        "packing fraction (enters only via the number density)")
      ->capture_default_str();
  double mass = 0;
  auto* o_mass = crossover->add_option("--mass", mass, "particle mass M (default ρ π D²/4 or ρ π D³/6)");
  auto* o_dphi = crossover->add_option("--delta-phi", delta_phi, "φ_c − φ, in (0, 1)");
  auto* o_lever = crossover->add_option("--lever", lever, "lever 𝓛 directly (instead of δφ)");
  crossover->add_option("--lever-amplitude", co.lever_amplitude, "A in 𝓛 = A δφ^lever_vs_dphi")
      ->capture_default_str();
  auto* o_rmin = crossover->add_option("--rate-min", rate_min, "default 1e-3 ε̇_{v→i}");
  auto* o_rmax = crossover->add_option("--rate-max", rate_max, "default 1e3 ε̇_{v→i}");
  crossover->add_option("--points", co.points, "points of the flow curve, log-spaced")
      ->capture_default_str();

  std::string infer_key;
  double infer_value = 0, infer_error = 0;
  auto* infer = app.add_subcommand("infer", "θe and its 1σ error from one measured exponent");
  add_common(infer, false);
  infer->add_option("--exponent", infer_key, "a θe-dependent exponent key")->required();
  infer->add_option("--value", infer_value, "measured value")->required();
  infer->add_option("--error", infer_error, "1σ error, >= 0")->required();

  auto* table1 = app.add_subcommand("table1", "Table 1 with the theory column computed");
  add_common(table1, true);

  auto* checks = app.add_subcommand("paper-checks",
                                    "every number the paper prints, against the theory module");
  add_common(checks, false);

  // An unknown first word is a mistyped subcommand: say so (CLI11 would call it an extra argument).
  if (argc > 1 && argv[1][0] != '-') {
    std::vector<std::string> names;
    for (const auto* s : app.get_subcommands({})) names.push_back(s->get_name());
    if (std::find(names.begin(), names.end(), argv[1]) == names.end()) {
      std::string msg = std::string("unknown subcommand '") + argv[1] + "'";
      const std::string near = jamscale::cli::closest_match(argv[1], names);
      if (!near.empty()) msg += " (did you mean '" + near + "'?)";
      msg += "; known:";
      for (const auto& n : names) msg += " " + n;
      throw UsageError(msg);
    }
  }

  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    if (e.get_exit_code() == 0) return app.exit(e);  // --help, --version
    throw UsageError(e.what());
  }

  for (const auto* o : report_options) {
    if (o->count() > 0 && theta_text != kMeasured) {
      throw UsageError("--report: read only with --theta-e measured (got --theta-e " + theta_text +
                       ")");
    }
  }
  const auto theta = [&] { return theta_from_option(theta_text, report_path); };
  if (*exponents) run_exponents(theta(), format);
  if (*predict) run_predict(theta(), relation, values, prefactor, format);
  if (*crossover) {
    if (*o_mass) co.params.mass = mass;
    if (*o_dphi) co.delta_phi = delta_phi;
    if (*o_lever) co.lever = lever;
    if (*o_rmin) co.rate_min = rate_min;
    if (*o_rmax) co.rate_max = rate_max;
    run_crossover(theta(), co, format);
  }
  if (*infer) run_infer(infer_key, infer_value, infer_error, format);
  if (*table1) run_table1(theta(), format);
  if (*checks) run_paper_checks(format);
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  try {
    return run(argc, argv);
  } catch (const UsageError& e) {
    std::cerr << "jamscale-theory: error: " << e.what() << '\n';
    return 2;
  } catch (const th::TheoryError& e) {
    std::cerr << "jamscale-theory: error: " << e.what() << '\n';
    return 2;
  } catch (const std::exception& e) {
    std::cerr << "jamscale-theory: internal error: " << e.what() << '\n';
    return 1;
  }
}
