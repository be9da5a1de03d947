#pragma once
/// \file remove_overlaps.hpp
/// Relaxation of a state for hard particles: FIRE (fire.hpp) on the overlaps of a packing.

#include "jamscale/sim/box.hpp"
#include "jamscale/sim/particles.hpp"

namespace jamscale::sim {

/// Removes the overlaps of a state for hard particles: FIRE minimization of the harmonic overlap
/// energy Σ δ²/2 (unit masses and stiffness, FIRE's standard parameters) until the largest
/// overlap is ≤ `tolerance` (units of d_s). Each pair is pushed as if its overlap were a tenth of
/// the tolerance larger, so that the minimization ends just beyond contact instead of creeping
/// towards it. Below jamming the energy minimum is zero and this converges; returns the largest
/// overlap reached, which exceeds `tolerance` only when `max_iterations` ran out (a jammed or
/// nearly jammed state: the caller reports it) or the state became non-finite (returned as is).
template <int D>
double remove_overlaps(Particles<D>& particles, const LeesEdwardsBox<D>& box, double tolerance,
                       int max_iterations = 200000);

}  // namespace jamscale::sim
