#pragma once
/// \file engine.hpp
/// The engine seam (STYLE.md): every dynamics engine honours "advance the state to strain T" and
/// "give me a snapshot with these fields". Expensive fields are computed only when asked for.
/// Engines are looked up by name in a table (engines.hpp); an unknown name lists the known ones.
/// Engines that make packings instead of advancing in strain are not Engine<D>s: their
/// descriptor's packing factory (registry.hpp, EngineKind::kPacking) makes one packing per seed.

#include <cstdint>
#include <iosfwd>
#include <map>
#include <stdexcept>
#include <string>
#include <vector>

#include "jamscale/sim/box.hpp"
#include "jamscale/sim/engine_error.hpp"
#include "jamscale/sim/vec.hpp"

namespace jamscale::sim {

/// Snapshot fields (bit mask): what a caller asks snapshot() for, what an engine's descriptor
/// says it can fill (EngineDescriptor::snapshot_fields) and what an observable needs
/// (observable_registry.hpp). Expensive fields are computed only when asked for.
enum SnapshotField : unsigned {
  kPositions = 1u << 0,
  kVelocities = 1u << 1,     ///< total and non-affine velocities
  kContacts = 1u << 2,       ///< contact list with per-contact forces (and the contact stress)
  kMasses = 1u << 3,         ///< particle masses (inertial engines)
  kKineticStress = 1u << 4,  ///< the kinetic (streaming) stress Σ m u u / Ω (inertial engines)
  kCollisions = 1u << 5,     ///< collision count and dissipated energy since the start (event-driven)
  kLeverTrace = 1u << 6,     ///< not a field: the engine records the lever between collisions
};

/// A contact: particles i < j, branch vector r_ij = R_j − R_i (minimum image), normal n = r/|r|,
/// repulsive normal force f > 0.
template <int D>
struct Contact {
  std::uint32_t i, j;
  Vec<D> branch;
  double force;
  double overlap;  ///< d_ij − |r_ij| (≥ 0 for soft contacts)
};

template <int D>
struct Snapshot {
  double strain = 0.0;
  double time = 0.0;
  double shear_rate = 0.0;
  LeesEdwardsBox<D> box;
  std::vector<double> diameter;
  VecArray<D> position;            ///< kPositions
  VecArray<D> velocity;            ///< kVelocities
  VecArray<D> nonaffine_velocity;  ///< kVelocities: V_i − V_aff(R_i) (and − the dilation flow)
  std::vector<Contact<D>> contacts;  ///< kContacts
  /// kContacts of a frictional engine: the tangential force f_t ⊥ n on j of contacts[k] (−f_t on
  /// i); empty without friction.
  VecArray<D> tangential_forces;
  double max_overlap = 0.0;          ///< always filled: largest overlap / d_s
  double drag = 0.0;                 ///< ξ of the affine solvent (0: none; J needs it)
  double volume_rate = 0.0;          ///< d ln Ω / dt (pressure control)
  std::vector<double> mass;          ///< kMasses
  Mat<D> kinetic_stress = Mat<D>::Zero();  ///< kKineticStress: (1/Ω) Σ_i m_i u_i u_iᵀ
  double collisions = 0.0;           ///< kCollisions: binary collisions since the run started
  double dissipated_energy = 0.0;    ///< kCollisions: energy lost in them since the run started
  /// Per-sample values an engine measures itself over the interval since its last
  /// advance_to_strain() began (inertial-soft: the energy balance, the dissipated powers, the
  /// collision rate), by observable name; instantaneous_observables() passes them on.
  std::map<std::string, double> engine_observables;
};

/// One point of the lever trace (engines with contact events): the lever from the rms
/// non-affine velocity, 𝓛 = √⟨|U|²⟩/(ε̇ ⟨d⟩), at a step, and whether a contact was created since
/// the previous point (a collision ends a collision-free segment of 𝓛(γ)).
struct LeverTracePoint {
  double strain;
  double lever;
  bool after_closing;
};

template <int D>
class Engine {
 public:
  virtual ~Engine() = default;
  virtual std::string name() const = 0;
  /// Advances until the strain equals `target` (≥ strain()). Throws EngineError when the state can
  /// no longer be advanced honestly; the state is then the last good one.
  virtual void advance_to_strain(double target) = 0;
  virtual double strain() const = 0;
  /// Engines that also run without shear (inertial-hard at ε̇ = 0: equilibrium, homogeneous
  /// cooling; INTERFACE.md) measure such a run in collisions per particle, τ = 2 N_coll/N (each
  /// collision counted for both partners). advance_to_collisions() advances until τ ≥ `target`,
  /// stopping just after the collision that reaches it; engines without a collision clock refuse.
  virtual bool has_collision_clock() const { return false; }
  virtual double collisions_per_particle() const { return 0.0; }
  virtual void advance_to_collisions(double /*target*/) {
    throw EngineError(EngineError::Kind::kInvalid, name() + " has no collision clock: it needs shear");
  }
  virtual Snapshot<D> snapshot(unsigned fields) const = 0;
  /// Engine counters for summary.json (steps, rejected steps, neighbour-list builds, ...).
  virtual std::map<std::string, double> counters() const = 0;
  /// The components the engine built (recorded in summary.json).
  virtual std::vector<std::string> components() const = 0;
  /// The lever at every step (for d𝓛/dγ between collisions, paper Eq. (20)); engines without
  /// contact events record nothing. take_lever_trace() hands over and clears what was recorded.
  virtual void enable_lever_trace() {}
  virtual std::vector<LeverTracePoint> take_lever_trace() { return {}; }
  /// Drops what save_state() does not hold (solver caches: a factor, a held solution), so that
  /// the run continues with the same numbers whether or not it is resumed from the state saved
  /// next. The runner calls it just before save_state().
  virtual void restart_point() {}
  /// Complete dynamic state, for bit-identical continuation (after restart_point()).
  virtual void save_state(std::ostream& out) const = 0;
  virtual void load_state(std::istream& in) = 0;
};

}  // namespace jamscale::sim
