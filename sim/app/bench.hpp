#pragma once
/// \file bench.hpp
/// `jamscale-sim bench`: throughput of an engine near jamming (a benchmark, not a test): steps,
/// particle-steps and strain per second of wall time and seconds per unit strain after a warm-up,
/// every engine counter that grew (pair evaluations, factorizations, contact events, ...) per unit
/// strain, and the mean pressure and shear stress over the timed strain.
///
/// Two drives: constant pressure at a viscous number (the overdamped engines, p/k = 1e-3 for soft
/// ones), or constant volume at a packing fraction and shear rate (--packing-fraction,
/// --shear-rate; the default of an engine that refuses pressure control, inertial-soft). A scene
/// file (--scene) sets the whole system and drive instead.
///
/// For inertial-soft the bench can write the same system as a LAMMPS input (--lammps-input DIR):
/// the state at the start of the timed run (positions, total velocities, diameters, masses, the
/// sheared cell) as a data file, and an input with pair gran/hooke (no tangential force),
/// fix nve/sphere, fix deform xy erate remap v, the same k, dt, shear rate and skin, the damping
/// mapped as lammps_input() says, and as many steps as the jamscale run took, printing the same
/// pressure and shear stress at the same strain interval (scripts/bench-lammps runs both).

#include <string>
#include <vector>

#include "jamscale/sim/engine.hpp"
#include "lammps_input.hpp"

namespace jamscale::simapp {

struct BenchOptions {
  int dimension = 0;   ///< 0: both 2D N = 1024 and 3D N = 1000
  int particles = 0;   ///< 0: 1024 (2D) / 1000 (3D)
  double seconds = 10; ///< timed wall time per case
  std::string engine;  ///< a registered engine; empty: the registry's first
  double viscous_number = 1e-2;
  std::string factor = "auto";  ///< [numerics] factor, for engines that have the key
  double warmup = 0.0;  ///< strain before timing; 0: 0.1 under pressure, 0.05 at constant volume
  // Constant volume (either > 0 selects it; it is also the drive of an engine that refuses
  // pressure control).
  double packing_fraction = 0.0;  ///< φ; 0: 0.80 (2D) / 0.58 (3D)
  double shear_rate = 0.0;        ///< ε̇; 0: 1e-2
  std::string scene;         ///< a scene file: its engine, system and drive (not its strain)
  double strain = 0.0;       ///< > 0: time this strain instead of `seconds`
  double sample = 1e-3;      ///< strain between stress samples
  std::string lammps_input;  ///< a directory: write in.lammps and data.lammps there (inertial-soft)
};

/// Prints one table row per case; returns the exit code.
int run_bench(const BenchOptions& options);

}  // namespace jamscale::simapp
