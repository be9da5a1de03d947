#pragma once
/// \file packing_forces.hpp
/// The small-force exponents of a packing ensemble, measured from its packings' forces.tsv
/// (sim: engines/quasistatic/network_summary.hpp): θe from the extended contacts and θ_ℓ from
/// the localized ones, by each of the two rules that class them (buckler, response), fitted by
/// analysis::small_force_exponent (the cumulative distribution of f/⟨f⟩ at small force, the
/// bootstrap over packings; force_distribution.hpp states the window and the errors).
///
/// These are ensemble quantities (a fit over all packings' pooled forces, not a mean of
/// per-packing numbers), so the packing runner cannot write them as the means of packings.tsv;
/// the verification computes them from the files and adds them to the point's observables
/// under the names
///     theta_e_buckler, theta_ell_buckler, theta_e_response, theta_ell_response,
/// each {mean (θ), error (σ), samples (packings), error_converged, estimator, ...}: the shape of
/// the engines' observables, so a claim reads them like any other (model "mean" over the sizes).
/// A fit that cannot be made, or a cumulative that is not a power law, gives mean = null and a
/// `reason` (the claim is then undetermined and says why).

#include <filesystem>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

namespace jamscale::verification {

/// One packing's forces.tsv: f/⟨f⟩ and the two classes of each backbone contact.
struct PackingForces {
  std::vector<double> force_over_mean;
  std::vector<char> buckler;   ///< 'e' extended, 'l' localized
  std::vector<char> response;  ///< 'e', 'l', or '-' (the rule did not apply)
};

/// Parses a forces.tsv; throws VerificationError naming the file and line when it is malformed.
PackingForces read_packing_forces(const std::filesystem::path& file);

/// The four observables above from the packings of one ensemble. Pure (no files).
nlohmann::json force_exponent_observables(const std::vector<PackingForces>& packings);

/// The empirical cumulative C(x) = (rank − 1/2)/n of f/⟨f⟩ of each class ("extended",
/// "localized") by `rule` ("buckler" | "response"), pooled over the packings, at up to `points`
/// ranks evenly spaced in log rank (the figure of P(f)): {class: [[x, C], …]}.
nlohmann::json cumulative_curves(const std::vector<PackingForces>& packings, const std::string& rule,
                                 std::size_t points = 60);

/// The packings' forces.tsv files of a finished packing point (RUN/packings/<k>/forces.tsv, in
/// order; packings without the file, which did not converge or computed no classes, are left
/// out), read.
std::vector<PackingForces> read_ensemble_forces(const std::filesystem::path& point_dir);

}  // namespace jamscale::verification
