#pragma once
/// \file theta.hpp
/// The one number the whole theory rests on: θe, the exponent of the density of weak *extended*
/// contacts, P(f/p) ∼ (f/p)^θe (paper Eq. (08)). Every exponent in exponents.hpp is a function of
/// θe alone. Equation references throughout theory/ are the \label names of the paper's source,
/// ../shared/paper/degiuli-during-lerner-wyart-2015.tex, e.g. "Eq. (6bis)".

#include <span>
#include <stdexcept>
#include <string>
#include <string_view>

namespace jamscale::theory {

/// Thrown for input outside a formula's domain. The message says which quantity, its value and
/// the accepted range. The theory library never prints and never exits.
class TheoryError : public std::domain_error {
 public:
  using std::domain_error::domain_error;
};

/// θe measured in packings, 2D and 3D (Lerner, Düring, Wyart 2013; DeGiuli et al. 2014): 0.44.
inline constexpr double kThetaENumerics = 0.44;
/// θe from the infinite-dimension replica solution (Charbonneau et al. 2014/15, via DeGiuli et al.
/// 2014): 0.42311, printed by the paper as "0.423...".
inline constexpr double kThetaEReplica = 0.42311;

/// A named value of θe that the calculator and the paper checks accept in place of a number.
struct NamedThetaE {
  std::string_view name;    ///< "numerics" or "replica"
  double value;
  std::string_view source;  ///< where the value comes from
};

/// The named θe values, the default ("numerics") first.
std::span<const NamedThetaE> named_theta_e_values();

/// Returns θe unchanged if every formula of the theory is defined there, throws TheoryError
/// otherwise. Domain: finite θe > −1. At θe = −1 the weak-force density (Eq. (16)) cannot be
/// integrated from f = 0 and f(δz) ∼ p δz^{1/(1+θe)} has its pole; every other pole of the
/// exponents (θe = −2, −3) lies below.
double validate_theta_e(double theta_e);

/// Parses θe from text: a number ("0.44", "4.4e-1") or a name from named_theta_e_values().
/// Throws TheoryError naming the text and the accepted values.
double parse_theta_e(std::string_view text);

/// Validates θ_ℓ, the exponent of the full weak-force distribution P(f) ∼ f^θ_ℓ: finite, in
/// (−1, 1). θ_ℓ ≤ −1 is not integrable; θ_ℓ = 1 is the pole of the marginal-stability relation.
double validate_theta_ell(double theta_ell);

/// Marginal-stability relation θe = 2θ_ℓ/(1 − θ_ℓ) (paper footnote to Eq. (08), DeGiuli et al.
/// 2014).
double theta_e_from_theta_ell(double theta_ell);

/// Inverse of theta_e_from_theta_ell: θ_ℓ = θe/(2 + θe).
double theta_ell_from_theta_e(double theta_e);

}  // namespace jamscale::theory
