#pragma once
/// \file overdamped_soft.hpp
/// The Durian bubble model with drag against an affinely sheared solvent (RD0 of Olsson & Teitel,
/// PRL 99, 178001 (2007); PHYSICS.md §2):
///
///     dR_i/dt = V_aff(R_i) + (1/ξ) Σ_j k (d_ij − r_ij) n_ji      (overlapping pairs)
///
/// n_ji the unit vector from j to i, d_ij = (d_i + d_j)/2. Under pressure control the box dilates
/// isotropically at the rate of the shared barostat (barostat.hpp), d ln Ω/dt = (ε̇/Δγ_p)(p/p_target
/// − 1), carrying the particles affinely; Δγ_p is the strain over which the volume relaxes
/// (numerics.pressure_relaxation_strain). The contact forces come from the shared pair loop
/// (pair_loop.hpp) with the harmonic law (contact_law.hpp).
///
/// Integrator: Heun (explicit trapezoid) with the embedded Euler step as error estimate,
/// e = (dt/2) max_i |k2_i − k1_i| in units of d_s; a step is accepted when e ≤ tolerance and the
/// next step is dt·min(2, max(0.2, 0.9 √(tol/e))). Stiff contacts (k/p up to 1e6 and beyond) only
/// shrink the step; an unstable step shows up as a large e and is rejected. Limits (EngineError):
/// the step falls below 1e-10 ξ/k, a non-finite state, or an overlap above numerics.max_overlap.
/// A random initial state may overlap by more than max_overlap: the limit is armed once the
/// largest overlap has first fallen below it, and the strain at which that happened is reported.

#include <cstdint>

#include "engines/overdamped_soft/defaults.hpp"
#include "jamscale/sim/barostat.hpp"
#include "jamscale/sim/contact_law.hpp"
#include "jamscale/sim/engine.hpp"
#include "jamscale/sim/neighbor_list.hpp"
#include "jamscale/sim/particles.hpp"

namespace jamscale::sim {

/// The engine's parameters. Defaults are the scene keys' defaults (defaults.hpp), so that an
/// engine built in code runs like a scene that omits the keys.
struct OverdampedSoftParams {
  double drag = overdamped_soft_defaults::kDrag;            ///< ξ
  double stiffness = overdamped_soft_defaults::kStiffness;  ///< k
  double shear_rate = 0.0;                                  ///< ε̇ > 0
  bool pressure_control = false;
  double target_pressure = 0.0;  ///< p (pressure control)
  double pressure_relaxation_strain =
      overdamped_soft_defaults::kPressureRelaxationStrain;  ///< Δγ_p
  double tolerance = overdamped_soft_defaults::kTolerance;  ///< local error per step, units of d_s
  double skin = overdamped_soft_defaults::kSkin;            ///< Verlet skin, units of d_s
  double max_overlap = overdamped_soft_defaults::kMaxOverlap;  ///< stop above this overlap, d_s
};

template <int D>
class OverdampedSoft final : public Engine<D> {
 public:
  OverdampedSoft(Particles<D> particles, LeesEdwardsBox<D> box, const OverdampedSoftParams& params);

  std::string name() const override { return "overdamped-soft"; }
  void advance_to_strain(double target) override;
  double strain() const override { return box_.strain(); }
  Snapshot<D> snapshot(unsigned fields) const override;
  std::map<std::string, double> counters() const override;
  std::vector<std::string> components() const override;
  void save_state(std::ostream& out) const override;
  void load_state(std::istream& in) override;

  const LeesEdwardsBox<D>& box() const { return box_; }
  double time() const { return time_; }

 private:
  struct Rates {
    VecArray<D> velocity;  ///< dR/dt
    double volume_rate = 0.0;
    double pressure = 0.0;
    double max_overlap = 0.0;
    std::uint32_t worst_i = 0, worst_j = 0;
  };
  /// Forces and velocities at (position, box). Updates the neighbour list (mutable cache).
  void rates(const VecArray<D>& position, const LeesEdwardsBox<D>& box, Rates& out) const;
  /// One attempted step of length dt; returns the error estimate and leaves the state unchanged
  /// unless the step is accepted.
  bool try_step(double dt);

  Particles<D> particles_;
  LeesEdwardsBox<D> box_;
  OverdampedSoftParams params_;
  HarmonicRepulsion law_;
  Barostat barostat_;  ///< pressure control: the box's dilation rate (unused at fixed volume)
  double cutoff_;
  mutable NeighborList<D> neighbors_;
  double time_ = 0.0;
  double dt_ = 0.0;  ///< proposal for the next step
  // Counters.
  std::uint64_t steps_ = 0, rejected_ = 0;
  mutable std::uint64_t pair_evaluations_ = 0;  ///< pairs visited by force evaluations
  double max_local_error_ = 0.0;
  double sum_local_error_ = 0.0;
  bool overlap_limit_armed_ = false;
  double armed_at_strain_ = -1.0;
  double initial_max_overlap_ = -1.0;
  // Scratch.
  Rates k1_, k2_;
  VecArray<D> predicted_;
};

}  // namespace jamscale::sim
