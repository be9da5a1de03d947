// jamscale-analyze lammps DIR: the run estimates of a LAMMPS round trip (jamscale-sim export --to
// lammps, then LAMMPS in DIR), with the estimators of our runner's summary.json.
#include <cmath>
#include <cstdio>
#include <nlohmann/json.hpp>
#include <sstream>
#include <vector>

#include "commands.hpp"
#include "jamscale/analysis/blocking.hpp"
#include "jamscale/analysis/error.hpp"
#include "jamscale/analysis/estimators.hpp"
#include "lammps_dump.hpp"
#include "output.hpp"

namespace jamscale::analyze {

namespace {

struct Entry {
  double mean = std::nan(""), error = std::nan("");
  std::size_t samples = 0;
  bool converged = false;
};

// One series over the averaged frames, as summary.json takes it (LammpsEstimator). Instants where
// x is not finite are left out (the runner's finite samples); a ratio with a zero weight counts it
// as the runner's ratio estimate does when the numerator vanishes, and gives no estimate when the
// drive holds it (no such instant occurs in a dense flow; the entry then says null).
Entry estimate(const simapp::LammpsRunSeries& run, const std::string& name, std::size_t first) {
  const auto& e = run.estimators.at(name);
  const auto& all = run.series.at(name);
  Entry out;
  if (e.kind == "ratio-of-means") {
    const auto& w = run.series.at(e.weight);
    std::vector<double> a, b;
    for (std::size_t i = first; i < all.size(); ++i) {
      if (w[i] == 0) {
        if (e.held_by_drive) return out;
        a.push_back(0), b.push_back(0);
      } else if (std::isfinite(all[i]) && std::isfinite(w[i])) {
        a.push_back(w[i] * std::pow(all[i], e.power)), b.push_back(w[i]);
      }
    }
    if (a.size() < 2) return out;
    const auto r = analysis::ratio_of_means(a, b);
    const double root = std::pow(r.value, 1.0 / e.power);
    return {root, e.power == 1 ? r.error : r.error * root / (e.power * r.value), r.samples,
            r.converged};
  }
  std::vector<double> x;
  for (std::size_t i = first; i < all.size(); ++i) {
    if (std::isfinite(all[i])) x.push_back(all[i]);
  }
  if (x.size() < 2) return out;
  if (e.kind == "rms") {
    const auto r = analysis::rms_estimate(x);
    return {r.value, r.error, r.samples, r.converged};
  }
  const auto b = analysis::block_average(x);
  return {b.mean, b.error, b.samples, b.converged};
}

// A run-level value with the runner's error: the standard error of its finite per-block values
// (the error blocks of the time origins).
Entry over_blocks(const simapp::LammpsRunLevel& r) {
  std::vector<double> v;
  for (double x : r.per_block) {
    if (std::isfinite(x) && x >= 0) v.push_back(x);
  }
  if (v.size() < 2) return {r.value, std::nan(""), v.size(), false};
  double mean = 0, var = 0;
  for (double x : v) mean += x / double(v.size());
  for (double x : v) var += (x - mean) * (x - mean) / double(v.size() - 1);
  return {r.value, std::sqrt(var / double(v.size())), v.size(), true};
}

}  // namespace

std::string run_lammps(const LammpsOptions& o) {
  simapp::LammpsRunSeries run;
  try {
    run = simapp::read_lammps_run(o.dir);
  } catch (const simapp::LammpsDumpError& e) {
    throw UsageError(e.what());
  }
  // The runner's averaged samples: k·every with k ≥ first_averaged.
  std::size_t first = 0;
  while (first < run.strain.size() &&
         std::lround(run.strain[first] / run.every) < long(run.first_averaged)) {
    ++first;
  }
  if (run.strain.size() - first < 2) {
    throw UsageError(o.dir + ": " + std::to_string(run.strain.size() - first) +
                     " frames after the transient " + std::to_string(run.transient) +
                     " (at least 2 are needed)");
  }
  nlohmann::json obs = nlohmann::json::object();
  for (const auto& [name, values] : run.series) {
    const Entry e = estimate(run, name, first);
    obs[name] = {{"mean", number(e.mean)},
                 {"error", number(e.error)},
                 {"samples", e.samples},
                 {"error_converged", e.converged},
                 {"estimator", run.estimators.at(name).kind}};
  }
  for (const auto& [name, r] : run.run_level) {
    const Entry e = over_blocks(r);
    obs[name] = {{"mean", number(e.mean)},
                 {"error", number(e.error)},
                 {"samples", e.samples},
                 {"error_converged", e.converged},
                 {"estimator", "over-blocks"}};
  }
  if (o.format == cli::Format::kJson) {
    const nlohmann::json j = {{"command", "lammps"},
                              {"dir", o.dir},
                              {"dimension", run.dimension},
                              {"particles", run.particles},
                              {"frames", run.strain.size()},
                              {"averaged_samples", run.strain.size() - first},
                              {"transient", run.transient},
                              {"every", run.every},
                              {"stress_mismatch", number(run.stress_mismatch)},
                              {"observables", obs}};
    return j.dump(2) + "\n";
  }
  std::ostringstream out;
  char line[256];
  std::snprintf(line, sizeof line,
                "# LAMMPS run in %s: %dD, N = %zu, %zu frames, %zu after the transient %g "
                "(every %g); pressure from the dumps vs LAMMPS's: %.2g relative at most\n",
                o.dir.c_str(), run.dimension, run.particles, run.strain.size(),
                run.strain.size() - first, run.transient, run.every, run.stress_mismatch);
  out << line;
  std::snprintf(line, sizeof line, "%-30s %-16s %-12s %-8s %s\n", "observable", "value", "error",
                "samples", "estimator");
  out << line;
  for (const auto& [name, e] : obs.items()) {
    std::snprintf(line, sizeof line, "%-30s %-16.8g %-12.3g %-8zu %s%s\n", name.c_str(),
                  e["mean"].is_null() ? std::nan("") : e["mean"].get<double>(),
                  e["error"].is_null() ? std::nan("") : e["error"].get<double>(),
                  e["samples"].get<std::size_t>(), e["estimator"].get<std::string>().c_str(),
                  e["error_converged"].get<bool>() ? "" : " (error not converged)");
    out << line;
  }
  return out.str();
}

}  // namespace jamscale::analyze
