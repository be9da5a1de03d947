#pragma once
/// \file lammps_dump.hpp
/// Reads back the dumps of a LAMMPS run that `jamscale-sim export --to lammps` wrote the input
/// of (lammps_input.hpp, LammpsDumpFiles): atoms.dump (dump custom with the triclinic box),
/// contacts.dump (dump local: the touching pairs with their normal force), stress.txt (LAMMPS's
/// global stress) and jamscale-export.json (how the run was sampled). Each frame becomes a
/// sim::Snapshot and goes through sim::instantaneous_observables, the code our runner's
/// per-sample observables come from (coordination with rattlers removed, the lever, φ, the
/// stress): nothing here recomputes an observable of its own.
///
/// This header uses standard types only, so that jamscale-analyze (which includes no header of
/// the simulation stack) can call it; the implementation links jamscale_sim_core.

#include <cstddef>
#include <filesystem>
#include <map>
#include <stdexcept>
#include <string>
#include <vector>

namespace jamscale::simapp {

/// A dump that cannot be read: the message names the file, the line and what was expected.
class LammpsDumpError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

/// How a series is taken over the run, from sim's observable registry (the runner's RunEstimator):
/// "mean" ⟨x⟩, "rms" √⟨x²⟩, "ratio-of-means" (⟨x^power w⟩/⟨w⟩)^{1/power} with w = `weight`;
/// `held_by_drive`: at w = 0 the numerator is set by the drive (the runner's kHeldByDrive).
struct LammpsEstimator {
  std::string kind = "mean";
  std::string weight;
  int power = 1;
  bool held_by_drive = false;
};

/// A run-level observable (the runner's accumulators): its value over every averaged frame and one
/// value per error block (NaN where a block has none).
struct LammpsRunLevel {
  double value = 0.0;
  std::vector<double> per_block;
};

/// The per-sample series of one LAMMPS run, in the order of its dumps.
struct LammpsRunSeries {
  int dimension = 0;
  std::size_t particles = 0;
  double shear_rate = 0.0, every = 0.0, transient = 0.0;
  std::size_t error_blocks = 0;
  std::vector<long> steps;
  std::vector<double> strain;
  /// Observable name (INTERFACE.md) → one value per frame. pressure and shear_stress are
  /// LAMMPS's global stress (stress.txt); the rest come from the dumps.
  std::map<std::string, std::vector<double>> series;
  /// The estimator of each series (every key of `series`).
  std::map<std::string, LammpsEstimator> estimators;
  /// "velocity_decorrelation_strain": ε_v, where C(Δγ) of the contacts' relative non-affine
  /// velocities (sim::VelocityCorrelation, as the runner's) first falls below the export's
  /// decorrelation_fraction, over the averaged frames, lags up to correlation_max_strain.
  std::map<std::string, LammpsRunLevel> run_level;
  /// Largest |p_dumps − p_LAMMPS| / p_LAMMPS over the frames: the pressure from the dumped
  /// contacts and velocities against LAMMPS's own (a check that the dumps hold every contact).
  double stress_mismatch = 0.0;
  /// The frames the runner would average: those after the transient (samples k·every with
  /// k ≥ first_averaged, k counted from 1 as in the runner; frame 0 is the initial state).
  std::size_t first_averaged = 1;
};

/// Reads `dir` (the export directory LAMMPS ran in). Throws LammpsDumpError.
LammpsRunSeries read_lammps_run(const std::filesystem::path& dir);

}  // namespace jamscale::simapp
