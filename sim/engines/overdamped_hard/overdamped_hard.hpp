#pragma once
/// \file overdamped_hard.hpp
/// The Affine Solvent Model (paper Sec. VI; PHYSICS.md §2; Lerner, Düring, Wyart, CPC 184, 628
/// (2013), arXiv:1111.7225): overdamped frictionless hard particles dragged by an affinely sheared
/// solvent, with exact contact forces at every instant.
///
/// Velocities V_i = V_aff(R_i) + U_i (+ the dilation flow under pressure control), with
/// ξ U = Sᵀ f: the non-affine motion is what the contact forces f drive. On the touching pairs
/// (gap h < numerics.contact_gap) the forces solve the linear complementarity problem
///
///     f_c ≥ 0,   ḣ_c = (S V)_c ≥ 0,   f_c ḣ_c = 0,
///
/// by an active set: on the active contacts ḣ = 0 gives (S W Sᵀ + a aᵀ/ξ_Ω) f = −g + a Ω p_t/ξ_Ω,
/// W = 1/ξ here (the solver's weights are uniform), with g_c = ε̇ n_x r_y the affine closing rate;
/// a negative force leaves the set, a touching pair that would close joins it, until both
/// conditions hold (contact_solver.hpp factors S W Sᵀ; the rank-one dilation term enters by
/// Sherman–Morrison).
///
/// Pressure control: the box dilation rate ė = d ln Ω/dt is one more degree of freedom with drag
/// ξ_Ω = Ω p_t Δγ_p/ε̇, ξ_Ω ė = Ω (p − p_t), a_c = |r_c|/d its column of S — the barostat law
/// every engine uses (jamscale/sim/barostat.hpp: dilation_drag, power_balance_terms), here solved
/// implicitly with the forces; the gap restoration scales the box with the particles.
///
/// Steps: forward Euler between events, bounded by (i) the accuracy rule max_i |U_i| dt ≤
/// numerics.step_displacement d_s, (ii) the first closing of an approaching pair (landing at half
/// the contact gap), (iii) the target strain. After each step the active gaps (and any overlap) are
/// projected back to contact. Opening is the active set dropping a contact whose force has
/// reached zero. Power balance at every instant (constant volume): Ω σ ε̇ = ξ Σ|U|² to solver
/// precision; with the barostat, + ξ_Ω ė² + p_t Ω ė.
///
/// The pieces, each in its own file under sim/hard_contacts/:
///   contact_geometry.hpp   the touching pairs, branch vectors and gaps; S, S W Sᵀ, W Sᵀ f
///   factor_cache.hpp       which factor the solver holds and what it may serve (numerics.factor)
///   active_set_lcp.hpp     the contact forces: the complementarity problem by an active set
///   gap_restoration.hpp    the projection back to contact after each step
///   event_predictor.hpp    the first closing of an approaching pair within a step
///   contact_solver.hpp     the sparse (CHOLMOD) and dense factors of S W Sᵀ
/// and the barostat (jamscale/sim/barostat.hpp) for pressure control. This class composes them:
/// the step, its retries, the events, the counters and the checkpoint.
///
/// The warm start of each force solve is the last active set plus the pair the step landed. A
/// step whose gap restoration fails is retried from the same state, first with the contacts'
/// current gaps as targets, then with a quarter of the step.
///
/// Limits (EngineError): an overlap above numerics.max_overlap d_s (named pair); a network whose
/// closing rates stay incompatible with it (kJammed: at constant volume the jammed outcome); an
/// active set that does not settle; a restoration that fails after the retries; a non-finite
/// state.

#include <cstdint>
#include <memory>
#include <utility>

#include "engines/overdamped_hard/defaults.hpp"
#include "hard_contacts/active_set_lcp.hpp"
#include "hard_contacts/contact_geometry.hpp"
#include "hard_contacts/factor_cache.hpp"
#include "hard_contacts/gap_restoration.hpp"
#include "hard_contacts/hard_contact_counters.hpp"
#include "jamscale/sim/barostat.hpp"
#include "jamscale/sim/engine.hpp"
#include "hard_contacts/event_predictor.hpp"
#include "jamscale/sim/neighbor_list.hpp"
#include "jamscale/sim/particles.hpp"

namespace jamscale::sim {

struct OverdampedHardParams {
  double drag = overdamped_hard_defaults::kDrag;  ///< ξ
  double shear_rate = 0.0;                         ///< ε̇ > 0
  bool pressure_control = false;
  double target_pressure = 0.0;  ///< p_t (pressure control)
  double pressure_relaxation_strain = overdamped_hard_defaults::kPressureRelaxationStrain;  ///< Δγ_p
  /// largest non-affine displacement per step, units of d_s
  double step_displacement = overdamped_hard_defaults::kStepDisplacement;
  double contact_gap = overdamped_hard_defaults::kContactGap;  ///< pairs closer are candidates for contact
  double max_overlap = overdamped_hard_defaults::kMaxOverlap;  ///< stop above this overlap (units of d_s)
  double skin = overdamped_hard_defaults::kSkin;                ///< Verlet skin, units of d_s
  std::string solver = overdamped_hard_defaults::kSolver;       ///< "cholmod" | "dense"
  /// Between events: refactor every force solve (kFresh), precondition CG by the previous
  /// factor (kReuse), or choose by the cost of a factorization (kAuto: reuse where it takes more
  /// than kReuseFlopsPerEntry flops per entry of the factor, in practice 3D; factor_cache.hpp).
  using Factor = FactorPolicy;
  Factor factor = factor_policy_named(overdamped_hard_defaults::kFactor);
};

/// The gap (units of d_s) within which every pair must stay listed at every step: the contact
/// pattern's window and a step's landing reach (the solver, the touching pairs and the landing
/// search read only listed pairs). The engine needs skin > this; its list is rebuilt before a
/// pair not listed can come within d_max + this.
double listed_gap_guard(const OverdampedHardParams& params, double d_small, double d_max);

template <int D>
class OverdampedHard final : public Engine<D> {
 public:
  OverdampedHard(Particles<D> particles, LeesEdwardsBox<D> box, const OverdampedHardParams& params);

  std::string name() const override { return "overdamped-hard"; }
  void advance_to_strain(double target) override;
  double strain() const override { return box_.strain(); }
  Snapshot<D> snapshot(unsigned fields) const override;
  std::map<std::string, double> counters() const override;
  std::vector<std::string> components() const override;
  void save_state(std::ostream& out) const override;
  void load_state(std::istream& in) override;
  void restart_point() override;
  void enable_lever_trace() override { trace_on_ = true; }
  std::vector<LeverTracePoint> take_lever_trace() override { return std::exchange(trace_, {}); }

  const LeesEdwardsBox<D>& box() const { return box_; }
  const VecArray<D>& positions() const { return particles_.position; }

  /// The solution at the current configuration (tests compare back ends with it).
  struct Solution {
    std::vector<Pair> active;     ///< force-carrying contacts
    std::vector<double> force;    ///< f_c ≥ 0 on `active`
    std::vector<Vec<D>> branch;   ///< r_c on `active`
    VecArray<D> nonaffine;        ///< U_i
    double volume_rate = 0.0;     ///< ė (pressure control)
    double pressure = 0.0;
    double shear_stress = 0.0;    ///< −σ_xy
    double max_overlap = 0.0;     ///< largest overlap over all listed pairs, units of d_s
    double min_active_gap_rate = 0.0;  ///< min ḣ over touching pairs (≥ −tolerance)
    std::uint32_t worst_i = 0, worst_j = 0;
  };
  const Solution& solve_now() const;

 private:
  /// Everything counted, in one struct; kCounterTable (the .cpp) names each field once for
  /// counters() and the checkpoint.
  struct Counters {
    HardContactCounters contact;
    std::uint64_t steps = 0, closing_steps = 0, retried_steps = 0, contacts_opened = 0, contacts_closed = 0;
  };
  struct CounterRow;
  static const CounterRow kCounterTable[];
  /// The checkpoint's fields, declared once for save_state() and load_state(): visit(name, field)
  /// in the order they are written.
  template <class Self, class Pattern, class Visit>
  static void checkpoint_fields(Self& self, Pattern& pattern, Visit&& visit);

  /// The geometry of the current configuration (the neighbour list brought up to date); the
  /// solver's pattern is extended to its touching pairs where needed.
  void geometry(ContactGeometry<D>& g) const;
  double pattern_window() const;  ///< the gap below which a pair is a candidate of the pattern
  /// The force solve at `g` (the current configuration's geometry) into the held solution.
  const Solution& solve_at(const ContactGeometry<D>& g) const;
  /// Projects the positions so that the gaps of `pairs` return to those in `held`.
  void project(const std::vector<Pair>& pairs, const HeldGaps& held);
  void step(double max_dt);
  void check_power_balance(const Solution& s);
  void trace_point(const Solution& s);
  /// The step's length and the pair it lands (accuracy rule, first closing, target).
  Landing plan_step(const Solution& s, double max_dt) const;
  /// The target gaps of the step's contacts: the gaps they joined at (held_), and their gaps now;
  /// returns whether any differ.
  bool step_targets(const Solution& s, HeldGaps& held, HeldGaps& now) const;
  /// The Euler step of length dt and the restorations after it, into g (the next solve's
  /// geometry); retried from the same state, shorter, where a restoration fails. Returns the
  /// step's final length.
  double advance_and_restore(const Solution& s, double dt, HeldGaps& held, HeldGaps& now, bool rejoined,
                             ContactGeometry<D>& g);
  /// Pairs the step or its restoration pushed into overlap join the restored set, until none does.
  void restore_new_overlaps(std::vector<Pair>& pairs, const HeldGaps& held, ContactGeometry<D>& g);
  [[noreturn]] void fail_overlap(double overlap, std::uint32_t i, std::uint32_t j) const;

  Particles<D> particles_;
  LeesEdwardsBox<D> box_;
  OverdampedHardParams params_;
  Barostat barostat_;  ///< pressure control: the dilation drag and its power terms
  double cutoff_;
  mutable NeighborList<D> neighbors_;
  mutable FactorCache<D> cache_;
  mutable Counters counters_;
  mutable LcpSettings lcp_settings_;
  RestorationSettings restoration_settings_;
  mutable std::vector<Pair> active_;  ///< warm start of the next force solve
  mutable std::vector<Pair> near_;    ///< the pairs within the pattern window at the last geometry()
  /// The gap each contact of the last step's active set is held at (sorted by pair): the gap it
  /// had when it joined, so that the restoration's residual errors do not ratchet the targets.
  HeldGaps held_;
  mutable Solution solution_;
  mutable bool solution_valid_ = false;
  double time_ = 0.0;
  double d_small_ = 1.0;
  double d_mean_ = 1.0;
  bool trace_on_ = false;
  bool closed_since_trace_ = false;  ///< a contact was created since the last trace point
  std::vector<LeverTracePoint> trace_;
  double max_power_residual_ = 0.0;
};

}  // namespace jamscale::sim
