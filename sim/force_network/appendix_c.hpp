#pragma once
/// \file appendix_c.hpp
/// The algebra of paper Appendix C on a self-stress space, as pure functions of vectors (no
/// packing needed): the basis f1 (along the true forces), f2; the stress measures
/// p = ⟨f|r⟩/(D Ω), σ_xy = ⟨f|l⟩/Ω (Eqs. (A001)–(A002); the paper prints d/Ω in (A002), the trace
/// of Eq. (A000) over D gives 1/(D Ω)); the increment δf = β1 f1 + β2 f2 of a shear-stress step at
/// fixed pressure (Eqs. (A003)–(A004)), δf² (Eq. (A009)); and δμ_N exactly: the interval of μ
/// over which the family f = a f1 + b f2 at fixed ⟨f|r⟩ keeps every force non-negative.
///
/// Signs. |l⟩ is the paper's, l_c = (r_c·x̂)(n_c·ŷ), so ⟨f|l⟩/Ω is σ_xy of contact_stress
/// (observables.hpp). μ is INTERFACE.md's, μ = σ/p with σ = −σ_xy (positive under ε̇ > 0), so
/// δμ_N+ is the increase of the forward stress ratio that opens a contact. β1, β2 solve
/// (A003)–(A004) as printed, with δσ an increment of σ_xy.

#include <Eigen/Core>
#include <cstddef>
#include <cstdint>
#include <limits>
#include <string>
#include <vector>

namespace jamscale::sim {

/// Returned for "no such contact" (an unbounded end of the μ interval).
inline constexpr std::size_t kNoContact = std::numeric_limits<std::size_t>::max();

/// The orthonormal basis of Appendix C from a self-stress basis and the true forces.
struct ForceBasis {
  Eigen::VectorXd
      f1;  ///< unit, the normalized projection of f_true on the space (oriented with it)
  /// Orthonormal complement of f1 in the space (columns), each oriented so that ⟨f2|l⟩ ≥ 0:
  /// f2 is column 0 when the space has dimension 2; empty for dimension 1; all of it for > 2.
  Eigen::MatrixXd complement;
  double angle = 0.0;  ///< angle (rad) between f_true and its projection on the space
  bool valid = false;  ///< false when the space is empty or f_true ⟂ it
  std::string note;    ///< what was returned and why (dimension, degeneracies)
  Eigen::VectorXd f2() const {
    return complement.cols() > 0 ? complement.col(0) : Eigen::VectorXd();
  }
};
/// `space`: orthonormal columns spanning ker Sᵀ; `l` fixes the sign of the complement.
ForceBasis force_basis(const Eigen::MatrixXd& space, const Eigen::VectorXd& f_true,
                       const Eigen::VectorXd& l);

/// The forces of a one-dimensional space without f_true (isostatic).
struct IsostaticForces {
  Eigen::VectorXd f;           ///< the unit basis vector oriented so that Σ f > 0
  bool repulsive = false;      ///< every f_c > 0
  double min_over_mean = 0.0;  ///< min_c f_c / mean f_c
  std::string verdict;         ///< "repulsive network", "not a repulsive network: ...", or why none
};
IsostaticForces isostatic_forces(const Eigen::MatrixXd& space);

/// Appendix C on the pair (f1, f2) with the contact vectors r, l and the volume Ω.
struct AppendixC {
  double f1_r = 0, f1_l = 0, f2_r = 0, f2_l = 0;  ///< ⟨f1|r⟩, ⟨f1|l⟩, ⟨f2|r⟩, ⟨f2|l⟩
  double beta1 = 0, beta2 = 0;    ///< δf = β1 f1 + β2 f2 for δσ_xy = 1 at ⟨δf|r⟩ = 0
  double delta_f2 = 0;            ///< δf² = (β1² + β2²)/N_c (Eq. (A009)) for δσ_xy = 1
  double mu_f1 = 0;               ///< μ of f1: −D ⟨f1|l⟩/⟨f1|r⟩
  double mu_min = 0, mu_max = 0;  ///< the interval of μ with every force ≥ 0 (±∞ if unbounded)
  std::size_t opens_at_min = kNoContact, opens_at_max = kNoContact;  ///< the contact that vanishes
  double delta_mu_plus = 0, delta_mu_minus = 0;  ///< μ_max − μ(f1), μ(f1) − μ_min
  /// The forces at the ends (⟨f|r⟩ = ⟨f1|r⟩), empty at an unbounded end: the contact that opens
  /// there is at zero, every other ≥ 0.
  Eigen::VectorXd f_at_min, f_at_max;
  bool valid = false;  ///< false when f1 is not non-negative or ⟨f1|r⟩ ≤ 0 (no interval)
  std::string note;
};
/// f1 must be ≥ 0 with ⟨f1|r⟩ > 0 (the true forces); f2 any vector not parallel to f1.
AppendixC appendix_c(const Eigen::VectorXd& f1, const Eigen::VectorXd& f2, const Eigen::VectorXd& r,
                     const Eigen::VectorXd& l, double volume, int dimension);

/// Pressure p = ⟨f|r⟩/(D Ω) and σ_xy = ⟨f|l⟩/Ω (Eqs. (A001)–(A002)).
inline double network_pressure(const Eigen::VectorXd& f, const Eigen::VectorXd& r, double volume,
                               int dimension) {
  return f.dot(r) / (dimension * volume);
}
inline double network_sigma_xy(const Eigen::VectorXd& f, const Eigen::VectorXd& l, double volume) {
  return f.dot(l) / volume;
}

/// Spatial correlation of a force vector on the contact graph: the Pearson correlation of
/// (x_c, x_c′) over the pairs of distinct contacts sharing a particle, for x and for a
/// reference vector (a random one in the tests): f2 ≈ random predicts both ≈ 0.
double shared_particle_correlation(const Eigen::VectorXd& x, const std::vector<std::uint32_t>& i,
                                   const std::vector<std::uint32_t>& j, std::size_t particles);

}  // namespace jamscale::sim
