#pragma once
/// \file contact_law.hpp
/// Contact laws, written once and shared by the engines that need them (STYLE.md): small
/// evaluators of the force on a pair given its geometry, separate from any equation of motion.

namespace jamscale::sim {

/// Harmonic repulsion between overlapping particles: f = k δ for overlap δ = d_ij − r_ij > 0,
/// energy k δ²/2, f > 0 repulsive. The same law as the DEM (PHYSICS.md §2), so `stiffness` means
/// one thing everywhere.
struct HarmonicRepulsion {
  double stiffness;
  double force(double overlap) const { return stiffness * overlap; }
  double energy(double overlap) const { return 0.5 * stiffness * overlap * overlap; }
};

}  // namespace jamscale::sim
