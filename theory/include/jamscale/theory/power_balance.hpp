#pragma once
/// \file power_balance.hpp
/// The viscous → inertial crossover of Sec. V (paper Eqs. (p), (co), (vis)). Power injected per
/// particle, (Ω/N) σ ε̇, balances the dissipation per particle
///
///     P/N = C1 η0 D^{d−2} V_r² + C2 M ε̇ V_r² / ε_v,   V_r = 𝓛 ε̇ D,  ε_v = 𝓛^{−2} (Eq. (7)),
///
/// i.e. C1 η0 D^d 𝓛² ε̇² + C2 M D² 𝓛⁴ ε̇³ (Eq. (p) with the factors of D the paper leaves implicit by
/// setting D = 1). Hence, with n = N/Ω = φ/(v_d D^d) and M = ρ v_d D^d (v_d = π/4 in 2D, π/6 in 3D):
///
///     ε̇_{v→i} = C1 η0 D^{d−2} / (C2 M 𝓛²)                                        (Eq. (co))
///     η/η0     = n C1 D^d 𝓛² · f(ε̇/ε̇_{v→i}),   f(x) = 1 + x                      (Eq. (vis))
///     σ_{v→i}  = η(ε̇_{v→i}) ε̇_{v→i} = 2 n C1² η0² D^{2d−2} / (C2 M),  independent of φ.
///
/// f → 1 as x → 0 (viscous plateau) and f ∼ x as x → ∞ (Bagnold, η ∝ ε̇). C1 and C2 are unknown
/// O(1) constants (they depend on particle shape, roughness and restitution); their defaults are 1.
/// 𝓛 is given directly or from δφ as 𝓛 = A δφ^{lever_vs_dphi(θe)} with an amplitude A (default 1).

#include <optional>

namespace jamscale::theory {

/// Inputs of the power balance. All must be finite and positive; dimension is 2 or 3; packing
/// fraction in (0, 1). Exactly one of `lever` and `delta_phi` is used: see lever_from().
struct PowerBalanceParams {
  int dimension = 2;
  double eta0 = 1.0;              ///< solvent viscosity η0
  double diameter = 1.0;          ///< particle diameter D
  double density = 1.0;           ///< particle mass density ρ
  double c1 = 1.0;                ///< viscous dissipation constant C1 (unknown, O(1))
  double c2 = 1.0;                ///< collisional dissipation constant C2 (unknown, O(1))
  double packing_fraction = 0.84; ///< φ, enters only through the number density n
  std::optional<double> mass;     ///< particle mass M; default ρ v_d D^d
};

/// Volume of one particle of diameter D: π D²/4 (2D) or π D³/6 (3D).
double particle_volume(int dimension, double diameter);

/// 𝓛 = amplitude · δφ^{lever_vs_dphi(θe)} (Eq. (6) with Eq. (21)). Throws for δφ ∉ (0, 1).
double lever_from_delta_phi(double theta_e, double delta_phi, double amplitude = 1.0);

/// Dissipated power per particle at strain rate ε̇, split into its two channels (Eq. (p)).
struct Dissipation {
  double viscous;      ///< C1 η0 D^d 𝓛² ε̇²
  double collisional;  ///< C2 M D² 𝓛⁴ ε̇³
};

/// The power balance at fixed lever 𝓛 (fixed φ). Validates its inputs once, at construction.
class PowerBalance {
 public:
  PowerBalance(const PowerBalanceParams& params, double lever);

  double lever() const { return lever_; }
  double mass() const { return mass_; }                      ///< M (default ρ v_d D^d)
  double number_density() const { return number_density_; }  ///< n = φ/(v_d D^d)

  Dissipation dissipation(double strain_rate) const;
  /// Eq. (co): the strain rate at which both channels dissipate equally.
  double crossover_rate() const;
  /// σ_{v→i} = η(ε̇_{v→i}) ε̇_{v→i}; independent of 𝓛, hence of φ.
  double crossover_stress() const;
  /// η/η0 as ε̇ → 0: n C1 D^d 𝓛².
  double viscous_plateau() const;
  /// Shear stress from power injected = dissipated: σ = n (P/N) / ε̇.
  double shear_stress(double strain_rate) const;
  /// η/η0 = σ/(η0 ε̇) = viscous_plateau() · f(ε̇/ε̇_{v→i}) (Eq. (vis)).
  double viscosity_ratio(double strain_rate) const;
  /// The scaling function of Eq. (vis): f(x) = 1 + x.
  static double scaling_function(double x);

 private:
  double check_rate(double strain_rate) const;
  PowerBalanceParams params_;
  double lever_;
  double mass_;
  double number_density_;
};

}  // namespace jamscale::theory
