#pragma once
/// \file engines.hpp
/// The engine table: builds the engine a scene names, with the initial state the scene asks for.
/// Adding an engine: implement Engine<D>, add a branch to make_engine(), mark it implemented and
/// list its observables in engine_table() (scene.cpp).

#include <memory>

#include "jamscale/sim/engine.hpp"
#include "jamscale/sim/scene.hpp"

namespace jamscale::sim {

template <int D>
std::unique_ptr<Engine<D>> make_engine(const Scene& scene);

}  // namespace jamscale::sim
