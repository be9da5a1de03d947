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
/// by an active set: on the active contacts ḣ = 0 gives (S Sᵀ/ξ + a aᵀ/ξ_Ω) f = −g + a Ω p_t/ξ_Ω,
/// with g_c = ε̇ n_x r_y the affine closing rate; a negative force leaves the set, a touching pair
/// that would close joins it, until both conditions hold (contact_solver.hpp factors S Sᵀ; the
/// rank-one dilation term enters by Sherman–Morrison).
///
/// Pressure control: the box dilation rate ė = d ln Ω/dt is one more degree of freedom with drag
/// ξ_Ω = Ω p_t Δγ_p/ε̇, ξ_Ω ė = Ω (p − p_t), a_c = |r_c|/d its column of S — the soft engine's
/// barostat law, here solved implicitly with the forces.
///
/// Steps: forward Euler between events, bounded by (i) the accuracy rule max_i |U_i| dt ≤
/// numerics.step_displacement d_s, (ii) the first closing of an approaching pair (landing at half
/// the contact gap), (iii) the target strain. After each step the active gaps (and any overlap) are
/// projected back to contact, δR = Sᵀ λ with S Sᵀ λ = −h (the restoring term for gap drift; one or
/// two solves with the step's factor). Opening is the active set dropping a contact whose force has
/// reached zero. Power balance at every instant (constant volume): Ω σ ε̇ = ξ Σ|U|² to solver
/// precision; with the barostat, + ξ_Ω ė² + p_t Ω ė.
///
/// The warm start is the last active set plus the pair the step landed; pivots are taken on the
/// unpolished forces where the violation is clear, and the settled set's forces are polished by
/// conjugate gradients on the exact operator, preconditioned by the factor (numerics.factor =
/// "reuse", and "auto" where factorizations are expensive: by the previous factor between
/// events). A state of self-stress at the fixed box (S Sᵀ singular) is solved with a regularized factor as the
/// preconditioner; an active set that cycles switches to Murty's least-index rule and then to
/// the regularized operator A + βI (counted: regularized_active_sets); a step whose gap
/// restoration fails is retried with a quarter of the step.
///
/// Limits (EngineError): an overlap above numerics.max_overlap d_s (named pair); a network whose
/// closing rates stay incompatible with it (kJammed: at constant volume the jammed outcome); an
/// active set that does not settle; a restoration that fails after the retries; a non-finite
/// state.

#include <cstdint>
#include <memory>
#include <utility>

#include "hard_contacts/contact_solver.hpp"
#include "jamscale/sim/engine.hpp"
#include "jamscale/sim/neighbor_list.hpp"
#include "jamscale/sim/particles.hpp"

namespace jamscale::sim {

struct OverdampedHardParams {
  double drag = 1.0;        ///< ξ
  double shear_rate = 0.0;  ///< ε̇ > 0
  bool pressure_control = false;
  double target_pressure = 0.0;              ///< p_t (pressure control)
  double pressure_relaxation_strain = 0.05;  ///< Δγ_p
  double step_displacement = 3e-3;  ///< largest non-affine displacement per step, units of d_s
  double contact_gap = 1e-6;        ///< pairs closer than this are candidates for contact
  double max_overlap = 1e-8;        ///< stop above this overlap (units of d_s)
  double skin = 0.3;                ///< Verlet skin, units of d_s
  std::string solver = "cholmod";   ///< "cholmod" | "dense"
  /// Between events: refactor every force solve (kFresh), precondition CG by the previous
  /// factor (kReuse), or choose by the cost of a factorization (kAuto: reuse where it takes more
  /// than kReuseFlopsPerEntry flops per entry of the factor, in practice 3D; see the .cpp).
  enum class Factor { kAuto, kFresh, kReuse };
  Factor factor = Factor::kAuto;
};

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
  struct Geometry {
    std::vector<Pair> touching;        ///< pairs with gap < contact_gap
    std::vector<Vec<D>> r;             ///< branch vectors of `touching`
    std::vector<double> gap;           ///< gaps of `touching`
    double min_gap = 0.0;              ///< over the pairs within the pattern window (∞ if none)
    std::uint32_t worst_i = 0, worst_j = 0;
  };
  void geometry(Geometry& g) const;
  /// Solves the complementarity problem on g.touching, starting from `active_` (warm start).
  void solve_lcp(const Geometry& g, Solution& s) const;
  /// Whether CG on the previous factor serves the force solves between events (numerics.factor).
  bool reuse_factor() const;
  std::uint64_t factor_state() const;  ///< changes whenever the solver's factor does
  double pattern_window() const;       ///< the gap below which a pair is a candidate of the pattern
  /// solve_lcp at `g` (the current configuration's geometry) into the held solution.
  const Solution& solve_at(const Geometry& g) const;
  /// Projects the positions so that the gaps of `pairs` return to the gaps in `held` (sorted by
  /// pair; the gaps the contacts joined at, clamped to [−max_overlap/2, contact_gap]) or to zero
  /// for pairs not listed (a few solves).
  void project(const std::vector<Pair>& pairs, const std::vector<std::pair<Pair, double>>& held);
  void step(double max_dt);
  [[noreturn]] void fail_overlap(double overlap, std::uint32_t i, std::uint32_t j) const;
  [[noreturn]] void throw_jammed(std::size_t contacts, std::size_t n) const;

  Particles<D> particles_;
  LeesEdwardsBox<D> box_;
  OverdampedHardParams params_;
  double cutoff_;
  mutable NeighborList<D> neighbors_;
  mutable std::unique_ptr<ContactSolver<D>> solver_;
  mutable std::vector<Pair> active_;      ///< warm start, and the pattern of the last factor
  mutable std::vector<Pair> factored_;    ///< the contacts of the current (exact) factor, in order
  mutable std::vector<Pair> pattern_;     ///< the solver's candidate pairs (its symbolic analysis)
  mutable std::vector<Pair> near_;        ///< the pairs within the pattern window at the last geometry()
  mutable std::uint64_t solve_serial_ = 0;   ///< counts solves
  mutable std::uint64_t factor_serial_ = 0;  ///< the solve whose normals the whole factor carries
  mutable bool restored_factor_ = false;  ///< the factor is the gap restoration's, of this configuration
  /// Under pressure control, the Sherman–Morrison pair the last force solve left: sm_z_ = P sm_c_
  /// for the factor of factored_ (P its inverse, sm_c_ the branch lengths of its contacts), valid
  /// while the solver's factor is unchanged (its factorization, row-update and analysis counts
  /// sum to sm_state_). The gap restoration starts from it instead of solving for it again.
  mutable Eigen::VectorXd sm_z_, sm_c_;
  mutable std::uint64_t sm_state_ = ~std::uint64_t(0);
  /// The gap each contact of the last step's active set is held at (sorted by pair): the gap it
  /// had when it joined, so that the restoration's residual errors do not ratchet the targets.
  std::vector<std::pair<Pair, double>> held_;
  mutable Solution solution_;
  mutable bool solution_valid_ = false;
  double time_ = 0.0;
  double d_small_ = 1.0;
  double d_mean_ = 1.0;
  bool trace_on_ = false;
  bool closed_since_trace_ = false;  ///< a contact was created since the last trace point
  std::vector<LeverTracePoint> trace_;
  // Counters.
  std::uint64_t steps_ = 0, closing_steps_ = 0, projections_ = 0, inexact_restorations_ = 0,
                retried_steps_ = 0, restoration_factorizations_ = 0;
  mutable std::uint64_t regularized_solves_ = 0, refinements_ = 0, regularized_lcps_ = 0;
  mutable std::uint64_t stale_factor_solves_ = 0, stale_factor_failures_ = 0, exact_cg_failures_ = 0;
  mutable bool factor_exact_ = false;  ///< the factor is of S Sᵀ/ξ (unregularized) for factored_
  mutable std::uint64_t lcp_iterations_ = 0, lcp_solves_ = 0, contacts_opened_ = 0, contacts_closed_ = 0;
  double max_power_residual_ = 0.0;
  double max_projection_ = 0.0;
};

}  // namespace jamscale::sim
