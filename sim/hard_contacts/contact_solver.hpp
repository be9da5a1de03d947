#pragma once
/// \file contact_solver.hpp
/// The linear algebra of the hard-particle engine (overdamped_hard.hpp): for a set of active
/// contacts c = (i, j, n_c) it factors the contact-space operator
///
///     A = S W Sᵀ + β I      (S δR)_c = n_c·(δR_j − δR_i),  n_c from i to j,
///     W = diag(w_i ⊗ I_D),  w_i = ω_i / ξ
///
/// (contact_geometry.hpp) and solves A x = b. S W Sᵀ is the "contact stiffness" of the network:
/// positive definite while the active contacts are independent (no state of self-stress),
/// singular when they are not. β ≥ 0 is an optional regularization. The weights are a mobility
/// per particle: 1/ξ for the overdamped engine (ω_i = 1, the default: A = S Sᵀ/ξ + βI), 1/m_i
/// for contact dynamics with masses, whatever a force network needs. Internally the factored
/// matrix is ξ A, whose entries are ω_i + ω_j + βξ on the diagonal and ±ω_q n_c·n_d between
/// contacts sharing particle q (2 + βξ and ±n_c·n_d in the uniform case, exactly).
///
/// Two back ends with one interface:
///  - CHOLMOD (sparse). The operator lives on a fixed *pattern* of candidate pairs (the pairs
///    near contact, set_pattern()): the inactive candidates carry identity rows, so one symbolic
///    analysis (AMD ordering, or METIS where AMD's factor is dense; elimination tree) serves
///    every active set inside the pattern. The factor is a simplicial LDLᵀ; factor() computes it
///    numerically afresh, update() moves it to another active set by CHOLMOD's row deletions and
///    additions (the Modify module: a rank-2 change per contact instead of a refactorization). A
///    contact outside the pattern extends it (one more analysis, counted).
///  - dense Eigen LLᵀ for small systems, the reference the tests hold the sparse path to
///    (update() refactors).
///
/// Singularity: a factorization or update that is not positive definite, or whose reciprocal
/// condition estimate (min D / max D over the active pivots of LDLᵀ; for the dense LLᵀ the square
/// of the diagonal ratio, the same quantity) is below `kSingularRcond`, is reported (false): the
/// caller decides (the engine regularizes, or reports a jammed state).

#include <Eigen/Core>
#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "hard_contacts/contact_geometry.hpp"
#include "jamscale/sim/neighbor_list.hpp"
#include "jamscale/sim/vec.hpp"

namespace jamscale::sim {

/// Below this reciprocal condition number S Sᵀ counts as singular: 1e-13 leaves three digits
/// above double round-off for the forces.
inline constexpr double kSingularRcond = 1e-13;

template <int D>
class ContactSolver {
 public:
  virtual ~ContactSolver() = default;
  virtual std::string name() const = 0;
  /// Candidate pairs (sorted, i < j) among n particles: every contact of the following calls
  /// should be one of them. A sparse back end analyses their pattern once here.
  virtual void set_pattern(const std::vector<Pair>& pairs, std::size_t n) = 0;
  /// The relative weights ω_i of W = diag(ω_i/ξ) (empty: all one) for the following factor()
  /// calls; the current factor is dropped (update() then factors afresh).
  virtual void set_weights(RelativeWeights relative) = 0;
  const RelativeWeights& weights() const { return weights_; }
  /// Factors A for these contacts (particles 0 … n−1), in this order (the order of solve()'s
  /// vectors). Returns false when A is singular (see above).
  virtual bool factor(const std::vector<SolverContact<D>>& contacts, std::size_t n, double drag,
                      double regularization = 0.0) = 0;
  /// Moves the factor to another contact set, with the drag and β of the last factor(): the
  /// contacts it keeps keep the normals they were factored with, the new ones enter with theirs.
  /// The order of `contacts` becomes the order of solve(). Returns false when singular.
  virtual bool update(const std::vector<SolverContact<D>>& contacts) = 0;
  /// x = A⁻¹ b with the current factor.
  virtual void solve(const Eigen::VectorXd& b, Eigen::VectorXd& x) = 0;
  /// x1 = A⁻¹ b1 and x2 = A⁻¹ b2 in one pass over the factor (counted as two solves).
  virtual void solve2(const Eigen::VectorXd& b1, const Eigen::VectorXd& b2, Eigen::VectorXd& x1,
                      Eigen::VectorXd& x2) = 0;
  /// Reciprocal condition estimate of the current factor.
  virtual double rcond() const = 0;
  /// Flops of a numeric factorization per entry of the factor, for the current analysis (0 for
  /// the dense reference): what a factorization costs in units of solves, up to a constant.
  virtual double flops_per_entry() const = 0;
  std::uint64_t analyses() const { return analyses_; }
  std::uint64_t factorizations() const { return factorizations_; }
  std::uint64_t row_updates() const { return row_updates_; }
  std::uint64_t solves() const { return solves_; }

 protected:
  std::uint64_t analyses_ = 0, factorizations_ = 0, row_updates_ = 0, solves_ = 0;
  RelativeWeights weights_;
};

/// "cholmod" or "dense".
template <int D>
std::unique_ptr<ContactSolver<D>> make_contact_solver(const std::string& kind);

}  // namespace jamscale::sim
