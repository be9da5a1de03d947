#pragma once
/// \file toy_engine.hpp
/// A toy engine for the registry tests: non-interacting particles carried by the affine flow,
/// each drifting by a constant non-affine velocity `[model] drift` along y (so positions change
/// and a resumed run can be compared with an uninterrupted one). It is registered by the tests
/// through EngineRegistry::add() alone: no file outside this folder names it.

#include "jamscale/sim/registry.hpp"

namespace jamscale::sim::testing {

EngineDescriptor toy_engine_descriptor();

}  // namespace jamscale::sim::testing
