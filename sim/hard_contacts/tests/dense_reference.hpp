#pragma once
// The slow, obviously correct twins of the hard-contact tests: S formed as a dense matrix, the
// operator S W Sᵀ from it, random networks with random normals and weights.
#include <Eigen/Dense>
#include <algorithm>
#include <cmath>
#include <random>
#include <vector>

#include "hard_contacts/contact_geometry.hpp"

namespace hard_reference {

namespace sim = jamscale::sim;

/// S (contacts × D n): row c holds +n_c at particle j's columns and −n_c at particle i's.
template <int D>
Eigen::MatrixXd contact_matrix(const std::vector<sim::SolverContact<D>>& contacts, std::size_t n) {
  Eigen::MatrixXd s = Eigen::MatrixXd::Zero(Eigen::Index(contacts.size()), Eigen::Index(D * n));
  for (std::size_t c = 0; c < contacts.size(); ++c) {
    for (int a = 0; a < D; ++a) {
      s(Eigen::Index(c), Eigen::Index(D * contacts[c].j + a)) += contacts[c].normal[a];
      s(Eigen::Index(c), Eigen::Index(D * contacts[c].i + a)) -= contacts[c].normal[a];
    }
  }
  return s;
}

/// W = diag(ω_i/ξ ⊗ I_D) (ω empty: all one).
template <int D>
Eigen::MatrixXd mobility(const sim::RelativeWeights& w, std::size_t n, double drag) {
  Eigen::VectorXd diag(Eigen::Index(D * n));
  for (std::size_t q = 0; q < n; ++q) diag.segment<D>(Eigen::Index(D * q)).setConstant((w.empty() ? 1.0 : w[q]) / drag);
  return diag.asDiagonal();
}

/// S W Sᵀ + βI.
template <int D>
Eigen::MatrixXd contact_operator(const std::vector<sim::SolverContact<D>>& contacts, std::size_t n, double drag,
                                 const sim::RelativeWeights& w, double beta = 0.0) {
  const Eigen::MatrixXd s = contact_matrix<D>(contacts, n);
  return s * mobility<D>(w, n, drag) * s.transpose() +
         beta * Eigen::MatrixXd::Identity(Eigen::Index(contacts.size()), Eigen::Index(contacts.size()));
}

template <int D>
sim::Vec<D> random_unit(std::mt19937_64& rng) {
  std::normal_distribution<double> g;
  sim::Vec<D> v;
  for (int a = 0; a < D; ++a) v[a] = g(rng);
  return v.normalized();
}

/// Weights ω_i uniform in [0.2, 5]: a mixture of masses over a decade and more.
inline sim::RelativeWeights random_weights(std::size_t n, std::mt19937_64& rng) {
  std::uniform_real_distribution<double> u(std::log(0.2), std::log(5.0));
  sim::RelativeWeights w(n);
  for (auto& x : w) x = std::exp(u(rng));
  return w;
}

/// m distinct random pairs on n particles (sorted), each with a random normal.
template <int D>
std::vector<sim::SolverContact<D>> random_contacts(std::size_t n, std::size_t m, std::mt19937_64& rng) {
  std::vector<sim::Pair> pairs;
  std::uniform_int_distribution<std::uint32_t> pick(0, std::uint32_t(n - 1));
  while (pairs.size() < m) {
    std::uint32_t i = pick(rng), j = pick(rng);
    if (i == j) continue;
    const sim::Pair p{std::min(i, j), std::max(i, j)};
    if (std::find(pairs.begin(), pairs.end(), p) == pairs.end()) pairs.push_back(p);
  }
  std::sort(pairs.begin(), pairs.end());
  std::vector<sim::SolverContact<D>> c;
  for (const auto& p : pairs) c.push_back({p.i, p.j, random_unit<D>(rng)});
  return c;
}

}  // namespace hard_reference
