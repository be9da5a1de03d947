#include "engines/inertial_hard/descriptor.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <numbers>
#include <sstream>

#include "engines/inertial_hard/defaults.hpp"
#include "jamscale/sim/initial_state.hpp"
#include "jamscale/sim/rng.hpp"
#include "minimize/remove_overlaps.hpp"

namespace jamscale::sim {

namespace {

namespace defaults = inertial_hard_defaults;

// A random start is relaxed (FIRE) with every diameter this much larger, to a largest overlap
// of a tenth of it: the true gaps are then ≥ 0.9e-6 d_s, a start without contacts.
constexpr double kStartInflation = 1e-6;

Range nonnegative() {
  return Range{0.0, std::numeric_limits<double>::infinity(), false, true};
}

std::vector<KeySpec> keys() {
  KeySpec temperature =
      noted(number_key("system", "temperature", 0.0, positive(), "",
                       "initial granular temperature T: velocities relative to the affine flow "
                       "Maxwell–Boltzmann (per component variance T/m_i), without total momentum, "
                       "rescaled to T exactly"),
            "m(⟨d⟩) (ε̇ ⟨d⟩)² sheared (thermal speed ε̇ ⟨d⟩), 1 unsheared");
  KeySpec collisions = noted(
      number_key("drive", "collisions_per_particle", 0.0, Range{0.0, 1e12, true, false}, "",
                 "the run length at shear_rate = 0, in collisions per particle τ = 2 N_coll/N "
                 "(transient, every, snapshot_every and checkpoint_every are then in τ too)"),
      "required with shear_rate = 0");
  collisions.condition = KeyCondition::kUnsheared;
  return {
      number_key("model", "restitution", defaults::kRestitution, closed(0.0, 1.0), "",
                 "normal coefficient of restitution e of every collision (frictionless); 1 = "
                 "elastic, 0 = perfectly inelastic"),
      number_key("model", "density", defaults::kDensity, positive(), "",
                 "mass density ρ: m_i = ρ v_i (the inertial number 𝓘 = ε̇ ⟨d⟩ √(ρ/p))"),
      number_key("model", "restitution_speed", defaults::kRestitutionSpeed, nonnegative(),
                 "velocity",
                 "v0 of a velocity-dependent restitution (McNamara & Falcon 2005): an impact at "
                 "normal speed g < v0 has e(g) = 1 − (1 − e)(g/v0)^{3/4} (→ 1 as g → 0), one at "
                 "g ≥ v0 has e; 0 = the same e at every speed"),
      number_key("model", "tc_duration", defaults::kTcDuration, nonnegative(), "time",
                 "TC model (Luding & McNamara 1998): a collision of a particle that collided less "
                 "than t_c ago is elastic; 0 = off (then an inelastic collapse stops the run)"),
      temperature,
      collisions,
      number_key("numerics", "skin", defaults::kSkin, closed(0.01, 2.0), "d_s",
                 "neighbour shell s: pairs closer than d_max + s are listed; a particle's own list "
                 "is rebuilt when it has moved 0.4 s relative to the affine flow (0.48 s "
                 "unsheared), every list when the strain since the build could close the rest"),
      string_key("numerics", "pair_search", "neighbor-list",
                 {{"neighbor-list", "the Verlet list with its shell events"},
                  {"all-pairs", "every pair (the O(N²) test oracle)"}},
                 "how collision partners are found"),
      number_key("numerics", "contact_window", defaults::kContactWindow, closed(1e-6, 1.0),
                 "strain",
                 "pairs that collided within this strain before a sample are its contacts "
                 "(coordination, rattlers, lever); an unsheared run takes those of the last 4 "
                 "mean collision times of a particle (N Δt/(2 N_coll))"),
      number_key("numerics", "collapse_window", defaults::kCollapseWindow, closed(0.01, 1e6), "",
                 "inelastic-collapse check: a window of this many collisions per particle"),
      number_key("numerics", "collapse_fraction", defaults::kCollapseFraction,
                 Range{0.0, 1.0, true, true}, "",
                 "a window that passes in less than this fraction of the previous window's time "
                 "is an inelastic collapse (the run stops, naming the particles)"),
      number_key("numerics", "max_collisions", defaults::kMaxCollisions, closed(1.0, 1e18), "",
                 "run budget: a run stops (with the estimate of what it needs) beyond this many "
                 "collisions; an unsheared one is refused before it starts (1e11: about a day of "
                 "one core)"),
      number_key("numerics", "max_overlap", defaults::kMaxOverlap, closed(1e-14, 1e-2), "d_s",
                 "stop with an error if an overlap above this is found at a sample (lost "
                 "collisions)"),
  };
}

bool unsheared(const Scene& s) {
  return !(s.shear_rate.value_or(0.0) > 0.0);
}

// The run length of an unsheared scene, in collisions per particle (0 when not given).
double run_collisions(const Scene& s) {
  if (!s.has("drive", "collisions_per_particle")) return 0.0;
  return s.number("drive", "collisions_per_particle");
}

void check(const Scene& s, std::vector<std::string>& problems) {
  if (s.control == Control::kPressure) {
    problems.push_back(
        "[drive] control = \"pressure\" is not built for inertial-hard: accepted \"volume\" "
        "(measure the inertial rows parametrically at constant volume)");
  }
  if (s.inertial_number) {
    problems.push_back(
        "[drive] inertial_number needs control = \"pressure\", not built for inertial-hard: give "
        "shear_rate");
  }
  if (s.text("numerics", "pair_search") == "neighbor-list") {
    check_box_holds_neighbour_range(s, s.number("numerics", "skin"), problems);
  }
  // A sample interval of an unsheared run must hold a collision, else its interval is empty
  // (its rates 0/0): every × N/2 ≥ 1.
  if (unsheared(s) && s.every > 0.0 && 0.5 * s.every * double(s.particles) < 1.0) {
    std::ostringstream m;
    m << "[measure] every = " << s.every << " collisions per particle is less than one collision "
      << "between samples at N = " << s.particles
      << ": accepted every >= " << 2.0 / double(s.particles);
    problems.push_back(m.str());
  }
  // The budget of an unsheared run is known before it starts: τ N/2 collisions.
  if (unsheared(s) && run_collisions(s) > 0.0) {
    const double tau = run_collisions(s);
    const double needed = 0.5 * tau * double(s.particles);
    const double budget = s.number("numerics", "max_collisions");
    if (needed > budget) {
      std::ostringstream m;
      m << "[numerics] max_collisions = " << budget << ": the run would take " << needed
        << " collisions (collisions_per_particle × N/2 = " << tau << " × " << s.particles
        << "/2); refused before it starts: lower collisions_per_particle or raise max_collisions";
      problems.push_back(m.str());
    }
  }
}

template <int D>
std::unique_ptr<Engine<D>> make(const Scene& scene) {
  return make_inertial_hard<D>(scene, inertial_hard_params(scene));
}

}  // namespace

template <int D>
std::unique_ptr<InertialHard<D>> make_inertial_hard(const Scene& scene,
                                                    const InertialHardParams& p) {
  InitialState<D> st = initial_state<D>(scene);
  const bool random = scene.initial == "random";
  if (random) {
    // Hard particles must start apart: relaxed with inflated diameters, then checked exactly
    // (the engine refuses a remaining overlap, naming the pair).
    Particles<D> inflated = st.particles;
    for (auto& d : inflated.diameter) d *= 1.0 + kStartInflation;
    const double left = remove_overlaps<D>(inflated, st.box, 0.1 * kStartInflation);
    if (!(left <= 0.1 * kStartInflation)) {
      std::ostringstream m;
      m << "inertial-hard: the random initial state keeps an overlap of " << left
        << " d_s after relaxation (jammed or too dense at phi = "
        << packing_fraction<D>(st.particles.diameter, st.box)
        << "): use a lower packing_fraction or start from a snapshot";
      throw EngineError(EngineError::Kind::kJammed, m.str());
    }
    st.particles.position = inflated.position;
  }
  bool moving = false;
  for (const auto& v : st.particles.velocity) moving = moving || v.squaredNorm() > 0.0;
  for (auto& x : st.particles.position) st.box.wrap(x);
  if (random || !moving) {
    maxwell_boltzmann_velocities<D>(
        st.particles, p.shear_rate,
        inertial_hard_temperature(scene, st.particles.diameter, p.shear_rate), scene.seed);
  }
  return std::make_unique<InertialHard<D>>(std::move(st.particles), st.box, p);
}

double inertial_hard_temperature(const Scene& scene, const std::vector<double>& diameter,
                                 double rate) {
  const double given = scene.number("system", "temperature");
  if (given > 0.0) return given;  // the placeholder 0 is the default
  if (!(rate > 0.0)) return 1.0;
  const double dm = mean_diameter(diameter);
  const double v =
      scene.dimension == 2 ? std::numbers::pi / 4 * dm * dm : std::numbers::pi / 6 * dm * dm * dm;
  const double m = scene.number("model", "density") * v;
  return m * (rate * dm) * (rate * dm);
}

template <int D>
void maxwell_boltzmann_velocities(Particles<D>& particles, double shear_rate, double temperature,
                                  std::uint64_t seed) {
  const std::size_t n = particles.size();
  VecArray<D> u(n);
  Vec<D> momentum = Vec<D>::Zero();
  double mass = 0.0;
  for (std::size_t i = 0; i < n; ++i) {
    CounterRng rng(seed, RngStream::kVelocities, i);
    for (int a = 0; a < D; ++a) {
      // Box–Muller: one normal from two uniforms (1 − U avoids log 0).
      const double r = std::sqrt(-2.0 * std::log(1.0 - rng.uniform()));
      u[i][a] = r * std::cos(2.0 * std::numbers::pi * rng.uniform()) *
                std::sqrt(temperature / particles.mass[i]);
    }
    momentum += particles.mass[i] * u[i];
    mass += particles.mass[i];
  }
  double twice_kinetic = 0.0;
  for (std::size_t i = 0; i < n; ++i) {
    u[i] -= momentum / mass;
    twice_kinetic += particles.mass[i] * u[i].squaredNorm();
  }
  const double scale = std::sqrt(temperature * double(D) * double(n) / twice_kinetic);
  for (std::size_t i = 0; i < n; ++i) {
    particles.velocity[i] = scale * u[i];
    particles.velocity[i][kFlow] += shear_rate * particles.position[i][kGradient];
  }
}

InertialHardParams inertial_hard_params(const Scene& scene) {
  InertialHardParams p;
  p.restitution = scene.number("model", "restitution");
  p.tc_duration = scene.number("model", "tc_duration");
  p.restitution_speed = scene.number("model", "restitution_speed");
  p.shear_rate = scene.shear_rate.value_or(0.0);
  p.skin = scene.number("numerics", "skin");
  p.pair_search = scene.text("numerics", "pair_search") == "all-pairs" ? PairSearch::kAllPairs
                                                                       : PairSearch::kNeighborList;
  p.contact_window = scene.number("numerics", "contact_window");
  p.collapse_window = scene.number("numerics", "collapse_window");
  p.collapse_fraction = scene.number("numerics", "collapse_fraction");
  p.max_collisions = scene.number("numerics", "max_collisions");
  p.max_overlap = scene.number("numerics", "max_overlap");
  p.run_strain = unsheared(scene) ? 0.0 : scene.strain;
  return p;
}

EngineDescriptor inertial_hard_descriptor() {
  EngineDescriptor d;
  d.name = "inertial-hard";
  d.summary =
      "event-driven MD of inelastic hard disks/spheres: ballistic flights, binary collisions "
      "with one restitution (optional TC model), Lees–Edwards shear or none (collision clock); "
      "constant volume";
  d.keys = keys();
  d.drive_rates = {"shear_rate"};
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
                   "inertial_number",
                   "energy_balance_residual",
                   "kinetic_energy",
                   "granular_temperature",
                   "temperature",
                   "number_density",
                   "compressibility_factor",
                   "collision_rate",
                   "collisions_per_strain",
                   "energy_dissipated_per_collision",
                   "max_overlap",
                   "velocity_decorrelation_strain",
                   "correlation_length"};
  d.snapshot_fields = kPositions | kVelocities | kContacts | kMasses | kKineticStress | kCollisions;
  d.components = {"lees-edwards-box",
                  "event-driven-hard-collisions",
                  "calendar-event-queue",
                  "binary-heap-event-queue",
                  "verlet-list",
                  "cell-list",
                  "all-pairs-prediction",
                  "tc-model",
                  "velocity-dependent-restitution"};
  d.check = check;
  d.make2 = make<2>;
  d.make3 = make<3>;
  return d;
}

template std::unique_ptr<InertialHard<2>> make_inertial_hard<2>(const Scene&,
                                                                const InertialHardParams&);
template std::unique_ptr<InertialHard<3>> make_inertial_hard<3>(const Scene&,
                                                                const InertialHardParams&);
template void maxwell_boltzmann_velocities<2>(Particles<2>&, double, double, std::uint64_t);
template void maxwell_boltzmann_velocities<3>(Particles<3>&, double, double, std::uint64_t);

}  // namespace jamscale::sim
