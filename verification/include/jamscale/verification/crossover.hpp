#pragma once
/// \file crossover.hpp
/// The viscous → inertial crossover of a flow curve (Table 1, General, γ_ε̇; paper Eq. (co)):
/// at each packing fraction a ladder of shear rates, and the rate ε̇_{v→i} where the power the
/// solvent drag dissipates equals the power the contacts (dashpots) dissipate — the power
/// balance's own definition of the crossover, measured directly. A claim's tier spec with a
/// `crossover` table turns its campaign points into one derived point per packing fraction,
/// which the ordinary fit (claim_fit.hpp) then takes: ε̇_{v→i} against φ.
///
/// Per packing fraction (the points grouped by the spec's x):
/// - R = first/second (e.g. P_drag/P_contacts) at every rate, its relative error the two
///   means' relative errors in quadrature (as if independent: one run gives both);
/// - ε̇_{v→i}: ln R interpolated linearly in ln ε̇ between the two rates that bracket R = 1
///   (R falls with the rate: drag dominates slow flows); its error by the delta method from the
///   two R's; a ladder that does not bracket R = 1 gives no point (listed, with its R range);
/// - σ_{v→i}: ln σ interpolated at ln ε̇_{v→i} (the theory: independent of φ);
/// - the intersection of the asymptotes, η_v ε̇ = B ε̇²: η_v = σ/ε̇ at the lowest rate, B = σ/ε̇²
///   at the highest, ε̇_× = η_v/B — the other definition, compared (it is an asymptote only where
///   R at the lowest rate is ≫ 1 and at the highest ≪ 1: both R's are recorded).

#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "jamscale/verification/claim_fit.hpp"
#include "jamscale/verification/claims.hpp"

namespace jamscale::verification {

/// The derived points (ids "<x>=<value>") with observables x, `crossover_rate`,
/// `crossover_stress` and `asymptote_crossover_rate`, and the per-group detail for the report.
struct CrossoverPoints {
  std::vector<PointObservables> points;
  std::vector<std::string> ids;
  nlohmann::json detail = nlohmann::json::array();
  std::vector<std::string> unbracketed;  ///< groups without R = 1 inside the ladder, with R's range
};

/// Pure: the spec's points (those named in spec.points), grouped by spec.x; throws
/// VerificationError when a point lacks an observable the crossover needs.
CrossoverPoints crossover_points(const ClaimTierSpec& spec, const std::vector<PointObservables>& points);

}  // namespace jamscale::verification
