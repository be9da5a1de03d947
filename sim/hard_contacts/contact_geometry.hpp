#pragma once
/// \file contact_geometry.hpp
/// The geometry of hard contacts and the contact matrix S.
///
/// For a pair c = (i, j), i < j, the branch vector r_c = R_j − R_i (minimum image), the gap
/// h_c = |r_c| − (d_i + d_j)/2 and the unit normal n_c = r_c/|r_c|. For a set of contacts the
/// matrix S maps particle displacements to gap changes,
///
///     (S δR)_c = n_c·(δR_j − δR_i),
///
/// and Sᵀ maps contact forces to the forces on the particles. S is never formed: the functions
/// below apply it. With per-particle weights W = diag(w_i ⊗ I_D) (a mobility: w_i = 1/ξ for the
/// overdamped engine, 1/m_i for contact dynamics with masses) the contact operator is S W Sᵀ and
/// the particles' response to the forces f is W Sᵀ f. The weights are given as w_i = ω_i / ξ:
/// a scale ξ (the drag) and dimensionless relative weights ω_i, where an empty list means ω_i = 1
/// (the uniform case, evaluated with exactly the arithmetic of S Sᵀ/ξ).

#include <Eigen/Core>
#include <algorithm>
#include <cassert>
#include <cmath>
#include <cstdint>
#include <limits>
#include <vector>

#include "jamscale/sim/box.hpp"
#include "jamscale/sim/neighbor_list.hpp"
#include "jamscale/sim/vec.hpp"

namespace jamscale::sim {

/// An active contact for the solver: particles i < j and the unit normal from i to j.
template <int D>
struct SolverContact {
  std::uint32_t i, j;
  Vec<D> normal;
};

/// Relative per-particle weights ω_i of W = diag(ω_i/ξ): empty for ω_i = 1.
using RelativeWeights = std::vector<double>;

/// The touching pairs of a configuration and what the solvers need of them.
template <int D>
struct ContactGeometry {
  std::vector<Pair> touching;  ///< pairs with gap < contact_gap, sorted (the list's order)
  std::vector<Vec<D>> r;       ///< branch vectors of `touching`
  std::vector<double> gap;     ///< gaps of `touching`
  double min_gap = 0.0;        ///< over the pairs within `window` (∞ if none)
  std::uint32_t worst_i = 0, worst_j = 0;  ///< the pair of min_gap
};

/// Scans the listed pairs (sorted): the pairs with gap < contact_gap go to g, those with gap <
/// window (≥ contact_gap) to `near`, in list order. Most pairs of a Verlet list are beyond the
/// window: they are passed over on the squared distance, without a square root.
template <int D>
void scan_contacts(const std::vector<Pair>& listed, const VecArray<D>& position,
                   const std::vector<double>& diameter, const LeesEdwardsBox<D>& box, double window,
                   double contact_gap, ContactGeometry<D>& g, std::vector<Pair>& near) {
  g.touching.clear();
  g.r.clear();
  g.gap.clear();
  near.clear();
  g.min_gap = std::numeric_limits<double>::infinity();
  assert(std::is_sorted(listed.begin(), listed.end()));  // touching and near inherit the order
  for (const Pair& p : listed) {
    const Vec<D> r = box.minimum_image(position[p.j] - position[p.i]);
    const double sigma = 0.5 * (diameter[p.i] + diameter[p.j]);
    if (r.squaredNorm() >= (sigma + window) * (sigma + window)) continue;
    const double h = r.norm() - sigma;
    if (h < g.min_gap) {
      g.min_gap = h;
      g.worst_i = p.i;
      g.worst_j = p.j;
    }
    if (h < window) near.push_back(p);
    if (h < contact_gap) {
      g.touching.push_back(p);
      g.r.push_back(r);
      g.gap.push_back(h);
    }
  }
}

/// out = (S W Sᵀ) x on these contacts, exactly from their normals (U: workspace, one entry per
/// particle; it holds Sᵀ x afterwards).
template <int D>
void apply_contact_operator(const std::vector<SolverContact<D>>& contacts, double drag,
                            const RelativeWeights& weight, VecArray<D>& U, const Eigen::VectorXd& x,
                            Eigen::VectorXd& out) {
  assert(x.size() == Eigen::Index(contacts.size()));
  std::fill(U.begin(), U.end(), Vec<D>::Zero());
  for (std::size_t k = 0; k < contacts.size(); ++k) {
    const Vec<D> fn = x[Eigen::Index(k)] * contacts[k].normal;
    U[contacts[k].j] += fn;
    U[contacts[k].i] -= fn;
  }
  out.resize(Eigen::Index(contacts.size()));
  if (weight.empty()) {
    for (std::size_t k = 0; k < contacts.size(); ++k) {
      out[Eigen::Index(k)] = contacts[k].normal.dot(U[contacts[k].j] - U[contacts[k].i]) / drag;
    }
    return;
  }
  for (std::size_t k = 0; k < contacts.size(); ++k) {
    const auto& c = contacts[k];
    out[Eigen::Index(k)] = c.normal.dot(weight[c.j] * U[c.j] - weight[c.i] * U[c.i]) / drag;
  }
}

/// U = W Sᵀ f: the particles' response (velocities, for the overdamped engine) to the contact
/// forces f. U is resized to n.
template <int D>
void particle_response(const std::vector<SolverContact<D>>& contacts, double drag,
                       const RelativeWeights& weight, const Eigen::VectorXd& f, std::size_t n,
                       VecArray<D>& U) {
  assert(f.size() == Eigen::Index(contacts.size()));
  assert(weight.empty() || weight.size() == n);
  U.resize(n);
  std::fill(U.begin(), U.end(), Vec<D>::Zero());
  for (std::size_t k = 0; k < contacts.size(); ++k) {
    const auto& c = contacts[k];
    const Vec<D> fn = (f[Eigen::Index(k)] / drag) * c.normal;
    if (weight.empty()) {
      U[c.j] += fn;
      U[c.i] -= fn;
    } else {
      U[c.j] += weight[c.j] * fn;
      U[c.i] -= weight[c.i] * fn;
    }
  }
}

/// (S V)_c = n_c·(V_j − V_i) of one contact: its closing rate (ḣ) under the velocities V.
template <int D>
double contact_rate(const Vec<D>& normal, const VecArray<D>& V, std::uint32_t i, std::uint32_t j) {
  return normal.dot(V[j] - V[i]);
}

}  // namespace jamscale::sim
