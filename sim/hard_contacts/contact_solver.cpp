#include "hard_contacts/contact_solver.hpp"

#include <cholmod.h>

#include <Eigen/Cholesky>
#include <algorithm>
#include <array>
#include <cmath>
#include <limits>
#include <stdexcept>

namespace jamscale::sim {

namespace {

template <int D>
class DenseSolver final : public ContactSolver<D> {
 public:
  std::string name() const override { return "dense"; }
  void set_pattern(const std::vector<Pair>&, std::size_t) override {}
  void set_weights(RelativeWeights relative) override { this->weights_ = std::move(relative); }
  bool factor(const std::vector<SolverContact<D>>& contacts, std::size_t n, double drag,
              double regularization) override {
    n_ = n;
    drag_ = drag;
    beta_ = regularization;
    const auto nc = static_cast<Eigen::Index>(contacts.size());
    Eigen::MatrixXd s = Eigen::MatrixXd::Zero(nc, Eigen::Index(D * n));
    for (Eigen::Index c = 0; c < nc; ++c) {
      const auto& k = contacts[std::size_t(c)];
      for (int a = 0; a < D; ++a) {
        s(c, D * k.j + a) += k.normal[a];
        s(c, D * k.i + a) -= k.normal[a];
      }
    }
    const auto& w = this->weights_;
    if (!w.empty() && w.size() != n) throw std::invalid_argument("contact solver: weights of the wrong size");
    Eigen::MatrixXd a;
    if (w.empty()) {
      a = s * s.transpose() / drag + regularization * Eigen::MatrixXd::Identity(nc, nc);
    } else {
      Eigen::VectorXd wd(Eigen::Index(D * n));
      for (std::size_t q = 0; q < n; ++q) wd.segment<D>(Eigen::Index(D * q)).setConstant(w[q]);
      a = s * wd.asDiagonal() * s.transpose() / drag + regularization * Eigen::MatrixXd::Identity(nc, nc);
    }
    ++this->factorizations_;
    llt_.compute(a);
    if (nc == 0) {
      rcond_ = 1.0;
      return true;
    }
    if (llt_.info() != Eigen::Success) {
      rcond_ = 0.0;
      return false;
    }
    // The square of the diagonal ratio of L: the min D / max D of the sparse back end's LDLᵀ.
    const Eigen::VectorXd d = Eigen::MatrixXd(llt_.matrixL()).diagonal();
    rcond_ = std::pow(d.minCoeff() / d.maxCoeff(), 2);
    return regularization > 0.0 || rcond_ >= kSingularRcond;
  }
  bool update(const std::vector<SolverContact<D>>& contacts) override {
    return factor(contacts, n_, drag_, beta_);  // the reference refactors
  }
  void solve(const Eigen::VectorXd& b, Eigen::VectorXd& x) override {
    ++this->solves_;
    if (b.size() != llt_.rows()) throw std::logic_error("contact solver: solve of the wrong size");
    x = b.size() ? Eigen::VectorXd(llt_.solve(b)) : Eigen::VectorXd();
  }
  void solve2(const Eigen::VectorXd& b1, const Eigen::VectorXd& b2, Eigen::VectorXd& x1, Eigen::VectorXd& x2) override {
    solve(b1, x1);
    solve(b2, x2);
  }
  double rcond() const override { return rcond_; }
  double flops_per_entry() const override { return 0.0; }

 private:
  Eigen::LLT<Eigen::MatrixXd> llt_;
  std::size_t n_ = 0;
  double drag_ = 1.0, beta_ = 0.0, rcond_ = 1.0;
};

// The numeric LDLᵀ of a matrix whose pattern is fixed for many factorizations: up-looking (row by
// row, as CHOLMOD's rowfac), with the elimination tree, the pattern of every row of L and the
// layout of every column computed once per pattern, written straight into a simplicial CHOLMOD
// factor (column j at p[j]: D_jj, then the rows of L below it, ascending, then one free slot)
// so that CHOLMOD's Modify and solve work on it as on its own; about half the time of
// cholmod_factorize on the sparse factors of 2D flows. Its pattern is the whole pattern's: the
// entries of candidates not in contact are explicit zeros, which CHOLMOD's row additions keep
// ("this column should be zero, but it may contain explicit zero entries"), and which make each
// solve dearer. They are not dropped: by value it is wrong (a structural nonzero can be exactly
// zero, contacts at right angles, and the row updates then lose their way; the square-grid test
// in contact_solver_test fails so); by structure it costs what it saves.
class FixedPatternLdl {
 public:
  // The pattern: the upper triangle of P A Pᵀ by columns (rows ascending not required), n × n.
  void analyze(int n, std::vector<int> ap, std::vector<int> ai) {
    n_ = n;
    ap_ = std::move(ap);
    ai_ = std::move(ai);
    const auto un = std::size_t(n);
    std::vector<int> parent(un, -1), flag(un), count(un, 0);
    for (int k = 0; k < n; ++k) {  // the elimination tree and column counts (as LDL's symbolic)
      flag[std::size_t(k)] = k;
      for (int q = ap_[std::size_t(k)]; q < ap_[std::size_t(k) + 1]; ++q) {
        for (int i = ai_[std::size_t(q)]; i < k && flag[std::size_t(i)] != k; i = parent[std::size_t(i)]) {
          if (parent[std::size_t(i)] == -1) parent[std::size_t(i)] = k;
          ++count[std::size_t(i)];
          flag[std::size_t(i)] = k;
        }
      }
    }
    // Column j holds D_jj, its count[j] rows, and one free slot: CHOLMOD's row addition reserves
    // room in every column it passes (it would move a full column to the end of the factor).
    lp_.assign(std::size_t(n) + 1, 0);
    for (int j = 0; j < n; ++j) lp_[std::size_t(j) + 1] = lp_[std::size_t(j)] + 2 + count[std::size_t(j)];
    lnz_.resize(std::size_t(n));
    for (int j = 0; j < n; ++j) lnz_[std::size_t(j)] = 1 + count[std::size_t(j)];
    li_.assign(std::size_t(lp_[std::size_t(n)]), 0);
    // The rows of L by row (the columns each row meets, in the order the solve needs them) and,
    // appended as they are found, the rows of each column (ascending).
    rp_.assign(std::size_t(n) + 1, 0);
    ri_.clear();
    std::vector<int> stack(un), fill(un, 1);
    for (int k = 0; k < n; ++k) {
      li_[std::size_t(lp_[std::size_t(k)])] = k;
      flag[std::size_t(k)] = -1 - k;  // a fresh mark
      int top = n;
      for (int q = ap_[std::size_t(k)]; q < ap_[std::size_t(k) + 1]; ++q) {
        int len = 0;
        for (int i = ai_[std::size_t(q)]; i < k && flag[std::size_t(i)] != -1 - k; i = parent[std::size_t(i)]) {
          stack[std::size_t(len++)] = i;
          flag[std::size_t(i)] = -1 - k;
        }
        while (len > 0) stack[std::size_t(--top)] = stack[std::size_t(--len)];
      }
      for (; top < n; ++top) {
        const int j = stack[std::size_t(top)];
        ri_.push_back(j);
        li_[std::size_t(lp_[std::size_t(j)] + fill[std::size_t(j)]++)] = k;
      }
      rp_[std::size_t(k) + 1] = int(ri_.size());
    }
    y_.assign(std::size_t(n), 0.0);
    fill_.assign(std::size_t(n), 0);
    ax_.assign(ai_.size(), 0.0);
  }

  // The matrix to factor: clear(), then set() each structurally nonzero entry (its place in the
  // pattern's order); the rest are zero.
  void clear() { std::fill(ax_.begin(), ax_.end(), 0.0); }
  void set(int at, double value) { ax_[std::size_t(at)] = value; }

  // Factors the matrix set into L, a simplicial numeric LDLᵀ factor of size n (its layout reset
  // to this pattern's). Returns the first column whose pivot is not positive and finite, or n.
  int factor(cholmod_factor* L, cholmod_common* cc) {
    const std::size_t total = std::size_t(lp_[std::size_t(n_)]);
    if (L->nzmax < total && !cholmod_reallocate_factor(total, L, cc)) {
      throw std::runtime_error("cholmod: out of memory for the factor");
    }
    auto* p = static_cast<int*>(L->p);
    auto* nz = static_cast<int*>(L->nz);
    auto* li = static_cast<int*>(L->i);
    auto* lx = static_cast<double*>(L->x);
    auto* next = static_cast<int*>(L->next);
    auto* prev = static_cast<int*>(L->prev);
    std::copy(lp_.begin(), lp_.end(), p);
    std::copy(lnz_.begin(), lnz_.end(), nz);
    std::copy(li_.begin(), li_.end(), li);
    // CHOLMOD's column list: head n + 1, tail n, in memory order.
    for (int j = 0; j < n_; ++j) {
      next[j] = j + 1;
      prev[j] = j == 0 ? n_ + 1 : j - 1;
    }
    next[n_ + 1] = 0;
    prev[n_ + 1] = -1;
    next[n_] = -1;
    prev[n_] = n_ - 1;
    L->is_monotonic = 1;
    // The values, over the whole pattern (the entries of candidates not in contact are exact
    // zeros: they add nothing).
    int minor = n_;
    for (int k = 0; k < n_; ++k) {
      for (int q = ap_[std::size_t(k)]; q < ap_[std::size_t(k) + 1]; ++q) y_[std::size_t(ai_[std::size_t(q)])] += ax_[std::size_t(q)];
      double dk = y_[std::size_t(k)];
      y_[std::size_t(k)] = 0.0;
      for (int t = rp_[std::size_t(k)]; t < rp_[std::size_t(k) + 1]; ++t) {
        const auto j = std::size_t(ri_[std::size_t(t)]);
        const double yj = y_[j];
        const int start = lp_[j];
        const int end = start + 1 + fill_[j]++;  // row k of column j (li[end] == k by the layout)
        if (yj == 0.0) {  // L(k, j) = 0 (no contact there): it subtracts nothing
          lx[end] = 0.0;
          continue;
        }
        y_[j] = 0.0;
        for (int q = start + 1; q < end; ++q) y_[std::size_t(li[q])] -= lx[q] * yj;
        const double l = yj / lx[start];
        dk -= l * yj;
        lx[end] = l;
      }
      lx[lp_[std::size_t(k)]] = dk;
      if (!(dk > 0.0 && std::isfinite(dk)) && minor == n_) minor = k;
    }
    std::fill(fill_.begin(), fill_.end(), 0);
    L->minor = std::size_t(minor);  // as cholmod_factorize reports it
    return minor;
  }

 private:
  int n_ = 0;
  std::vector<int> ap_, ai_;        // the upper triangle of P A Pᵀ
  std::vector<int> lp_, lnz_, li_;  // the layout of L (CHOLMOD's p, nz, i)
  std::vector<int> rp_, ri_;        // the pattern of every row of L
  std::vector<double> ax_;          // the values of the upper triangle of P A Pᵀ
  std::vector<double> y_;           // workspace, zero between factorizations
  std::vector<int> fill_;           // workspace: the entries of each column written so far
};

// CHOLMOD on a fixed pattern of candidate pairs. The factored matrix is ξ A = S Ω Sᵀ + βξ I on the
// active candidates and the identity on the others, in candidate order; CHOLMOD permutes it
// (AMD, or METIS: analyze(), on the whole pattern) and keeps a simplicial LDLᵀ, which its Modify
// module can change a row at a time. Row k of the permuted factor belongs to candidate Perm[k].
//
// METIS is tried as well where AMD's factorization takes more flops per entry of L than this:
// below, its factors are no cheaper than AMD's and its analysis is not worth its cost; above
// (2D N ≳ 1000, 3D), its factorizations take up to half the flops of AMD's.
constexpr double kTryNestedDissection = 35.0;
// The numeric factorizations are FixedPatternLdl's where the factorization of the pattern takes
// at most this many flops per entry of L, cholmod_factorize's otherwise. FixedPatternLdl's factor
// keeps the zeros of the candidates not in contact, which makes each solve dearer, and where
// the factor is dense the engine solves many times per factorization (numerics.factor = "auto"
// reuses it above 80): there cholmod_factorize's factor without the zeros is faster overall.
constexpr double kFixedPatternFlopsPerEntry = 80.0;

template <int D>
class CholmodSolver final : public ContactSolver<D> {
 public:
  CholmodSolver() {
    cholmod_start(&c_);
    c_.print = 0;
    c_.error_handler = nullptr;
    c_.quick_return_if_not_posdef = 1;
    c_.supernodal = CHOLMOD_SIMPLICIAL;  // row additions and deletions need a simplicial factor
    c_.final_ll = 0;                     // LDLᵀ
    c_.nmethods = 1;  // the ordering: analyze() below
    c_.method[0].ordering = CHOLMOD_AMD;
  }
  ~CholmodSolver() override {
    if (factor_) cholmod_free_factor(&factor_, &c_);
    if (symbolic_) cholmod_free_factor(&symbolic_, &c_);
    for (cholmod_dense** d : {&b_, &x_, &y_, &e_, &b2_, &x2_, &y2_, &e2_}) {
      if (*d) cholmod_free_dense(d, &c_);
    }
    cholmod_finish(&c_);
  }
  CholmodSolver(const CholmodSolver&) = delete;
  CholmodSolver& operator=(const CholmodSolver&) = delete;

  std::string name() const override { return "cholmod"; }

  void set_pattern(const std::vector<Pair>& pairs, std::size_t n) override {
    pattern_ = pairs;
    std::sort(pattern_.begin(), pattern_.end());
    pattern_.erase(std::unique(pattern_.begin(), pattern_.end()), pattern_.end());
    n_ = n;
    analyze();
  }

  void set_weights(RelativeWeights relative) override {
    this->weights_ = std::move(relative);
    valid_ = false;
  }

  bool factor(const std::vector<SolverContact<D>>& contacts, std::size_t n, double drag,
              double regularization) override {
    drag_ = drag;
    beta_ = regularization;
    if (!this->weights_.empty() && this->weights_.size() != n) {
      throw std::invalid_argument("contact solver: weights of the wrong size");
    }
    cover(contacts, n);
    const std::size_t np = pattern_.size();
    std::fill(in_.begin(), in_.end(), 0);
    for (auto& l : incident_) l.clear();
    order_.clear();
    for (const auto& ct : contacts) {
      const int c = candidate(ct.i, ct.j);
      if (c < 0) throw std::logic_error("contact solver: a contact outside the pattern");
      if (in_[std::size_t(c)]) throw std::logic_error("contact solver: a contact is listed twice");
      enter(c, ct.normal);
    }
    valid_ = false;
    if (np == 0) {
      rcond_ = 1.0;
      return true;
    }
    ++this->factorizations_;
    if (fixed_pattern_ ? !factor_fixed_pattern() : !factor_cholmod()) {
      rcond_ = 0.0;
      return false;
    }
    valid_ = true;
    return finish();
  }

  bool update(const std::vector<SolverContact<D>>& contacts) override {
    if (!valid_) return factor(contacts, n_, drag_, beta_);
    std::vector<int> next(contacts.size());
    for (std::size_t k = 0; k < contacts.size(); ++k) {
      next[k] = candidate(contacts[k].i, contacts[k].j);
      if (next[k] < 0) return factor(contacts, n_, drag_, beta_);  // extends the pattern
    }
    ++stamp_;
    for (const int c : next) wanted_[std::size_t(c)] = stamp_;
    for (const int c : order_) {
      if (wanted_[std::size_t(c)] == stamp_) continue;
      if (!cholmod_rowdel(std::size_t(position_[std::size_t(c)]), nullptr, factor_, &c_)) {
        throw std::runtime_error("cholmod_rowdel failed (status " + std::to_string(c_.status) + ")");
      }
      ++this->row_updates_;
      leave(c);
    }
    const std::size_t np = pattern_.size();
    for (std::size_t k = 0; k < contacts.size(); ++k) {
      const int c = next[k];
      if (in_[std::size_t(c)]) continue;
      // Column c of ξ A against the candidates already in the factor, in permuted indices.
      const Pair& pc = pattern_[std::size_t(c)];
      const std::size_t cnt = 1 + incident_[pc.i].size() + incident_[pc.j].size();
      cholmod_sparse* col = cholmod_allocate_sparse(np, 1, cnt, 0, 1, 0, CHOLMOD_REAL, &c_);
      if (!col) throw std::runtime_error("cholmod: out of memory building a row");
      auto* r = static_cast<int*>(col->i);
      auto* x = static_cast<double*>(col->x);
      normal_[std::size_t(c)] = contacts[k].normal;
      std::size_t e = 0;
      r[e] = position_[std::size_t(c)];
      x[e++] = diagonal_entry(std::size_t(c));
      for (const std::uint32_t q : {pc.i, pc.j}) {
        for (const int d : incident_[q]) {
          r[e] = position_[std::size_t(d)];
          x[e++] = coupling(c, d, q);
        }
      }
      static_cast<int*>(col->p)[0] = 0;
      static_cast<int*>(col->p)[1] = int(e);
      const int ok = cholmod_rowadd(std::size_t(position_[std::size_t(c)]), col, factor_, &c_);
      cholmod_free_sparse(&col, &c_);
      if (!ok && c_.status != CHOLMOD_NOT_POSDEF) {
        throw std::runtime_error("cholmod_rowadd failed (status " + std::to_string(c_.status) + ")");
      }
      ++this->row_updates_;
      enter(c, contacts[k].normal);
      if (!ok) {  // not positive definite: a state of self-stress closed
        valid_ = false;
        order_ = next;
        rcond_ = 0.0;
        return false;
      }
    }
    order_ = next;
    return finish();
  }

  void solve(const Eigen::VectorXd& b, Eigen::VectorXd& x) override {
    solve_columns<1>("solve", {&b}, {&x}, b_, {&x_, &y_, &e_});
  }
  void solve2(const Eigen::VectorXd& b1, const Eigen::VectorXd& b2, Eigen::VectorXd& x1, Eigen::VectorXd& x2) override {
    solve_columns<2>("solve2", {&b1, &b2}, {&x1, &x2}, b2_, {&x2_, &y2_, &e2_});
  }
  double rcond() const override { return rcond_; }
  double flops_per_entry() const override { return flops_per_entry_; }

 private:
  // x_c = A⁻¹ b_c for C right-hand sides in one cholmod_solve2 on `rhs` (C columns of the
  // pattern's size) with its workspaces `ws` (solution, y, e): scattered to the candidates'
  // rows, gathered back in solve() order.
  template <std::size_t C>
  void solve_columns(const char* what, const std::array<const Eigen::VectorXd*, C>& b,
                     const std::array<Eigen::VectorXd*, C>& x, cholmod_dense* rhs,
                     const std::array<cholmod_dense**, 3>& ws) {
    this->solves_ += C;
    for (const Eigen::VectorXd* bc : b) {
      if (std::size_t(bc->size()) != order_.size() || (!order_.empty() && !valid_)) {
        throw std::logic_error(std::string("contact solver: ") + what + " of " + std::to_string(bc->size()) +
                               " contacts with " +
                               (valid_ ? "a factor of " + std::to_string(order_.size()) : std::string("no valid factor")));
      }
    }
    for (Eigen::VectorXd* xc : x) xc->resize(Eigen::Index(order_.size()));
    if (order_.empty()) return;
    const std::size_t np = pattern_.size();
    auto* bx = static_cast<double*>(rhs->x);
    std::fill_n(bx, C * np, 0.0);
    for (std::size_t c = 0; c < C; ++c) {
      for (std::size_t k = 0; k < order_.size(); ++k) bx[c * np + std::size_t(order_[k])] = (*b[c])[Eigen::Index(k)];
    }
    if (!cholmod_solve2(CHOLMOD_A, factor_, rhs, nullptr, ws[0], nullptr, ws[1], ws[2], &c_)) {
      throw std::runtime_error("cholmod_solve failed (status " + std::to_string(c_.status) + ")");
    }
    const auto* xx = static_cast<const double*>((*ws[0])->x);
    for (std::size_t c = 0; c < C; ++c) {  // A⁻¹ = ξ (ξA)⁻¹
      for (std::size_t k = 0; k < order_.size(); ++k) (*x[c])[Eigen::Index(k)] = drag_ * xx[c * np + std::size_t(order_[k])];
    }
  }

  // ξ A on the pattern (the identity on the candidates not in contact) factored by ldl_, in the
  // upper triangle of P A Pᵀ; false when not positive definite.
  bool factor_fixed_pattern() {
    const std::size_t np = pattern_.size();
    ldl_.clear();
    if (this->weights_.empty()) {
      set_fixed_pattern_entries<false>();
    } else {
      set_fixed_pattern_entries<true>();
    }
    if (!factor_) {  // a numeric simplicial LDLᵀ of this analysis, laid out by ldl_.factor()
      factor_ = cholmod_copy_factor(symbolic_, &c_);
      if (!factor_ || !cholmod_change_factor(CHOLMOD_REAL, 0, 0, 0, 1, factor_, &c_)) {
        throw std::runtime_error("cholmod: out of memory allocating the factor");
      }
    }
    return ldl_.factor(factor_, &c_) == int(np);
  }

  // The entries of ξ A into ldl_ (the weights' test taken once per factorization, not per entry).
  template <bool kWeighted>
  void set_fixed_pattern_entries() {
    const std::size_t np = pattern_.size();
    const double diag = 2.0 + beta_ * drag_;
    for (std::size_t c = 0; c < np; ++c) {
      ldl_.set(diagonal_[c], in_[c] ? (kWeighted ? diagonal_entry(c) : diag) : 1.0);
      if (!in_[c]) continue;
      for (const Coupled& e : coupled_[c]) {
        if (!in_[std::size_t(e.d)]) continue;
        const double unit = unit_coupling(int(c), e.d, e.q);
        ldl_.set(e.at, kWeighted ? this->weights_[e.q] * unit : unit);
      }
    }
  }

  // The same by cholmod_factorize, from the lower triangle of ξ A in candidate order (column c
  // holds the diagonal and the candidates d > c that share a particle with it).
  bool factor_cholmod() {
    const std::size_t np = pattern_.size();
    std::size_t nnz = np;
    for (const auto& l : incident_) nnz += l.size() * l.size();
    cholmod_sparse* m = cholmod_allocate_sparse(np, np, nnz, 0, 1, -1, CHOLMOD_REAL, &c_);
    if (!m) throw std::runtime_error("cholmod: out of memory building S Sᵀ");
    auto* p = static_cast<int*>(m->p);
    auto* r = static_cast<int*>(m->i);
    auto* x = static_cast<double*>(m->x);
    std::size_t k = 0;
    for (std::size_t c = 0; c < np; ++c) {
      p[c] = int(k);
      r[k] = int(c);
      x[k++] = in_[c] ? diagonal_entry(c) : 1.0;
      if (!in_[c]) continue;
      for (const std::uint32_t q : {pattern_[c].i, pattern_[c].j}) {
        for (const int d : incident_[q]) {
          if (std::size_t(d) <= c) continue;
          r[k] = d;
          x[k++] = coupling(int(c), d, q);
        }
      }
    }
    p[np] = int(k);
    // A numeric factor of this analysis is refactored in place (rowfac overwrites its entries;
    // columns that row additions have grown keep their room): no allocation per factorization.
    if (!factor_) factor_ = cholmod_copy_factor(symbolic_, &c_);
    if (!factor_) throw std::runtime_error("cholmod: out of memory copying the analysis");
    cholmod_factorize(m, factor_, &c_);
    cholmod_free_sparse(&m, &c_);
    if (c_.status == CHOLMOD_NOT_POSDEF || factor_->minor < factor_->n) return false;
    if (c_.status < CHOLMOD_OK) throw std::runtime_error("cholmod_factorize failed (status " + std::to_string(c_.status) + ")");
    if (factor_->is_super || factor_->is_ll) throw std::logic_error("cholmod: expected a simplicial LDLᵀ factor");
    return true;
  }

  // Makes the pattern hold every contact (and the particle count n): missing pairs are added
  // and the pattern analysed again.
  void cover(const std::vector<SolverContact<D>>& contacts, std::size_t n) {
    std::vector<Pair> missing;
    for (const auto& ct : contacts) {
      if (n != n_ || candidate(ct.i, ct.j) < 0) missing.push_back({std::min(ct.i, ct.j), std::max(ct.i, ct.j)});
    }
    if (missing.empty() && symbolic_) return;
    if (n != n_) pattern_.clear();
    pattern_.insert(pattern_.end(), missing.begin(), missing.end());
    set_pattern(pattern_, n);
  }

  void analyze() {
    const std::size_t np = pattern_.size();
    by_first_.assign(n_, {});
    for (std::size_t c = 0; c < np; ++c) {
      const std::uint32_t a = std::min(pattern_[c].i, pattern_[c].j), b = std::max(pattern_[c].i, pattern_[c].j);
      if (b >= n_) throw std::invalid_argument("contact solver: a pair names a particle beyond n");
      by_first_[a].push_back({b, int(c)});
    }
    std::vector<std::vector<int>> all(n_);
    for (std::size_t c = 0; c < np; ++c) {
      all[pattern_[c].i].push_back(int(c));
      all[pattern_[c].j].push_back(int(c));
    }
    if (factor_) cholmod_free_factor(&factor_, &c_);
    if (symbolic_) cholmod_free_factor(&symbolic_, &c_);
    valid_ = false;
    in_.assign(np, 0);
    wanted_.assign(np, 0);
    normal_.assign(np, Vec<D>::Zero());
    incident_.assign(n_, {});
    order_.clear();
    position_.assign(np, 0);
    if (b_) cholmod_free_dense(&b_, &c_);
    if (b2_) cholmod_free_dense(&b2_, &c_);
    if (np == 0) return;
    b_ = cholmod_zeros(np, 1, CHOLMOD_REAL, &c_);
    b2_ = cholmod_zeros(np, 2, CHOLMOD_REAL, &c_);
    std::size_t nnz = np;
    for (const auto& l : all) nnz += l.size() * l.size();
    cholmod_sparse* m = cholmod_allocate_sparse(np, np, nnz, 1, 1, -1, CHOLMOD_PATTERN, &c_);
    if (!m || !b_ || !b2_) throw std::runtime_error("cholmod: out of memory building the pattern");
    auto* p = static_cast<int*>(m->p);
    auto* r = static_cast<int*>(m->i);
    std::size_t k = 0;
    std::vector<int> rows;
    for (std::size_t c = 0; c < np; ++c) {
      p[c] = int(k);
      rows.assign(1, int(c));
      for (const std::uint32_t q : {pattern_[c].i, pattern_[c].j}) {
        for (const int d : all[q]) {
          if (std::size_t(d) > c) rows.push_back(d);
        }
      }
      std::sort(rows.begin(), rows.end());
      for (const int d : rows) r[k++] = d;
    }
    p[np] = int(k);
    // The ordering: AMD, and METIS nested dissection as well where AMD's factor is dense (more
    // than kTryNestedDissection flops of a factorization per entry of L), the one whose
    // factorization takes fewer flops kept.
    symbolic_ = cholmod_analyze(m, &c_);
    ++this->analyses_;
    if (!symbolic_) throw std::runtime_error("cholmod_analyze failed (status " + std::to_string(c_.status) + ")");
    flops_per_entry_ = c_.lnz > 0 ? c_.fl / c_.lnz : 0.0;
    if (c_.fl > kTryNestedDissection * c_.lnz) {
      const double fl_amd = c_.fl;
      c_.method[0].ordering = CHOLMOD_METIS;
      cholmod_factor* nd = cholmod_analyze(m, &c_);
      c_.method[0].ordering = CHOLMOD_AMD;
      if (nd && c_.fl < fl_amd) {
        std::swap(nd, symbolic_);
        flops_per_entry_ = c_.lnz > 0 ? c_.fl / c_.lnz : 0.0;
      }
      if (nd) cholmod_free_factor(&nd, &c_);
    }
    cholmod_free_sparse(&m, &c_);
    const auto* perm = static_cast<const int*>(symbolic_->Perm);
    for (std::size_t q = 0; q < np; ++q) position_[std::size_t(perm[q])] = int(q);
    // The factorization: ldl_ where the factor is sparse, cholmod_factorize where it is dense.
    fixed_pattern_ = flops_per_entry_ <= kFixedPatternFlopsPerEntry;
    if (fixed_pattern_) lay_out_fixed_pattern(all);
  }

  // The upper triangle of P A Pᵀ for ldl_: column max(P c, P d) holds (c, d); where each
  // candidate's diagonal and couplings go (`all`: particle → its candidates).
  void lay_out_fixed_pattern(const std::vector<std::vector<int>>& all) {
    const std::size_t np = pattern_.size();
    std::vector<int> ap(np + 1, 0);
    coupled_.assign(np, {});
    for (std::size_t c = 0; c < np; ++c) {
      ++ap[std::size_t(position_[c]) + 1];
      for (const std::uint32_t q : {pattern_[c].i, pattern_[c].j}) {
        for (const int d : all[q]) {
          if (std::size_t(d) <= c) continue;
          coupled_[c].push_back({d, q, 0});
          ++ap[std::size_t(std::max(position_[c], position_[std::size_t(d)])) + 1];
        }
      }
    }
    for (std::size_t col = 0; col < np; ++col) ap[col + 1] += ap[col];
    std::vector<int> ai(static_cast<std::size_t>(ap[np])), at(ap.begin(), ap.end() - 1);
    diagonal_.assign(np, 0);
    for (std::size_t c = 0; c < np; ++c) {
      const int pc = position_[c];
      diagonal_[c] = at[std::size_t(pc)];
      ai[std::size_t(at[std::size_t(pc)]++)] = pc;
      for (Coupled& e : coupled_[c]) {
        const int pd = position_[std::size_t(e.d)];
        const int col = std::max(pc, pd);
        e.at = at[std::size_t(col)];
        ai[std::size_t(at[std::size_t(col)]++)] = std::min(pc, pd);
      }
    }
    ldl_.analyze(int(np), std::move(ap), std::move(ai));
  }

  void enter(int c, const Vec<D>& normal) {
    in_[std::size_t(c)] = 1;
    normal_[std::size_t(c)] = normal;
    incident_[pattern_[std::size_t(c)].i].push_back(c);
    incident_[pattern_[std::size_t(c)].j].push_back(c);
    order_.push_back(c);  // factor() builds the order this way; update() overwrites it
  }
  void leave(int c) {
    in_[std::size_t(c)] = 0;
    for (const std::uint32_t q : {pattern_[std::size_t(c)].i, pattern_[std::size_t(c)].j}) {
      auto& l = incident_[q];
      l.erase(std::find(l.begin(), l.end(), c));
    }
  }
  // (ξ S W Sᵀ)_cd of two candidates sharing particle q: ω_q (±n_c)·(±n_d), + where q is the
  // pair's j (ω_q = 1 unweighted).
  double coupling(int c, int d, std::uint32_t q) const {
    const double s = unit_coupling(c, d, q);
    return this->weights_.empty() ? s : this->weights_[q] * s;
  }
  double unit_coupling(int c, int d, std::uint32_t q) const {
    const double sc = pattern_[std::size_t(c)].j == q ? 1.0 : -1.0;
    const double sd = pattern_[std::size_t(d)].j == q ? 1.0 : -1.0;
    return sc * sd * normal_[std::size_t(c)].dot(normal_[std::size_t(d)]);
  }
  // (ξ A)_cc = ω_i + ω_j + βξ of an active candidate (2 + βξ unweighted).
  double diagonal_entry(std::size_t c) const {
    if (this->weights_.empty()) return 2.0 + beta_ * drag_;
    return (this->weights_[pattern_[c].i] + this->weights_[pattern_[c].j]) + beta_ * drag_;
  }
  // rcond = min D / max D over the active pivots; false when singular.
  bool finish() {
    const auto* lp = static_cast<const int*>(factor_->p);
    const auto* lx = static_cast<const double*>(factor_->x);
    double dmin = std::numeric_limits<double>::infinity(), dmax = 0.0;
    for (const int c : order_) {
      const double d = lx[lp[position_[std::size_t(c)]]];
      dmin = std::min(dmin, d);
      dmax = std::max(dmax, d);
    }
    if (order_.empty()) {
      rcond_ = 1.0;
    } else {
      rcond_ = (dmin > 0.0 && std::isfinite(dmax)) ? dmin / dmax : 0.0;
    }
    if (!(rcond_ > 0.0)) valid_ = false;  // an indefinite factor serves no solve or update
    return beta_ > 0.0 ? valid_ : rcond_ >= kSingularRcond;
  }

  // A candidate d > c sharing particle q with candidate c, and where their entry of P A Pᵀ goes.
  struct Coupled {
    int d;
    std::uint32_t q;
    int at;
  };

  cholmod_common c_{};
  bool fixed_pattern_ = false;          // ldl_ factors this pattern (else cholmod_factorize)
  FixedPatternLdl ldl_;                 // the numeric factorization of this pattern
  std::vector<std::vector<Coupled>> coupled_;  // candidate → the candidates after it it couples to
  std::vector<int> diagonal_;           // candidate → the place of its diagonal entry in ldl_
  std::vector<Pair> pattern_;
  // The candidates by their first particle (the smaller index): (the other, candidate). A few per
  // particle, so a scan beats a hash map (three lookups per contact and step).
  std::vector<std::vector<std::pair<std::uint32_t, int>>> by_first_;
  // The candidate of the pair (i, j), or −1 where it is not in the pattern.
  int candidate(std::uint32_t i, std::uint32_t j) const {
    const std::uint32_t a = std::min(i, j), b = std::max(i, j);
    if (a >= by_first_.size()) return -1;
    for (const auto& [other, c] : by_first_[a]) {
      if (other == b) return c;
    }
    return -1;
  }
  std::size_t n_ = 0;
  cholmod_factor* symbolic_ = nullptr;  // the analysis of the pattern, kept pristine
  cholmod_factor* factor_ = nullptr;    // the numeric LDLᵀ
  bool valid_ = false;                  // factor_ is a positive definite factor of in_
  std::vector<int> position_;           // candidate → row of the permuted factor
  std::vector<char> in_;                // candidate is in the factor
  std::vector<Vec<D>> normal_;          // its normal as factored
  std::vector<std::vector<int>> incident_;  // particle → candidates in the factor
  std::vector<int> order_;              // solve()'s k → candidate
  std::vector<std::uint64_t> wanted_;
  std::uint64_t stamp_ = 0;
  cholmod_dense *b_ = nullptr, *x_ = nullptr, *y_ = nullptr, *e_ = nullptr;
  cholmod_dense *b2_ = nullptr, *x2_ = nullptr, *y2_ = nullptr, *e2_ = nullptr;  // solve2()'s
  double drag_ = 1.0, beta_ = 0.0, rcond_ = 1.0;
  double flops_per_entry_ = 0.0;  // of the kept analysis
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
