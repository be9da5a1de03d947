#pragma once
/// \file lammps_input.hpp
/// The LAMMPS input of an inertial-soft state: one writer for `jamscale-sim bench --lammps-input`
/// (scripts/bench-lammps, the speed comparison) and `jamscale-sim export --to lammps` (the
/// round trip that `jamscale-analyze lammps` reads back). docs/engines/inertial-soft.md § Beyond
/// one machine: LAMMPS.

#include <string>
#include <vector>

#include "jamscale/sim/engine.hpp"

namespace jamscale::simapp {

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
  /// > 0: the input also dumps every this many steps, for `jamscale-analyze lammps` (the atoms
  /// with the box and its tilt, the contacts with their forces, the global stress: lammps_dumps).
  long dump_every = 0;
  /// true: pair_style granular (hooke, damping velocity) with one dashpot per pair of atom types,
  /// η_ab = 2 ζ √(k m_ab): every pair has jamscale's e (needs at most 8 distinct diameters).
  /// false: gran/hooke with one γ_n (LammpsDamping), as the bench has always written it.
  bool per_pair_damping = false;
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

/// The files the input's dumps write (LammpsModel::dump_every > 0), in the directory LAMMPS runs
/// in.
struct LammpsDumpFiles {
  static constexpr const char* atoms =
      "atoms.dump";  ///< dump custom: id type diameter mass x y z vx vy vz
  static constexpr const char* contacts = "contacts.dump";  ///< dump local: i j distance force
  static constexpr const char* stress = "stress.txt";  ///< fix print: step pressure shear_stress
};

}  // namespace jamscale::simapp
