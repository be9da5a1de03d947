#include "jamscale/sim/engines.hpp"

#include "engines/overdamped_hard/overdamped_hard.hpp"
#include "engines/overdamped_soft/overdamped_soft.hpp"
#include "jamscale/sim/snapshot_io.hpp"

namespace jamscale::sim {

template <int D>
std::unique_ptr<Engine<D>> make_engine(const Scene& scene) {
  Particles<D> particles;
  LeesEdwardsBox<D> box;
  if (scene.initial == "random") {
    const auto diameters =
        make_diameters(scene.particles, scene.dispersity, scene.size_ratio, scene.seed);
    box = box_for_packing_fraction<D>(diameters, scene.packing_fraction);
    particles = random_particles<D>(diameters, box, scene.density, scene.seed);
  } else {
    // A snapshot (validated with the scene): its cell, positions and sizes; masses ρ v_i.
    const SnapshotState<D> st = read_xyz<D>(scene.initial);
    box = st.box;
    particles.resize(st.diameter.size());
    particles.position = st.position;
    particles.velocity = st.velocity;
    particles.diameter = st.diameter;
    for (std::size_t i = 0; i < st.diameter.size(); ++i) {
      particles.mass[i] = scene.density * particle_volume<D>(st.diameter[i]);
    }
  }
  const double d_mean = mean_diameter(particles.diameter);
  if (scene.engine == "overdamped-soft") {
    OverdampedSoftParams p;
    p.drag = scene.drag;
    p.stiffness = scene.stiffness;
    p.shear_rate = scene.resolved_shear_rate(d_mean);
    p.pressure_control = scene.control == Control::kPressure;
    if (scene.pressure) p.target_pressure = *scene.pressure;
    p.tolerance = scene.numerics.at("tolerance");
    p.skin = scene.numerics.at("skin");
    p.max_overlap = scene.numerics.at("max_overlap");
    if (p.pressure_control) p.pressure_relaxation_strain = scene.numerics.at("pressure_relaxation_strain");
    return std::make_unique<OverdampedSoft<D>>(std::move(particles), box, p);
  }
  if (scene.engine == "overdamped-hard") {
    OverdampedHardParams p;
    p.drag = scene.drag;
    p.shear_rate = scene.resolved_shear_rate(d_mean);
    p.pressure_control = scene.control == Control::kPressure;
    if (scene.pressure) p.target_pressure = *scene.pressure;
    p.step_displacement = scene.numerics.at("step_displacement");
    p.contact_gap = scene.numerics.at("contact_gap");
    p.skin = scene.numerics.at("skin");
    p.max_overlap = scene.numerics.at("max_overlap");
    p.solver = scene.solver;
    p.factor = scene.factor_policy == "reuse"   ? OverdampedHardParams::Factor::kReuse
               : scene.factor_policy == "fresh" ? OverdampedHardParams::Factor::kFresh
                                                : OverdampedHardParams::Factor::kAuto;
    // Hard particles start without overlaps: a random (or soft) state is relaxed first.
    const double left = remove_overlaps<D>(particles, box, 0.1 * p.max_overlap);
    if (left > 0.1 * p.max_overlap) {
      throw EngineError(EngineError::Kind::kInvalid,
                        "overdamped-hard: the initial state keeps an overlap of " + std::to_string(left) +
                            " d_s after relaxation (jammed or too dense at phi = " +
                            std::to_string(packing_fraction<D>(particles.diameter, box)) +
                            "): start from a lower packing fraction or under pressure control");
    }
    if (p.pressure_control) p.pressure_relaxation_strain = scene.numerics.at("pressure_relaxation_strain");
    return std::make_unique<OverdampedHard<D>>(std::move(particles), box, p);
  }
  throw EngineError(EngineError::Kind::kInvalid, "engine '" + scene.engine + "' is not implemented");
}

template std::unique_ptr<Engine<2>> make_engine<2>(const Scene&);
template std::unique_ptr<Engine<3>> make_engine<3>(const Scene&);

}  // namespace jamscale::sim
