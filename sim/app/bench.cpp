#include "bench.hpp"

#include <chrono>
#include <cstdio>

#include "jamscale/sim/engines.hpp"
#include "jamscale/sim/scene.hpp"

namespace jamscale::simapp {

namespace {

template <int D>
void bench_case(int particles, double seconds) {
  // Near φ_c: constant pressure p/k = 1e-3 at 𝓙 = 1e-2 (φ ≈ 0.834 in 2D), as in the verification.
  const std::string text = "[system]\ndimension = " + std::to_string(D) +
                           "\nparticles = " + std::to_string(particles) +
                           "\nseed = 1\n[model]\nengine = \"overdamped-soft\"\n[drive]\n"
                           "control = \"pressure\"\npressure = 1e-3\nviscous_number = 1e-2\n"
                           "strain = 1e6\n";
  const sim::Scene scene = sim::parse_scene(text, "bench");
  auto engine = sim::make_engine<D>(scene);
  engine->advance_to_strain(0.02);  // warm-up: relax the random initial state
  const auto c0 = engine->counters();
  const double g0 = engine->strain();
  const auto start = std::chrono::steady_clock::now();
  double elapsed = 0;
  double target = g0;
  while (elapsed < seconds) {
    target += 1e-3;
    engine->advance_to_strain(target);
    elapsed = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  }
  const auto c1 = engine->counters();
  const double steps = c1.at("steps") - c0.at("steps");
  const double pairs = c1.at("pair_evaluations") - c0.at("pair_evaluations");
  const double strain = engine->strain() - g0;
  std::printf("%-6s %-6d %-10.4g %-14.4g %-12.4g %-12.4g %-10.4g\n", scene.engine == "" ? "?" : (D == 2 ? "2D" : "3D"),
              particles, elapsed, pairs / elapsed, steps / elapsed, strain / elapsed,
              elapsed / strain);
}

}  // namespace

int run_bench(const BenchOptions& o) {
  std::printf("# jamscale-sim bench: overdamped-soft, p/k = 1e-3, J = 1e-2, after 0.02 strain of warm-up\n");
  std::printf("%-6s %-6s %-10s %-14s %-12s %-12s %-10s\n", "dim", "N", "wall_s", "pair_evals/s",
              "steps/s", "strain/s", "s/strain");
  if (o.dimension == 0 || o.dimension == 2) bench_case<2>(o.particles ? o.particles : 1024, o.seconds);
  if (o.dimension == 0 || o.dimension == 3) bench_case<3>(o.particles ? o.particles : 1000, o.seconds);
  return 0;
}

}  // namespace jamscale::simapp
