#pragma once
/// \file descriptor.hpp
/// quasistatic's entry in the engine registry: its scene keys, its packing factory
/// (registry.hpp, EngineKind::kPacking), and the engine parameters a validated scene gives.

#include "engines/quasistatic/quasistatic.hpp"
#include "jamscale/sim/registry.hpp"
#include "jamscale/sim/scene.hpp"

namespace jamscale::sim {

EngineDescriptor quasistatic_descriptor();

/// The parameters of a validated quasistatic scene.
QuasistaticParams quasistatic_params(const Scene& scene);

/// The smallest p/k a scene may ask for: below it double precision cannot meet the force
/// criterion (docs/engines/quasistatic.md § Limits).
inline constexpr double kSmallestPressureOverStiffness = 1e-12;

}  // namespace jamscale::sim
