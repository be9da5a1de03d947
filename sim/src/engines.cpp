#include "jamscale/sim/engines.hpp"

#include "jamscale/sim/registry.hpp"

namespace jamscale::sim {

template <int D>
std::unique_ptr<Engine<D>> make_engine(const Scene& scene) {
  const EngineDescriptor* e = engine_registry().find(scene.engine);
  if (!e) {
    throw EngineError(EngineError::Kind::kInvalid, "engine '" + scene.engine + "' is not registered");
  }
  if (e->kind == EngineKind::kPacking) {
    throw EngineError(EngineError::Kind::kInvalid,
                      "engine '" + scene.engine +
                          "' is a packing engine: it makes packings (run_scene), it does not advance in strain");
  }
  const EngineFactory<D>& make = [&]() -> const EngineFactory<D>& {
    if constexpr (D == 2) return e->make2;
    else return e->make3;
  }();
  if (!make) {
    throw EngineError(EngineError::Kind::kInvalid,
                      "engine '" + scene.engine + "' does not run in " + std::to_string(D) + "D");
  }
  return make(scene);
}

template std::unique_ptr<Engine<2>> make_engine<2>(const Scene&);
template std::unique_ptr<Engine<3>> make_engine<3>(const Scene&);

}  // namespace jamscale::sim
