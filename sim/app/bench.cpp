#include "bench.hpp"

#include <chrono>
#include <cstdio>
#include <stdexcept>

#include "jamscale/sim/engines.hpp"
#include "jamscale/sim/registry.hpp"
#include "jamscale/sim/scene.hpp"

namespace jamscale::simapp {

namespace {

// Strain before timing: the state is compressed from φ = 0.8 to its flowing density first.
constexpr double kDefaultWarmup = 0.1;
// Pressure of a soft contact law in units of its stiffness (k = 1): p/k = 1e-3, as in the
// verification, near the hard limit.
constexpr double kSoftPressureOverStiffness = 1e-3;

template <int D>
void bench_case(const BenchOptions& o, const sim::EngineDescriptor& e, int particles) {
  // Near φ_c at constant pressure, as in the verification. Engines without a stiffness have no
  // p/k: p = 1 sets the units.
  const bool soft = e.find_key("model", "stiffness") != nullptr;
  const bool has_factor = e.find_key("numerics", "factor") != nullptr;
  const std::string text = "[system]\ndimension = " + std::to_string(D) +
                           "\nparticles = " + std::to_string(particles) +
                           "\nseed = 1\n[model]\nengine = \"" + e.name + "\"\n[drive]\n"
                           "control = \"pressure\"\npressure = " +
                           (soft ? std::to_string(kSoftPressureOverStiffness) : "1.0") +
                           "\nviscous_number = " + std::to_string(o.viscous_number) + "\nstrain = 1e6\n" +
                           (has_factor ? "[numerics]\nfactor = \"" + o.factor + "\"\n" : "");
  const sim::Scene scene = sim::parse_scene(text, "bench");
  auto engine = sim::make_engine<D>(scene);
  engine->advance_to_strain(o.warmup > 0 ? o.warmup : kDefaultWarmup);
  const auto c0 = engine->counters();
  const double g0 = engine->strain();
  const auto start = std::chrono::steady_clock::now();
  double elapsed = 0;
  double target = g0;
  while (elapsed < o.seconds) {
    target += 1e-3;
    engine->advance_to_strain(target);
    elapsed = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  }
  const auto c1 = engine->counters();
  const double steps = c1.at("steps") - c0.at("steps");
  const double strain = engine->strain() - g0;
  std::printf("%-15s %-3s %-6d %-8.2g %-8.4g %-10.4g %-10.4g %-10.4g %-10.4g", e.name.c_str(),
              D == 2 ? "2D" : "3D", particles, o.viscous_number, elapsed, steps / elapsed,
              strain / elapsed, elapsed / strain, steps / strain);
  // Every other counter that grew, per unit strain.
  for (const auto& [key, v] : c1) {
    if (key == "steps" || !c0.count(key) || v == c0.at(key)) continue;
    std::printf(" %s/str=%.4g", key.c_str(), (v - c0.at(key)) / strain);
  }
  std::printf("\n");
}

}  // namespace

int run_bench(const BenchOptions& o) {
  const auto& registry = sim::engine_registry();
  const sim::EngineDescriptor* e = registry.find(o.engine.empty() ? registry.names().front() : o.engine);
  if (!e) throw std::invalid_argument("bench: no engine '" + o.engine + "'");
  std::printf("# jamscale-sim bench: %s at constant pressure%s, after a warm-up\n", e->name.c_str(),
              e->find_key("model", "stiffness") ? " (p/k = 1e-3)" : "");
  std::printf("%-15s %-3s %-6s %-8s %-8s %-10s %-10s %-10s %-10s %s\n", "engine", "dim", "N", "J",
              "wall_s", "steps/s", "strain/s", "s/strain", "steps/str", "counters per strain");
  if (o.dimension == 0 || o.dimension == 2) bench_case<2>(o, *e, o.particles ? o.particles : 1024);
  if (o.dimension == 0 || o.dimension == 3) bench_case<3>(o, *e, o.particles ? o.particles : 1000);
  return 0;
}

}  // namespace jamscale::simapp
