// jamscale-sim: runs scenes (INTERFACE.md § Scene files).
//   jamscale-sim run SCENE.toml --out DIR [--resume [--allow-other-build]] [--quiet]
//   jamscale-sim check SCENE.toml
//   jamscale-sim engines [NAME] [--format text|json|markdown]
//   jamscale-sim bench [--dimension 2|3] [--particles N] [--seconds S]
//                      [--engine NAME] [--viscous-number J] [--packing-fraction PHI --shear-rate R]
//                      [--scene FILE] [--strain S] [--lammps-input DIR]
//   jamscale-sim export --to lammps SCENE.toml --out DIR
// Exit codes: 0 completed (check: valid), 2 bad usage or invalid scene (one line on stderr; no
// output left behind), or an output that cannot be written (full disk, read-only folder, the
// folder locked by another run: the path, the call and the reason; the last checkpoint intact), 3 the engine stopped at one of its limits, or a packing did not converge
// (the summary says why and what was written is kept), 130 interrupted (checkpoint written, or
// the finished packings kept; continue with --resume).

#include <CLI/CLI.hpp>
#include <iostream>
#include <string>
#include <vector>

#include "jamscale/sim/engine.hpp"
#include "jamscale/sim/registry.hpp"
#include "jamscale/sim/scene.hpp"
#include "jamscale/version.hpp"
#include "bench.hpp"
#include "engines_command.hpp"
#include "lammps_export.hpp"
#include "runner.hpp"

namespace sim = jamscale::sim;
namespace app = jamscale::simapp;

int main(int argc, char** argv) {
  CLI::App cli{"jamscale-sim: simulations of dense frictionless particle flows.\n\n"
               "Examples:\n"
               "  jamscale-sim check scenes/viscous-2d.toml\n"
               "  jamscale-sim run scenes/viscous-2d.toml --out runs/v2d\n"
               "  jamscale-sim run scenes/viscous-2d.toml --out runs/v2d --resume",
               "jamscale-sim"};
  cli.set_version_flag("--version", std::string("jamscale-sim ") +
                                        std::string(jamscale::version_string()) + " (" +
                                        std::string(jamscale::git_commit()) + ")");
  cli.require_subcommand(1);
  std::string scene_file, out;
  app::RunOptions options;
  auto* run = cli.add_subcommand("run", "run a scene into an output directory");
  run->add_option("scene", scene_file, "scene file (TOML)")->required();
  run->add_option("--out", out, "output directory")->required();
  run->add_flag("--resume", options.resume, "continue an interrupted run from its checkpoint");
  run->add_flag("--quiet", options.quiet, "no progress line (there is none either when stderr is not a terminal)");
  run->add_flag("--allow-other-build", options.allow_other_build,
                "with --resume: continue a checkpoint that another build of jamscale-sim wrote (or one that records "
                "no build); the resumed trajectory is then not guaranteed to be the one this build gives");
  auto* check = cli.add_subcommand("check", "validate a scene and print it with its defaults");
  check->add_option("scene", scene_file, "scene file (TOML)")->required();
  std::string engine_name, engine_format = "text";
  auto* engines = cli.add_subcommand("engines", "list the engines, or one engine's scene keys");
  engines->add_option("name", engine_name, "an engine: its keys with default, range and doc");
  engines->add_option("--format", engine_format, "text | json | markdown (markdown: an engine's key table)")
      ->check(CLI::IsMember({"text", "json", "markdown"}))->capture_default_str();
  app::BenchOptions bench_options;
  auto* bench = cli.add_subcommand("bench", "throughput near jamming (pairs, steps, strain per second)");
  bench->add_option("--dimension", bench_options.dimension, "2 or 3 (default: both)")
      ->check(CLI::IsMember({2, 3}));
  bench->add_option("--particles", bench_options.particles, "N (default 1024 in 2D, 1000 in 3D)")
      ->check(CLI::Range(16, 10000000));
  bench->add_option("--seconds", bench_options.seconds, "timed wall time per case")
      ->check(CLI::Range(0.1, 3600.0))->capture_default_str();
  // bench times strain per second: the dynamics engines only (a packing engine has no strain).
  std::vector<std::string> dynamics;
  for (const auto& e : sim::engine_registry().all()) {
    if (e.kind == sim::EngineKind::kDynamics) dynamics.push_back(e.name);
  }
  bench->add_option("--engine", bench_options.engine, "a registered dynamics engine (default: the first of `engines`)")
      ->check(CLI::IsMember(dynamics));
  bench->add_option("--viscous-number", bench_options.viscous_number, "J of the state point")
      ->check(CLI::Range(1e-7, 1.0))->capture_default_str();
  bench->add_option("--factor", bench_options.factor, "[numerics] factor of engines that have it: auto | reuse | fresh")
      ->check(CLI::IsMember({"auto", "reuse", "fresh"}))->capture_default_str();
  bench->add_option("--warmup", bench_options.warmup, "strain before timing (0: engine default)")
      ->check(CLI::Range(0.0, 10.0));
  bench->add_option("--packing-fraction", bench_options.packing_fraction,
                    "constant volume at this phi (default for engines without pressure control: 0.80 2D, 0.58 3D)")
      ->check(CLI::Range(0.01, 0.99));
  bench->add_option("--shear-rate", bench_options.shear_rate, "constant volume at this shear rate (default 1e-2)")
      ->check(CLI::Range(1e-12, 1e6));
  bench->add_option("--scene", bench_options.scene, "bench this scene (its engine, system and drive; not its strain)")
      ->check(CLI::ExistingFile);
  bench->add_option("--strain", bench_options.strain, "time this strain instead of --seconds")
      ->check(CLI::Range(0.0, 1e6));
  bench->add_option("--sample", bench_options.sample, "strain between stress samples")
      ->check(CLI::Range(1e-7, 1.0))->capture_default_str();
  bench->add_option("--lammps-input", bench_options.lammps_input,
                    "inertial-soft: write DIR/in.lammps and DIR/data.lammps, the same system for LAMMPS (scripts/bench-lammps)");
  std::string export_format, export_scene, export_out;
  auto* export_cmd = cli.add_subcommand(
      "export", "write an inertial-soft scene as a LAMMPS run (jamscale-analyze lammps reads its dumps)");
  export_cmd->add_option("--to", export_format, "the format: lammps")->required();
  export_cmd->add_option("scene", export_scene, "scene file")->required();
  export_cmd->add_option("--out", export_out, "directory for in.lammps, data.lammps, jamscale-export.json")
      ->required();
  try {
    cli.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    if (e.get_exit_code() == 0) return cli.exit(e);
    std::cerr << "jamscale-sim: error: " << e.what() << '\n';
    return app::kExitBadInput;
  }
  try {
    if (*bench) return app::run_bench(bench_options);
    if (*engines) return app::print_engines(engine_name, engine_format);
    if (*export_cmd) return app::run_export(export_format, export_scene, export_out);
    const sim::Scene scene = sim::load_scene(scene_file);
    if (*check) {
      std::cout << scene.to_json().dump(2) << '\n';
      return 0;
    }
    return app::run_scene(scene, out, options);
  } catch (const sim::SceneError& e) {
    std::cerr << "jamscale-sim: error: " << e.what() << '\n';
    return app::kExitBadInput;
  } catch (const app::RunError& e) {
    std::cerr << "jamscale-sim: error: " << e.what() << '\n';
    return app::kExitBadInput;
  } catch (const sim::EngineError& e) {
    std::cerr << "jamscale-sim: error: " << e.what() << '\n';
    return app::kExitEngineFailure;
  } catch (const std::exception& e) {
    std::cerr << "jamscale-sim: internal error: " << e.what() << '\n';
    return 1;
  }
}
