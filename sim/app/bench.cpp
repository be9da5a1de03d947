#include "bench.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <ctime>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <stdexcept>

#include "jamscale/sim/engines.hpp"
#include "jamscale/sim/observables.hpp"
#include "jamscale/sim/registry.hpp"
#include "jamscale/sim/scene.hpp"
#include "number_format.hpp"

namespace jamscale::simapp {

namespace {

// Strain before timing: the state is compressed from φ = 0.8 to its flowing density first.
constexpr double kDefaultWarmup = 0.1;
// At constant volume the random start (relaxed, with the affine flow) only has to lose its
// start-up transient.
constexpr double kDefaultVolumeWarmup = 0.05;
// Pressure of a soft contact law in units of its stiffness (k = 1): p/k = 1e-3, as in the
// verification, near the hard limit.
constexpr double kSoftPressureOverStiffness = 1e-3;
// Constant volume defaults: dense flows below jamming (a random start at these φ relaxes).
constexpr double kDefaultPhi2 = 0.80, kDefaultPhi3 = 0.58, kDefaultShearRate = 1e-2;
// An unsheared run (collision clock): warm-up and sampling interval in collisions per particle.
constexpr double kUnshearedWarmup = 10.0, kUnshearedSample = 1.0;
// Blocks for the standard error of the mean stresses.
constexpr int kStressBlocks = 10;

// CPU time of this process (s): the rate per CPU second does not depend on how loaded the
// machine is (wall time does, when the core is shared).
double cpu_seconds() {
  timespec t{};
  clock_gettime(CLOCK_PROCESS_CPUTIME_ID, &t);
  return double(t.tv_sec) + 1e-9 * double(t.tv_nsec);
}

/// Mean and standard error from kStressBlocks block means (NaN error with too few samples).
std::pair<double, double> mean_and_error(const std::vector<double>& x) {
  if (x.empty()) return {std::nan(""), std::nan("")};
  double mean = 0.0;
  for (double v : x) mean += v;
  mean /= double(x.size());
  const std::size_t per = x.size() / kStressBlocks;
  if (per == 0) return {mean, std::nan("")};
  std::vector<double> blocks(kStressBlocks, 0.0);
  for (int b = 0; b < kStressBlocks; ++b) {
    for (std::size_t k = 0; k < per; ++k) blocks[b] += x[b * per + k];
    blocks[b] /= double(per);
  }
  double bm = 0.0, var = 0.0;
  for (double b : blocks) bm += b;
  bm /= kStressBlocks;
  for (double b : blocks) var += (b - bm) * (b - bm);
  var /= double(kStressBlocks - 1);
  return {mean, std::sqrt(var / kStressBlocks)};
}

struct Case {
  sim::Scene scene;
  bool volume = false;
};

Case make_case(const BenchOptions& o, const sim::EngineDescriptor& e, int dimension, int particles) {
  const bool has_factor = e.find_key("numerics", "factor") != nullptr;
  const std::string head = "[system]\ndimension = " + std::to_string(dimension) +
                           "\nparticles = " + std::to_string(particles) +
                           "\nseed = 1\n[model]\nengine = \"" + e.name + "\"\n[drive]\n";
  // The bench runs for a time, not to the scene's strain (1e6): a step budget is lifted.
  const bool has_budget = e.find_key("numerics", "max_steps") != nullptr;
  const std::string numerics =
      (has_factor || has_budget ? std::string("[numerics]\n") : std::string()) +
      (has_factor ? "factor = \"" + o.factor + "\"\n" : "") +
      (has_budget ? "max_steps = 1e15\n" : "");
  auto volume_scene = [&] {
    const double phi = o.packing_fraction > 0   ? o.packing_fraction
                       : dimension == 2          ? kDefaultPhi2
                                                 : kDefaultPhi3;
    const double rate = o.shear_rate > 0 ? o.shear_rate : kDefaultShearRate;
    return Case{sim::parse_scene(head + "control = \"volume\"\npacking_fraction = " + exact_decimal(phi) +
                                     "\nshear_rate = " + exact_decimal(rate) + "\nstrain = 1e6\n" +
                                     numerics,
                                 "bench"),
                true};
  };
  if (o.packing_fraction > 0 || o.shear_rate > 0) return volume_scene();
  // Near φ_c at constant pressure, as in the verification. Engines without a stiffness have no
  // p/k: p = 1 sets the units. An engine that refuses pressure control runs at constant volume.
  const bool soft = e.find_key("model", "stiffness") != nullptr;
  try {
    return Case{sim::parse_scene(head + "control = \"pressure\"\npressure = " +
                                     (soft ? exact_decimal(kSoftPressureOverStiffness) : "1.0") +
                                     "\nviscous_number = " + exact_decimal(o.viscous_number) +
                                     "\nstrain = 1e6\n" + numerics,
                                 "bench"),
                false};
  } catch (const sim::SceneError&) {
    return volume_scene();
  }
}

template <int D>
void write_lammps(const BenchOptions& o, const sim::Scene& scene, const sim::Snapshot<D>& start,
                  double dt, double timed_strain) {
  // LAMMPS's gran/hooke needs a spring–dashpot between particles with mass: an engine with
  // these keys (inertial-soft), whatever its name.
  if (!scene.has("model", "stiffness") || !scene.has("model", "restitution") ||
      !scene.has("model", "density")) {
    throw std::invalid_argument(
        "bench --lammps-input: needs an engine with [model] stiffness, restitution and density "
        "(a spring-dashpot with masses, such as inertial-soft; got " + scene.engine + ")");
  }
  LammpsModel m;
  m.stiffness = scene.number("model", "stiffness");
  m.restitution = scene.number("model", "restitution");
  m.dt = dt;
  m.shear_rate = start.shear_rate;
  m.skin = scene.number("numerics", "skin");
  m.steps = std::lround(timed_strain / (m.shear_rate * dt));
  m.thermo_every = std::max(1L, std::lround(o.sample / (m.shear_rate * dt)));
  m.source = "jamscale-sim bench (inertial-soft, " + std::to_string(D) + "D, N = " +
             std::to_string(start.diameter.size()) + ", seed " + std::to_string(scene.seed) +
             "), the state at strain " + exact_decimal(start.strain) + " after the warm-up";
  const LammpsInput in = lammps_input<D>(start, m);
  const std::filesystem::path dir(o.lammps_input);
  std::filesystem::create_directories(dir);
  std::ofstream(dir / "in.lammps") << in.input;
  std::ofstream(dir / "data.lammps") << in.data;
  std::printf("# lammps input: %s (steps %ld, thermo every %ld, gamma_n %.6g matched at m_ij %.6g;",
              (dir / "in.lammps").c_str(), m.steps, m.thermo_every, in.damping.gamma_n,
              in.damping.matched_reduced_mass);
  for (const auto& p : in.damping.pairs) {
    std::printf(" e(%g,%g)=%.4f", p.diameter_i, p.diameter_j, p.restitution);
  }
  std::printf(")\n");
}

template <int D>
void bench_case(const BenchOptions& o, const Case& c) {
  const sim::Scene& scene = c.scene;
  auto engine = sim::make_engine<D>(scene);
  // An unsheared scene of an engine with a collision clock (inertial-hard at shear_rate = 0)
  // runs in collisions per particle τ: the warm-up, the samples and --strain are then in τ.
  const bool unsheared = engine->has_collision_clock() && !(scene.shear_rate.value_or(0.0) > 0.0);
  auto clock = [&] { return unsheared ? engine->collisions_per_particle() : engine->strain(); };
  auto advance = [&](double target) {
    if (unsheared) {
      engine->advance_to_collisions(target);
    } else {
      engine->advance_to_strain(target);
    }
  };
  const double warmup = o.warmup > 0 ? o.warmup
                        : unsheared  ? kUnshearedWarmup
                                     : (c.volume ? kDefaultVolumeWarmup : kDefaultWarmup);
  const double sample = unsheared ? kUnshearedSample : o.sample;
  advance(warmup);
  const bool lammps = !o.lammps_input.empty();
  sim::Snapshot<D> start;
  if (lammps) start = engine->snapshot(sim::kPositions | sim::kVelocities | sim::kMasses);
  const auto c0 = engine->counters();
  // Time-stepped engines count steps; event-driven ones count collisions.
  const bool events = !c0.count("steps") && c0.count("collisions");
  const char* unit = events ? "collisions" : "steps";
  const double g0 = clock();
  const double strain0 = engine->strain();
  const std::size_t n = scene.particles;
  std::vector<double> pressure, shear;
  double elapsed = 0, cpu = 0;  // in advance_to_strain only (not the stress samples)
  double target = g0;
  while (o.strain > 0 ? target < g0 + o.strain - 0.5 * sample : elapsed < o.seconds) {
    target += sample;
    const auto t0 = std::chrono::steady_clock::now();
    const double cpu0 = cpu_seconds();
    advance(target);
    cpu += cpu_seconds() - cpu0;
    elapsed += std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    const sim::Snapshot<D> s = engine->snapshot(sim::kContacts);
    if (s.engine_observables.count("pressure")) {
      // An engine that measures its stress itself over the interval (inertial-hard: the
      // collisional virial and the time-averaged kinetic stress).
      pressure.push_back(s.engine_observables.at("pressure"));
      shear.push_back(s.engine_observables.at("shear_stress"));
    } else {
      const sim::Mat<D> sigma = sim::snapshot_stress<D>(s);
      pressure.push_back(sigma.trace() / D);
      shear.push_back(-sigma(sim::kFlow, sim::kGradient));
    }
  }
  const auto c1 = engine->counters();
  const double steps = c1.at(unit) - c0.at(unit);
  const double strain = engine->strain() - strain0;
  const double rate = c.volume ? engine->snapshot(0).shear_rate : o.viscous_number;
  // Unsheared: the strain columns are per collision per particle instead (no strain).
  const double per = unsheared ? clock() - g0 : strain;
  std::printf("%-15s %-3s %-6zu %-8.2g %-8.4g %-10.4g %-10.4g %-10.4g %-10.4g %-10.4g",
              scene.engine.c_str(), D == 2 ? "2D" : "3D", n, rate, elapsed, steps / elapsed,
              double(n) * steps / elapsed, per / elapsed, elapsed / per, steps / per);
  // Every other counter that grew, per unit strain.
  for (const auto& [key, v] : c1) {
    if (key == unit || !c0.count(key) || v == c0.at(key)) continue;
    std::printf(" %s/%s=%.4g", key.c_str(), unsheared ? "tau" : "str", (v - c0.at(key)) / per);
  }
  std::printf("\n");
  if (events) {
    std::printf("# %s: %.4g collisions per CPU second, %.4g %s per CPU second%s\n",
                scene.engine.c_str(), steps / cpu, per / cpu,
                unsheared ? "collisions per particle" : "strain",
                unsheared ? " (unsheared: the strain columns are per collision per particle)" : "");
  }
  std::printf("# cpu: %.4g s of CPU in %.4g s of wall time (%.0f %%): %.4g particle-%s per CPU "
              "second\n",
              cpu, elapsed, 100.0 * cpu / elapsed, double(n) * steps / cpu, unit);
  const auto [pm, pe] = mean_and_error(pressure);
  const auto [sm, se] = mean_and_error(shear);
  std::printf("# stress over strain %.6g from %.6g (%zu samples every %g): pressure %.6g +- %.2g, "
              "shear_stress %.6g +- %.2g, mu %.5g\n",
              strain, g0, pressure.size(), o.sample, pm, pe, sm, se, sm / pm);
  if (lammps) {
    const auto k = c0.find("step");
    if (k == c0.end()) throw std::invalid_argument("bench --lammps-input: the engine has no step");
    write_lammps<D>(o, scene, start, k->second, strain);
  }
}

}  // namespace


int run_bench(const BenchOptions& o) {
  const auto& registry = sim::engine_registry();
  std::vector<std::pair<int, Case>> cases;
  if (!o.scene.empty()) {
    sim::Scene scene = sim::load_scene(o.scene);
    const bool volume = scene.control == sim::Control::kVolume;
    cases.emplace_back(scene.dimension, Case{std::move(scene), volume});
  } else {
    const sim::EngineDescriptor* e =
        registry.find(o.engine.empty() ? registry.names().front() : o.engine);
    if (!e) throw std::invalid_argument("bench: no engine '" + o.engine + "'");
    if (o.dimension == 0 || o.dimension == 2)
      cases.emplace_back(2, make_case(o, *e, 2, o.particles ? o.particles : 1024));
    if (o.dimension == 0 || o.dimension == 3)
      cases.emplace_back(3, make_case(o, *e, 3, o.particles ? o.particles : 1000));
  }
  const Case& first = cases.front().second;
  const sim::EngineDescriptor* e = registry.find(first.scene.engine);
  if (first.volume) {
    std::printf("# jamscale-sim bench: %s at constant volume (phi %.4g), after a warm-up\n",
                first.scene.engine.c_str(), first.scene.packing_fraction);
  } else {
    std::printf("# jamscale-sim bench: %s at constant pressure%s, after a warm-up\n",
                first.scene.engine.c_str(),
                e && e->find_key("model", "stiffness") ? " (p/k = 1e-3)" : "");
  }
  // An event-driven engine (one with a collision clock) counts collisions instead of steps.
  const bool events = e && e->find_key("drive", "collisions_per_particle") != nullptr;
  std::printf("%-15s %-3s %-6s %-8s %-8s %-10s %-10s %-10s %-10s %-10s %s\n", "engine", "dim", "N",
              first.volume ? "rate" : "J", "wall_s", events ? "coll/s" : "steps/s",
              events ? "pcoll/s" : "pstep/s", "strain/s", "s/strain",
              events ? "coll/str" : "steps/str", "counters per strain");
  for (const auto& [d, c] : cases) {
    if (d == 2) {
      bench_case<2>(o, c);
    } else {
      bench_case<3>(o, c);
    }
  }
  return 0;
}

}  // namespace jamscale::simapp
