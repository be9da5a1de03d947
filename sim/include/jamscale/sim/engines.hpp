#pragma once
/// \file engines.hpp
/// Builds the engine a validated scene names, by its descriptor in the engine registry
/// (registry.hpp), with the initial state the scene asks for.

#include <memory>

#include "jamscale/sim/engine.hpp"
#include "jamscale/sim/scene.hpp"

namespace jamscale::sim {

template <int D>
std::unique_ptr<Engine<D>> make_engine(const Scene& scene);

}  // namespace jamscale::sim
