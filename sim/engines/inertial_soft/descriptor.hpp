#pragma once
/// \file descriptor.hpp
/// inertial-soft's entry in the engine registry: its scene keys, observables, components and
/// factory (registry.hpp), and the engine parameters a validated scene gives.

#include "engines/inertial_soft/inertial_soft.hpp"
#include "jamscale/sim/registry.hpp"
#include "jamscale/sim/scene.hpp"

namespace jamscale::sim {

EngineDescriptor inertial_soft_descriptor();

/// The parameters of a validated inertial-soft scene.
InertialSoftParams inertial_soft_params(const Scene& scene, double mean_diameter);

}  // namespace jamscale::sim
