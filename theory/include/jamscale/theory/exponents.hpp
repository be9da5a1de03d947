#pragma once
/// \file exponents.hpp
/// Every exponent of the scaling theory of DeGiuli, Düring, Lerner & Wyart, PRE 91, 062206 (2015),
/// as a function of θe (see theta.hpp). Each function's value is the exponent of the relation *as
/// the paper writes it*: lever_vs_dz() is x in 𝓛 ∼ δz^x (a negative number), gamma_mu() is γ_μ in
/// δμ ∼ 𝓙^γ_μ. Functions are *derived* along the paper's chain of arguments (each body composes
/// earlier relations); the closed forms the paper prints are kept separately in the registry as
/// the twin that the tests compare against.
///
/// Notation: 𝓛 lever (Eq. (1)), δz = 2d − z, δμ = μ − μ_c, δφ = φ_c − φ, 𝓙 viscous number,
/// 𝓘 inertial number, ε_v velocity-decorrelation strain, ℓ_c correlation length, N particles.
/// All functions throw TheoryError for θe outside validate_theta_e().

#include <span>
#include <string_view>

namespace jamscale::theory {

// --- Sec. II: lever and coordination ------------------------------------------------------------

/// Eq. (16): characteristic force of the δz weakest extended contacts, f(δz) ∼ p δz^{1/(1+θe)}.
double weak_force_vs_dz(double theta_e);
/// Eq. (001)/(17): 𝓛 ∼ δz^{−(2+θe)/(1+θe)}, from virtual work Ω σ δε ∼ N δz δr f(δz) (Eq. (15)).
double lever_vs_dz(double theta_e);
/// Footnote to Eq. (17): the earlier variational result 𝓛 ∼ δz^{−(3+θ)/(2+2θ)} (Lerner, Düring,
/// Wyart PNAS 2012), where θ is θ_ℓ, the exponent of *all* weak forces (the argument assumed the
/// weakest contacts open). Superseded by lever_vs_dz() once extended contacts are distinguished.
double lever_vs_dz_variational(double theta_ell);

// --- Sec. III: coordination and stress anisotropy -----------------------------------------------

/// Eq. (8): force change in a contact for a stress-ratio increment, δf ∼ p δμ N^{1/2}: power of N.
double force_change_vs_N();
/// Eq. (12): smallest extended force, f_s ∼ p N^{−1/(1+θe)}: power of N.
double smallest_force_vs_N(double theta_e);
/// Eq. (4bis): δμ_N ∼ N^{−α_N} with α_N = 1/2 + 1/(1+θe), from δf(δμ_N) = f_s (Eqs. (8), (12)).
/// Table 1 writes δμ ∼ N^{−α_N}; this returns α_N (positive).
double alpha_N(double theta_e);
/// Eq. (10)/(13): δμ ∼ δz^{y_μ}; comparing Eq. (10) with Eq. (4bis) at δz ∼ 1/N gives y_μ = α_N.
double y_mu(double theta_e);
/// Eq. (002): δz ∼ δμ^{1/y_μ} = δμ^{(2+2θe)/(3+θe)}.
double dz_vs_dmu(double theta_e);
/// Eq. (6): 𝓛 ∼ δμ^x, x = (power of δz in 𝓛)·(power of δμ in δz) = −(4+2θe)/(3+θe).
double lever_vs_dmu(double theta_e);
/// Refs. During13/During14 (quoted before Eq. (6bis)): ℓ_c ∼ δz^{−1/2}.
double ell_vs_dz();
/// Eq. (6bis): ℓ_c ∼ δμ^{−(1+θe)/(3+θe)}.
double ell_vs_dmu(double theta_e);

// --- Sec. I: dissipation ------------------------------------------------------------------------

/// Eq. (2): η/η0 ∼ 1/𝓙 ∼ 𝓛² (viscous power balance): power of 𝓛 in η/η0.
double viscosity_vs_lever();
/// Eq. (2): 𝓛 ∼ 𝓙^{−1/2}.
double lever_vs_J();
/// Eq. (2): η/η0 ∼ 𝓙^{−1}.
double viscosity_vs_J();
/// Eq. (4): 𝓘 ∼ √ε_v / 𝓛 (inertial power balance): power of ε_v in 𝓘 (the power of 𝓛 is −1).
double inertial_number_vs_eps_v();
/// Eq. (4) with Eq. (7): 𝓘 ∼ 𝓛^{−2}, so 𝓛 ∼ 𝓘^{−1/2} (Table 1, Inertial, row 4).
double lever_vs_I();

// --- Sec. IV: strain scale ----------------------------------------------------------------------

/// Eq. (20): d𝓛/dε ∼ −𝓛^3 between collisions: the power, 3.
double dlever_dgamma_power();
/// Eq. (7): ε_v ∼ 𝓛^{−2}.
double eps_v_vs_lever();
/// Eq. (7) with Eq. (2): ε_v ∼ 𝓙 (Table 1, General, row 2).
double eps_v_vs_J();
/// Eq. (7) with Eq. (4): ε_v ∼ 𝓘.
double eps_v_vs_I();

// --- Sec. V: packing fraction -------------------------------------------------------------------

/// Eq. (21): δφ ∼ δμ (finite dilatancy argument): power 1.
double dphi_vs_dmu();
/// Eq. (coord): δz ∼ δφ^{1/y_μ}.
double dz_vs_dphi(double theta_e);
/// Eq. (6) with Eq. (21): 𝓛 ∼ δφ^{−(4+2θe)/(3+θe)}.
double lever_vs_dphi(double theta_e);
/// Eq. (6bis) with Eq. (21): ℓ_c ∼ δφ^{−γ_ℓ/γ_φ} (Table 1, Viscous, row 4).
double ell_vs_dphi(double theta_e);

// --- Constitutive exponents (Sec. I, Eqs. (0)–(06), and Table 1) --------------------------------

/// δμ ∼ 𝓙^{γ_μ}: from 𝓛 ∼ δμ^{x} (Eq. (6)) and 𝓛 ∼ 𝓙^{−1/2} (Eq. (2)). Closed form (3+θe)/(8+4θe).
double gamma_mu(double theta_e);
/// δφ ∼ 𝓙^{γ_φ} = γ_μ by Eq. (21).
double gamma_phi(double theta_e);
/// δμ ∼ 𝓘^{α_μ}: from Eq. (6) and 𝓛 ∼ 𝓘^{−1/2}. Closed form (3+θe)/(8+4θe).
double alpha_mu(double theta_e);
/// δφ ∼ 𝓘^{α_φ} = α_μ by Eq. (21).
double alpha_phi(double theta_e);
/// δz ∼ 𝓙^{γ_z} (Table 1; caption of Fig. fdmu: (1+θe)/(4+2θe)).
double gamma_z(double theta_e);
/// ℓ_c ∼ 𝓙^{−γ_ℓ} (Eq. (05)). Closed form (1+θe)/(8+4θe).
double gamma_ell(double theta_e);
/// ℓ_c ∼ 𝓘^{−α_ℓ} (Eq. (02)). Closed form (1+θe)/(8+4θe).
double alpha_ell(double theta_e);
/// Eq. (06)/(8bis): η/η0 ∼ δφ^{−1/γ_φ} = δφ^{−(8+4θe)/(3+θe)}.
double viscosity_vs_dphi(double theta_e);
/// Eq. (epsco)/(co): ε̇_{v→i} ∼ δφ^{γ_ε̇}, γ_ε̇ = −2·(power of δφ in 𝓛) = (8+4θe)/(3+θe) = 1/γ_φ.
double gamma_edot(double theta_e);

/// The paper's closed formula of an exponent, (a θe + b)/(c θe + d). Every θe-dependent exponent
/// of the paper has this Möbius form, so the formula can be inverted exactly (infer_theta_e) and
/// its limits on θe ∈ (−1, ∞) are known. θe-independent exponents have a = c = 0.
struct ClosedForm {
  double a, b, c, d;
  double operator()(double theta_e) const { return (a * theta_e + b) / (c * theta_e + d); }
  /// d/dθe of the formula: (ad − bc)/(cθe + d)².
  double derivative(double theta_e) const;
  /// θe at which the formula takes `value` (requires depends_on_theta()).
  double inverse(double value) const { return (b - value * d) / (value * c - a); }
  bool depends_on_theta() const { return a * d - b * c != 0.0; }
  /// Limit as θe → −1⁺ (±infinity at a pole) and as θe → +∞.
  double limit_at_minus_one() const;
  double limit_at_infinity() const;
};

/// One entry of the exponent registry: the INTERFACE.md key, the relation, the reference, the
/// derived value and the paper's closed form.
struct ExponentInfo {
  std::string_view key;        ///< e.g. "lever_vs_dz" (INTERFACE.md § Theory calculator)
  std::string_view relation;   ///< e.g. "𝓛 ∼ δz^x", x being the value
  std::string_view paper_ref;  ///< e.g. "Eq. (001)/(17)"
  double (*value)(double theta_e);
  ClosedForm closed_form;
};

/// Every exponent, in the order of INTERFACE.md's key list followed by the extra ones; the last
/// two are θe itself ("theta_e", closed form θe/1) and θ_ℓ = θe/(2+θe) ("theta_ell", the
/// marginal-stability relation, theta.hpp), so that a measured θe or θ_ℓ can be a claim's
/// prediction and `infer` can invert θ_ℓ.
std::span<const ExponentInfo> exponent_registry();
/// The entry for `key`, or nullptr.
const ExponentInfo* find_exponent(std::string_view key);

/// θe inferred from one measured exponent.
struct ThetaInference {
  double theta_e;        ///< the θe at which the exponent's formula equals the measured value
  double theta_e_error;  ///< 1σ, linear propagation: error / |d exponent / dθe|
  double theta_e_low;    ///< θe at value ∓ error (whichever bounds θe from below); −1 if outside
  double theta_e_high;   ///< θe at value ± error from above; +∞ if outside the formula's range
  double slope;          ///< d exponent / dθe at theta_e
  double range_low;      ///< the formula's range over θe ∈ (−1, ∞): (range_low, range_high)
  double range_high;
};

/// Inverts the closed form of `key` at `value` with 1σ `error` (≥ 0). Throws TheoryError for an
/// unknown key, a θe-independent exponent, a non-finite input, or a value outside the range the
/// formula takes on θe ∈ (−1, ∞) (the message gives that range).
ThetaInference infer_theta_e(std::string_view key, double value, double error);

}  // namespace jamscale::theory
