#include "force_network/nnls.hpp"

#include <Eigen/QR>
#include <cmath>
#include <limits>
#include <stdexcept>
#include <vector>

namespace jamscale::sim {

namespace {

/// The unconstrained least-squares solution on the passive columns (zero elsewhere).
Eigen::VectorXd passive_solution(const Eigen::MatrixXd& a, const Eigen::VectorXd& b,
                                 const std::vector<bool>& passive) {
  std::vector<Eigen::Index> cols;
  for (Eigen::Index q = 0; q < a.cols(); ++q) {
    if (passive[std::size_t(q)]) cols.push_back(q);
  }
  Eigen::MatrixXd ap(a.rows(), Eigen::Index(cols.size()));
  for (std::size_t q = 0; q < cols.size(); ++q) ap.col(Eigen::Index(q)) = a.col(cols[q]);
  const Eigen::VectorXd zp = ap.colPivHouseholderQr().solve(b);
  Eigen::VectorXd z = Eigen::VectorXd::Zero(a.cols());
  for (std::size_t q = 0; q < cols.size(); ++q) z[cols[q]] = zp[Eigen::Index(q)];
  return z;
}

}  // namespace

NnlsResult nnls(const Eigen::MatrixXd& a, const Eigen::VectorXd& b, double tol,
                int max_iterations) {
  if (b.size() != a.rows()) throw std::invalid_argument("nnls: b needs one entry per row of A");
  const Eigen::Index n = a.cols();
  if (tol < 0.0) {
    tol = 10.0 * std::numeric_limits<double>::epsilon() * a.norm() * b.norm() *
          double(std::max(a.rows(), a.cols()));
  }
  if (max_iterations < 0) max_iterations = int(3 * n) + 10;
  NnlsResult out;
  out.x = Eigen::VectorXd::Zero(n);
  std::vector<bool> passive(std::size_t(n), false);
  Eigen::VectorXd w = a.transpose() * (b - a * out.x);
  while (out.iterations < max_iterations) {
    // The most promising active variable: the largest gradient component.
    Eigen::Index t = -1;
    for (Eigen::Index q = 0; q < n; ++q) {
      if (!passive[std::size_t(q)] && w[q] > tol && (t < 0 || w[q] > w[t])) t = q;
    }
    if (t < 0) {
      out.converged = true;
      break;
    }
    ++out.iterations;
    passive[std::size_t(t)] = true;
    for (;;) {
      const Eigen::VectorXd z = passive_solution(a, b, passive);
      bool feasible = true;
      double alpha = 1.0;
      for (Eigen::Index q = 0; q < n; ++q) {
        if (passive[std::size_t(q)] && z[q] <= 0.0) {
          feasible = false;
          alpha = std::min(alpha, out.x[q] / (out.x[q] - z[q]));
        }
      }
      if (feasible) {
        out.x = z;
        break;
      }
      // Step towards z until the first passive variable reaches 0; it goes back to the active set.
      out.x += alpha * (z - out.x);
      bool moved = false;
      for (Eigen::Index q = 0; q < n; ++q) {
        if (passive[std::size_t(q)] && out.x[q] <= 0.0) {
          passive[std::size_t(q)] = false;
          out.x[q] = 0.0;
          moved = true;
        }
      }
      // Round-off can leave the blocking variable at a tiny positive value: drop the smallest
      // infeasible one so that the inner loop always shrinks the passive set.
      if (!moved) {
        Eigen::Index worst = -1;
        for (Eigen::Index q = 0; q < n; ++q) {
          if (passive[std::size_t(q)] && z[q] <= 0.0 && (worst < 0 || out.x[q] < out.x[worst]))
            worst = q;
        }
        passive[std::size_t(worst)] = false;
        out.x[worst] = 0.0;
      }
    }
    w = a.transpose() * (b - a * out.x);
  }
  out.residual = (a * out.x - b).norm();
  return out;
}

NnlsResult nonnegative_forces(const Eigen::SparseMatrix<double>& s, const Eigen::VectorXd& r,
                              double normalization) {
  if (r.size() != s.rows()) throw std::invalid_argument("nonnegative_forces: one r per contact");
  const double weight = 1.0 / r.norm();  // the normalization row of unit norm
  Eigen::MatrixXd a(s.cols() + 1, s.rows());
  a.topRows(s.cols()) = Eigen::MatrixXd(s.transpose());
  a.row(s.cols()) = weight * r.transpose();
  Eigen::VectorXd b = Eigen::VectorXd::Zero(s.cols() + 1);
  b[s.cols()] = weight * normalization;
  return nnls(a, b);
}

}  // namespace jamscale::sim
