#pragma once
/// \file descriptor.hpp
/// overdamped-hard's entry in the engine registry: its scene keys, observables, components and
/// factory (registry.hpp), and the engine parameters a validated scene gives.

#include "engines/overdamped_hard/overdamped_hard.hpp"
#include "jamscale/sim/registry.hpp"
#include "jamscale/sim/scene.hpp"

namespace jamscale::sim {

EngineDescriptor overdamped_hard_descriptor();

/// The parameters of a validated overdamped-hard scene (ε̇ from the viscous number needs ⟨d⟩).
OverdampedHardParams overdamped_hard_params(const Scene& scene, double mean_diameter);

}  // namespace jamscale::sim
