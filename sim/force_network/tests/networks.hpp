#pragma once
// Networks for the force-network tests and the benchmark: periodic lattices, hand-built
// clusters, random networks (all pairs within a cutoff of a random configuration) and soft
// packings brought close to jamming by FIRE.
#include <algorithm>
#include <cmath>
#include <cstdint>
#include <random>
#include <vector>

#include "jamscale/sim/box.hpp"
#include "jamscale/sim/engine.hpp"
#include "jamscale/sim/neighbor_list.hpp"
#include "jamscale/sim/vec.hpp"
#include "minimize/fire.hpp"

namespace network_fixtures {

namespace sim = jamscale::sim;

template <int D>
struct Configuration {
  sim::LeesEdwardsBox<D> box;
  sim::VecArray<D> position;
  std::vector<double> diameter;
  std::vector<sim::Contact<D>> contacts;
};

/// Every pair i < j whose minimum-image distance is below `cutoff`, with unit forces (brute
/// force over all pairs: the test oracle's way, fine up to a few thousand particles).
template <int D>
std::vector<sim::Contact<D>> pairs_within(const sim::LeesEdwardsBox<D>& box,
                                          const sim::VecArray<D>& x, double cutoff) {
  std::vector<sim::Contact<D>> out;
  for (std::uint32_t i = 0; i < x.size(); ++i) {
    for (std::uint32_t j = i + 1; j < x.size(); ++j) {
      const sim::Vec<D> r = box.minimum_image(x[j] - x[i]);
      if (r.squaredNorm() < cutoff * cutoff) out.push_back({i, j, r, 1.0, 0.0});
    }
  }
  return out;
}

/// The square (2D) or simple cubic (3D) lattice of L^D unit disks/spheres in a periodic box of
/// side L: every particle touches its 2D nearest neighbours.
template <int D>
Configuration<D> cubic_lattice(int L) {
  Configuration<D> c;
  c.box = sim::LeesEdwardsBox<D>(sim::Vec<D>::Constant(double(L)));
  const int n = int(std::pow(L, D));
  for (int q = 0; q < n; ++q) {
    sim::Vec<D> r;
    int rest = q;
    for (int a = 0; a < D; ++a) {
      r[a] = rest % L;
      rest /= L;
    }
    c.position.push_back(r);
  }
  c.diameter.assign(std::size_t(n), 1.0);
  c.contacts = pairs_within<D>(c.box, c.position, 1.0 + 1e-9);
  return c;
}

/// The triangular lattice of Lx × Ly unit disks (Ly even) in its periodic box Lx × Ly √3/2:
/// six contacts per disk.
inline Configuration<2> triangular_lattice(int lx, int ly) {
  Configuration<2> c;
  const double h = std::sqrt(3.0) / 2.0;
  c.box = sim::LeesEdwardsBox<2>(sim::Vec<2>(lx, ly * h));
  for (int j = 0; j < ly; ++j) {
    for (int i = 0; i < lx; ++i) c.position.push_back(sim::Vec<2>(i + 0.5 * (j % 2), j * h));
  }
  c.diameter.assign(c.position.size(), 1.0);
  c.contacts = pairs_within<2>(c.box, c.position, 1.0 + 1e-9);
  return c;
}

/// n random points at unit number density in a box with the given strain, all pairs within
/// `cutoff` (≈ √(z/π) in 2D for a mean coordination z before rattler removal).
template <int D>
Configuration<D> random_network(std::size_t n, double cutoff, double strain, std::uint64_t seed) {
  Configuration<D> c;
  const double side = std::pow(double(n), 1.0 / D);
  c.box = sim::LeesEdwardsBox<D>(sim::Vec<D>::Constant(side), strain);
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> u(0.0, side);
  for (std::size_t q = 0; q < n; ++q) {
    sim::Vec<D> r;
    for (int a = 0; a < D; ++a) r[a] = u(rng);
    c.position.push_back(r);
  }
  c.diameter.assign(n, 1.0);
  c.contacts = pairs_within<D>(c.box, c.position, cutoff);
  return c;
}

/// Harmonic soft contacts (unit stiffness) of a configuration: f = δ = d_ij − |r_ij| > 0.
template <int D>
std::vector<sim::Contact<D>> soft_contacts(const Configuration<D>& c) {
  std::vector<sim::Contact<D>> out;
  const double largest = *std::max_element(c.diameter.begin(), c.diameter.end());
  for (const auto& p : sim::brute_force_pairs<D>(c.position, c.box, largest)) {
    const sim::Vec<D> r = c.box.minimum_image(c.position[p.j] - c.position[p.i]);
    const double overlap = 0.5 * (c.diameter[p.i] + c.diameter[p.j]) - r.norm();
    if (overlap > 0.0) out.push_back({p.i, p.j, r, overlap, overlap});
  }
  return out;
}

/// FIRE on the harmonic energy at fixed box until the largest net force is ≤ tolerance (pairs
/// from the cell/Verlet list of the sim core).
template <int D>
sim::FireResult relax(Configuration<D>& c, double tolerance) {
  const double largest = *std::max_element(c.diameter.begin(), c.diameter.end());
  sim::NeighborList<D> list(largest, 0.2 * largest);
  sim::FireProblem<D> problem;
  problem.evaluate = [&](const sim::VecArray<D>& x, sim::VecArray<D>& force) {
    std::fill(force.begin(), force.end(), sim::Vec<D>::Zero());
    // The list needs a box of at least twice its range (minimum image); small boxes use all pairs.
    const bool small = c.box.lengths().minCoeff() < 2.0 * list.range();
    if (!small) list.update(x, c.box);
    std::vector<sim::Pair> all;
    const auto& pairs = small ? (all = sim::brute_force_pairs<D>(x, c.box, largest)) : list.pairs();
    for (const auto& p : pairs) {
      const sim::Vec<D> r = c.box.minimum_image(x[p.j] - x[p.i]);
      const double sigma = 0.5 * (c.diameter[p.i] + c.diameter[p.j]);
      if (r.squaredNorm() >= sigma * sigma) continue;
      const double d = r.norm();
      const sim::Vec<D> f = ((sigma - d) / d) * r;  // repulsion on j, along r
      force[p.j] += f;
      force[p.i] -= f;
    }
    double worst = 0.0;
    for (const auto& f : force) worst = std::max(worst, f.cwiseAbs().maxCoeff());
    return worst;
  };
  problem.wrap = [&](sim::Vec<D>& r) { c.box.wrap(r); };
  sim::FireParams params;
  params.max_iterations = 1000000;
  return sim::fire_minimize<D>(c.position, problem, tolerance, params);
}

/// A bidisperse (1 : 1.4) soft packing of n particles just above jamming at fixed box: bisection
/// in φ (positions rescaled affinely from the last jammed state, relaxed by FIRE) until the
/// jammed and unjammed densities are `resolution` apart; the last jammed state is returned, its
/// overlaps of order resolution. `force_tolerance` is FIRE's on the largest net force.
template <int D>
Configuration<D> packing_near_jamming(std::size_t n, std::uint64_t seed, double resolution,
                                      double force_tolerance) {
  const double phi_start = D == 2 ? 0.92 : 0.72;  // above φ_J of any small bidisperse packing
  Configuration<D> c = random_network<D>(n, 0.0, 0.0, seed);
  for (std::size_t q = 0; q < n; ++q) c.diameter[q] = q % 2 ? 1.4 : 1.0;
  double volume_particles = 0.0;
  for (double d : c.diameter) volume_particles += D == 2 ? M_PI * d * d / 4 : M_PI * d * d * d / 6;
  const auto set_phi = [&](Configuration<D>& s, double phi) {
    const double side = std::pow(volume_particles / phi, 1.0 / D);
    const double factor = side / s.box.length(0);
    for (auto& r : s.position) r *= factor;
    s.box.scale(factor);
  };
  set_phi(c, phi_start);
  relax<D>(c, force_tolerance);
  Configuration<D> jammed = c;
  double hi = phi_start, lo = 0.5 * phi_start;
  while (hi - lo > resolution) {
    const double mid = 0.5 * (hi + lo);
    Configuration<D> trial = jammed;
    set_phi(trial, mid);
    relax<D>(trial, force_tolerance);
    // Jammed: overlaps survive the minimization (an unjammed state relaxes them to ~tolerance).
    double overlap = 0.0;
    for (const auto& k : soft_contacts<D>(trial)) overlap = std::max(overlap, k.overlap);
    if (overlap > 1e3 * force_tolerance) {
      hi = mid;
      jammed = trial;
    } else {
      lo = mid;
    }
  }
  jammed.contacts = soft_contacts<D>(jammed);
  return jammed;
}

}  // namespace network_fixtures
