#include "jamscale/sim/contact_solver.hpp"

#include <cholmod.h>

#include <Eigen/Cholesky>
#include <cmath>
#include <stdexcept>

namespace jamscale::sim {

namespace {

template <int D>
class DenseSolver final : public ContactSolver<D> {
 public:
  std::string name() const override { return "dense"; }
  bool factor(const std::vector<SolverContact<D>>& contacts, std::size_t n, double drag,
              bool, double regularization) override {
    const auto nc = static_cast<Eigen::Index>(contacts.size());
    Eigen::MatrixXd s = Eigen::MatrixXd::Zero(nc, Eigen::Index(D * n));
    for (Eigen::Index c = 0; c < nc; ++c) {
      const auto& k = contacts[std::size_t(c)];
      for (int a = 0; a < D; ++a) {
        s(c, D * k.j + a) += k.normal[a];
        s(c, D * k.i + a) -= k.normal[a];
      }
    }
    const Eigen::MatrixXd a = s * s.transpose() / drag + regularization * Eigen::MatrixXd::Identity(nc, nc);
    ++this->factorizations_;
    ++this->analyses_;
    llt_.compute(a);
    if (nc == 0) {
      rcond_ = 1.0;
      return true;
    }
    if (llt_.info() != Eigen::Success) {
      rcond_ = 0.0;
      return false;
    }
    // CHOLMOD's estimate: (min diag L / max diag L)².
    const Eigen::VectorXd d = Eigen::MatrixXd(llt_.matrixL()).diagonal();
    rcond_ = std::pow(d.minCoeff() / d.maxCoeff(), 2);
    return regularization > 0.0 || rcond_ >= kSingularRcond;
  }
  void solve(const Eigen::VectorXd& b, Eigen::VectorXd& x) override {
    ++this->solves_;
    x = b.size() ? Eigen::VectorXd(llt_.solve(b)) : Eigen::VectorXd();
  }
  double rcond() const override { return rcond_; }

 private:
  Eigen::LLT<Eigen::MatrixXd> llt_;
  double rcond_ = 1.0;
};

template <int D>
class CholmodSolver final : public ContactSolver<D> {
 public:
  CholmodSolver() {
    cholmod_start(&c_);
    c_.print = 0;
    c_.error_handler = nullptr;
    c_.quick_return_if_not_posdef = 1;
  }
  ~CholmodSolver() override {
    if (factor_) cholmod_free_factor(&factor_, &c_);
    if (s_) cholmod_free_sparse(&s_, &c_);
    cholmod_finish(&c_);
  }
  CholmodSolver(const CholmodSolver&) = delete;
  CholmodSolver& operator=(const CholmodSolver&) = delete;

  std::string name() const override { return "cholmod"; }

  bool factor(const std::vector<SolverContact<D>>& contacts, std::size_t n, double drag,
              bool same_pattern, double regularization) override {
    nc_ = contacts.size();
    if (nc_ == 0) {
      rcond_ = 1.0;
      return true;
    }
    // Sᵀ/√ξ as a (dN × N_c) column-compressed matrix: column c holds ∓n_c/√ξ at the rows of i
    // and j. CHOLMOD factors F Fᵀ for an unsymmetric F, so F = S/√ξ (N_c × dN) is what it
    // needs; it is stored as the transpose of that column-compressed Sᵀ (cholmod_transpose).
    const double w = 1.0 / std::sqrt(drag);
    cholmod_sparse* st = cholmod_allocate_sparse(D * n, nc_, 2 * D * nc_, 1, 1, 0, CHOLMOD_REAL, &c_);
    auto* p = static_cast<int*>(st->p);
    auto* r = static_cast<int*>(st->i);
    auto* x = static_cast<double*>(st->x);
    std::size_t k = 0;
    for (std::size_t c = 0; c < nc_; ++c) {
      p[c] = int(k);
      const auto& ct = contacts[c];
      const bool i_first = ct.i < ct.j;
      for (int pass = 0; pass < 2; ++pass) {
        const bool is_i = (pass == 0) == i_first;
        const std::uint32_t q = is_i ? ct.i : ct.j;
        for (int a = 0; a < D; ++a) {
          r[k] = int(D * q + a);
          x[k] = (is_i ? -w : w) * ct.normal[a];
          ++k;
        }
      }
    }
    p[nc_] = int(k);
    if (s_) cholmod_free_sparse(&s_, &c_);
    s_ = cholmod_transpose(st, 1, &c_);  // F = S/√ξ, N_c × dN
    cholmod_free_sparse(&st, &c_);
    if (!s_) throw std::runtime_error("cholmod: out of memory building S");
    if (!same_pattern || !factor_) {
      if (factor_) cholmod_free_factor(&factor_, &c_);
      factor_ = cholmod_analyze(s_, &c_);
      ++this->analyses_;
      if (!factor_) throw std::runtime_error("cholmod_analyze failed (status " + std::to_string(c_.status) + ")");
    }
    ++this->factorizations_;
    double beta[2] = {regularization, 0.0};
    cholmod_factorize_p(s_, beta, nullptr, 0, factor_, &c_);
    if (c_.status == CHOLMOD_NOT_POSDEF || factor_->minor < factor_->n) {
      rcond_ = 0.0;
      return false;
    }
    if (c_.status < CHOLMOD_OK) throw std::runtime_error("cholmod_factorize failed (status " + std::to_string(c_.status) + ")");
    rcond_ = cholmod_rcond(factor_, &c_);
    return regularization > 0.0 || rcond_ >= kSingularRcond;
  }

  void solve(const Eigen::VectorXd& b, Eigen::VectorXd& x) override {
    ++this->solves_;
    x.resize(b.size());
    if (nc_ == 0) return;
    cholmod_dense bd{};
    bd.nrow = nc_;
    bd.ncol = 1;
    bd.nzmax = nc_;
    bd.d = nc_;
    bd.x = const_cast<double*>(b.data());
    bd.xtype = CHOLMOD_REAL;
    bd.dtype = CHOLMOD_DOUBLE;
    cholmod_dense* xd = cholmod_solve(CHOLMOD_A, factor_, &bd, &c_);
    if (!xd) throw std::runtime_error("cholmod_solve failed (status " + std::to_string(c_.status) + ")");
    std::copy_n(static_cast<const double*>(xd->x), nc_, x.data());
    cholmod_free_dense(&xd, &c_);
  }
  double rcond() const override { return rcond_; }

 private:
  cholmod_common c_{};
  cholmod_sparse* s_ = nullptr;
  cholmod_factor* factor_ = nullptr;
  std::size_t nc_ = 0;
  double rcond_ = 1.0;
};

}  // namespace

template <int D>
std::unique_ptr<ContactSolver<D>> make_contact_solver(const std::string& kind) {
  if (kind == "cholmod") return std::make_unique<CholmodSolver<D>>();
  if (kind == "dense") return std::make_unique<DenseSolver<D>>();
  throw std::invalid_argument("contact solver '" + kind + "' is unknown: accepted cholmod, dense");
}

template std::unique_ptr<ContactSolver<2>> make_contact_solver<2>(const std::string&);
template std::unique_ptr<ContactSolver<3>> make_contact_solver<3>(const std::string&);

}  // namespace jamscale::sim
