#include "minimize/fire.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>

namespace jamscale::sim {

std::string_view to_string(FireStatus status) {
  switch (status) {
    case FireStatus::kConverged:
      return "converged";
    case FireStatus::kMaxIterations:
      return "max-iterations";
    case FireStatus::kNonFinite:
      return "non-finite";
  }
  return "unknown";
}

FireParams fire2_params(double dt_start, double dt_max) {
  FireParams p;
  p.fire2 = true;
  p.dt_start = dt_start;
  p.dt_max = dt_max;
  p.dt_min = 0.02 * dt_start;
  p.alpha_start = 0.25;
  p.n_min = 20;
  return p;
}

namespace {

// FIRE 2.0 (fire.hpp).
template <int D>
FireResult fire2_minimize(VecArray<D>& x, const FireProblem<D>& problem, double tolerance,
                          const FireParams& params) {
  const std::size_t n = x.size();
  VecArray<D> force(n, Vec<D>::Zero()), vel(n, Vec<D>::Zero());
  double dt = params.dt_start, alpha = params.alpha_start, residual = 0.0;
  int uphill_steps = 0, downhill_steps = 0;
  auto move = [&](std::size_t i, double by) {
    x[i] += by * vel[i];
    if (problem.wrap) problem.wrap(x[i]);
  };
  for (int it = 0; it < params.max_iterations; ++it) {
    std::fill(force.begin(), force.end(), Vec<D>::Zero());
    residual = problem.evaluate(x, force);
    if (residual <= tolerance) return {FireStatus::kConverged, it, residual};
    double power = 0.0, fnorm = 0.0;
    for (std::size_t i = 0; i < n; ++i) {
      power += force[i].dot(vel[i]);
      fnorm += force[i].squaredNorm();
    }
    if (!std::isfinite(residual) || !std::isfinite(fnorm)) return {FireStatus::kNonFinite, it, residual};
    if (power > 0.0) {
      uphill_steps = 0;
      if (++downhill_steps > params.n_min) {
        dt = std::min(dt * params.f_inc, params.dt_max);
        alpha *= params.f_alpha;
      }
    } else {
      downhill_steps = 0;
      if (++uphill_steps > params.max_uphill) return {FireStatus::kMaxIterations, it, residual};
      if (it >= params.n_min) {  // the initial delay
        dt = std::max(dt * params.f_dec, params.dt_min);
        alpha = params.alpha_start;
      }
      for (std::size_t i = 0; i < n; ++i) move(i, -0.5 * dt);
      std::fill(vel.begin(), vel.end(), Vec<D>::Zero());
    }
    double vnorm = 0.0;
    for (std::size_t i = 0; i < n; ++i) {
      vel[i] += dt * force[i];
      vnorm += vel[i].squaredNorm();
    }
    const double mix = fnorm > 0 ? alpha * std::sqrt(vnorm / fnorm) : 0.0;
    for (std::size_t i = 0; i < n; ++i) {
      vel[i] = (1 - alpha) * vel[i] + mix * force[i];
      move(i, dt);
    }
  }
  return {FireStatus::kMaxIterations, params.max_iterations, residual};
}

}  // namespace

template <int D>
FireResult fire_minimize(VecArray<D>& x, const FireProblem<D>& problem, double tolerance,
                         const FireParams& params) {
  if (!problem.evaluate) throw std::invalid_argument("fire_minimize: no evaluate function");
  if (params.fire2) return fire2_minimize<D>(x, problem, tolerance, params);
  const std::size_t n = x.size();
  VecArray<D> force(n, Vec<D>::Zero()), vel(n, Vec<D>::Zero());
  double dt = params.dt_start, alpha = params.alpha_start, residual = 0.0;
  int since_negative = 0;
  for (int it = 0; it < params.max_iterations; ++it) {
    std::fill(force.begin(), force.end(), Vec<D>::Zero());
    residual = problem.evaluate(x, force);
    if (residual <= tolerance) return {FireStatus::kConverged, it, residual};
    double power = 0.0, vnorm = 0.0, fnorm = 0.0;
    for (std::size_t i = 0; i < n; ++i) {
      power += force[i].dot(vel[i]);
      vnorm += vel[i].squaredNorm();
      fnorm += force[i].squaredNorm();
    }
    if (!std::isfinite(residual) || !std::isfinite(fnorm)) {
      return {FireStatus::kNonFinite, it, residual};
    }
    vnorm = std::sqrt(vnorm);
    fnorm = std::sqrt(fnorm);
    if (power > 0.0) {
      const double mix = fnorm > 0 ? alpha * vnorm / fnorm : 0.0;
      for (std::size_t i = 0; i < n; ++i) vel[i] = (1 - alpha) * vel[i] + mix * force[i];
      if (++since_negative > params.n_min) {
        dt = std::min(dt * params.f_inc, params.dt_max);
        alpha *= params.f_alpha;
      }
    } else {
      since_negative = 0;
      dt *= params.f_dec;
      alpha = params.alpha_start;
      std::fill(vel.begin(), vel.end(), Vec<D>::Zero());
    }
    for (std::size_t i = 0; i < n; ++i) {
      vel[i] += dt * force[i];
      x[i] += dt * vel[i];
      if (problem.wrap) problem.wrap(x[i]);
    }
  }
  return {FireStatus::kMaxIterations, params.max_iterations, residual};
}

template FireResult fire_minimize<2>(VecArray<2>&, const FireProblem<2>&, double, const FireParams&);
template FireResult fire_minimize<3>(VecArray<3>&, const FireProblem<3>&, double, const FireParams&);

}  // namespace jamscale::sim
