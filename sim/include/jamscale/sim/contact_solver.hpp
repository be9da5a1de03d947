#pragma once
/// \file contact_solver.hpp
/// The linear algebra of the hard-particle engine (overdamped_hard.hpp): for a set of active
/// contacts c = (i, j, n_c) it factors the contact-space operator
///
///     A = S Sᵀ / ξ          (S δR)_c = n_c·(δR_j − δR_i),  n_c from i to j
///
/// and solves A x = b. S Sᵀ is the "contact stiffness" of the network: positive definite while the
/// active contacts are independent (no state of self-stress), singular when they are not.
///
/// Two back ends with one interface: CHOLMOD (sparse; factors S Sᵀ from S itself, keeping the
/// symbolic analysis while the contact set is unchanged) and a dense Eigen LLᵀ for small systems,
/// the reference the tests hold the sparse path to.
///
/// Singularity: a factorization that is not positive definite, or whose reciprocal condition
/// estimate (CHOLMOD's rcond, Eigen's from the diagonal of L) is below `kSingularRcond`, is
/// reported (factor() returns false): the caller decides (the engine reports a jammed state).

#include <Eigen/Core>
#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "jamscale/sim/vec.hpp"

namespace jamscale::sim {

/// An active contact for the solver: particles i, j and the unit normal from i to j.
template <int D>
struct SolverContact {
  std::uint32_t i, j;
  Vec<D> normal;
};

/// Below this reciprocal condition number S Sᵀ counts as singular: 1e-13 leaves three digits
/// above double round-off for the forces.
inline constexpr double kSingularRcond = 1e-13;

template <int D>
class ContactSolver {
 public:
  virtual ~ContactSolver() = default;
  virtual std::string name() const = 0;
  /// Factors A for these contacts (particles 0 … n−1). `same_pattern`: the contacts are the same
  /// pairs in the same order as at the last call (only the normals moved), so a sparse back end
  /// can keep its symbolic analysis. Returns false when A is singular (see above).
  /// `regularization` β adds β I to A (positive definite then even with a state of
  /// self-stress; used to restore gaps, never for the forces).
  virtual bool factor(const std::vector<SolverContact<D>>& contacts, std::size_t n, double drag,
                      bool same_pattern, double regularization = 0.0) = 0;
  /// x = A⁻¹ b with the last factor.
  virtual void solve(const Eigen::VectorXd& b, Eigen::VectorXd& x) = 0;
  /// Reciprocal condition estimate of the last factor.
  virtual double rcond() const = 0;
  std::uint64_t analyses() const { return analyses_; }
  std::uint64_t factorizations() const { return factorizations_; }
  std::uint64_t solves() const { return solves_; }

 protected:
  std::uint64_t analyses_ = 0, factorizations_ = 0, solves_ = 0;
};

/// "cholmod" or "dense".
template <int D>
std::unique_ptr<ContactSolver<D>> make_contact_solver(const std::string& kind);

}  // namespace jamscale::sim
