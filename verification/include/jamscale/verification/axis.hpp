#pragma once
/// \file axis.hpp
/// An axis of a claim's fit (claims.toml `x`, `y`) as a product of powers of a point's
/// observables and of the scene constants the point's summary fixes, e.g. Eq. (4)'s power balance
///
///     y = "shear_stress / (density * shear_rate^2 * mean_diameter^2)"    (σ/(ρ ε̇² ⟨d⟩²))
///     x = "lever^2 / velocity_decorrelation_strain"                      (⟨𝓛²⟩/ε_v)
///
/// Grammar: `expr = term {("*" | "/") term}`, `term = factor ["^" number]`,
/// `factor = name | "1" | "(" expr ")"`; a name is `[A-Za-z_][A-Za-z0-9_]*` (an observable of
/// summary.json, or one of the scene constants below); a number is a signed decimal
/// (`^-2`, `^0.5`). A name that appears twice has its powers added; a power that cancels to zero is
/// refused, as is an empty or constant-only expression.
///
/// Error of a product Π vᵢ^{pᵢ}: the delta method on the logarithm, relative errors added in
/// quadrature, σ/|y| = √Σ (pᵢ σᵢ/vᵢ)², which takes the factors' errors as independent.
/// summary.json carries each observable's block error only (no covariance between observables),
/// so nothing better can be done from it; the factors of one run are correlated (σ and 𝓛 rise
/// together in a burst), so this is an estimate whose sign of error is not known.

#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "jamscale/verification/claim_fit.hpp"

namespace jamscale::verification {

/// Parses an axis. Throws VerificationError naming the offending token and its position (the
/// caller adds the claim and key).
std::vector<ObservableTerm> parse_axis(const std::string& text);

/// True when the axis is one observable to the first power (a column of timeseries.tsv).
bool is_single_observable(const std::vector<ObservableTerm>& terms);

/// The axis's value at a point with its error (above); converged and window-tested only when
/// every factor is. Throws VerificationError naming the point and the token when the point has no
/// such observable.
Observed observed_axis(const PointObservables& p, const std::vector<ObservableTerm>& terms);

/// The scene constants an axis may name, for the error message of an unknown name.
inline constexpr const char* kSceneConstants = "density, shear_rate, mean_diameter";

/// Adds to `observables` the scene constants that the point's summary.json (`scene`) fixes, each
/// as {mean, error, error_converged = true, estimator}, unless an observable of that name exists:
/// - `density`: [model] density (exact);
/// - `mean_diameter` ⟨d⟩ of a random start: 1 (monodisperse); (n_s + n_l r)/N with
///   n_s = ⌊N/2⌋ small ones of diameter 1 and the rest r = size_ratio (bidisperse, exact: the
///   engines make exactly ⌊N/2⌋ small ones); (1 + r)/2 ± (r − 1)/√(12 N) (polydisperse: N
///   diameters uniform in [1, r], the error the spread of their mean). Left out for a snapshot
///   start (`[system] initial` a file: its diameters are not in the summary);
/// - `shear_rate` ε̇: [drive] shear_rate when given, else the rate the engine resolves from the
///   drive's dimensionless number at the target pressure p_t (Scene::resolved_shear_rate):
///   𝓘 √(p_t/ρ)/⟨d⟩ (`inertial_number`), 𝓙 p_t ⟨d⟩^{d−2}/ξ (`viscous_number`), error from ⟨d⟩'s.
void add_scene_constants(const nlohmann::json& summary, nlohmann::json& observables);

}  // namespace jamscale::verification
