#pragma once
/// \file point_curves.hpp
/// The curves of a state point that a claim's figures draw (paper Fig. 6b–d), read from the run
/// folder when the claim is evaluated, so that the report carries them and its figures can be
/// redrawn from verification.json alone (`jamscale-verify --figures-only`).
///
/// A curve is a JSON object {"point": id, "columns": [names], "rows": [[numbers]], ...scalars}.

#include <filesystem>
#include <nlohmann/json.hpp>

namespace jamscale::verification {

/// The binned −d𝓛/dγ of a run's collision-free segments (lever_rate.tsv): columns lever, rate,
/// rate_error, count; only the bins the run fitted its exponent over (column `fitted`; a file
/// without that column: the bins with at least 20 rates). Null when the file is missing or no
/// bin was fitted.
nlohmann::json lever_rate_curve(const std::filesystem::path& run_dir, const std::string& point);

/// The relative-velocity autocorrelation C(Δγ) of a run (velocity_correlation.tsv, columns
/// lag_strain, C) with the run's rms lever and ε_v from `summary` (keys `lever`,
/// `velocity_decorrelation_strain`, `decorrelation_fraction`). Null when the file or the lever is
/// missing.
nlohmann::json velocity_correlation_curve(const std::filesystem::path& run_dir,
                                          const std::string& point, const nlohmann::json& summary);

}  // namespace jamscale::verification
