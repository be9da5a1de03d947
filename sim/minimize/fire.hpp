#pragma once
/// \file fire.hpp
/// FIRE, the Fast Inertial Relaxation Engine (Bitzek, Koskinen, Gähler, Moseler & Gumbsch,
/// PRL 97, 170201 (2006)): energy minimization by damped dynamics of unit masses that mixes the
/// velocity towards the force direction while the power P = F·v is positive and stops dead when it
/// turns negative. Near jamming, where the energy landscape is flat in most directions and stiff in
/// a few, it converges far faster than steepest descent at no more memory.
///
/// One iteration, with F = −∇U at the current x (the caller's evaluate):
///   1. residual ≤ tolerance: converged (the caller chooses what the residual is: the largest
///      overlap, the largest force, ...);
///   2. P = F·v; P > 0: v ← (1 − α) v + α |v| F/|F|, and after more than n_min such steps in a row
///      dt ← min(f_inc dt, dt_max), α ← f_α α; P ≤ 0: v ← 0, dt ← f_dec dt, α ← α_start;
///   3. semi-implicit Euler: v ← v + dt F, x ← x + dt v (then x mapped back by the caller's wrap).
/// The result says how it ended; it never ends silently: running out of iterations or meeting a
/// non-finite force is a status, with the last residual.
///
/// FIRE 2.0 (FireParams::fire2 = true; Guénolé, Nöhring, Vaid, Houllé, Xie, Prakash & Bitzek,
/// Comput. Mater. Sci. 175, 109584 (2020), their Algorithm 2 with semi-implicit Euler) changes:
///   - P ≤ 0: x ← x − dt v/2 (the half step back to where the power turned), then v ← 0; during
///     the first n_min iterations (the initial delay) dt and α are left as they are; dt never
///     falls below dt_min;
///   - the mixing follows the velocity update: v ← v + dt F, v ← (1 − α) v + α |v| F/|F|,
///     x ← x + dt v;
///   - more than max_uphill P ≤ 0 steps in a row stop it (kMaxIterations).
/// Its standard parameters: n_min (N_delay) = 20, α_start = 0.25, dt_min = 0.02 dt_start
/// (fire2_params() below). The default (fire2 = false) is the original rule, unchanged.

#include <functional>
#include <string_view>

#include "jamscale/sim/vec.hpp"

namespace jamscale::sim {

/// FIRE's parameters; the defaults are the standard ones of Bitzek et al. (dt in the units of
/// the caller's time, √(mass/stiffness) for unit masses and stiffness).
struct FireParams {
  double dt_start = 0.1;
  double dt_max = 0.5;
  double alpha_start = 0.1;
  double f_inc = 1.1;
  double f_dec = 0.5;
  double f_alpha = 0.99;
  int n_min = 5;
  int max_iterations = 200000;
  bool fire2 = false;      ///< FIRE 2.0 rules (the file comment)
  double dt_min = 0.0;     ///< FIRE 2.0: the smallest dt
  int max_uphill = 2000;   ///< FIRE 2.0: P ≤ 0 steps in a row before it gives up
};

/// FIRE 2.0 with the standard parameters of Guénolé et al. (2020), Table 1 (dt_start, dt_max as
/// given: in the caller's time unit).
FireParams fire2_params(double dt_start, double dt_max);

enum class FireStatus {
  kConverged,      ///< residual ≤ tolerance
  kMaxIterations,  ///< max_iterations moves made, residual still above tolerance
  kNonFinite,      ///< the residual or a force was NaN or infinite: stopped, x as it was then
};
std::string_view to_string(FireStatus status);

struct FireResult {
  FireStatus status;
  int iterations;   ///< moves made (force evaluations − 1)
  double residual;  ///< the residual at the last evaluation
  bool converged() const { return status == FireStatus::kConverged; }
};

/// The function to minimize, given by its forces.
template <int D>
struct FireProblem {
  /// Fills `force` (sized like x) with −∇U at x and returns the residual compared with the
  /// tolerance.
  std::function<double(const VecArray<D>& x, VecArray<D>& force)> evaluate;
  /// Maps a moved coordinate back into its domain (a periodic box's wrap); none if empty.
  std::function<void(Vec<D>&)> wrap;
};

/// Minimizes from x (updated in place) until evaluate's residual ≤ tolerance.
template <int D>
FireResult fire_minimize(VecArray<D>& x, const FireProblem<D>& problem, double tolerance,
                         const FireParams& params = {});

}  // namespace jamscale::sim
