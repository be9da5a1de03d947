#pragma once
/// \file runner.hpp
/// Runs one validated scene into an output directory (INTERFACE.md § Scene files): summary.json,
/// timeseries.tsv, snapshots/NNNNNN.xyz, checkpoint, and the correlation tables. Survives
/// interruption: SIGINT/SIGTERM write a checkpoint and an "interrupted" summary; a killed run
/// continues from its last periodic checkpoint. `--resume` continues bit-identically.
///
/// A packing engine's scene (registry.hpp, EngineKind::kPacking) is not advanced in strain:
/// its [system] packings packings are made one after the other from the seeds seed … seed + M − 1,
/// each into packings/<k>/ (its files, then its summary.json), then packings.tsv and the
/// ensemble's summary.json (docs/engines/quasistatic.md § Outputs). `--resume` skips the
/// packings that have a summary.json; a packing that did not converge is recorded and the run
/// exits kExitEngineFailure after making the rest.

#include <filesystem>

#include "jamscale/sim/scene.hpp"

namespace jamscale::simapp {

/// Exit codes of `jamscale-sim run`.
inline constexpr int kExitCompleted = 0;
inline constexpr int kExitBadInput = 2;
inline constexpr int kExitEngineFailure = 3;
inline constexpr int kExitInterrupted = 130;

struct RunOptions {
  bool resume = false;
  bool quiet = false;
};

/// Bad usage found by the runner (output directory conflicts, checkpoint mismatch): exit 2.
class RunError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

/// Runs the scene; returns the exit code. Throws RunError for bad usage before any output.
int run_scene(const sim::Scene& scene, const std::filesystem::path& out, const RunOptions& options);

}  // namespace jamscale::simapp
