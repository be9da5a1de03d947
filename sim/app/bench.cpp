#include "bench.hpp"

#include <chrono>
#include <cstdio>

#include "jamscale/sim/engines.hpp"
#include "jamscale/sim/scene.hpp"

namespace jamscale::simapp {

namespace {

template <int D>
void bench_case(const BenchOptions& o, int particles) {
  // Near φ_c at constant pressure, as in the verification: p/k = 1e-3 for the soft engine; the
  // hard engine has no p/k (p = 1 sets the units).
  const bool hard = o.engine == "overdamped-hard";
  const std::string text = "[system]\ndimension = " + std::to_string(D) +
                           "\nparticles = " + std::to_string(particles) +
                           "\nseed = 1\n[model]\nengine = \"" + o.engine + "\"\n[drive]\n"
                           "control = \"pressure\"\npressure = " + (hard ? "1.0" : "1e-3") +
                           "\nviscous_number = " + std::to_string(o.viscous_number) + "\nstrain = 1e6\n" +
                           (hard ? "[numerics]\nfactor = \"" + o.factor + "\"\n" : "");
  const sim::Scene scene = sim::parse_scene(text, "bench");
  auto engine = sim::make_engine<D>(scene);
  engine->advance_to_strain(o.warmup > 0 ? o.warmup : (hard ? 0.1 : 0.02));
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
  auto per_strain = [&](const char* key, double strain) {
    return c1.count(key) ? (c1.at(key) - c0.at(key)) / strain : 0.0;
  };
  const double steps = c1.at("steps") - c0.at("steps");
  const double strain = engine->strain() - g0;
  std::printf("%-15s %-3s %-6d %-8.2g %-8.4g %-10.4g %-10.4g %-10.4g %-10.4g", o.engine.c_str(),
              D == 2 ? "2D" : "3D", particles, o.viscous_number, elapsed, steps / elapsed,
              strain / elapsed, elapsed / strain, steps / strain);
  if (hard) {
    std::printf(" %-12.4g %-12.4g %-12.4g %-12.4g\n", per_strain("contacts_closed", strain),
                per_strain("factorizations", strain), per_strain("row_updates", strain),
                per_strain("symbolic_analyses", strain));
  } else {
    std::printf(" %-12.4g\n", per_strain("pair_evaluations", strain));
  }
}

}  // namespace

int run_bench(const BenchOptions& o) {
  const bool hard = o.engine == "overdamped-hard";
  std::printf("# jamscale-sim bench: %s at constant pressure%s, after a warm-up\n", o.engine.c_str(),
              hard ? "" : " (p/k = 1e-3)");
  std::printf("%-15s %-3s %-6s %-8s %-8s %-10s %-10s %-10s %-10s %s\n", "engine", "dim", "N", "J",
              "wall_s", "steps/s", "strain/s", "s/strain", "steps/str",
              hard ? "closings/str factor/str    updates/str  analyses/str" : "pair_evals/strain");
  if (o.dimension == 0 || o.dimension == 2) bench_case<2>(o, o.particles ? o.particles : 1024);
  if (o.dimension == 0 || o.dimension == 3) bench_case<3>(o, o.particles ? o.particles : 1000);
  return 0;
}

}  // namespace jamscale::simapp
