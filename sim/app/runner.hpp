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

#include <chrono>
#include <filesystem>
#include <memory>
#include <string>
#include <string_view>

#include "jamscale/sim/scene.hpp"

namespace jamscale::simapp {

/// Exit codes of `jamscale-sim run`.
inline constexpr int kExitCompleted = 0;
inline constexpr int kExitBadInput = 2;
/// An output that cannot be written (a full disk, a read-only folder, another run holding the
/// folder's lock): the same code as bad input, with a message naming the path, the call that
/// failed and the system's reason. The last checkpoint is left intact.
inline constexpr int kExitCannotWrite = kExitBadInput;
inline constexpr int kExitEngineFailure = 3;
inline constexpr int kExitInterrupted = 130;

struct RunOptions {
  bool resume = false;
  bool quiet = false;
  /// --resume a checkpoint that another build wrote (or one that records no build).
  bool allow_other_build = false;
};

/// Bad usage found by the runner (output directory conflicts, checkpoint mismatch): exit 2.
class RunError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

/// Runs the scene; returns the exit code. Throws RunError for bad usage before any output.
int run_scene(const sim::Scene& scene, const std::filesystem::path& out, const RunOptions& options);

/// Reads checkpoint bytes as `--resume` would, into a runner of `scene` that writes nothing: the
/// runner is set up once (its initial state made) and each load() reads one checkpoint's bytes
/// into it. A load that was refused may leave the runner's state half read: the next load reads
/// every field anew. For the checkpoint fuzz targets and the checkpoint mutation test, where
/// setting up per input would dominate.
class CheckpointLoader {
 public:
  explicit CheckpointLoader(const sim::Scene& scene, const RunOptions& options = {});
  ~CheckpointLoader();
  CheckpointLoader(const CheckpointLoader&) = delete;
  CheckpointLoader& operator=(const CheckpointLoader&) = delete;
  /// Throws RunError with the reason when the bytes are refused.
  void load(const std::string& bytes);
  /// Advances the state the last load() accepted by `fraction` of the scene's sample interval
  /// (`every`) on the run's clock, as the run would go on after --resume: what a load accepted
  /// must be a state the engine can step from (an index in range, arrays of one size), or one it
  /// refuses loudly (sim::EngineError). Not after a refused load (its state is half read).
  void advance(double fraction);

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace jamscale::simapp
