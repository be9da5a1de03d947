#pragma once
/// \file particles.hpp
/// Particle arrays and their generation. Length unit: the small diameter d_s = 1.

#include <cstdint>
#include <string>
#include <vector>

#include "jamscale/sim/box.hpp"
#include "jamscale/sim/vec.hpp"

namespace jamscale::sim {

enum class Dispersity { kMonodisperse, kBidisperse, kPolydisperse };

/// Struct of arrays. Invariant: all arrays have size() entries; diameters > 0.
template <int D>
struct Particles {
  VecArray<D> position;
  VecArray<D> velocity;  ///< total velocity (affine part included)
  std::vector<double> diameter;
  std::vector<double> mass;
  std::size_t size() const { return diameter.size(); }
  void resize(std::size_t n) {
    position.assign(n, Vec<D>::Zero());
    velocity.assign(n, Vec<D>::Zero());
    diameter.assign(n, 1.0);
    mass.assign(n, 1.0);
  }
};

/// Volume of a particle: π d²/4 (2D) or π d³/6 (3D).
template <int D>
double particle_volume(double diameter);

/// Diameters for `n` particles. Monodisperse: all 1. Bidisperse: exactly n/2 small (1) and the
/// rest large (`size_ratio`), assigned in a seeded random order. Polydisperse: uniform in
/// [1, size_ratio]. Deterministic in `seed` (stream kDiameters, keyed by particle index).
std::vector<double> make_diameters(std::size_t n, Dispersity dispersity, double size_ratio,
                                   std::uint64_t seed);

/// Mean diameter ⟨d⟩ (the D of J, I, 𝓛, ℓ_c).
double mean_diameter(const std::vector<double>& diameters);

/// A cubic (square) Lees–Edwards box holding particles of these diameters at packing fraction φ.
template <int D>
LeesEdwardsBox<D> box_for_packing_fraction(const std::vector<double>& diameters, double phi);

/// Packing fraction Σ v_i / Ω.
template <int D>
double packing_fraction(const std::vector<double>& diameters, const LeesEdwardsBox<D>& box);

/// Uniformly random positions in the box (overlaps allowed: for soft engines), zero velocities,
/// masses from `density` (ρ v_i). Deterministic in `seed` (stream kInitialPositions).
template <int D>
Particles<D> random_particles(const std::vector<double>& diameters, const LeesEdwardsBox<D>& box,
                              double density, std::uint64_t seed);

}  // namespace jamscale::sim
