#pragma once
/// \file nnls.hpp
/// Non-negative least squares, min ‖A x − b‖₂ subject to x ≥ 0, by the active-set method of
/// Lawson & Hanson (Solving Least Squares Problems, 1974, ch. 23), dense (Eigen): the third route
/// to the contact forces of small packings (force_network.hpp, appendix_c.hpp being the others).
///
/// The forces: f ≥ 0 with Sᵀ f = 0 and one normalization row w (⟨f|r⟩ − D Ω p) appended,
/// A = [Sᵀ; w rᵀ], b = [0; w D Ω p]. On an isostatic packing the solution is the self-stress,
/// unique up to the normalization; on a packing with more self-stresses it is one of the
/// non-negative ones.

#include <Eigen/Core>
#include <Eigen/SparseCore>

namespace jamscale::sim {

struct NnlsResult {
  Eigen::VectorXd x;
  double residual = 0.0;  ///< ‖A x − b‖₂
  int iterations = 0;     ///< outer iterations (each adds one variable to the passive set)
  bool converged =
      false;  ///< the KKT conditions hold within the tolerance (else: out of iterations)
};

/// Lawson–Hanson. Stops when every gradient component wᵢ = (Aᵀ(b − A x))ᵢ of the active set is
/// ≤ tol; tol < 0: 10 ε ‖A‖_F ‖b‖ max(rows, cols) (the rule of Lawson & Hanson's code).
NnlsResult nnls(const Eigen::MatrixXd& a, const Eigen::VectorXd& b, double tol = -1.0,
                int max_iterations = -1);

/// Contact forces f ≥ 0 with Sᵀ f = 0 and ⟨f|r⟩ = normalization, by nnls of the system above
/// (the normalization row scaled by 1/‖r‖ to unit norm, like the rows of Sᵀ's scale).
NnlsResult nonnegative_forces(const Eigen::SparseMatrix<double>& s, const Eigen::VectorXd& r,
                              double normalization);

}  // namespace jamscale::sim
