#pragma once
/// \file event_predictor.hpp
/// The event that bounds a step of an event-bounded integrator: the first approaching pair that
/// closes. A pair not yet touching (gap h ≥ contact_gap) whose gap closes at the rate
///
///     ḣ = n·(U_j − U_i) + ε̇ n_x r_y + (ė/d) |r|     (non-affine, affine shear, dilation)
///
/// lands at half the contact gap after (h − contact_gap/2)/(−ḣ): the step is cut there, so the
/// pair enters the next solve as touching. Touching pairs are the complementarity problem's.

#include <cassert>
#include <cmath>
#include <vector>

#include "jamscale/sim/box.hpp"
#include "jamscale/sim/neighbor_list.hpp"
#include "jamscale/sim/vec.hpp"

namespace jamscale::sim {

struct Landing {
  double dt = 0.0;       ///< the step: the earliest landing time, or the bound given
  bool closing = false;  ///< a pair lands within the bound
  Pair pair{};           ///< the pair that lands first (when closing)
};

/// The earliest landing among `candidates` within `dt_bound` (ties: the first in list order).
/// `dilation` is ė/D, the rate of every length's logarithm.
template <int D>
Landing first_closing(const std::vector<Pair>& candidates, const VecArray<D>& position,
                      const std::vector<double>& diameter, const LeesEdwardsBox<D>& box,
                      const VecArray<D>& nonaffine, double shear_rate, double dilation,
                      double contact_gap, double dt_bound) {
  Landing out;
  out.dt = dt_bound;
  for (const Pair& p : candidates) {
    const Vec<D> r = box.minimum_image(position[p.j] - position[p.i]);
    const double len = r.norm();
    const double h = len - 0.5 * (diameter[p.i] + diameter[p.j]);
    if (h < contact_gap) continue;  // touching: the complementarity problem governs it
    assert(len > 0.0);
    const Vec<D> n = r / len;
    const double hdot = n.dot(nonaffine[p.j] - nonaffine[p.i]) + shear_rate * n[kFlow] * r[kGradient] + dilation * len;
    if (hdot >= 0.0) continue;
    const double t = (h - 0.5 * contact_gap) / -hdot;
    if (t < out.dt) {
      out.dt = t;
      out.closing = true;
      out.pair = p;
    }
  }
  return out;
}

/// How far (in gap) a pair of a Verlet list with this cutoff and skin can close within a step of
/// the accuracy rule (max |U| dt ≤ step_displacement d_s, affine and dilation speeds included in
/// the rule's denominator): a pair approaches at |ḣ| ≤ 2 max|U| + (ε̇ + |ė|) |r| with |r| ≤
/// cutoff + 2 skin, so by at most step_displacement d_s (2 + (cutoff + 2 skin)/cutoff). The pairs
/// within that reach (plus half the contact gap) of contact are the only ones that can land.
inline double landing_reach(double step_displacement, double d_small, double cutoff, double skin) {
  return step_displacement * d_small * (2.0 + (cutoff + 2.0 * skin) / cutoff);
}

}  // namespace jamscale::sim
