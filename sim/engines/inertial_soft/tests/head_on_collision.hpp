#pragma once
/// \file head_on_collision.hpp
/// For the engine's tests (inertial_soft_test.cpp, hertz_test.cpp): two particles of diameters 1
/// and 1.4 (ρ = 1: unequal masses) approaching head-on along x at relative speed `speed` in a
/// 20^D box, no shear, advanced by steps of dt, and what the engine measures of their contact.

#include <algorithm>
#include <boost/test/unit_test.hpp>
#include <cmath>

#include "engines/inertial_soft/inertial_soft.hpp"

namespace jamscale::testing {

struct HeadOnCollision {
  double restitution = 0.0;       ///< post/pre normal relative speed
  double contact_time = 0.0;      ///< from the first to the last zero of the overlap
  double max_overlap = 0.0;       ///< the largest overlap at a step
  double max_energy_error = 0.0;  ///< max |E(t) − E(0)|/E(0) (E kinetic + elastic)
};

/// The contact starts `gap_steps` steps of dt after the start; the run lasts 30 dt + t_c.
/// `params` must give the step dt (the caller sets contact_steps and the law so that it does;
/// checked). Zeros of δ(t) by linear interpolation between steps: exact at the start (free
/// flight), O(dt²)/t_c at the end.
template <int D>
HeadOnCollision head_on_collision(const sim::InertialSoftParams& params, double speed, double dt,
                                  double tc, double gap_steps) {
  sim::Particles<D> p;
  p.resize(2);
  p.diameter = {1.0, 1.4};
  for (int i = 0; i < 2; ++i) p.mass[i] = sim::particle_volume<D>(p.diameter[i]);
  const double contact = 1.2, gap = gap_steps * dt * speed;
  const sim::Vec<D> c = sim::Vec<D>::Constant(10.0);
  p.position[0] = c;
  p.position[1] = c;
  p.position[1][0] += contact + gap;
  p.velocity[0][0] = 0.5 * speed;
  p.velocity[1][0] = -0.5 * speed;
  sim::InertialSoft<D> engine(p, sim::LeesEdwardsBox<D>(sim::Vec<D>::Constant(20.0)), params);
  // The caller's dt and the engine's come from the law by separate arithmetic (Hertz: t_c through
  // pow and the dimensionless collision's τ): they agree to a few ulp; 1e-12 bounds that with room.
  BOOST_REQUIRE(std::abs(engine.step() - dt) <= 1e-12 * dt);
  HeadOnCollision out;
  const double e0 = engine.kinetic_energy();
  auto overlap = [&] {
    const auto& q = engine.particles().position;
    return contact - engine.box().minimum_image(q[1] - q[0]).norm();
  };
  double t_prev = 0.0, d_prev = overlap(), start = -1.0, end = -1.0;
  const double duration = 30.0 * dt + tc;
  while (engine.time() < duration) {
    engine.advance_time(dt);
    const double t = engine.time(), d = overlap();
    if (d_prev <= 0.0 && d > 0.0 && start < 0.0)
      start = t_prev + (t - t_prev) * (-d_prev) / (d - d_prev);
    if (d_prev > 0.0 && d <= 0.0 && start >= 0.0)
      end = t_prev + (t - t_prev) * d_prev / (d_prev - d);
    out.max_overlap = std::max(out.max_overlap, d);
    const double energy = engine.kinetic_energy() + engine.elastic_energy();
    out.max_energy_error = std::max(out.max_energy_error, std::abs(energy - e0) / e0);
    t_prev = t;
    d_prev = d;
  }
  BOOST_REQUIRE(start >= 0.0 && end > start);
  out.contact_time = end - start;
  const auto& v = engine.particles().velocity;
  out.restitution = (v[1][0] - v[0][0]) / speed;
  return out;
}

}  // namespace jamscale::testing
