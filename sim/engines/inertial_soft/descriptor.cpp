#include "engines/inertial_soft/descriptor.hpp"

#include <cmath>
#include <limits>
#include <numbers>
#include <sstream>

#include "engines/inertial_soft/defaults.hpp"
#include "jamscale/sim/initial_state.hpp"
#include "minimize/remove_overlaps.hpp"

namespace jamscale::sim {

namespace {

namespace defaults = inertial_soft_defaults;

// A random start is relaxed until its largest overlap is below this (d_s): its elastic energy,
// k δ²/2 per contact, is then negligible against that of the flow (1e-8 at k = 1e4).
constexpr double kInitialOverlapTolerance = 1e-6;

std::vector<KeySpec> keys() {
  KeySpec drag = drag_key(defaults::kDrag);
  drag.range = Range{0.0, std::numeric_limits<double>::infinity(), false, true};
  drag.doc += "; here against the affine flow, −ξ (V − ε̇ y x̂); 0 = dry granular (no solvent)";
  return {
      number_key("model", "stiffness", defaults::kStiffness, positive(), "",
                 "contact stiffness k: the spring f = k δ of an overlap δ (the hard limit is "
                 "κ = k/(p ⟨d⟩^{d−2}) → ∞)"),
      number_key(
          "model", "restitution", defaults::kRestitution, closed(defaults::kMinRestitution, 1.0),
          "",
          "coefficient of restitution e of every pair (the dashpot of a pair is set from its "
          "reduced mass); 1 = no dashpot; e → 0 is critical damping, where the contact time "
          "√(π² + ln² e)/ω0 diverges and the explicit dashpot's stable step shrinks: below "
          "0.01 the fewest contact_steps would exceed half the stable step"),
      number_key("model", "density", defaults::kDensity, positive(), "",
                 "mass density ρ: m_i = ρ v_i (the inertial number 𝓘 = ε̇ ⟨d⟩ √(ρ/p))"),
      drag,
      string_key("model", "contact_law", "linear",
                 {{"linear", "spring–dashpot f = k δ − η v_n"},
                  {"hertz", "Hertzian contacts: not built yet (refused)"}},
                 "normal contact law"),
      number_key(
          "model", "friction", defaults::kFriction,
          Range{0.0, std::numeric_limits<double>::infinity(), false, true}, "",
          "Coulomb friction coefficient μ_p of the contacts; only 0 (frictionless) is built"),
      integer_key("numerics", "contact_steps", defaults::kContactSteps, closed(1, 1e8),
                  "t_c/dt: velocity-Verlet steps per contact of the lightest pair (the shortest "
                  "contact time); at least 20 (refused below, with the stable step)"),
      skin_key(defaults::kSkin),
      number_key("numerics", "max_overlap", defaults::kMaxOverlap, closed(1e-6, 0.9), "d_s",
                 "stop with an error above this overlap (armed once the largest overlap is below "
                 "it)"),
  };
}

// Reduced mass of the two smallest particles of a random start (d_s = 1): the lightest pair.
double lightest_pair_mass(const Scene& s) {
  const double v = s.dimension == 2 ? std::numbers::pi / 4 : std::numbers::pi / 6;
  return 0.5 * s.number("model", "density") * v;
}

void check(const Scene& s, std::vector<std::string>& problems) {
  if (s.control == Control::kPressure) {
    problems.push_back(
        "[drive] control = \"pressure\" is not built yet for inertial-soft (the "
        "barostat comes next); use control = \"volume\" with packing_fraction");
  }
  if (s.text("model", "contact_law") == "hertz") {
    problems.push_back(
        "[model] contact_law = \"hertz\" is not built yet for inertial-soft; use "
        "\"linear\"");
  }
  if (s.number("model", "friction") != 0.0) {
    std::ostringstream m;
    m << "[model] friction = " << s.number("model", "friction")
      << " is not built yet for inertial-soft (frictionless only): accepted 0";
    problems.push_back(m.str());
  }
  const auto steps = s.integer("numerics", "contact_steps");
  if (steps < defaults::kMinContactSteps) {
    const double k = s.number("model", "stiffness");
    const double m = lightest_pair_mass(s);
    const auto law =
        UniformRestitutionSpringDashpot::from_restitution(k, s.number("model", "restitution"));
    const double tc = law.contact_time(m);
    const double stable = inertial_soft_stable_step(k, law.damping_ratio, m);
    std::ostringstream msg;
    msg << "[numerics] contact_steps = " << steps << " is below the minimum "
        << defaults::kMinContactSteps << ": accepted [" << defaults::kMinContactSteps
        << ", 1e+08] (t_c = " << tc << " of the lightest pair, dt = t_c/" << steps << " = "
        << tc / double(steps) << "; the stable step is " << stable << " = t_c/" << tc / stable
        << ")";
    problems.push_back(msg.str());
  }
  check_box_holds_neighbour_range(s, s.number("numerics", "skin"), problems);
}

template <int D>
std::unique_ptr<Engine<D>> make(const Scene& scene) {
  InitialState<D> st = initial_state<D>(scene);
  const InertialSoftParams p = inertial_soft_params(scene, mean_diameter(st.particles.diameter));
  const bool random = scene.initial == "random";
  if (random) {
    // Random positions overlap: relaxed first (FIRE).
    const double left = remove_overlaps<D>(st.particles, st.box, kInitialOverlapTolerance);
    if (!(left <= kInitialOverlapTolerance)) {
      throw EngineError(EngineError::Kind::kInvalid,
                        "inertial-soft: the random initial state keeps an overlap of " +
                            std::to_string(left) +
                            " d_s after relaxation (jammed or too dense at phi = " +
                            std::to_string(packing_fraction<D>(st.particles.diameter, st.box)) +
                            "): use a lower packing_fraction or start from a snapshot");
    }
  }
  // A random start, or a snapshot without velocities (its velo column absent: zeros), is given
  // the affine flow; a snapshot's own velocities are kept.
  bool moving = false;
  for (const auto& v : st.particles.velocity) moving = moving || v.squaredNorm() > 0.0;
  if (random || !moving) {
    for (std::size_t i = 0; i < st.particles.size(); ++i) {
      st.box.wrap(st.particles.position[i]);
      st.particles.velocity[i] = st.box.affine_velocity(st.particles.position[i], p.shear_rate);
    }
  }
  return std::make_unique<InertialSoft<D>>(std::move(st.particles), st.box, p);
}

}  // namespace

InertialSoftParams inertial_soft_params(const Scene& scene, double mean_diameter) {
  InertialSoftParams p;
  p.stiffness = scene.number("model", "stiffness");
  p.restitution = scene.number("model", "restitution");
  p.drag = scene.number("model", "drag");
  p.shear_rate = scene.resolved_shear_rate(mean_diameter);
  p.contact_steps = double(scene.integer("numerics", "contact_steps"));
  p.skin = scene.number("numerics", "skin");
  p.max_overlap = scene.number("numerics", "max_overlap");
  return p;
}

EngineDescriptor inertial_soft_descriptor() {
  EngineDescriptor d;
  d.name = "inertial-soft";
  d.summary =
      "spring–dashpot DEM: frictionless soft particles with mass, one restitution for "
      "every pair, velocity Verlet, optional drag against the affine flow; constant volume";
  d.keys = keys();
  d.drive_rates = {"shear_rate", "viscous_number", "inertial_number"};
  d.observables = {"pressure",
                   "shear_stress",
                   "mu",
                   "packing_fraction",
                   "coordination",
                   "coordination_deficit",
                   "rattler_fraction",
                   "lever",
                   "nonaffine_velocity",
                   "viscosity",
                   "viscous_number",
                   "inertial_number",
                   "power_injected",
                   "power_dissipated",
                   "power_dissipated_contacts",
                   "power_dissipated_drag",
                   "energy_balance_residual",
                   "contact_time_resolution",
                   "kinetic_energy",
                   "granular_temperature",
                   "temperature",
                   "collision_rate",
                   "collisions_per_strain",
                   "max_overlap",
                   "velocity_decorrelation_strain",
                   "correlation_length"};
  d.snapshot_fields = kPositions | kVelocities | kContacts | kMasses | kKineticStress | kCollisions;
  d.components = {"lees-edwards-box", "linear-spring-dashpot",      "verlet-list",
                  "cell-list",        "velocity-verlet-integrator", "affine-drag"};
  d.check = check;
  d.dimensionless = [](const Scene& s, const nlohmann::json& obs, nlohmann::json& out) {
    // κ = k/(p ⟨d⟩^{d−2}); in 3D ⟨d⟩ of a random start (a file's sizes are not at hand here).
    if (!obs.contains("pressure") || !obs["pressure"]["mean"].is_number()) return;
    const double p = obs["pressure"]["mean"].get<double>();
    const double k = s.number("model", "stiffness");
    out["pressure_over_stiffness"] = p / k;
    if (s.dimension == 2) {
      out["stiffness_level"] = k / p;
    } else if (s.initial == "random") {
      const double dm =
          mean_diameter(make_diameters(s.particles, s.dispersity, s.size_ratio, s.seed));
      out["stiffness_level"] = k / (p * dm);
    }
  };
  d.make2 = make<2>;
  d.make3 = make<3>;
  return d;
}

}  // namespace jamscale::sim
