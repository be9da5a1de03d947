#include "jamscale/sim/observable_registry.hpp"

namespace jamscale::sim {

const std::vector<ObservableSpec>& observable_specs() {
  using K = ObservableKind;
  constexpr unsigned c = kContacts, v = kVelocities, x = kPositions;
  static const std::vector<ObservableSpec> s{
      {"pressure", K::kPerSample, c, "p = tr σ/d, contact stress (INTERFACE.md § Conventions)"},
      {"shear_stress", K::kPerSample, c, "σ = −σ_xy"},
      {"mu", K::kPerSample, c, "σ/p of the sample (undefined, and left out, where p = 0)"},
      {"packing_fraction", K::kPerSample, 0, "φ = Σ v_i/Ω"},
      {"coordination", K::kPerSample, c, "z of the non-rattlers"},
      {"coordination_deficit", K::kPerSample, c, "δz = 2d − z"},
      {"rattler_fraction", K::kPerSample, c, "fraction of particles removed as rattlers"},
      {"lever", K::kPerSample, c | v, "𝓛 = V_r/(ε̇ ⟨d⟩), V_r the rms relative velocity of contacts"},
      {"nonaffine_velocity", K::kPerSample, c | v, "rms non-affine velocity / (ε̇ ⟨d⟩)"},
      {"viscosity", K::kPerSample, c, "η/η0 = μ/𝓙"},
      {"viscous_number", K::kPerSample, c, "𝓙 = ξ ε̇/(p ⟨d⟩^{d−2})", true},
      {"inertial_number", K::kPerSample, c | kMasses, "𝓘 = ε̇ ⟨d⟩ √(ρ/p)", true},
      {"power_injected", K::kPerSample, c | v, "power per particle by the shear and the barostat"},
      {"power_dissipated", K::kPerSample, c | v, "power per particle dissipated by the drag"},
      {"kinetic_energy", K::kPerSample, v | kMasses, "kinetic energy per particle"},
      {"granular_temperature", K::kPerSample, v | kMasses, "granular temperature"},
      {"collision_rate", K::kPerSample, kCollisions, "collisions per particle per unit time"},
      {"max_overlap", K::kPerSample, 0, "largest overlap / d_s"},
      {"velocity_decorrelation_strain", K::kRunLevel, c | v,
       "ε_v: where C(Δγ) of the contacts' relative velocities falls below decorrelation_fraction"},
      {"correlation_length", K::kRunLevel, x | v, "ℓ_c: first minimum of C_⊥(x)"},
      {"lever_rate_exponent", K::kRunLevel, kLeverTrace,
       "exponent of −d𝓛/dγ against 𝓛 between collisions (paper Eq. (20))"},
  };
  return s;
}

const ObservableSpec* find_observable(const std::string& name) {
  for (const auto& o : observable_specs()) {
    if (o.name == name) return &o;
  }
  return nullptr;
}

const std::vector<ObservableGroup>& observable_groups() {
  static const std::vector<ObservableGroup> g{
      {"stress", {"pressure", "shear_stress", "mu", "viscosity"}, {"viscous_number", "inertial_number"}},
      {"coordination", {"coordination", "coordination_deficit", "rattler_fraction"}, {}},
      {"lever", {"lever", "nonaffine_velocity"}, {}},
      {"power", {"power_injected", "power_dissipated"}, {}},
      {"energy", {"kinetic_energy", "granular_temperature", "collision_rate"}, {}},
  };
  return g;
}

std::vector<std::string> observable_and_group_names() {
  std::vector<std::string> n;
  for (const auto& o : observable_specs()) n.push_back(o.name);
  for (const auto& g : observable_groups()) n.push_back(g.name);
  return n;
}

}  // namespace jamscale::sim
