#pragma once
/// \file scene.hpp
/// A scene: one run, described in TOML (INTERFACE.md § Scene files). Validated fully before any
/// work: unknown keys (with a suggestion for a near miss or the section a key belongs to), wrong
/// types, out-of-range values, inconsistent combinations and keys that do not apply to the chosen
/// engine are all reported together. Defaults are filled in and echoed by to_json().

#include <filesystem>
#include <map>
#include <nlohmann/json.hpp>
#include <optional>
#include <stdexcept>
#include <string>
#include <vector>

#include "jamscale/sim/particles.hpp"

namespace jamscale::sim {

/// Every problem of a scene, each naming file, key, value and the accepted range.
class SceneError : public std::runtime_error {
 public:
  SceneError(const std::string& file, std::vector<std::string> problems);
  const std::vector<std::string>& problems() const { return problems_; }

 private:
  std::vector<std::string> problems_;
};

/// Engines by name: every name of INTERFACE.md, and whether this version implements it.
struct EngineInfo {
  std::string name;
  bool implemented;
  std::vector<std::string> observables;  ///< observables the engine provides
};
const std::vector<EngineInfo>& engine_table();

/// All observable names of INTERFACE.md and the groups a scene may name.
const std::vector<std::string>& observable_names();
const std::map<std::string, std::vector<std::string>>& observable_groups();

enum class Control { kPressure, kVolume };

struct Scene {
  std::filesystem::path file;
  std::string name;
  // [system]
  int dimension = 2;
  std::size_t particles = 0;
  Dispersity dispersity = Dispersity::kBidisperse;
  double size_ratio = 1.4;
  std::uint64_t seed = 1;
  std::string initial = "random";
  // [model]
  std::string engine;
  double drag = 1.0;
  double stiffness = 1.0;
  std::optional<double> restitution;
  double density = 1.0;
  // [drive]
  Control control = Control::kVolume;
  std::optional<double> pressure;
  double packing_fraction = 0.0;  ///< constant volume: the value; pressure: the initial value
  std::optional<double> shear_rate, viscous_number, inertial_number;
  double strain = 0.0;
  double transient = 0.0;
  // [measure]
  double every = 0.01;
  std::vector<std::string> observables;  ///< expanded names, always with max_overlap, packing_fraction
  double snapshot_every = 0.0;
  double decorrelation_fraction = 0.0;   ///< C(Δγ) threshold defining ε_v
  double correlation_max_strain = 0.0;   ///< largest lag of C(Δγ)
  double correlation_bin = 0.25;         ///< bin width of C_⊥(x)
  double correlation_strip = 0.5;        ///< strip half-width of C_⊥(x)
  std::size_t error_blocks = 8;          ///< blocks for the errors of ε_v and ℓ_c
  // [numerics]: engine-specific, defaults filled in
  std::map<std::string, double> numerics;
  std::string solver = "cholmod";  ///< overdamped-hard: [numerics] solver
  std::string factor_policy = "auto";  ///< overdamped-hard: [numerics] factor (auto | fresh | reuse)
  double checkpoint_every = 0.0;  ///< strain between checkpoints

  bool wants(const std::string& observable) const;
  /// ε̇ for the run: given, or from the viscous number (pressure control: ε̇ = 𝓙 p ⟨d⟩^{d−2}/ξ).
  double resolved_shear_rate(double mean_diameter) const;
  /// The validated scene with defaults, as echoed in summary.json.
  nlohmann::json to_json() const;
};

/// Reads and validates a scene file. Throws SceneError with every problem found.
Scene load_scene(const std::filesystem::path& file);
/// The same from TOML text (for tests); `file` names it in messages.
Scene parse_scene(const std::string& toml_text, const std::filesystem::path& file);

}  // namespace jamscale::sim
