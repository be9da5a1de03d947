#pragma once
/// \file contact_law.hpp
/// Contact laws, written once and shared by the engines that need them (STYLE.md): small
/// evaluators of the normal force on a pair given its overlap δ = d_ij − r_ij > 0 (and, for a
/// dissipative law, its normal relative velocity), separate from any equation of motion. The pair
/// loop (pair_loop.hpp) applies them to the listed pairs.
///
/// Sign conventions (INTERFACE.md § Conventions): f > 0 is repulsive; the normal n_ij = r_ij/|r_ij|
/// points from i to j; the normal relative velocity v_n = (V_j − V_i)·n_ij is negative while the
/// particles approach (the overlap grows at the rate δ̇ = −v_n).
///
/// Two kinds of law, told apart by the pair loop from their force() signature:
///   elastic      force(δ) and energy(δ) with f = dU/dδ      (HarmonicRepulsion, HertzRepulsion)
///   dissipative  force(δ, v_n)                              (LinearSpringDashpot)

#include <cmath>
#include <numbers>
#include <stdexcept>

namespace jamscale::sim {

/// Harmonic repulsion between overlapping particles: f = k δ for overlap δ = d_ij − r_ij > 0,
/// energy k δ²/2, f > 0 repulsive. The same law as the DEM (PHYSICS.md §2), so `stiffness` means
/// one thing everywhere.
struct HarmonicRepulsion {
  double stiffness;
  double force(double overlap) const { return stiffness * overlap; }
  double energy(double overlap) const { return 0.5 * stiffness * overlap * overlap; }
};

/// Hertzian repulsion: f = k δ^{3/2}, energy U = (2/5) k δ^{5/2}, so that f = dU/dδ. For spheres
/// of radii a_i, a_j and an elastic material k = (4/3) E* √(a_eff); here k is the scene's
/// `stiffness` as it stands (units of force per length^{3/2}).
struct HertzRepulsion {
  double stiffness;
  double force(double overlap) const { return stiffness * overlap * std::sqrt(overlap); }
  double energy(double overlap) const {
    return 0.4 * stiffness * overlap * overlap * std::sqrt(overlap);
  }
};

/// The linear spring–dashpot of DEM: f = k δ − γ_n v_n. For two particles of reduced mass
/// m_eff = m_i m_j/(m_i + m_j) the overlap obeys m_eff δ̈ + γ_n δ̇ + k δ = 0, a damped oscillator of
/// natural frequency ω_0 = √(k/m_eff) and damping ratio β = γ_n/(2√(m_eff k)) < 1. A contact that
/// starts at δ = 0 with approach speed v ends at δ = 0 after the contact time t_c = π/ω_d,
/// ω_d = ω_0 √(1 − β²), with the normal speed multiplied by the coefficient of restitution
///
///     e = exp(−π β / √(1 − β²)),   inversely   β = −ln e / √(π² + ln² e).
///
/// The force is not clipped at zero: near the end of a contact the dashpot may pull (f < 0), as
/// the formula for e assumes; an engine that clips f ≥ 0 gets a larger e than the formula says.
/// energy(δ) is the spring's elastic energy k δ²/2 (the dashpot stores none). With one γ_n for
/// all pairs, e depends on the pair's m_eff (three values in a bidisperse system): an engine that
/// wants one e for every pair builds the law per pair (from_restitution with the pair's m_eff).
struct LinearSpringDashpot {
  double stiffness;  ///< k
  double damping;    ///< γ_n ≥ 0

  /// The damping ratio β ∈ (0, 1) that gives restitution e ∈ (0, 1]; e = 1 gives β = 0.
  static double damping_ratio_for_restitution(double restitution) {
    if (!(restitution > 0.0 && restitution <= 1.0)) {
      throw std::invalid_argument("LinearSpringDashpot: restitution must be in (0, 1]");
    }
    const double log_e = std::log(restitution);
    return -log_e / std::sqrt(std::numbers::pi * std::numbers::pi + log_e * log_e);
  }
  /// The law with stiffness k whose head-on collision of two particles of reduced mass m_eff has
  /// restitution e: γ_n = 2 β √(m_eff k) with β = damping_ratio_for_restitution(e).
  static LinearSpringDashpot from_restitution(double stiffness, double restitution,
                                              double reduced_mass) {
    if (!(stiffness > 0.0) || !(reduced_mass > 0.0)) {
      throw std::invalid_argument("LinearSpringDashpot: stiffness and reduced mass must be > 0");
    }
    const double beta = damping_ratio_for_restitution(restitution);
    return {stiffness, 2.0 * beta * std::sqrt(reduced_mass * stiffness)};
  }

  double force(double overlap, double normal_velocity) const {
    return stiffness * overlap - damping * normal_velocity;
  }
  double energy(double overlap) const { return 0.5 * stiffness * overlap * overlap; }

  /// β = γ_n/(2√(m_eff k)) for a pair of reduced mass m_eff.
  double damping_ratio(double reduced_mass) const {
    return damping / (2.0 * std::sqrt(reduced_mass * stiffness));
  }
  /// e = exp(−π β/√(1 − β²)) for a pair of reduced mass m_eff; 0 when overdamped (β ≥ 1: the
  /// overlap then never returns to zero within the contact).
  double restitution(double reduced_mass) const {
    const double beta = damping_ratio(reduced_mass);
    return beta < 1.0 ? std::exp(-std::numbers::pi * beta / std::sqrt(1.0 - beta * beta)) : 0.0;
  }
  /// t_c = π/(ω_0 √(1 − β²)), ω_0 = √(k/m_eff): the duration of a binary contact (β < 1).
  double contact_time(double reduced_mass) const {
    const double beta = damping_ratio(reduced_mass);
    return std::numbers::pi / (std::sqrt(stiffness / reduced_mass) * std::sqrt(1.0 - beta * beta));
  }
};

/// The linear spring–dashpot with one restitution e for every pair: the dashpot of a pair of
/// reduced mass m_ij = m_i m_j/(m_i + m_j) is η_ij = 2 ζ √(k m_ij), with the damping ratio
/// ζ = −ln e/√(π² + ln² e) (LinearSpringDashpot::damping_ratio_for_restitution), so that every
/// pair, whatever its species, has the restitution e and the contact time
/// t_c = π/(ω0 √(1 − ζ²)), ω0 = √(k/m_ij). (A single γ_n for all pairs, or one scaled by a species
/// mass, gives each species pair another e.) e = 1 is the undamped spring (ζ = 0); e → 0 is
/// critical damping (ζ → 1), where t_c = √(π² + ln² e)/ω0 diverges logarithmically.
struct UniformRestitutionSpringDashpot {
  double stiffness;      ///< k
  double damping_ratio;  ///< ζ ∈ [0, 1)

  static UniformRestitutionSpringDashpot from_restitution(double stiffness, double restitution) {
    if (!(stiffness > 0.0)) {
      throw std::invalid_argument("UniformRestitutionSpringDashpot: stiffness must be > 0");
    }
    return {stiffness, LinearSpringDashpot::damping_ratio_for_restitution(restitution)};
  }
  /// The law of one pair: k and η_ij = 2 ζ √(k m_ij).
  LinearSpringDashpot pair(double reduced_mass) const {
    return {stiffness, 2.0 * damping_ratio * std::sqrt(stiffness * reduced_mass)};
  }
  /// t_c of a pair of reduced mass m_ij.
  double contact_time(double reduced_mass) const {
    return std::numbers::pi * std::sqrt(reduced_mass / stiffness) /
           std::sqrt(1.0 - damping_ratio * damping_ratio);
  }
};

/// The head-on collision of the Hertz law with the Tsuji dashpot, in units where it is universal.
/// For a pair of reduced mass m_ij, f = k δ^{3/2} − α √(k m_ij) δ^{1/4} v_n, and the lengths
/// L = (m_ij v²/k)^{2/5} and times T = L/v of an impact at speed v bring m_ij δ̈ = −f to
///
///     x'' = −x^{3/2} − α x^{1/4} x',   x(0) = 0, x'(0) = 1,
///
/// which holds no v: every impact speed has the same restitution e(α) and the same dimensionless
/// contact time τ(α) and largest overlap x_max(α) (Tsuji, Tanaka & Ishida, Powder Technol. 71,
/// 239 (1992)). hertz_dashpot_collision() integrates it to the separation, x = 0 again, in three
/// pieces chosen so that the integrand is smooth in each (δ^{1/4} and δ^{3/2} are not at δ = 0):
/// the approach in s = t^{1/4}, the middle in t, the separation in w = x^{1/4}, each with 2048
/// fixed RK4 steps (at α = 0 it gives the exact τ = (4/5) x_max B(2/5, 1/2) to 1e-12,
/// contact_law_test.cpp).
struct HertzDashpotCollision {
  double damping = 0.0;       ///< α
  double restitution = 1.0;   ///< e = −x'(τ)
  double contact_time = 0.0;  ///< τ, in units of T
  double max_overlap = 0.0;   ///< x_max, in units of L
};
/// Throws std::invalid_argument for α < 0 or an α whose separation is too slow to resolve
/// (e < 1e-6, α ≳ 2.1).
HertzDashpotCollision hertz_dashpot_collision(double damping);

/// Hertzian contacts with one restitution e for every pair and every impact speed (Tsuji et
/// al. 1992): f = k δ^{3/2} − η_ij δ^{1/4} v_n with η_ij = α √(k m_ij), α = α(e) solved from the
/// dimensionless collision above. k is the scene's `stiffness` as it stands (force per
/// length^{3/2}; HertzRepulsion). Unlike the linear law, a contact's duration depends on the
/// impact: t_c = τ √(m_ij/k) L^{−1/4} for a collision whose largest overlap is δ_max = x_max L,
/// shorter for harder impacts, so an engine takes its step from the largest overlap it accepts.
struct UniformRestitutionHertzDashpot {
  double stiffness = 0.0;          ///< k
  HertzDashpotCollision unit;      ///< α and the dimensionless collision of e

  /// α(e) for e ∈ [1e-4, 1] by regula falsi on hertz_dashpot_collision() (|e(α) − e| ≤ 1e-13);
  /// below 1e-4 the slow separation is not resolved (refused).
  static UniformRestitutionHertzDashpot from_restitution(double stiffness, double restitution);

  /// The dashpot coefficient of a pair at overlap δ: η_ij δ^{1/4} (f_dashpot = −that × v_n).
  double dashpot(double overlap, double reduced_mass) const {
    return unit.damping * std::sqrt(stiffness * reduced_mass) * std::sqrt(std::sqrt(overlap));
  }
  double spring(double overlap) const { return stiffness * overlap * std::sqrt(overlap); }
  double energy(double overlap) const {
    return 0.4 * stiffness * overlap * overlap * std::sqrt(overlap);
  }
  /// df/dδ of the spring, (3/2) k δ^{1/2}.
  double tangent_stiffness(double overlap) const { return 1.5 * stiffness * std::sqrt(overlap); }
  /// The duration of a collision of a pair of reduced mass m whose largest overlap is δ_max.
  double contact_time_at_overlap(double reduced_mass, double max_overlap) const {
    const double length = max_overlap / unit.max_overlap;
    return unit.contact_time * std::sqrt(reduced_mass / stiffness) / std::sqrt(std::sqrt(length));
  }
  /// The duration and the largest overlap of an impact at normal speed v.
  double contact_time(double reduced_mass, double speed) const {
    return unit.contact_time * impact_length(reduced_mass, speed) / speed;
  }
  double max_overlap(double reduced_mass, double speed) const {
    return unit.max_overlap * impact_length(reduced_mass, speed);
  }
  /// L = (m v²/k)^{2/5}.
  double impact_length(double reduced_mass, double speed) const {
    return std::pow(reduced_mass * speed * speed / stiffness, 0.4);
  }
};

}  // namespace jamscale::sim
