#include "minimize/remove_overlaps.hpp"

#include <algorithm>

#include "jamscale/sim/neighbor_list.hpp"
#include "minimize/fire.hpp"

namespace jamscale::sim {

namespace {
// Verlet skin of the relaxation's neighbour list, d_s: the particles move by a fraction of a
// diameter while their overlaps are removed.
constexpr double kSkin = 0.3;
// The overlap each pair is pushed beyond, as a fraction of the tolerance (see the header).
constexpr double kOvershoot = 0.1;
}  // namespace

template <int D>
double remove_overlaps(Particles<D>& particles, const LeesEdwardsBox<D>& box, double tolerance,
                       int max_iterations) {
  const double cutoff = *std::max_element(particles.diameter.begin(), particles.diameter.end());
  NeighborList<D> list(cutoff, kSkin);
  const auto& diameter = particles.diameter;
  FireProblem<D> problem;
  // The overlap test compares |r| with d_ij (not r² with d_ij²) and the push is
  // (δ + δ_tol/10) n: this loop is not pair_loop.hpp's, whose contact laws vanish at contact.
  problem.evaluate = [&](const VecArray<D>& x, VecArray<D>& force) {
    list.update(x, box);
    double worst = 0.0;
    for (const Pair& p : list.pairs()) {
      const Vec<D> r = box.minimum_image(x[p.j] - x[p.i]);
      const double contact = 0.5 * (diameter[p.i] + diameter[p.j]);
      const double dist = r.norm();
      if (dist >= contact) continue;
      const double overlap = contact - dist;
      worst = std::max(worst, overlap);
      const Vec<D> f = ((overlap + kOvershoot * tolerance) / dist) * r;
      force[p.i] -= f;
      force[p.j] += f;
    }
    return worst;
  };
  problem.wrap = [&](Vec<D>& r) { box.wrap(r); };
  FireParams params;
  params.max_iterations = max_iterations;
  return fire_minimize<D>(particles.position, problem, tolerance, params).residual;
}

template double remove_overlaps<2>(Particles<2>&, const LeesEdwardsBox<2>&, double, int);
template double remove_overlaps<3>(Particles<3>&, const LeesEdwardsBox<3>&, double, int);

}  // namespace jamscale::sim
