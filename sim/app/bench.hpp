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

/// The model of an inertial-soft scene as LAMMPS needs it.
struct LammpsModel {
  double stiffness = 0.0;    ///< k (gran/hooke Kn: force per distance)
  double restitution = 0.0;  ///< e of every pair in jamscale
  double dt = 0.0;           ///< the engine's step
  double shear_rate = 0.0;   ///< ε̇ (fix deform xy erate)
  double skin = 0.0;         ///< Verlet skin (LAMMPS `neighbor`)
  long steps = 0;            ///< steps to run
  long thermo_every = 0;     ///< steps between stress samples
  std::string source;        ///< a comment: what wrote it
};

/// gran/hooke's damping is F_damp = −m_ij γ_n v_n with one γ_n for all pairs (damping per unit
/// reduced mass, 1/time), so its damping ratio β_ij = (γ_n/2) √(m_ij/k) grows with the pair's
/// reduced mass: one γ_n gives jamscale's e (η_ij = 2 ζ √(k m_ij), the same ζ for every pair) to
/// one reduced mass only. γ_n = 2 ζ √(k/m*) with m* that of the smallest and the largest particle
/// (the small–large pair of a bidisperse system); the other pairs' e are listed.
struct LammpsDamping {
  double gamma_n = 0.0;
  double matched_reduced_mass = 0.0;  ///< m*
  struct PairE {
    double diameter_i, diameter_j, reduced_mass, restitution;  ///< e in LAMMPS
  };
  std::vector<PairE> pairs;  ///< each pair of distinct diameters (at most 8 species)
};

struct LammpsInput {
  std::string input;  ///< in.lammps (reads data.lammps)
  std::string data;   ///< data.lammps
  LammpsDamping damping;
};

/// The LAMMPS input of `state` (positions, velocities, masses and diameters filled; drag 0).
/// Throws std::invalid_argument when the system has a drag (gran/hooke has none).
template <int D>
LammpsInput lammps_input(const sim::Snapshot<D>& state, const LammpsModel& model);

}  // namespace jamscale::simapp
