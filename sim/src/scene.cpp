#include "jamscale/sim/scene.hpp"

#include <algorithm>
#include <cmath>
#include <fstream>
#include <numbers>
#include <set>
#include <sstream>
#include <toml++/toml.h>

#include "cli_support.hpp"
#include "jamscale/sim/snapshot_io.hpp"

namespace jamscale::sim {

namespace {

// Jamming packing fractions of 50:50 bidisperse frictionless particles, diameter ratio 1.4
// (2D: Olsson & Teitel, PRL 99, 178001 (2007); 3D: O'Hern et al., PRE 68, 011306 (2003)).
// A constant-volume soft scene at or above them would be a sheared soft solid, not a flow in the
// hard-particle regime.
constexpr double kPhiJ2D = 0.8434;
constexpr double kPhiJ3D = 0.648;

const std::vector<std::string> kAllEngines{"overdamped-hard", "overdamped-soft", "inertial-soft",
                                           "inertial-hard", "quasistatic"};
const std::vector<std::string> kOverdamped{"overdamped-hard", "overdamped-soft"};
const std::vector<std::string> kInertial{"inertial-soft", "inertial-hard"};

enum class Type { kInt, kFloat, kString, kStringArray };

struct KeySpec {
  std::string section;  ///< "" for top level
  std::string key;
  Type type;
  std::vector<std::string> engines;  ///< empty: every engine
};

const std::vector<KeySpec>& schema() {
  static const std::vector<KeySpec> s{
      {"", "name", Type::kString, {}},
      {"system", "dimension", Type::kInt, {}},
      {"system", "particles", Type::kInt, {}},
      {"system", "dispersity", Type::kString, {}},
      {"system", "size_ratio", Type::kFloat, {}},
      {"system", "seed", Type::kInt, {}},
      {"system", "initial", Type::kString, {}},
      {"model", "engine", Type::kString, {}},
      {"model", "drag", Type::kFloat, {"overdamped-hard", "overdamped-soft", "inertial-soft"}},
      {"model", "stiffness", Type::kFloat, {"overdamped-soft", "inertial-soft", "quasistatic"}},
      {"model", "restitution", Type::kFloat, kInertial},
      {"model", "density", Type::kFloat, kInertial},
      {"drive", "control", Type::kString, {}},
      {"drive", "pressure", Type::kFloat, {}},
      {"drive", "packing_fraction", Type::kFloat, {}},
      {"drive", "shear_rate", Type::kFloat, {}},
      {"drive", "viscous_number", Type::kFloat, kOverdamped},
      {"drive", "inertial_number", Type::kFloat, kInertial},
      {"drive", "strain", Type::kFloat, {}},
      {"drive", "transient", Type::kFloat, {}},
      {"measure", "every", Type::kFloat, {}},
      {"measure", "observables", Type::kStringArray, {}},
      {"measure", "snapshot_every", Type::kFloat, {}},
      {"measure", "decorrelation_fraction", Type::kFloat, {}},
      {"measure", "correlation_max_strain", Type::kFloat, {}},
      {"measure", "correlation_bin", Type::kFloat, {}},
      {"measure", "correlation_strip", Type::kFloat, {}},
      {"measure", "error_blocks", Type::kInt, {}},
      {"numerics", "checkpoint_every", Type::kFloat, {}},
      {"numerics", "tolerance", Type::kFloat, {"overdamped-soft"}},
      {"numerics", "skin", Type::kFloat, kOverdamped},
      {"numerics", "max_overlap", Type::kFloat, kOverdamped},
      {"numerics", "pressure_relaxation_strain", Type::kFloat, kOverdamped},
      {"numerics", "step_displacement", Type::kFloat, {"overdamped-hard"}},
      {"numerics", "contact_gap", Type::kFloat, {"overdamped-hard"}},
      {"numerics", "solver", Type::kString, {"overdamped-hard"}},
      {"numerics", "factor", Type::kString, {"overdamped-hard"}},
  };
  return s;
}

// The [numerics] numbers of each engine: default and accepted range, with their meaning in the
// engine's header (overdamped_soft.hpp, overdamped_hard.hpp). The overlap budget of hard
// particles is 1e-8 d_s (PHYSICS.md §6); a pair closer than 1e-6 d_s is a contact candidate.
struct NumericKey {
  double value, lo, hi;
};
const std::map<std::string, std::map<std::string, NumericKey>> kEngineNumerics{
    {"overdamped-soft",
     {{"tolerance", {1e-6, 1e-14, 1e-2}},
      {"skin", {0.3, 0.01, 2.0}},
      {"max_overlap", {0.3, 1e-6, 0.9}},
      {"pressure_relaxation_strain", {0.05, 1e-4, 10.0}}}},
    {"overdamped-hard",
     {{"step_displacement", {3e-3, 1e-7, 0.1}},
      {"contact_gap", {1e-6, 1e-12, 1e-3}},
      {"skin", {0.3, 0.01, 2.0}},
      {"max_overlap", {1e-8, 1e-14, 1e-2}},
      {"pressure_relaxation_strain", {0.05, 1e-4, 10.0}}}},
};

std::string join(const std::vector<std::string>& v, const char* sep = ", ") {
  std::string s;
  for (const auto& x : v) s += (s.empty() ? "" : sep) + x;
  return s;
}

using jamscale::cli::edit_distance;

std::string dotted(const std::string& section, const std::string& key) {
  return section.empty() ? key : "[" + section + "] " + key;
}

std::string fmt(double x) {
  std::ostringstream s;
  s << x;
  return s.str();
}

// Reads typed values from the TOML document and collects every problem.
class Reader {
 public:
  Reader(const toml::table& doc, std::vector<std::string>& problems)
      : doc_(doc), problems_(problems) {}

  const toml::node* node(const std::string& section, const std::string& key) const {
    if (section.empty()) return doc_.get(key);
    const toml::table* t = doc_.get_as<toml::table>(section);
    return t ? t->get(key) : nullptr;
  }
  bool has(const std::string& section, const std::string& key) const {
    return node(section, key) != nullptr;
  }

  std::optional<double> number(const std::string& section, const std::string& key) {
    const toml::node* n = node(section, key);
    if (!n) return std::nullopt;
    if (auto v = n->value<double>(); v && (n->is_floating_point() || n->is_integer())) {
      if (!std::isfinite(*v)) {
        problem(section, key, fmt(*v) + " is not finite");
        return std::nullopt;
      }
      return *v;
    }
    problem(section, key, "must be a number");
    return std::nullopt;
  }
  std::optional<std::int64_t> integer(const std::string& section, const std::string& key) {
    const toml::node* n = node(section, key);
    if (!n) return std::nullopt;
    if (n->is_integer()) return n->value<std::int64_t>();
    problem(section, key, "must be an integer");
    return std::nullopt;
  }
  std::optional<std::string> string(const std::string& section, const std::string& key) {
    const toml::node* n = node(section, key);
    if (!n) return std::nullopt;
    if (n->is_string()) return n->value<std::string>();
    problem(section, key, "must be a string");
    return std::nullopt;
  }
  std::optional<std::vector<std::string>> strings(const std::string& section,
                                                  const std::string& key) {
    const toml::node* n = node(section, key);
    if (!n) return std::nullopt;
    const toml::array* a = n->as_array();
    std::vector<std::string> out;
    if (a) {
      for (const auto& e : *a) {
        if (!e.is_string()) {
          a = nullptr;
          break;
        }
        out.push_back(*e.value<std::string>());
      }
    }
    if (!a) {
      problem(section, key, "must be an array of strings");
      return std::nullopt;
    }
    return out;
  }
  void problem(const std::string& section, const std::string& key, const std::string& what) {
    problems_.push_back(dotted(section, key) + " " + what);
  }
  /// Checks lo < x < hi (open) or lo <= x <= hi (closed ends as flagged).
  bool in_range(const std::string& section, const std::string& key, double x, double lo, double hi,
                bool lo_open, bool hi_open) {
    const bool ok = (lo_open ? x > lo : x >= lo) && (hi_open ? x < hi : x <= hi);
    if (!ok) {
      problem(section, key,
              "= " + fmt(x) + " is out of range: accepted " + (lo_open ? "(" : "[") + fmt(lo) +
                  ", " + (std::isinf(hi) ? "inf" : fmt(hi)) + (hi_open ? ")" : "]"));
    }
    return ok;
  }

 private:
  const toml::table& doc_;
  std::vector<std::string>& problems_;
};

void check_unknown_keys(const toml::table& doc, std::vector<std::string>& problems) {
  std::set<std::string> sections;
  for (const auto& k : schema()) sections.insert(k.section);
  auto suggest = [&](const std::string& section, const std::string& key) {
    std::string best;
    std::size_t best_d = 3;
    for (const auto& k : schema()) {
      if (k.section != section) continue;
      const std::size_t d = edit_distance(key, k.key);
      if (d < best_d) {
        best_d = d;
        best = k.key;
      }
    }
    if (!best.empty()) return " (did you mean '" + best + "'?)";
    for (const auto& k : schema()) {
      if (k.key == key) return " (it belongs in [" + k.section + "])";
    }
    return std::string(" (known keys of ") + (section.empty() ? "the top level" : "[" + section + "]") +
           ": " + [&] {
             std::vector<std::string> names;
             for (const auto& k : schema()) {
               if (k.section == section) names.push_back(k.key);
             }
             return join(names);
           }() + ")";
  };
  for (const auto& [k, v] : doc) {
    const std::string key(k.str());
    if (v.is_table()) {
      if (!sections.count(key) || key.empty()) {
        problems.push_back("unknown section [" + key + "] (known: system, model, drive, measure, numerics)");
        continue;
      }
      for (const auto& [k2, v2] : *v.as_table()) {
        const std::string key2(k2.str());
        const bool known = std::any_of(schema().begin(), schema().end(), [&](const KeySpec& s) {
          return s.section == key && s.key == key2;
        });
        if (!known) problems.push_back("unknown key " + dotted(key, key2) + suggest(key, key2));
      }
    } else {
      const bool known = std::any_of(schema().begin(), schema().end(), [&](const KeySpec& s) {
        return s.section.empty() && s.key == key;
      });
      if (!known) problems.push_back("unknown key " + key + suggest("", key));
    }
  }
}

void check_applicability(const Reader& r, const std::string& engine,
                         std::vector<std::string>& problems) {
  for (const auto& k : schema()) {
    if (k.engines.empty() || !r.has(k.section, k.key)) continue;
    if (std::find(k.engines.begin(), k.engines.end(), engine) == k.engines.end()) {
      problems.push_back(dotted(k.section, k.key) + " does not apply to engine '" + engine +
                         "' (it applies to: " + join(k.engines) + ")");
    }
  }
}

}  // namespace

SceneError::SceneError(const std::string& file, std::vector<std::string> problems)
    : std::runtime_error([&] {
        std::string msg = file + ": " + std::to_string(problems.size()) + " problem" +
                          (problems.size() == 1 ? "" : "s") + ": ";
        for (std::size_t i = 0; i < problems.size(); ++i) msg += (i ? "; " : "") + problems[i];
        return msg;
      }()),
      problems_(std::move(problems)) {}

const std::vector<std::string>& observable_names() {
  static const std::vector<std::string> n{
      "pressure", "shear_stress", "mu", "packing_fraction", "coordination",
      "coordination_deficit", "rattler_fraction", "lever", "nonaffine_velocity", "viscosity",
      "viscous_number", "inertial_number", "power_injected", "power_dissipated", "kinetic_energy",
      "granular_temperature", "collision_rate", "max_overlap", "velocity_decorrelation_strain",
      "correlation_length", "lever_rate_exponent"};
  return n;
}

const std::map<std::string, std::vector<std::string>>& observable_groups() {
  static const std::map<std::string, std::vector<std::string>> g{
      {"stress", {"pressure", "shear_stress", "mu", "viscosity"}},  // + the engine's number
      {"coordination", {"coordination", "coordination_deficit", "rattler_fraction"}},
      {"lever", {"lever", "nonaffine_velocity"}},
      {"power", {"power_injected", "power_dissipated"}},
      {"energy", {"kinetic_energy", "granular_temperature", "collision_rate"}},
  };
  return g;
}

const std::vector<EngineInfo>& engine_table() {
  static const std::vector<EngineInfo> t{
      {"overdamped-hard", true,
       {"pressure", "shear_stress", "mu", "packing_fraction", "coordination",
        "coordination_deficit", "rattler_fraction", "lever", "nonaffine_velocity", "viscosity",
        "viscous_number", "power_injected", "power_dissipated", "max_overlap",
        "velocity_decorrelation_strain", "correlation_length", "lever_rate_exponent"}},
      {"overdamped-soft", true,
       {"pressure", "shear_stress", "mu", "packing_fraction", "coordination",
        "coordination_deficit", "rattler_fraction", "lever", "nonaffine_velocity", "viscosity",
        "viscous_number", "power_injected", "power_dissipated", "max_overlap",
        "velocity_decorrelation_strain", "correlation_length"}},
      {"inertial-soft", false, {}},
      {"inertial-hard", false, {}},
      {"quasistatic", false, {}},
  };
  return t;
}

bool Scene::wants(const std::string& observable) const {
  return std::find(observables.begin(), observables.end(), observable) != observables.end();
}

double Scene::resolved_shear_rate(double mean_diameter) const {
  if (shear_rate) return *shear_rate;
  return *viscous_number * *pressure * std::pow(mean_diameter, dimension - 2) / drag;
}

Scene parse_scene(const std::string& toml_text, const std::filesystem::path& file) {
  toml::table doc;
  try {
    doc = toml::parse(toml_text, file.string());
  } catch (const toml::parse_error& e) {
    throw SceneError(file.string(), {"line " + std::to_string(e.source().begin.line) + ": " +
                                     std::string(e.description())});
  }
  std::vector<std::string> problems;
  check_unknown_keys(doc, problems);
  Reader r(doc, problems);
  Scene s;
  s.file = file;
  s.name = r.string("", "name").value_or(file.stem().string());

  // [model] engine first: applicability of other keys depends on it.
  const auto engine = r.string("model", "engine");
  const EngineInfo* info = nullptr;
  if (!engine) {
    if (!r.has("model", "engine")) problems.push_back("[model] engine is required (one of: " + join(kAllEngines) + ")");
  } else {
    for (const auto& e : engine_table()) {
      if (e.name == *engine) info = &e;
    }
    if (!info) {
      std::string near;
      for (const auto& e : kAllEngines) {
        if (edit_distance(*engine, e) <= 3) near = " (did you mean '" + e + "'?)";
      }
      problems.push_back("[model] engine = '" + *engine + "' is unknown" + near +
                         "; known: " + join(kAllEngines));
    } else {
      s.engine = *engine;
      check_applicability(r, s.engine, problems);
      if (!info->implemented) {
        std::vector<std::string> implemented;
        for (const auto& e : engine_table()) {
          if (e.implemented) implemented.push_back(e.name);
        }
        problems.push_back("[model] engine = '" + s.engine +
                           "' is not implemented in this version (implemented: " +
                           join(implemented) + ")");
      }
    }
  }

  // [system]
  if (auto v = r.integer("system", "dimension")) {
    if (*v != 2 && *v != 3) {
      r.problem("system", "dimension", "= " + std::to_string(*v) + " is out of range: accepted 2 or 3");
    } else {
      s.dimension = int(*v);
    }
  }
  // `initial` first: a snapshot file fixes the particle count, the sizes and the cell.
  std::optional<std::size_t> file_particles;
  std::optional<double> file_phi;
  if (auto v = r.string("system", "initial"); v && *v != "random") {
    std::filesystem::path p = *v;
    if (p.is_relative()) p = file.parent_path() / p;
    try {
      std::vector<double> diameters;
      if (s.dimension == 2) {
        const auto st = read_xyz<2>(p);
        diameters = st.diameter;
        file_phi = sim::packing_fraction<2>(st.diameter, st.box);
      } else {
        const auto st = read_xyz<3>(p);
        diameters = st.diameter;
        file_phi = sim::packing_fraction<3>(st.diameter, st.box);
      }
      file_particles = diameters.size();
      const auto [lo, hi] = std::minmax_element(diameters.begin(), diameters.end());
      s.size_ratio = *hi / *lo;
      s.initial = std::filesystem::absolute(p).lexically_normal().string();
    } catch (const SnapshotError& e) {
      r.problem("system", "initial", "= '" + *v + "': " + e.what() +
                " (accepted: \"random\" or an extended-XYZ snapshot such as jamscale-sim writes; "
                "to continue a run from its checkpoint use `jamscale-sim run --resume`)");
    }
    for (const char* key : {"dispersity", "size_ratio"}) {
      if (r.has("system", key)) {
        problems.push_back(std::string("[system] ") + key + " does not apply with initial = a file "
                           "(the sizes are the file's)");
      }
    }
  }
  const auto given_particles = r.integer("system", "particles");
  if (file_particles) {
    if (given_particles && std::size_t(*given_particles) != *file_particles) {
      r.problem("system", "particles", "= " + std::to_string(*given_particles) +
                " but the initial file has " + std::to_string(*file_particles) + " particles");
    }
    s.particles = *file_particles;
  } else if (const auto& v = given_particles) {
    if (*v < 2 || *v > 10'000'000) {
      r.problem("system", "particles", "= " + std::to_string(*v) + " is out of range: accepted [2, 10000000]");
    } else {
      s.particles = std::size_t(*v);
    }
  } else if (!r.has("system", "particles")) {
    problems.push_back("[system] particles is required (an integer in [2, 10000000])");
  }
  if (auto v = r.string("system", "dispersity")) {
    if (*v == "monodisperse") s.dispersity = Dispersity::kMonodisperse;
    else if (*v == "bidisperse") s.dispersity = Dispersity::kBidisperse;
    else if (*v == "polydisperse") s.dispersity = Dispersity::kPolydisperse;
    else r.problem("system", "dispersity", "= '" + *v + "' is unknown: accepted monodisperse, bidisperse, polydisperse");
  }
  if (auto v = r.number("system", "size_ratio")) {
    if (s.dispersity == Dispersity::kMonodisperse) {
      r.problem("system", "size_ratio", "does not apply to dispersity = \"monodisperse\"");
    } else if (r.in_range("system", "size_ratio", *v, 1.0, 10.0, false, false)) {
      s.size_ratio = *v;
    }
  }
  if (s.dispersity == Dispersity::kMonodisperse) s.size_ratio = 1.0;
  if (auto v = r.integer("system", "seed")) {
    if (*v < 0) r.problem("system", "seed", "= " + std::to_string(*v) + " must be >= 0");
    else s.seed = std::uint64_t(*v);
  }

  // [model]
  if (auto v = r.number("model", "drag"); v && r.in_range("model", "drag", *v, 0, INFINITY, true, true)) s.drag = *v;
  if (auto v = r.number("model", "stiffness"); v && r.in_range("model", "stiffness", *v, 0, INFINITY, true, true)) s.stiffness = *v;
  if (auto v = r.number("model", "restitution"); v && r.in_range("model", "restitution", *v, 0, 1, false, false)) s.restitution = *v;
  if (auto v = r.number("model", "density"); v && r.in_range("model", "density", *v, 0, INFINITY, true, true)) s.density = *v;

  // [drive]
  const auto control = r.string("drive", "control");
  if (!control) {
    if (!r.has("drive", "control")) problems.push_back("[drive] control is required (\"pressure\" or \"volume\")");
  } else if (*control == "pressure") {
    s.control = Control::kPressure;
  } else if (*control == "volume") {
    s.control = Control::kVolume;
  } else {
    r.problem("drive", "control", "= '" + *control + "' is unknown: accepted \"pressure\", \"volume\"");
  }
  if (auto v = r.number("drive", "pressure")) {
    if (s.control == Control::kVolume && control) {
      r.problem("drive", "pressure", "is given but control = \"volume\" (pressure is then an output)");
    } else if (r.in_range("drive", "pressure", *v, 0, INFINITY, true, true)) {
      s.pressure = *v;
    }
  } else if (control && s.control == Control::kPressure && !r.has("drive", "pressure")) {
    problems.push_back("[drive] pressure is required with control = \"pressure\" (a number > 0)");
  }
  if (file_phi) {
    // The initial state is the file's; a packing fraction given as well must be that one.
    if (auto v = r.number("drive", "packing_fraction"); v && std::abs(*v - *file_phi) > 1e-9 * *file_phi) {
      r.problem("drive", "packing_fraction", "= " + fmt(*v) + " but the initial file is at " +
                fmt(*file_phi) + " (omit the key to take the file's)");
    }
    s.packing_fraction = *file_phi;
  } else if (auto v = r.number("drive", "packing_fraction")) {
    if (r.in_range("drive", "packing_fraction", *v, 0, 1, true, true)) s.packing_fraction = *v;
  } else if (control && s.control == Control::kVolume && !r.has("drive", "packing_fraction")) {
    problems.push_back("[drive] packing_fraction is required with control = \"volume\" (in (0, 1))");
  }
  if (s.packing_fraction == 0.0 && s.control == Control::kPressure) {
    s.packing_fraction = s.dimension == 2 ? 0.80 : 0.58;  // initial state only
  }
  int rates = 0;
  for (const char* key : {"shear_rate", "viscous_number", "inertial_number"}) {
    if (!r.has("drive", key)) continue;
    ++rates;
    if (auto v = r.number("drive", key); v && r.in_range("drive", key, *v, 0, INFINITY, true, true)) {
      (std::string(key) == "shear_rate" ? s.shear_rate
       : std::string(key) == "viscous_number" ? s.viscous_number
                                              : s.inertial_number) = *v;
    }
  }
  if (rates != 1) {
    problems.push_back("[drive] give exactly one of shear_rate, viscous_number, inertial_number (found " +
                       std::to_string(rates) + ")");
  }
  if (r.has("drive", "viscous_number") && control && s.control == Control::kVolume) {
    problems.push_back("[drive] viscous_number needs control = \"pressure\" (at constant volume p is an output; give shear_rate)");
  }
  if (auto v = r.number("drive", "strain")) {
    if (r.in_range("drive", "strain", *v, 0, 1e7, true, false)) s.strain = *v;
  } else if (!r.has("drive", "strain")) {
    problems.push_back("[drive] strain is required (> 0)");
  }
  if (auto v = r.number("drive", "transient")) {
    if (s.strain > 0 && r.in_range("drive", "transient", *v, 0, s.strain, false, true)) s.transient = *v;
  }

  // [measure]
  if (auto v = r.number("measure", "every")) {
    if (s.strain > 0 && r.in_range("measure", "every", *v, 0, s.strain - s.transient, true, false)) s.every = *v;
  } else if (s.strain > 0) {
    s.every = std::min(0.01, s.strain - s.transient);
  }
  std::vector<std::string> requested =
      r.strings("measure", "observables").value_or(std::vector<std::string>{"stress", "coordination"});
  std::vector<std::string> expanded{"packing_fraction", "max_overlap"};
  auto add = [&](const std::string& o) {
    if (std::find(expanded.begin(), expanded.end(), o) == expanded.end()) expanded.push_back(o);
  };
  for (const auto& o : requested) {
    if (auto g = observable_groups().find(o); g != observable_groups().end()) {
      for (const auto& x : g->second) add(x);
      if (o == "stress") {
        if (std::find(kOverdamped.begin(), kOverdamped.end(), s.engine) != kOverdamped.end()) add("viscous_number");
        if (std::find(kInertial.begin(), kInertial.end(), s.engine) != kInertial.end()) add("inertial_number");
      }
    } else if (std::find(observable_names().begin(), observable_names().end(), o) !=
               observable_names().end()) {
      add(o);
    } else {
      std::vector<std::string> all = observable_names();
      for (const auto& [group, members] : observable_groups()) all.push_back(group);
      std::string near;
      for (const auto& c : all) {
        if (edit_distance(o, c) <= 2) near = " (did you mean '" + c + "'?)";
      }
      r.problem("measure", "observables", "names '" + o + "', not an observable or group" + near);
    }
  }
  if (info && info->implemented) {
    for (const auto& o : expanded) {
      if (std::find(info->observables.begin(), info->observables.end(), o) == info->observables.end()) {
        r.problem("measure", "observables", "names '" + o + "', which engine '" + s.engine + "' does not provide");
      }
    }
  }
  s.observables = expanded;
  if (auto v = r.number("measure", "snapshot_every"); v && r.in_range("measure", "snapshot_every", *v, 0, INFINITY, false, true)) s.snapshot_every = *v;
  s.decorrelation_fraction = std::exp(-1.0);
  if (auto v = r.number("measure", "decorrelation_fraction"); v && r.in_range("measure", "decorrelation_fraction", *v, 0, 1, true, true)) s.decorrelation_fraction = *v;
  s.correlation_max_strain = std::min(0.5, std::max(s.every, (s.strain - s.transient) / 4));
  if (auto v = r.number("measure", "correlation_max_strain"); v && r.in_range("measure", "correlation_max_strain", *v, s.every, std::max(s.every, s.strain - s.transient), false, false)) s.correlation_max_strain = *v;
  if (auto v = r.number("measure", "correlation_bin"); v && r.in_range("measure", "correlation_bin", *v, 0, 10, true, false)) s.correlation_bin = *v;
  if (auto v = r.number("measure", "correlation_strip"); v && r.in_range("measure", "correlation_strip", *v, 0, 10, true, false)) s.correlation_strip = *v;
  if (auto v = r.integer("measure", "error_blocks")) {
    if (*v < 2 || *v > 1000) r.problem("measure", "error_blocks", "= " + std::to_string(*v) + " is out of range: accepted [2, 1000]");
    else s.error_blocks = std::size_t(*v);
  }

  // [numerics]
  if (const auto spec = kEngineNumerics.find(s.engine); spec != kEngineNumerics.end()) {
    for (const auto& [key, k] : spec->second) {
      s.numerics[key] = k.value;
      if (auto v = r.number("numerics", key); v && r.in_range("numerics", key, *v, k.lo, k.hi, false, false)) s.numerics[key] = *v;
    }
    if (r.has("numerics", "pressure_relaxation_strain") && s.control == Control::kVolume) {
      problems.push_back("[numerics] pressure_relaxation_strain applies only to control = \"pressure\"");
    }
    if (s.control == Control::kVolume) s.numerics.erase("pressure_relaxation_strain");
  }
  if (s.engine == "overdamped-hard") {
    // The string choices: `key` must be one of `accepted` (each with its meaning).
    auto choice = [&](const char* key, const std::vector<std::pair<std::string, std::string>>& accepted,
                      std::string& out) {
      const auto v = r.string("numerics", key);
      if (!v) return;
      std::string list;
      for (const auto& [name, meaning] : accepted) {
        if (*v == name) {
          out = *v;
          return;
        }
        list += (list.empty() ? "" : ", ") + ("\"" + name + "\"") + (meaning.empty() ? "" : " (" + meaning + ")");
      }
      r.problem("numerics", key, "= '" + *v + "' is unknown: accepted " + list);
    };
    choice("solver", {{"cholmod", ""}, {"dense", ""}}, s.solver);
    choice("factor",
           {{"auto", "reuse where a factorization costs over 80 flops per factor entry, i.e. 3D; else fresh"},
            {"reuse", "CG on the previous factor between events"},
            {"fresh", "refactor every solve"}},
           s.factor_policy);
    if (s.solver == "dense" && s.particles > 2000) {
      problems.push_back("[numerics] solver = \"dense\" is the reference for small systems: particles = " +
                         std::to_string(s.particles) + " exceeds its 2000 (use \"cholmod\")");
    }
  }
  s.checkpoint_every = std::max(s.every, s.strain / 20);
  if (auto v = r.number("numerics", "checkpoint_every"); v && r.in_range("numerics", "checkpoint_every", *v, s.every, INFINITY, false, true)) s.checkpoint_every = *v;

  // Combinations that cannot be run honestly.
  if (s.engine == "overdamped-soft" && s.control == Control::kVolume && s.packing_fraction > 0) {
    const double phi_j = s.dimension == 2 ? kPhiJ2D : kPhiJ3D;
    if (s.packing_fraction >= phi_j) {
      problems.push_back("[drive] packing_fraction = " + fmt(s.packing_fraction) +
                         " is at or above phi_J ~ " + fmt(phi_j) + " (" + std::to_string(s.dimension) +
                         "D, 50:50 bidisperse 1:1.4): at constant volume soft particles there shear as "
                         "an elastic solid, not in the hard-particle flow regime; use control = "
                         "\"pressure\" or a packing fraction below phi_J");
    }
  }
  if (s.particles > 0 && s.packing_fraction > 0 &&
      (s.engine == "overdamped-soft" || s.engine == "overdamped-hard")) {
    // The box must hold twice the neighbour range (largest diameter + skin) along every axis,
    // with room for the sheared images (factor √(1 + 1/4) at the largest tilt of a square box).
    // The mean particle volume is the 50:50 one: an estimate for the other dispersities.
    const double mean_volume = s.dimension == 2
        ? std::numbers::pi / 4 * 0.5 * (1 + s.size_ratio * s.size_ratio)
        : std::numbers::pi / 6 * 0.5 * (1 + std::pow(s.size_ratio, 3));
    const double length = std::pow(double(s.particles) * mean_volume / s.packing_fraction, 1.0 / s.dimension);
    const double needed = 2.0 * (s.size_ratio + s.numerics["skin"]) * std::sqrt(1.25);
    if (length < needed) {
      problems.push_back("[system] particles = " + std::to_string(s.particles) + " gives a box of length " +
                         fmt(length) + " d_s, below the " + fmt(needed) +
                         " that the neighbour range needs under shear; use more particles");
    }
  }
  if (!problems.empty()) throw SceneError(file.string(), problems);
  return s;
}

Scene load_scene(const std::filesystem::path& file) {
  std::ifstream in(file);
  if (!in) throw SceneError(file.string(), {"cannot be read"});
  std::stringstream ss;
  ss << in.rdbuf();
  return parse_scene(ss.str(), file);
}

nlohmann::json Scene::to_json() const {
  using nlohmann::json;
  const char* disp = initial != "random"                        ? "file"
                     : dispersity == Dispersity::kMonodisperse ? "monodisperse"
                     : dispersity == Dispersity::kBidisperse ? "bidisperse"
                                                             : "polydisperse";
  json drive{{"control", control == Control::kPressure ? "pressure" : "volume"},
             {"packing_fraction", packing_fraction},
             {"strain", strain},
             {"transient", transient}};
  if (pressure) drive["pressure"] = *pressure;
  if (shear_rate) drive["shear_rate"] = *shear_rate;
  if (viscous_number) drive["viscous_number"] = *viscous_number;
  if (inertial_number) drive["inertial_number"] = *inertial_number;
  json model{{"engine", engine}};
  if (engine == "overdamped-soft") {
    model["drag"] = drag;
    model["stiffness"] = stiffness;
  }
  if (engine == "overdamped-hard") model["drag"] = drag;
  json num = numerics;
  num["checkpoint_every"] = checkpoint_every;
  if (engine == "overdamped-hard") {
    num["solver"] = solver;
    num["factor"] = factor_policy;
  }
  return {{"name", name},
          {"system",
           {{"dimension", dimension},
            {"particles", particles},
            {"dispersity", disp},
            {"size_ratio", size_ratio},
            {"seed", seed},
            {"initial", initial}}},
          {"model", model},
          {"drive", drive},
          {"measure",
           {{"every", every},
            {"observables", observables},
            {"snapshot_every", snapshot_every},
            {"decorrelation_fraction", decorrelation_fraction},
            {"correlation_max_strain", correlation_max_strain},
            {"correlation_bin", correlation_bin},
            {"correlation_strip", correlation_strip},
            {"error_blocks", error_blocks}}},
          {"numerics", num}};
}

}  // namespace jamscale::sim
