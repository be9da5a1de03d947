#include "force_network/force_network.hpp"

#include <SuiteSparseQR.hpp>

#include <Eigen/SVD>
#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>
#include <string>

#include "jamscale/sim/observables.hpp"

namespace jamscale::sim {

namespace {

/// cholmod_common of the long-index interface SPQR uses, started and finished with its scope.
class CholmodCommon {
 public:
  CholmodCommon() { cholmod_l_start(&cc_); }
  ~CholmodCommon() { cholmod_l_finish(&cc_); }
  CholmodCommon(const CholmodCommon&) = delete;
  CholmodCommon& operator=(const CholmodCommon&) = delete;
  cholmod_common* get() { return &cc_; }

 private:
  cholmod_common cc_;
};

/// A copy of a compressed column-major Eigen matrix as a cholmod_sparse, freed with its scope.
class CholmodSparse {
 public:
  CholmodSparse(const Eigen::SparseMatrix<double>& a, cholmod_common* cc) : cc_(cc) {
    const auto nnz = static_cast<std::size_t>(a.nonZeros());
    m_ = cholmod_l_allocate_sparse(std::size_t(a.rows()), std::size_t(a.cols()), nnz, 1, 1, 0,
                                   CHOLMOD_REAL, cc);
    if (m_ == nullptr) throw std::runtime_error("force network: cholmod_l_allocate_sparse failed");
    auto* p = static_cast<SuiteSparse_long*>(m_->p);
    auto* i = static_cast<SuiteSparse_long*>(m_->i);
    auto* x = static_cast<double*>(m_->x);
    for (Eigen::Index k = 0; k <= a.cols(); ++k) p[k] = a.outerIndexPtr()[k];
    for (std::size_t k = 0; k < nnz; ++k) {
      i[k] = a.innerIndexPtr()[k];
      x[k] = a.valuePtr()[k];
    }
  }
  ~CholmodSparse() { cholmod_l_free_sparse(&m_, cc_); }
  CholmodSparse(const CholmodSparse&) = delete;
  CholmodSparse& operator=(const CholmodSparse&) = delete;
  cholmod_sparse* get() { return m_; }

 private:
  cholmod_common* cc_;
  cholmod_sparse* m_ = nullptr;
};

/// Residual and orthonormality of a basis of ker Sᵀ.
void check_basis(const Eigen::SparseMatrix<double>& s, SelfStressSpace& out) {
  out.residual = 0.0;
  out.orthonormality = 0.0;
  if (out.basis.cols() == 0) return;
  const Eigen::MatrixXd st_q = s.transpose() * out.basis;
  out.residual = st_q.colwise().norm().maxCoeff();
  const Eigen::MatrixXd gram = out.basis.transpose() * out.basis;
  out.orthonormality =
      (gram - Eigen::MatrixXd::Identity(gram.rows(), gram.cols())).cwiseAbs().maxCoeff();
}

template <int D>
void check_contact(std::size_t n, const Contact<D>& c, std::size_t k) {
  if (c.i >= n || c.j >= n || c.i == c.j) {
    throw std::invalid_argument("contact_network: contact " + std::to_string(k) + " joins " +
                                std::to_string(c.i) + " and " + std::to_string(c.j) + " of " +
                                std::to_string(n) + " particles");
  }
}

/// The network of `contacts` with their branches `branch` (same order).
template <int D>
ContactNetwork<D> build_network(std::size_t n, const std::vector<Contact<D>>& contacts,
                                const VecArray<D>& branch, RattlerRule rule) {
  for (std::size_t k = 0; k < contacts.size(); ++k) check_contact<D>(n, contacts[k], k);
  std::vector<bool> dropped(n, true);
  if (rule == RattlerRule::kRemove) {
    const auto coord = coordination<D>(n, contacts);
    for (std::size_t q = 0; q < n; ++q) dropped[q] = coord.rattler[q];
  } else {
    for (const auto& c : contacts) dropped[c.i] = dropped[c.j] = false;
  }
  ContactNetwork<D> net;
  std::vector<std::uint32_t> index(n, 0);
  for (std::size_t q = 0; q < n; ++q) {
    if (dropped[q]) continue;
    index[q] = std::uint32_t(net.particle.size());
    net.particle.push_back(std::uint32_t(q));
  }
  net.particles = net.particle.size();
  net.rattlers = rule == RattlerRule::kRemove ? n - net.particles : 0;
  std::vector<double> r, l, f;
  for (std::size_t k = 0; k < contacts.size(); ++k) {
    const auto& c = contacts[k];
    if (dropped[c.i] || dropped[c.j]) continue;
    const double length = branch[k].norm();
    if (!(length > 0.0) || !std::isfinite(length)) {
      throw std::invalid_argument("contact_network: contact " + std::to_string(k) +
                                  " has a zero or non-finite branch");
    }
    const Vec<D> normal = branch[k] / length;
    const bool ordered = c.i < c.j;  // the normal points from the lower index to the higher
    net.source.push_back(k);
    net.i.push_back(index[ordered ? c.i : c.j]);
    net.j.push_back(index[ordered ? c.j : c.i]);
    net.normal.push_back(ordered ? normal : Vec<D>(-normal));
    r.push_back(length);
    l.push_back(branch[k][kFlow] * normal[kGradient]);  // invariant under r → −r
    f.push_back(c.force);
  }
  net.r = Eigen::Map<const Eigen::VectorXd>(r.data(), Eigen::Index(r.size()));
  net.l = Eigen::Map<const Eigen::VectorXd>(l.data(), Eigen::Index(l.size()));
  net.force = Eigen::Map<const Eigen::VectorXd>(f.data(), Eigen::Index(f.size()));
  return net;
}

}  // namespace

template <int D>
ContactNetwork<D> contact_network(std::size_t n, const std::vector<Contact<D>>& contacts,
                                  RattlerRule rule) {
  VecArray<D> branch(contacts.size());
  for (std::size_t k = 0; k < contacts.size(); ++k) branch[k] = contacts[k].branch;
  return build_network<D>(n, contacts, branch, rule);
}

template <int D>
ContactNetwork<D> contact_network(const LeesEdwardsBox<D>& box, const VecArray<D>& position,
                                  const std::vector<Contact<D>>& contacts, RattlerRule rule) {
  VecArray<D> branch(contacts.size());
  for (std::size_t k = 0; k < contacts.size(); ++k) {
    check_contact<D>(position.size(), contacts[k], k);
    branch[k] = box.minimum_image(position[contacts[k].j] - position[contacts[k].i]);
  }
  return build_network<D>(position.size(), contacts, branch, rule);
}

template <int D>
Eigen::SparseMatrix<double> equilibrium_matrix(const ContactNetwork<D>& network) {
  std::vector<Eigen::Triplet<double>> t;
  t.reserve(2 * D * network.contacts());
  for (std::size_t c = 0; c < network.contacts(); ++c) {
    for (int a = 0; a < D; ++a) {
      t.emplace_back(Eigen::Index(c), Eigen::Index(D * network.j[c] + a), network.normal[c][a]);
      t.emplace_back(Eigen::Index(c), Eigen::Index(D * network.i[c] + a), -network.normal[c][a]);
    }
  }
  Eigen::SparseMatrix<double> s(Eigen::Index(network.contacts()),
                                Eigen::Index(D * network.particles));
  s.setFromTriplets(t.begin(), t.end());
  s.makeCompressed();
  return s;
}

template <int D>
Eigen::VectorXd net_forces(const ContactNetwork<D>& network, const Eigen::VectorXd& f) {
  if (f.size() != Eigen::Index(network.contacts())) {
    throw std::invalid_argument("net_forces: one force per contact expected");
  }
  Eigen::VectorXd out = Eigen::VectorXd::Zero(Eigen::Index(D * network.particles));
  for (std::size_t c = 0; c < network.contacts(); ++c) {
    const Vec<D> fn = f[Eigen::Index(c)] * network.normal[c];
    out.template segment<D>(Eigen::Index(D * network.j[c])) += fn;
    out.template segment<D>(Eigen::Index(D * network.i[c])) -= fn;
  }
  return out;
}

SelfStressSpace self_stress_spqr(const Eigen::SparseMatrix<double>& s, int dimension, double tol) {
  SelfStressSpace out;
  out.contacts = s.rows();
  out.columns = s.cols();
  if (s.rows() == 0) {
    out.basis.resize(0, 0);
    return out;
  }
  // The translations' columns (the first particle's) dropped: the range of S is unchanged.
  const Eigen::Index kept = std::max<Eigen::Index>(s.cols() - dimension, 0);
  if (kept == 0) {
    out.basis = Eigen::MatrixXd::Identity(s.rows(), s.rows());
    check_basis(s, out);
    return out;
  }
  Eigen::SparseMatrix<double> reduced = s.rightCols(kept);
  reduced.makeCompressed();
  CholmodCommon cc;
  CholmodSparse a(reduced, cc.get());
  SuiteSparseQR_factorization<double>* qr = SuiteSparseQR_factorize<double>(
      SPQR_ORDERING_DEFAULT, tol < 0.0 ? SPQR_DEFAULT_TOL : tol, a.get(), cc.get());
  if (qr == nullptr) {
    throw std::runtime_error("self_stress_spqr: SuiteSparseQR_factorize failed (status " +
                             std::to_string(cc.get()->status) + ")");
  }
  out.rank = qr->rank;
  out.tolerance = cc.get()->SPQR_tol_used;
  const Eigen::Index m = s.rows();
  const Eigen::Index k = m - out.rank;
  out.basis.resize(m, k);
  if (k > 0) {
    cholmod_dense* x = cholmod_l_zeros(std::size_t(m), std::size_t(k), CHOLMOD_REAL, cc.get());
    auto* xv = static_cast<double*>(x->x);
    for (Eigen::Index c = 0; c < k; ++c) xv[c * m + out.rank + c] = 1.0;  // column-major, ld = m
    cholmod_dense* y = SuiteSparseQR_qmult<double>(SPQR_QX, qr, x, cc.get());
    cholmod_l_free_dense(&x, cc.get());
    if (y == nullptr) {
      SuiteSparseQR_free<double>(&qr, cc.get());
      throw std::runtime_error("self_stress_spqr: SuiteSparseQR_qmult failed");
    }
    const auto* yv = static_cast<const double*>(y->x);
    for (Eigen::Index c = 0; c < k; ++c) {
      for (Eigen::Index row = 0; row < m; ++row)
        out.basis(row, c) = yv[c * Eigen::Index(y->d) + row];
    }
    cholmod_l_free_dense(&y, cc.get());
  }
  SuiteSparseQR_free<double>(&qr, cc.get());
  check_basis(s, out);
  return out;
}

SelfStressSpace self_stress_dense(const Eigen::MatrixXd& s, double rel_tol) {
  SelfStressSpace out;
  out.contacts = s.rows();
  out.columns = s.cols();
  const Eigen::Index m = s.rows();
  if (m == 0) return out;
  if (rel_tol < 0.0)
    rel_tol = 20.0 * double(s.rows() + s.cols()) * std::numeric_limits<double>::epsilon();
  // Two-sided Jacobi: slow but accurate on the many exactly-zero singular values of lattices
  // (the divide-and-conquer BDCSVD of Eigen 3.4 returned NaN vectors on the cubic lattice).
  const Eigen::JacobiSVD<Eigen::MatrixXd> svd(s, Eigen::ComputeFullU);
  const Eigen::VectorXd& sv = svd.singularValues();
  const double top = sv.size() > 0 ? sv[0] : 0.0;
  out.tolerance = rel_tol * top;
  out.rank = 0;
  for (Eigen::Index q = 0; q < sv.size(); ++q) out.rank += sv[q] > out.tolerance;
  out.basis = svd.matrixU().rightCols(m - out.rank);
  check_basis(s.sparseView(), out);
  return out;
}

double projector_distance(const Eigen::MatrixXd& a, const Eigen::MatrixXd& b) {
  if (a.cols() != b.cols()) return 1.0;
  if (a.cols() == 0) return 0.0;
  if (!a.allFinite() || !b.allFinite()) return std::nan("");  // fails any comparison
  // ‖(I − P_a) b‖₂ = sin of the largest principal angle = ‖P_a − P_b‖₂ for equal dimensions;
  // formed this way it keeps small angles to round-off (√(1 − cos²) would not).
  const Eigen::MatrixXd off = b - a * (a.transpose() * b);
  const Eigen::JacobiSVD<Eigen::MatrixXd> svd(off);
  return svd.singularValues()[0];
}

template <int D>
ForceNetwork<D> force_network(const LeesEdwardsBox<D>& box, const VecArray<D>& position,
                              const std::vector<Contact<D>>& contacts, RattlerRule rule) {
  ForceNetwork<D> out;
  out.network = contact_network<D>(box, position, contacts, rule);
  out.space = self_stress_spqr(equilibrium_matrix<D>(out.network), D);
  out.volume = box.volume();
  return out;
}

template <int D>
PackingAppendixC appendix_c_of(const ForceNetwork<D>& fn) {
  const auto& net = fn.network;
  PackingAppendixC out;
  out.pressure = network_pressure(net.force, net.r, fn.volume, D);
  out.sigma_xy = network_sigma_xy(net.force, net.l, fn.volume);
  out.basis = force_basis(fn.space.basis, net.force, net.l);
  if (!out.basis.valid || out.basis.complement.cols() == 0) {
    out.quantities.note = "no f2: " + out.basis.note;
    return out;
  }
  // A contact at zero force can come out slightly negative in f1: the projection moves each
  // entry of the unit f1 by at most sin(angle). Those are zero for the interval.
  Eigen::VectorXd f1 = out.basis.f1;
  const double floor = 2.0 * std::sin(out.basis.angle) + 1e-14;
  for (auto& x : f1) {
    if (x < 0.0 && x > -floor) x = 0.0;
  }
  out.quantities = appendix_c(f1, out.basis.f2(), net.r, net.l, fn.volume, D);
  if (out.basis.complement.cols() > 1)
    out.quantities.note += (out.quantities.note.empty() ? "" : "; ") + out.basis.note;
  return out;
}

#define JAMSCALE_FORCE_NETWORK_INSTANTIATE(D)                                                 \
  template ContactNetwork<D> contact_network<D>(std::size_t, const std::vector<Contact<D>>&,  \
                                                RattlerRule);                                 \
  template ContactNetwork<D> contact_network<D>(const LeesEdwardsBox<D>&, const VecArray<D>&, \
                                                const std::vector<Contact<D>>&, RattlerRule); \
  template Eigen::SparseMatrix<double> equilibrium_matrix<D>(const ContactNetwork<D>&);       \
  template Eigen::VectorXd net_forces<D>(const ContactNetwork<D>&, const Eigen::VectorXd&);   \
  template ForceNetwork<D> force_network<D>(const LeesEdwardsBox<D>&, const VecArray<D>&,     \
                                            const std::vector<Contact<D>>&, RattlerRule);     \
  template PackingAppendixC appendix_c_of<D>(const ForceNetwork<D>&);
JAMSCALE_FORCE_NETWORK_INSTANTIATE(2)
JAMSCALE_FORCE_NETWORK_INSTANTIATE(3)
#undef JAMSCALE_FORCE_NETWORK_INSTANTIATE

}  // namespace jamscale::sim
