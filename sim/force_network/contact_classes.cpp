#include "force_network/contact_classes.hpp"

#include <Eigen/SPQRSupport>
#include <Eigen/SparseCore>
#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>

namespace jamscale::sim {
namespace {

/// E = [S without the first particle's D columns | r | l (with the shear)] (see the header).
template <int D>
Eigen::SparseMatrix<double> extended_matrix(const ContactNetwork<D>& net, BoxFreedom freedom) {
  const Eigen::SparseMatrix<double> s = equilibrium_matrix<D>(net);
  const Eigen::Index particle_columns = s.cols() - D;
  const Eigen::Index box_columns = freedom == BoxFreedom::kVolume ? 1 : 2;
  std::vector<Eigen::Triplet<double>> entries;
  entries.reserve(std::size_t(s.nonZeros() + box_columns * s.rows()));
  for (Eigen::Index col = D; col < s.cols(); ++col) {
    for (Eigen::SparseMatrix<double>::InnerIterator it(s, col); it; ++it) {
      entries.emplace_back(it.row(), col - D, it.value());
    }
  }
  for (Eigen::Index c = 0; c < s.rows(); ++c) {
    entries.emplace_back(c, particle_columns, net.r[c]);
    if (box_columns == 2) entries.emplace_back(c, particle_columns + 1, net.l[c]);
  }
  Eigen::SparseMatrix<double> e(s.rows(), particle_columns + box_columns);
  e.setFromTriplets(entries.begin(), entries.end());
  return e;
}

/// The box freedoms of an isostatic network, or the reason it is not one.
template <int D>
bool freedom_of(const ContactNetwork<D>& net, BoxFreedom& freedom, std::string& why) {
  const auto excess = std::int64_t(net.contacts()) - std::int64_t(D * (net.particles - 1));
  if (net.particles >= 2 && (excess == 1 || excess == 2)) {
    freedom = excess == 1 ? BoxFreedom::kVolume : BoxFreedom::kVolumeAndShear;
    return true;
  }
  why = "N_c = " + std::to_string(net.contacts()) +
        " against D(N'-1) = " + std::to_string(D * (std::int64_t(net.particles) - 1)) +
        ": not isostatic (the response rule needs N_c - D(N'-1) = 1 or 2)";
  return false;
}

/// One factorization of E, solved for blocks of unit right-hand sides.
class OpeningSolver {
 public:
  explicit OpeningSolver(const Eigen::SparseMatrix<double>& e) : e_(e) {
    qr_.compute(e_);
    if (qr_.info() != Eigen::Success) throw std::runtime_error("response rule: SPQR failed");
    r_ = qr_.matrixR();
  }
  bool full_rank() const { return qr_.rank() == e_.cols(); }
  Eigen::Index rank() const { return qr_.rank(); }
  /// E⁻¹ B (E square, full rank): x = P R⁻¹ Qᵀ B, P the fill-reducing column permutation.
  Eigen::MatrixXd solve(const Eigen::MatrixXd& b) const {
    const Eigen::MatrixXd y = qr_.matrixQ().transpose() * b;
    const Eigen::MatrixXd z = r_.triangularView<Eigen::Upper>().solve(y.topRows(e_.cols()).eval());
    const auto perm = qr_.colsPermutation();
    if (perm.indices().data() == nullptr) return z;  // SPQR kept the columns in order
    Eigen::MatrixXd x(z.rows(), z.cols());
    for (Eigen::Index k = 0; k < z.rows(); ++k) x.row(perm.indices()[k]) = z.row(k);
    return x;
  }
  const Eigen::SparseMatrix<double>& matrix() const { return e_; }

 private:
  Eigen::SparseMatrix<double> e_;
  Eigen::SPQR<Eigen::SparseMatrix<double>> qr_;
  Eigen::SparseMatrix<double> r_;
};

/// The response of column u of E⁻¹ as particle displacements (mean removed) and box strains.
template <int D>
OpeningResponse<D> response_of(const ContactNetwork<D>& net, const Eigen::VectorXd& u,
                               BoxFreedom freedom) {
  OpeningResponse<D> out;
  out.displacement.assign(net.particles, Vec<D>::Zero());
  Vec<D> mean = Vec<D>::Zero();
  for (std::size_t q = 1; q < net.particles; ++q) {
    for (int a = 0; a < D; ++a) out.displacement[q][a] = u[Eigen::Index(D * (q - 1) + a)];
    mean += out.displacement[q];
  }
  mean /= double(net.particles);
  for (auto& d : out.displacement) d -= mean;
  const Eigen::Index box = Eigen::Index(D * (net.particles - 1));
  out.dilation = u[box];
  if (freedom == BoxFreedom::kVolumeAndShear) out.shear = u[box + 1];
  return out;
}

}  // namespace

template <int D>
std::vector<std::size_t> contacts_per_particle(const ContactNetwork<D>& network) {
  std::vector<std::size_t> z(network.particles, 0);
  for (std::size_t c = 0; c < network.contacts(); ++c) {
    ++z[network.i[c]];
    ++z[network.j[c]];
  }
  return z;
}

template <int D>
std::vector<ContactClass> buckler_classes(const ContactNetwork<D>& network) {
  const auto z = contacts_per_particle<D>(network);
  std::vector<ContactClass> out(network.contacts(), ContactClass::kExtended);
  for (std::size_t c = 0; c < network.contacts(); ++c) {
    if (z[network.i[c]] == D + 1 || z[network.j[c]] == D + 1) out[c] = ContactClass::kLocalized;
  }
  return out;
}

template <int D>
ContactResponses response_classes(const ContactNetwork<D>& network,
                                  const ResponseOptions& options) {
  ContactResponses out;
  if (!freedom_of<D>(network, out.freedom, out.message)) {
    out.status = ResponseStatus::kNotIsostatic;
    return out;
  }
  const OpeningSolver solver(extended_matrix<D>(network, out.freedom));
  if (!solver.full_rank()) {
    out.status = ResponseStatus::kSingular;
    out.message = "E has rank " + std::to_string(solver.rank()) + " of " +
                  std::to_string(solver.matrix().cols()) + ": the network is floppy";
    return out;
  }
  const Eigen::Index n = solver.matrix().rows();
  out.pair_fraction.resize(std::size_t(n));
  out.participation.resize(std::size_t(n));
  out.dilation.resize(std::size_t(n));
  out.classes.resize(std::size_t(n));
  const Eigen::Index block = std::max<Eigen::Index>(1, options.block);
  const double threshold = std::pow(double(network.particles), options.localized_exponent);
  for (Eigen::Index start = 0; start < n; start += block) {
    const Eigen::Index width = std::min(block, n - start);
    Eigen::MatrixXd b = Eigen::MatrixXd::Zero(n, width);
    for (Eigen::Index k = 0; k < width; ++k) b(start + k, k) = 1.0;
    const Eigen::MatrixXd u = solver.solve(b);
    out.residual = std::max(out.residual, (solver.matrix() * u - b).cwiseAbs().maxCoeff());
    for (Eigen::Index k = 0; k < width; ++k) {
      const auto c = std::size_t(start + k);
      const auto resp = response_of<D>(network, u.col(k), out.freedom);
      double sum2 = 0.0, sum4 = 0.0;
      for (const auto& d : resp.displacement) {
        sum2 += d.squaredNorm();
        sum4 += d.squaredNorm() * d.squaredNorm();
      }
      const double pair = resp.displacement[network.i[c]].squaredNorm() +
                          resp.displacement[network.j[c]].squaredNorm();
      out.dilation[c] = resp.dilation;
      out.pair_fraction[c] = sum2 > 0.0 ? pair / sum2 : 0.0;
      out.participation[c] = sum4 > 0.0 ? sum2 * sum2 / (double(network.particles) * sum4) : 0.0;
      out.classes[c] = out.participation[c] * double(network.particles) < threshold
                           ? ContactClass::kLocalized
                           : ContactClass::kExtended;
    }
  }
  return out;
}

template <int D>
OpeningResponse<D> opening_response(const ContactNetwork<D>& network, std::size_t c) {
  if (c >= network.contacts()) {
    throw std::invalid_argument("opening_response: contact " + std::to_string(c) + " of " +
                                std::to_string(network.contacts()));
  }
  BoxFreedom freedom = BoxFreedom::kVolume;
  std::string why;
  if (!freedom_of<D>(network, freedom, why))
    throw std::invalid_argument("opening_response: " + why);
  const OpeningSolver solver(extended_matrix<D>(network, freedom));
  if (!solver.full_rank()) throw std::invalid_argument("opening_response: the network is floppy");
  Eigen::MatrixXd b = Eigen::MatrixXd::Zero(solver.matrix().rows(), 1);
  b(Eigen::Index(c), 0) = 1.0;
  return response_of<D>(network, solver.solve(b).col(0), freedom);
}

double classification_agreement(const std::vector<ContactClass>& a,
                                const std::vector<ContactClass>& b) {
  if (a.size() != b.size() || a.empty()) {
    throw std::invalid_argument("classification_agreement: " + std::to_string(a.size()) +
                                " against " + std::to_string(b.size()) + " contacts");
  }
  std::size_t same = 0;
  for (std::size_t c = 0; c < a.size(); ++c) same += a[c] == b[c];
  return double(same) / double(a.size());
}

#define JAMSCALE_CONTACT_CLASSES(D)                                                                \
  template std::vector<std::size_t> contacts_per_particle<D>(const ContactNetwork<D>&);            \
  template std::vector<ContactClass> buckler_classes<D>(const ContactNetwork<D>&);                 \
  template ContactResponses response_classes<D>(const ContactNetwork<D>&, const ResponseOptions&); \
  template OpeningResponse<D> opening_response<D>(const ContactNetwork<D>&, std::size_t);
JAMSCALE_CONTACT_CLASSES(2)
JAMSCALE_CONTACT_CLASSES(3)
#undef JAMSCALE_CONTACT_CLASSES

}  // namespace jamscale::sim
