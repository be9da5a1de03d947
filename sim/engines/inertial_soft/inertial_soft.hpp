#pragma once
/// \file inertial_soft.hpp
/// Spring–dashpot DEM of frictionless soft disks (2D) or spheres (3D) under simple shear in a
/// Lees–Edwards box (PHYSICS.md §2, inertial-soft; the frictionless simulations of Table 1,
/// e.g. Peyneau & Roux 2008). Particle masses m_i = ρ v_i. On every overlapping pair (overlap
/// δ = d_ij − r_ij > 0, normal n_ij from i to j, normal relative velocity v_n = −δ̇)
///
///     f_ij = k δ − η_ij v_n,   η_ij = 2 ζ √(k m_ij),   ζ = −ln e/√(π² + ln² e),
///
/// m_ij = m_i m_j/(m_i + m_j), so that every pair has the restitution e and the contact time
/// t_c = π/(ω0 √(1 − ζ²)), ω0 = √(k/m_ij) (contact_law.hpp, UniformRestitutionSpringDashpot).
/// The force is not clipped at zero: at the end of a contact the dashpot may pull, as the
/// analytic e and t_c assume. An optional drag against the affine flow, −ξ (V_i − ε̇ y_i x̂),
/// makes it the viscous + inertial model of the crossover (paper Sec. V).
///
/// Integrator: velocity Verlet with a fixed step dt = t_c,min/contact_steps, t_c,min the contact
/// time of the lightest pair (the two smallest particles). The dashpot and the drag at the end of
/// a step need the velocity there, which the second half-kick is computing: they are fed the
/// predicted velocity Ṽ = V_{n+1/2} + dt F_n/(2m) (= V_n + dt F_n/m, error O(dt²)), so the
/// scheme stays second order; with e = 1 and no drag it is plain velocity Verlet.
/// Velocities are total (lab) velocities; a particle that crosses the sheared y boundary has its
/// x velocity changed by ∓ε̇ L_y with its position (box.hpp, wrap()). The last step before a
/// strain target is shortened to land on it.
///
/// Energy balance over the interval of each advance_to_strain() (INTERFACE.md observables):
///
///     W_shear = W_baro + ΔE_kin + ΔE_elastic + D_dashpot + D_drag   (W_baro = 0 at constant
///     volume),
///
/// E_kin = Σ m |u|²/2 with u = V − ε̇ y x̂ (continuous across the boundary), E_elastic = Σ k δ²/2,
/// W_shear the trapezoidal time integral of the stress power ε̇ Ω σ (σ = −σ_xy, contact part
/// from the forces as applied, kinetic part −Σ m u_x u_y/Ω), D_dashpot of Σ η_ij ṽ_n v_n (the
/// dashpot force as applied times the pair's normal velocity at the end of the step), D_drag of
/// ξ Σ ũ·u. With the powers taken at the step ends, the trapezoid differs from the kicks of the
/// scheme by telescoping terms and by O(dt²) per contact event (the dashpot force jumps at the
/// start and end of a contact), so the residual is O(dt²) (tested: it shrinks 4× when dt halves).
///
/// Pressure control (the shared barostat, barostat.hpp, as overdamped-soft and -hard): the box
/// dilates isotropically, every length at d ln L/dt = a = ė/d with ė = (ε̇/Δγ_p)(p/p_t − 1), p
/// the instantaneous total pressure (contacts as applied + kinetic), a held over a step and set
/// at the end of the one before, the law solved linearly implicitly (settle_dilation()). The
/// particles follow the dilation as part of the stream: with u the velocity relative to
/// V_s(r) = ε̇ y x̂ + a r,
///
///     dr/dt = u + V_s(r),   m du/dt = F − m ε̇ u_y x̂ − m a u   (g-SLLOD),
///
/// and the dashpot sees the pair's full normal velocity, v_n = (u_j − u_i + ε̇ r_y x̂ + a r)·n.
/// Then dE/dt = ε̇ Ω σ − ė Ω p − (dashpot) − (drag) exactly: the barostat takes
/// W_baro = ∫ ė Ω p dt, −p dΩ with the instantaneous p. The step is the symmetric splitting
/// kick(dt/2) · dilate(dt/2) · drift(dt) · dilate(dt/2) · kick(dt/2) (dilate: r and L × e^{a τ}, u
/// × e^{−a τ}, exact for the frozen a), so it stays second order and takes one force evaluation per
/// step.
///
/// Hertzian contacts (params.hertz): f_ij = k δ^{3/2} − η_ij δ^{1/4} v_n, η_ij = α(e) √(k m_ij)
/// (contact_law.hpp, UniformRestitutionHertzDashpot: Tsuji's dashpot, the one whose restitution
/// is the same at every impact speed, so every pair and every impact has e), elastic energy
/// (2/5) k δ^{5/2}. A Hertzian contact lasts longer the softer the impact, t_c ∝ δ_max^{−1/4}:
/// the step is dt = t_c(δ_max)/contact_steps with t_c(δ_max) the duration of the lightest pair's
/// collision whose largest overlap is numerics.max_overlap, the largest the run accepts, so that
/// every contact the run can have is resolved by at least contact_steps steps. A step above half
/// the stable step of the law linearized at that overlap is refused (inertial_soft_step_problem;
/// e = 0.01 needs 30 steps). The barostat's stiffness term takes the tangent
/// stiffness (3/2) k δ^{1/2} of each contact. contact_time_resolution is then t_c at the
/// interval's largest overlap over dt (≥ contact_steps).
///
/// Limits (EngineError): a non-finite state, or an overlap above numerics.max_overlap (armed once
/// the largest overlap is below it).
///
/// Friction (μ_p > 0; friction.hpp): a Cundall–Strack tangential spring with a Coulomb limit,
/// the particles' rotations (ω kicked with the torques in the same half-kicks), E_kin with
/// Σ I ω²/2, E_elastic with Σ k_t |ξ|²/2, the slip dissipation D_friction in the balance, the
/// shear power with the full contact force (−ε̇ Σ F_x r_y). At μ_p = 0 none of it runs.

#include <cstdint>
#include <limits>
#include <vector>

#include "engines/inertial_soft/defaults.hpp"
#include "engines/inertial_soft/friction.hpp"
#include "jamscale/sim/barostat.hpp"
#include "jamscale/sim/contact_law.hpp"
#include "jamscale/sim/engine.hpp"
#include "jamscale/sim/neighbor_list.hpp"
#include "jamscale/sim/particles.hpp"

namespace jamscale::sim {

class StateWriter;
class StateReader;

/// The engine's parameters. Defaults are the scene keys' (defaults.hpp).
struct InertialSoftParams {
  double stiffness = inertial_soft_defaults::kStiffness;      ///< k
  double restitution = inertial_soft_defaults::kRestitution;  ///< e ∈ [kMinRestitution, 1]
  double drag = inertial_soft_defaults::kDrag;                ///< ξ ≥ 0
  double shear_rate = 0.0;  ///< ε̇ ≥ 0 (0 only in code: advance_time(); scenes shear)
  double contact_steps = double(inertial_soft_defaults::kContactSteps);  ///< t_c,min/dt
  double skin = inertial_soft_defaults::kSkin;                           ///< Verlet skin, d_s
  double max_overlap = inertial_soft_defaults::kMaxOverlap;  ///< stop above this overlap, d_s
  bool pressure_control = false;  ///< the box dilates to hold target_pressure (barostat.hpp)
  double target_pressure = 0.0;   ///< p_t > 0 (pressure control)
  double pressure_relaxation_strain = inertial_soft_defaults::kPressureRelaxationStrain;  ///< Δγ_p
  /// Hertzian contacts, f = k δ^{3/2} − η_ij δ^{1/4} v_n (UniformRestitutionHertzDashpot),
  /// instead of the linear spring–dashpot.
  bool hertz = false;
  double friction = inertial_soft_defaults::kFriction;  ///< μ_p ≥ 0 (0: frictionless)
  double tangential_stiffness_ratio = inertial_soft_defaults::kTangentialStiffnessRatio;  ///< k_t/k
};

/// The largest step for which the scheme above is stable on one pair of reduced mass m with
/// spring k and damping ratio ζ (spectral radius of its linear step map ≤ 1, by bisection):
/// 2/ω0 at ζ = 0 (velocity Verlet), smaller with the dashpot.
double inertial_soft_stable_step(double stiffness, double damping_ratio, double reduced_mass);

/// The shortest contact of a pair of reduced mass m under `params`' law: the linear t_c, or the
/// Hertzian collision whose largest overlap is params.max_overlap. dt = that/contact_steps.
double inertial_soft_contact_time(const InertialSoftParams& params, double reduced_mass);
/// The stable step of the scheme on that pair (Hertz: the law linearized at params.max_overlap,
/// tangent stiffness (3/2) k δ^{1/2} and dashpot η δ^{1/4}).
double inertial_soft_stable_step(const InertialSoftParams& params, double reduced_mass);
/// Why params.contact_steps is refused for the lightest pair of reduced mass m ("" if it is not):
/// below kMinContactSteps, or a step dt = t_c/contact_steps above half the stable step (which
/// the linear law cannot reach for an accepted e, defaults.hpp, but a Hertzian one can: its
/// t_c(max_overlap)/dt_stable is 3.05 at e = 0.5 and 14.7 at e = 0.01).
std::string inertial_soft_step_problem(const InertialSoftParams& params, double reduced_mass);

template <int D>
class InertialSoft final : public Engine<D> {
 public:
  /// `particles` carry positions, total velocities and masses (random_particles: ρ v_i).
  InertialSoft(Particles<D> particles, LeesEdwardsBox<D> box, const InertialSoftParams& params);

  std::string name() const override;
  void advance_to_strain(double target) override;
  /// Advances by a time `duration` (at any shear rate, 0 included): the tests' clock.
  void advance_time(double duration);
  double strain() const override { return box_.strain(); }
  Snapshot<D> snapshot(unsigned fields) const override;
  std::map<std::string, double> counters() const override;
  std::vector<std::string> components() const override;
  void save_state(std::ostream& out) const override;
  void load_state(std::istream& in) override;

  const LeesEdwardsBox<D>& box() const { return box_; }
  double time() const { return time_; }
  double step() const { return dt_; }
  double shortest_contact_time() const { return tc_min_; }
  const Particles<D>& particles() const { return particles_; }
  /// E_kin (relative to the affine flow) + E_elastic now.
  double kinetic_energy() const;
  double elastic_energy() const { return elastic_energy_; }

  /// The instantaneous total pressure p = tr σ/d (contacts as applied + kinetic).
  double pressure() const;
  /// ė = d ln Ω/dt in effect for the next step (0 at constant volume).
  double volume_rate() const { return double(D) * dilation_; }

  /// The energy terms of the interval since the last advance began.
  struct EnergyBalance {
    double shear_work = 0.0, dashpot = 0.0, drag = 0.0;  ///< W_shear, D_dashpot, D_drag
    double barostat_work = 0.0;                          ///< W_baro = ∫ ė Ω p dt
    double friction = 0.0;                               ///< D_friction (Coulomb slip)
    double kinetic_change = 0.0, elastic_change = 0.0;   ///< ΔE_kin, ΔE_elastic
    double residual = 0.0;  ///< W − W_baro − ΔE_kin − ΔE_elastic − D_dashpot − D_drag − D_fric
    double scale = 0.0;     ///< |W| + |W_baro|, or E_kin + E_elastic + D when both are 0
  };
  EnergyBalance energy_balance() const;
  /// The angular velocities (empty at μ_p = 0).
  const std::vector<friction::Spin<D>>& spins() const { return spin_; }
  /// Sets the angular velocity of particle i (μ_p > 0; the tests' initial conditions).
  void set_spin(std::size_t i, const friction::Spin<D>& w) { spin_.at(i) = w; }

 private:
  /// A contact of the current state, as the forces were applied.
  struct AppliedContact {
    std::uint32_t i, j;
    Vec<D> branch;  ///< r_ij, minimum image
    double distance, overlap;
    double force;          ///< k δ − η_ij ṽ_n (total, > 0 repulsive)
    double dashpot_force;  ///< −η_ij ṽ_n
    double damping;        ///< η_ij
  };
  /// The step powers at the current state (for the trapezoids), split so that the dilation
  /// rate a of either adjacent step can be applied: dashpot power = dashpot + a · dashpot_dilation,
  /// barostat power ė Ω p = a · virial.
  struct Powers {
    double shear = 0.0, dashpot = 0.0, drag = 0.0;
    double dashpot_dilation = 0.0;  ///< −Σ_c f_dashpot r_c
    double virial = 0.0;            ///< d Ω p = Σ_c f_c r_c + Σ_i m_i |u_i|²
  };
  /// The dashpot power of `p` with dilation rate a.
  static double dashpot_power(const Powers& p, double a) {
    return p.dashpot + a * p.dashpot_dilation;
  }
  /// Pressure control: sets a = ė/d for the next step from the state just computed (forces with
  /// the dashpots fed the predicted velocities, `predicted_peculiar` relative to the flow, and the
  /// previous a), solving the barostat law linearly implicitly (see the .cpp), and changes the
  /// dashpot forces to the new a.
  void settle_dilation(const VecArray<D>& predicted_peculiar);
  /// r and L × e^{a τ}, u × e^{−a τ} (the dilation's exact flow at frozen a).
  void dilate(double a, double tau);
  void one_step(double dt);
  /// Forces at the current positions with the dashpot and drag fed the predicted velocities,
  /// given relative to the flow (`predicted_peculiar`, ũ = Ṽ − ε̇ y x̂, as every use takes them);
  /// fills force_, contacts_ and elastic_energy_. `travel` bounds every particle's displacement
  /// since the last call, `crossings` says whether one crossed the sheared boundary
  /// (NeighborList::update; +inf: unknown), `peculiar_travel` every particle's displacement
  /// relative to the flow, dt |u|max (+inf: unknown).
  void compute_forces(const VecArray<D>& predicted_peculiar,
                      double travel = std::numeric_limits<double>::infinity(),
                      BoundaryCrossings crossings = BoundaryCrossings::kSome,
                      double peculiar_travel = std::numeric_limits<double>::infinity());
  /// The powers of the applied forces with the current velocities (the predicted ones, relative
  /// to the flow, as fed).
  Powers powers(const VecArray<D>& predicted_peculiar) const;
  /// The second half-kick, v += dt F/(2m), and then powers(predicted_peculiar) of the new
  /// velocities: the same numbers (powers() is its slow twin, compared in debug builds), with the
  /// particles' terms summed in the kick's pass and the contacts' static ones from contact_sums_.
  Powers kick_and_powers(double dt, const VecArray<D>& predicted_peculiar);
  Vec<D> peculiar(std::size_t i, const Vec<D>& v) const;
  /// u[i] = peculiar(i, v[i]) for every particle.
  void peculiar_into(VecArray<D>& u, const VecArray<D>& v) const;
  void start_interval();
  void check_overlap();
  // Friction (friction.hpp): called only at μ_p > 0.
  /// ω, torques and tangential states of a new engine (ω of the affine flow, ξ = 0).
  void start_friction();
  /// After the normal forces (and the dilation's dashpot change) of a step of length dt: carries
  /// each persisting contact's ξ over from previous_tangential_, increments and limits it, adds
  /// f_t to force_ and the torques to torque_, k_t |ξ|²/2 to elastic_energy_; returns the slip
  /// dissipation of the step.
  double apply_friction(double dt);
  /// ω += τ dt/(2 I) (a half-kick).
  void kick_spins(double half_dt);
  /// Σ I |ω|²/2.
  double rotational_energy() const;
  /// Σ_c f_t,x r_y: the tangential forces' part of −Ω σ_xy as the power needs it.
  double tangential_shear_virial() const;
  void save_friction(StateWriter& w) const;
  void load_friction(StateReader& r);

  Particles<D> particles_;
  LeesEdwardsBox<D> box_;
  InertialSoftParams params_;
  UniformRestitutionSpringDashpot law_;
  UniformRestitutionHertzDashpot hertz_law_;  ///< params.hertz
  double lightest_pair_mass_ = 0.0;
  Barostat barostat_;  ///< pressure control: ė from p (unused at constant volume)
  double cutoff_;
  double tc_min_ = 0.0, dt_ = 0.0;
  mutable NeighborList<D> neighbors_;
  std::vector<double> inverse_mass_;
  // Dynamic state.
  VecArray<D> force_;  ///< F_n as applied (needed by the next half-kick)
  std::vector<AppliedContact> contacts_;
  double elastic_energy_ = 0.0;
  double time_ = 0.0;
  Powers powers_;          ///< at the current state
  /// The contacts' terms of powers() that need no velocity, over contacts_ as applied, summed in
  /// contact order as powers() sums them (compute_forces(), settle_dilation()).
  struct ContactSums {
    double omega_sigma = 0.0;       ///< −Σ_c f r_x r_y/r
    double virial = 0.0;            ///< Σ_c f r
    double dashpot_dilation = 0.0;  ///< −Σ_c f_dashpot r
  };
  ContactSums contact_sums_;
  double dilation_ = 0.0;  ///< a = ė/d of the next step (settle_dilation; 0 at constant volume)
  /// 1 + G (B + dt C)/p_t of the last settle_dilation(): the factor by which the implicit
  /// solution divides the explicit law's ė (counter barostat_implicit_factor). Its dt C part ≫ 1
  /// (stiff particles) means the explicit law would overshoot: the pressure is then corrected
  /// in about one step; its B part is the dashpots' bulk viscosity, a real slowing down.
  double barostat_factor_ = 1.0;
  // Interval accumulators.
  double kinetic0_ = 0.0, elastic0_ = 0.0, time0_ = 0.0, strain0_ = 0.0;
  double shear_work_ = 0.0, dashpot_work_ = 0.0, drag_work_ = 0.0, barostat_work_ = 0.0;
  std::uint64_t interval_collisions_ = 0;
  // Counters.
  std::uint64_t steps_ = 0, collisions_ = 0;
  bool overlap_limit_armed_ = false;
  double max_overlap_ = 0.0;
  double interval_max_overlap_ = 0.0;  ///< the largest overlap since the interval began
  double total_dissipated_ = 0.0;  ///< D_dashpot + D_drag since the start (kCollisions)
  // Scratch.
  /// m_ij and the linear law's η_ij of each listed pair (by index in neighbors_.pairs()), for the
  /// list of build number pair_law_builds_.
  std::vector<double> pair_mass_, pair_damping_;
  std::vector<double> pair_contact2_;  ///< d_ij² of each listed pair (the overlap test)
  std::vector<double> pair_gap_;       ///< |r_ij| − d_ij of each listed pair at the list build
  /// A candidate pair as the force loop reads it, in one record: (i, j), its index k in the list,
  /// the factor of its reach (compute_forces()) and its d_ij².
  struct Candidate {
    std::uint32_t i, j, k;
    float reach_scale;  ///< ≤ 1/(2 (d_ij + skin))
    double contact2;
  };
  /// The listed pairs (in list order) with pair_gap_ ≤ candidate_level_: every pair that can
  /// overlap while the list's separation change bound stays below that level.
  std::vector<Candidate> candidates_;
  /// The candidates (by index in candidates_) that overlap this step, found by compute_forces()'s
  /// first pass.
  std::vector<std::uint32_t> overlapping_;
  /// Each candidate's reach: the relative-motion bound's value at which it could first overlap
  /// (compute_forces()); the candidates due for the overlap test this step (by index).
  std::vector<double> candidate_reach_;
  std::vector<std::uint32_t> tested_;
  std::vector<Candidate> previous_candidates_;  ///< scratch of the candidates' refresh
  std::vector<double> previous_reach_;
  double candidate_level_ = 0.0;
  double peculiar_travel_ = 0.0;  ///< Σ dt |u|max since the list build (+inf if unknown)
  double strain_at_build_ = 0.0;  ///< when pair_gap_ was measured
  bool gaps_at_build_ = false;    ///< pair_gap_ measured at the list's build itself
  std::uint64_t pair_law_builds_ = 0;
  VecArray<D> peculiar_;  ///< the predicted velocities relative to the flow, ũ
  mutable VecArray<D> powers_scratch_;  ///< powers(): the velocities relative to the flow, reused each step
  std::vector<AppliedContact> previous_contacts_;
  // Friction (μ_p > 0 only; empty otherwise).
  bool frictional_ = false;
  double tangential_stiffness_ = 0.0;  ///< k_t = r k
  std::vector<friction::Spin<D>> spin_, torque_;
  std::vector<double> inverse_inertia_;
  std::vector<friction::Tangential<D>> tangential_, previous_tangential_;  ///< by contacts_ index
  double friction_work_ = 0.0;  ///< D_friction of the interval
};

}  // namespace jamscale::sim
