#include "lammps_export.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <nlohmann/json.hpp>

#include "cli_support.hpp"
#include "jamscale/sim/engines.hpp"
#include "jamscale/sim/scene.hpp"
#include "lammps_input.hpp"
#include "runner.hpp"

namespace jamscale::simapp {

using cli::format_g;
using cli::write_atomic;

namespace {

template <int D>
int export_lammps(const sim::Scene& scene, const std::filesystem::path& out) {
  auto engine = sim::make_engine<D>(scene);
  const auto start = engine->snapshot(sim::kPositions | sim::kVelocities | sim::kMasses);
  const auto counters = engine->counters();
  const auto step = counters.find("step");
  if (step == counters.end()) throw RunError("export --to lammps: the engine has no step");
  LammpsModel m;
  m.stiffness = scene.number("model", "stiffness");
  m.restitution = scene.number("model", "restitution");
  m.dt = step->second;
  m.shear_rate = start.shear_rate;
  m.skin = scene.number("numerics", "skin");
  const double per_step = m.shear_rate * m.dt;  // strain per step
  m.steps = std::lround(scene.strain / per_step);
  // LAMMPS dumps on whole steps: the nearest whole number of steps to the scene's interval (the
  // runner samples on strain, at most half a step from it); the meta file has the interval the
  // dumps have, and jamscale-analyze lammps counts the transient in it.
  m.dump_every = std::max(1L, std::lround(scene.every / per_step));
  const double every = double(m.dump_every) * per_step;
  m.thermo_every = m.dump_every;
  m.per_pair_damping = true;
  m.source = "jamscale-sim export --to lammps " + scene.file.string() + " (inertial-soft, " +
             std::to_string(D) + "D, N = " + std::to_string(start.diameter.size()) + ", seed " +
             std::to_string(scene.seed) + "), the scene's initial state";
  LammpsInput in;
  try {
    in = lammps_input<D>(start, m);
  } catch (const std::invalid_argument& e) {
    throw RunError("export --to lammps: " + scene.file.string() + ": " + e.what());
  }
  nlohmann::json meta = {{"scene", scene.file.string()},
                         {"engine", scene.engine},
                         {"dimension", D},
                         {"particles", start.diameter.size()},
                         {"shear_rate", m.shear_rate},
                         {"dt", m.dt},
                         {"steps", m.steps},
                         {"dump_every", m.dump_every},
                         {"every", every},
                         {"scene_every", scene.every},
                         {"transient", scene.transient},
                         {"strain", scene.strain},
                         {"error_blocks", scene.error_blocks},
                         {"decorrelation_fraction", scene.decorrelation_fraction},
                         {"correlation_max_strain", scene.correlation_max_strain}};
  std::filesystem::create_directories(out);
  write_atomic(out / "data.lammps", in.data);
  write_atomic(out / "in.lammps", in.input);
  write_atomic(out / kLammpsExportMeta, meta.dump(2) + "\n");
  std::printf(
      "# lammps: %s (N = %zu, %ld steps, dumps every %ld steps = strain %.9g): run with\n"
      "#   cd %s && mpirun -np 2 lmp -in in.lammps\n"
      "# then jamscale-analyze lammps %s\n",
      (out / "in.lammps").c_str(), start.diameter.size(), m.steps, m.dump_every, every, out.c_str(),
      out.c_str());
  return 0;
}

}  // namespace

int run_export(const std::string& format, const std::filesystem::path& scene_file,
               const std::filesystem::path& out) {
  if (format != "lammps") {
    throw RunError("export --to: '" + format + "' is not a format (accepted: lammps)");
  }
  const sim::Scene scene = sim::load_scene(scene_file);
  const std::string where = "export --to lammps: " + scene_file.string() + ": ";
  // What the LAMMPS input expresses the same way: a frictionless linear spring–dashpot between
  // particles with mass, at constant volume under a steady shear, without a solvent.
  if (!scene.has("model", "stiffness") || !scene.has("model", "restitution") ||
      !scene.has("model", "density")) {
    throw RunError(where + "[model] engine = \"" + scene.engine +
                   "\" has no stiffness, restitution and density (accepted: a spring-dashpot "
                   "engine with masses, inertial-soft)");
  }
  if (scene.control != sim::Control::kVolume) {
    throw RunError(where +
                   "[drive] control = \"pressure\": the export has no barostat (our "
                   "engine's pressure feedback on the cell has no LAMMPS fix that acts the same "
                   "way; accepted: \"volume\")");
  }
  if (scene.has("model", "drag") && scene.number("model", "drag") != 0.0) {
    throw RunError(where + "[model] drag = " + format_g(scene.number("model", "drag")) +
                   ": the drag against the affine flow has no LAMMPS counterpart that acts the "
                   "same way (fix viscous damps total velocities; accepted: 0)");
  }
  if (scene.has("model", "friction") && scene.number("model", "friction") != 0.0) {
    throw RunError(where + "[model] friction = " + format_g(scene.number("model", "friction")) +
                   " (accepted: 0)");
  }
  if (scene.has("model", "contact_law") && scene.text("model", "contact_law") != "linear") {
    throw RunError(where + "[model] contact_law = \"" + scene.text("model", "contact_law") +
                   "\" (accepted: \"linear\")");
  }
  if (!scene.shear_rate || !(*scene.shear_rate > 0.0)) {
    throw RunError(where +
                   "[drive]: needs shear_rate > 0 (the dumps are sampled in strain; "
                   "inertial_number and viscous_number need a pressure)");
  }
  return scene.dimension == 2 ? export_lammps<2>(scene, out) : export_lammps<3>(scene, out);
}

}  // namespace jamscale::simapp
