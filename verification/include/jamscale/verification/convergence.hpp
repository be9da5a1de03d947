#pragma once
/// \file convergence.hpp
/// Hard-limit convergence as a reported result (claims.toml [[convergence]]): at a shared state
/// point, the soft engine's observables at decreasing p/k against the hard engine's, with each
/// run's time — the soft engine's error (statistical ⊕ its distance from the hard value) against
/// its run time, next to what the hard engine reached in its own time.
#include <filesystem>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "jamscale/verification/report.hpp"

namespace jamscale::verification {

struct ConvergenceRun {
  std::string campaign, point;
  double p_over_k = 0.0;  ///< 0 for the hard reference
};

struct ConvergenceSpec {
  std::string id, description;
  Tier tier = Tier::kQuick;
  std::vector<std::string> observables;
  ConvergenceRun reference;            ///< the hard engine
  std::vector<ConvergenceRun> approach;  ///< the soft engine, p/k decreasing
};

/// Reads the [[convergence]] tables (validated: unknown keys, missing keys, all reported together).
std::vector<ConvergenceSpec> load_convergence(const std::filesystem::path& file);

/// Runs (or reuses) the campaigns and builds the table: one row per run and observable with the
/// mean, its 1σ block error, the deviation from the hard value in units of the combined error,
/// the total error √(σ² + Δ²) and the run time.
nlohmann::json evaluate_convergence(const ConvergenceSpec& spec, const VerifyContext& ctx);

/// The markdown section of the report for the evaluated tables.
std::string convergence_markdown(const nlohmann::json& tables);

}  // namespace jamscale::verification
