#include "jamscale/verification/packing_forces.hpp"

#include <algorithm>
#include <cmath>
#include <fstream>
#include <sstream>

#include "jamscale/analysis/error.hpp"
#include "jamscale/analysis/force_distribution.hpp"
#include "jamscale/verification/claims.hpp"

namespace jamscale::verification {

namespace an = jamscale::analysis;
using nlohmann::json;

namespace {

char class_code(const std::string& word, bool allow_none) {
  if (word == "extended") return 'e';
  if (word == "localized") return 'l';
  if (allow_none && word == "-") return '-';
  return '?';
}

std::vector<std::string> split_tabs(const std::string& line) {
  std::vector<std::string> out;
  std::stringstream s(line);
  std::string f;
  while (std::getline(s, f, '\t')) out.push_back(f);
  return out;
}

// One observable from the per-packing forces of one class.
json exponent_observable(const std::vector<std::vector<double>>& forces, const std::string& what) {
  std::size_t contacts = 0;
  for (const auto& f : forces) contacts += f.size();
  json o{{"samples", forces.size()},
         {"contacts", contacts},
         {"estimator", "small-force exponent of the cumulative of f/<f> of the " + what +
                           " contacts pooled over the packings (analysis/force_distribution.hpp); "
                           "error: bootstrap over packings and the window's systematic in quadrature"}};
  try {
    const an::SmallForceExponent r = an::small_force_exponent(forces);
    o["window"] = {r.x_lo, r.x_hi};
    o["in_window"] = r.in_window;
    o["sigma_bootstrap"] = r.sigma_bootstrap;
    o["sigma_window"] = r.sigma_window;
    o["theta_fitted"] = r.theta;
    o["theta_lower_half"] = r.theta_lower_half;
    o["theta_upper_half"] = r.theta_upper_half;
    json local = json::array();
    for (const auto& l : r.local) local.push_back({{"x", l.x}, {"theta", l.theta}, {"sigma", l.sigma}, {"below", l.below}});
    o["local_slope"] = local;
    if (r.verdict == an::SmallForceVerdict::kNoPowerLaw) {
      o["mean"] = nullptr;
      o["error"] = nullptr;
      o["error_converged"] = false;
      o["reason"] = "the small-force cumulative of the " + what + " contacts is not a power law: " + r.reason;
    } else {
      o["mean"] = r.theta;
      o["error"] = r.sigma;
      // The bootstrap's σ is itself uncertain by ~1/√(2(M−1)) over M packings: fewer than 8
      // leave it a guess (the same rule as the ensemble means, network_summary.hpp).
      o["error_converged"] = forces.size() >= 8 && r.failed * 10 <= r.resamples;
      if (r.failed > 0) o["bootstrap_failed"] = r.failed;
    }
  } catch (const an::AnalysisError& e) {
    o["mean"] = nullptr;
    o["error"] = nullptr;
    o["error_converged"] = false;
    o["reason"] = "no small-force fit of the " + what + " contacts: " + std::string(e.what());
  }
  return o;
}

}  // namespace

PackingForces read_packing_forces(const std::filesystem::path& file) {
  std::ifstream in(file);
  if (!in) throw VerificationError(file.string() + ": cannot be read");
  PackingForces p;
  std::string line;
  std::vector<std::string> header;
  std::size_t fo = 0, bu = 0, re = 0, n = 0;
  while (std::getline(in, line)) {
    ++n;
    if (line.empty() || line[0] == '#') continue;
    const auto f = split_tabs(line);
    if (header.empty()) {
      header = f;
      auto col = [&](const char* name) {
        const auto it = std::find(header.begin(), header.end(), name);
        if (it == header.end()) {
          throw VerificationError(file.string() + ": line " + std::to_string(n) + ": no column '" + name + "'");
        }
        return std::size_t(it - header.begin());
      };
      fo = col("force_over_mean");
      bu = col("buckler");
      re = col("response");
      continue;
    }
    if (f.size() != header.size()) {
      throw VerificationError(file.string() + ": line " + std::to_string(n) + " has " + std::to_string(f.size()) +
                              " fields, the header " + std::to_string(header.size()));
    }
    double x = 0;
    try {
      x = std::stod(f[fo]);
    } catch (const std::exception&) {
      throw VerificationError(file.string() + ": line " + std::to_string(n) + ": force_over_mean '" + f[fo] +
                              "' is no number");
    }
    const char b = class_code(f[bu], false), r = class_code(f[re], true);
    if (b == '?' || r == '?') {
      throw VerificationError(file.string() + ": line " + std::to_string(n) +
                              ": a class is neither extended nor localized ('" + f[bu] + "', '" + f[re] + "')");
    }
    p.force_over_mean.push_back(x);
    p.buckler.push_back(b);
    p.response.push_back(r);
  }
  if (header.empty()) throw VerificationError(file.string() + ": no header line");
  return p;
}

namespace {

// The per-packing forces of one class by one rule (packings where the rule did not apply left out).
std::vector<std::vector<double>> class_forces(const std::vector<PackingForces>& packings, bool buckler, char cls) {
  std::vector<std::vector<double>> forces;
  for (const auto& p : packings) {
    const std::vector<char>& c = buckler ? p.buckler : p.response;
    if (!buckler && std::find(c.begin(), c.end(), '-') != c.end()) continue;  // rule did not apply
    std::vector<double> f;
    for (std::size_t k = 0; k < c.size(); ++k) {
      if (c[k] == cls) f.push_back(p.force_over_mean[k]);
    }
    forces.push_back(std::move(f));
  }
  return forces;
}

}  // namespace

json cumulative_curves(const std::vector<PackingForces>& packings, const std::string& rule, std::size_t points) {
  if (rule != "buckler" && rule != "response") throw VerificationError("cumulative_curves: unknown rule '" + rule + "'");
  json out = json::object();
  for (const char cls : {'e', 'l'}) {
    std::vector<double> x;
    for (const auto& f : class_forces(packings, rule == "buckler", cls)) x.insert(x.end(), f.begin(), f.end());
    std::sort(x.begin(), x.end());
    json curve = json::array();
    const double n = double(x.size());
    std::size_t last = 0;
    for (std::size_t q = 0; q < points && !x.empty(); ++q) {
      // rank 1 … n, evenly spaced in log rank
      const double t = points > 1 ? double(q) / double(points - 1) : 1.0;
      const auto rank = std::size_t(std::llround(std::exp(t * std::log(n))));
      if (rank <= last || rank > x.size()) continue;
      last = rank;
      if (x[rank - 1] > 0.0) curve.push_back({x[rank - 1], (double(rank) - 0.5) / n});
    }
    out[cls == 'e' ? "extended" : "localized"] = curve;
  }
  return out;
}

json force_exponent_observables(const std::vector<PackingForces>& packings) {
  json out = json::object();
  for (const char* rule : {"buckler", "response"}) {
    const bool buckler = std::string(rule) == "buckler";
    for (const char cls : {'e', 'l'}) {
      const auto forces = class_forces(packings, buckler, cls);
      const std::string name = std::string(cls == 'e' ? "theta_e_" : "theta_ell_") + rule;
      out[name] = exponent_observable(forces, std::string(cls == 'e' ? "extended" : "localized") +
                                                  " (" + rule + " rule)");
    }
  }
  return out;
}

std::vector<PackingForces> read_ensemble_forces(const std::filesystem::path& point_dir) {
  std::vector<std::filesystem::path> files;
  const auto root = point_dir / "packings";
  if (!std::filesystem::is_directory(root)) return {};
  for (const auto& e : std::filesystem::directory_iterator(root)) {
    if (e.is_directory() && std::filesystem::exists(e.path() / "forces.tsv")) files.push_back(e.path() / "forces.tsv");
  }
  std::sort(files.begin(), files.end());
  std::vector<PackingForces> out;
  for (const auto& f : files) out.push_back(read_packing_forces(f));
  return out;
}

}  // namespace jamscale::verification
