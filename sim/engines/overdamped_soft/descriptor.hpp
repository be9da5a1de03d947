#pragma once
/// \file descriptor.hpp
/// overdamped-soft's entry in the engine registry: its scene keys, observables, components and
/// factory (registry.hpp), and the engine parameters a validated scene gives.

#include "engines/overdamped_soft/overdamped_soft.hpp"
#include "jamscale/sim/registry.hpp"
#include "jamscale/sim/scene.hpp"

namespace jamscale::sim {

EngineDescriptor overdamped_soft_descriptor();

/// The parameters of a validated overdamped-soft scene (ε̇ from the viscous number needs ⟨d⟩).
OverdampedSoftParams overdamped_soft_params(const Scene& scene, double mean_diameter);

}  // namespace jamscale::sim
