#pragma once
/// \file pair_loop.hpp
/// The one loop over the listed pairs that every soft engine uses (STYLE.md: HOOMD's templated
/// pair loop with small evaluators): it finds the overlapping pairs of a neighbour list
/// (neighbor_list.hpp) in a Lees–Edwards box and applies a contact law (contact_law.hpp) to them.
///
/// Geometry of a pair (i, j), i < j: branch vector r_ij = R_j − R_i (minimum image), distance
/// r = |r_ij|, contact distance d_ij = (d_i + d_j)/2, overlap δ = d_ij − r. A pair overlaps when
/// r² < d_ij² (squared distances compared before any sqrt). Its normal force f (> 0 repulsive) acts
/// along n_ij = r_ij/r: −f n_ij on i, +f n_ij on j. The virial sum Σ f r gives the contact pressure
/// p = Σ f r/(d Ω) (the trace of σ = (1/Ω) Σ f r n n, INTERFACE.md § Conventions).
///
/// Relative velocity across the sheared boundary: with peculiar velocities u_i = V_i − ε̇ y_i x̂
/// (velocities relative to the affine flow) the total relative velocity of i and the image of j
/// that touches it is u_j − u_i + ε̇ r_y x̂, whichever image that is; so a dissipative law is fed
/// v_n = (u_j − u_i + ε̇ r_y x̂)·n_ij with no boundary bookkeeping.
///
/// Floating-point order: pairs in list order (sorted, neighbor_list.hpp), each pair's force added
/// to i then j and to the sums at once; an engine whose trajectory must not change keeps this.

#include <concepts>
#include <cmath>
#include <cstdint>
#include <vector>

#include "jamscale/sim/box.hpp"
#include "jamscale/sim/contact_law.hpp"
#include "jamscale/sim/neighbor_list.hpp"
#include "jamscale/sim/vec.hpp"

namespace jamscale::sim {

/// An elastic law: f(δ) and U(δ) (HarmonicRepulsion, HertzRepulsion).
template <class Law>
concept ElasticContactLaw = requires(const Law& law, double overlap) {
  { law.force(overlap) } -> std::convertible_to<double>;
  { law.energy(overlap) } -> std::convertible_to<double>;
};

/// A dissipative law: f(δ, v_n) (LinearSpringDashpot).
template <class Law>
concept DissipativeContactLaw = requires(const Law& law, double overlap, double normal_velocity) {
  { law.force(overlap, normal_velocity) } -> std::convertible_to<double>;
};

/// One overlapping pair as the loop sees it.
template <int D>
struct PairOverlap {
  std::uint32_t i, j;  ///< i < j
  Vec<D> branch;       ///< r_ij = R_j − R_i, minimum image
  double distance;     ///< |r_ij|
  double overlap;      ///< δ = d_ij − |r_ij| > 0
};

/// The geometry of the listed pair p into c; false (c unspecified) unless r² < d_ij².
template <int D>
inline bool find_overlap(const Pair& p, const VecArray<D>& position,
                         const std::vector<double>& diameter, const LeesEdwardsBox<D>& box,
                         PairOverlap<D>& c) {
  const Vec<D> r = box.minimum_image(position[p.j] - position[p.i]);
  const double contact = 0.5 * (diameter[p.i] + diameter[p.j]);
  const double r2 = r.squaredNorm();
  if (r2 >= contact * contact) return false;
  const double dist = std::sqrt(r2);
  c = PairOverlap<D>{p.i, p.j, r, dist, contact - dist};
  return true;
}

/// Calls visit(const PairOverlap<D>&) for every listed pair with r² < d_ij², in list order.
template <int D, class Visit>
void for_each_overlap(const std::vector<Pair>& pairs, const VecArray<D>& position,
                      const std::vector<double>& diameter, const LeesEdwardsBox<D>& box,
                      Visit&& visit) {
  PairOverlap<D> c;
  for (const Pair& p : pairs) {
    if (find_overlap<D>(p, position, diameter, box, c)) visit(static_cast<const PairOverlap<D>&>(c));
  }
}

/// What a force evaluation sums besides the forces.
struct PairForceSums {
  double virial = 0.0;       ///< Σ f r over overlapping pairs (p = virial/(d Ω))
  double max_overlap = 0.0;  ///< largest δ (0 without overlaps)
  std::uint32_t worst_i = 0, worst_j = 0;  ///< the pair with the largest δ (first in list order)
};

/// Peculiar velocities and the shear rate, for dissipative laws (see the file comment).
template <int D>
struct PairVelocities {
  const VecArray<D>& peculiar;  ///< u_i = V_i − ε̇ y_i x̂
  double shear_rate;            ///< ε̇
};

/// Normal relative velocity v_n = (u_j − u_i + ε̇ r_y x̂)·n_ij of an overlapping pair.
template <int D>
double normal_velocity(const PairOverlap<D>& c, const PairVelocities<D>& v) {
  const Vec<D> du = v.peculiar[c.j] - v.peculiar[c.i];
  // rel = du + ε̇ r_y x̂ built from its components: `rel[kFlow] += …` on the vector went through the
  // stack (a partial store, then the dot product's wide load waiting on it). The same numbers.
  static_assert(kFlow == 0);
  const double shift = v.shear_rate * c.branch[kGradient];
  Vec<D> rel;
  if constexpr (D == 2) {
    rel = Vec<2>(du[0] + shift, du[1]);
  } else {
    rel = Vec<3>(du[0] + shift, du[1], du[2]);
  }
  return rel.dot(c.branch) / c.distance;
}

namespace pair_loop_detail {
// The one force loop: pair_force(c) gives f for the overlapping pair c. Its sums are locals (not
// captured by a lambda), so the compiler keeps them in registers across the stores to the force
// array, which it could otherwise not prove they do not alias.
template <int D, class PairForce>
PairForceSums accumulate(const std::vector<Pair>& pairs, const VecArray<D>& position,
                         const std::vector<double>& diameter, const LeesEdwardsBox<D>& box,
                         const PairForce& pair_force, VecArray<D>& force) {
  double virial = 0.0, max_overlap = 0.0;
  std::uint32_t worst_i = 0, worst_j = 0;
  PairOverlap<D> c;
  for (const Pair& p : pairs) {
    if (!find_overlap<D>(p, position, diameter, box, c)) continue;
    const double f = pair_force(c);
    const Vec<D> fn = (f / c.distance) * c.branch;  // along n_ij, from i to j
    force[c.i] -= fn;                               // repulsion pushes i away from j
    force[c.j] += fn;
    virial += f * c.distance;
    if (c.overlap > max_overlap) {
      max_overlap = c.overlap;
      worst_i = c.i;
      worst_j = c.j;
    }
  }
  return {virial, max_overlap, worst_i, worst_j};
}
}  // namespace pair_loop_detail

/// Adds the forces of an elastic law to `force` (which the caller has sized and zeroed or
/// pre-filled): force[i] −= f n_ij, force[j] += f n_ij for every overlapping listed pair.
template <int D, ElasticContactLaw Law>
PairForceSums accumulate_pair_forces(const std::vector<Pair>& pairs, const VecArray<D>& position,
                                     const std::vector<double>& diameter,
                                     const LeesEdwardsBox<D>& box, const Law& law,
                                     VecArray<D>& force) {
  return pair_loop_detail::accumulate<D>(
      pairs, position, diameter, box,
      [&law](const PairOverlap<D>& c) { return law.force(c.overlap); }, force);
}

/// The same for a dissipative law, fed each pair's normal relative velocity. The virial holds
/// the total (spring and dashpot) force.
template <int D, DissipativeContactLaw Law>
PairForceSums accumulate_pair_forces(const std::vector<Pair>& pairs, const VecArray<D>& position,
                                     const std::vector<double>& diameter,
                                     const LeesEdwardsBox<D>& box, const Law& law,
                                     const PairVelocities<D>& velocities, VecArray<D>& force) {
  return pair_loop_detail::accumulate<D>(
      pairs, position, diameter, box,
      [&law, &velocities](const PairOverlap<D>& c) {
        return law.force(c.overlap, normal_velocity(c, velocities));
      },
      force);
}

/// Σ U(δ) over the overlapping listed pairs: the elastic energy of a law that has one (kept out of
/// the force loops, which most steps run without needing it).
template <int D, class Law>
  requires requires(const Law& law, double overlap) { law.energy(overlap); }
double pair_energy(const std::vector<Pair>& pairs, const VecArray<D>& position,
                   const std::vector<double>& diameter, const LeesEdwardsBox<D>& box,
                   const Law& law) {
  double energy = 0.0;
  for_each_overlap<D>(pairs, position, diameter, box,
                      [&](const PairOverlap<D>& c) { energy += law.energy(c.overlap); });
  return energy;
}

}  // namespace jamscale::sim
