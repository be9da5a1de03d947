#include "jamscale/sim/contact_law.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <stdexcept>
#include <string>

namespace jamscale::sim {

namespace {

// Fixed RK4 steps per piece of the dimensionless collision: the integrand is smooth in each
// piece, so the error is ~ (1/2048)^4 of its derivatives (at α = 0 the contact time is exact to
// 1e-12: hertz_test.cpp).
constexpr int kSteps = 2048;
// The smallest restitution whose collision the pieces resolve (e = 1e-6 at α ≈ 2.1; the law's
// accepted e, ≥ kMinRestitution = 1e-4, needs α ≤ 2.0).
constexpr double kSlowestSeparation = 1e-6;
constexpr double kMinRestitution = 1e-4;

using State = std::array<double, 2>;

template <class F>
State rk4(const F& f, double s, const State& y, double h) {
  auto add = [](const State& a, const State& b, double c) {
    return State{a[0] + c * b[0], a[1] + c * b[1]};
  };
  const State k1 = f(s, y);
  const State k2 = f(s + 0.5 * h, add(y, k1, 0.5 * h));
  const State k3 = f(s + 0.5 * h, add(y, k2, 0.5 * h));
  const State k4 = f(s + h, add(y, k3, h));
  return {y[0] + h / 6.0 * (k1[0] + 2.0 * k2[0] + 2.0 * k3[0] + k4[0]),
          y[1] + h / 6.0 * (k1[1] + 2.0 * k2[1] + 2.0 * k3[1] + k4[1])};
}

}  // namespace

HertzDashpotCollision hertz_dashpot_collision(double alpha) {
  if (!(alpha >= 0.0) || !std::isfinite(alpha)) {
    throw std::invalid_argument("hertz_dashpot_collision: damping must be finite and >= 0");
  }
  // x'' = a(x, v) = −x^{3/2} − α x^{1/4} v.
  auto accel = [alpha](double x, double v) {
    const double q = std::sqrt(std::sqrt(std::max(x, 0.0)));
    return -x * q * q - alpha * q * v;
  };
  HertzDashpotCollision out;
  out.damping = alpha;
  // Approach, in s = t^{1/4} (x and v are power series in s there): y = (x, v), dt/ds = 4 s³,
  // until v ≤ 0 (the largest overlap). At α = 0 that is t = 1.6 (s = 1.12); a damped approach is
  // shorter. The step: s up to 1.2 in kSteps steps.
  const double hs = 1.2 / kSteps;
  auto approach = [&](double s, const State& y) {
    const double j = 4.0 * s * s * s;
    return State{j * y[1], j * accel(y[0], y[1])};
  };
  State y{0.0, 1.0};
  double s = 0.0;
  for (int n = 0; y[1] > 0.0; ++n) {
    if (n > 64 * kSteps) throw std::runtime_error("hertz_dashpot_collision: no turning point");
    y = rk4(approach, s, y, hs);
    s += hs;
  }
  double t = s * s * s * s;
  // The largest overlap: the turning point lies within this step, where x ≈ x_max + a τ²/2 and
  // v ≈ a τ, so x_max = x − v²/(2a) up to O(v³) (v ~ 1e-3 here: ~1e-9).
  out.max_overlap = y[0] - y[1] * y[1] / (2.0 * accel(y[0], y[1]));
  // Middle, in t, from just past the turning point until x has fallen to half its largest value
  // (x stays away from 0: smooth). Step: the approach's duration over kSteps.
  const double ht = t / kSteps;
  auto middle = [&](double, const State& z) { return State{z[1], accel(z[0], z[1])}; };
  for (int n = 0; !(y[0] <= 0.5 * out.max_overlap && y[1] < 0.0); ++n) {
    if (n > 64 * kSteps) throw std::runtime_error("hertz_dashpot_collision: no separation");
    y = rk4(middle, t, y, ht);
    t += ht;
  }
  // Separation, in w = x^{1/4} from its value now to 0, state (t, v): dt/dw = 4w³/v,
  // dv/dw = 4w³ a/v = −4w⁹/v − 4α w⁴ (v < 0 and away from 0 here: smooth).
  const double w0 = std::sqrt(std::sqrt(y[0]));
  const double hw = -w0 / kSteps;
  auto separation = [alpha](double w, const State& z) {
    const double w3 = w * w * w, w4 = w3 * w;
    return State{4.0 * w3 / z[1], -4.0 * w4 * w4 * w / z[1] - 4.0 * alpha * w4};
  };
  State z{t, y[1]};
  double w = w0;
  for (int n = 0; n < kSteps; ++n) {
    z = rk4(separation, w, z, hw);
    w += hw;
  }
  out.contact_time = z[0];
  out.restitution = -z[1];
  // Beyond α ≈ 2 the separation crawls (e(2.2) ≈ 3e-8) and the fixed pieces no longer resolve
  // it (at α = 3 the contact time changes by 8× from 2048 to 16384 steps): refused, not returned.
  if (!(out.restitution >= kSlowestSeparation)) {
    throw std::invalid_argument("hertz_dashpot_collision: damping " + std::to_string(alpha) +
                                " gives a separation too slow to resolve (e below " +
                                std::to_string(kSlowestSeparation) + ")");
  }
  return out;
}

UniformRestitutionHertzDashpot UniformRestitutionHertzDashpot::from_restitution(
    double stiffness, double restitution) {
  if (!(stiffness > 0.0)) {
    throw std::invalid_argument("UniformRestitutionHertzDashpot: stiffness must be > 0");
  }
  if (!(restitution >= kMinRestitution && restitution <= 1.0)) {
    throw std::invalid_argument("UniformRestitutionHertzDashpot: restitution must be in [1e-4, 1]");
  }
  UniformRestitutionHertzDashpot law;
  law.stiffness = stiffness;
  law.unit = hertz_dashpot_collision(0.0);
  if (restitution == 1.0) return law;
  // e(α) falls from 1 at α = 0 towards 0: bracket (α × 1.25), then regula falsi (Illinois) in α.
  // An α whose separation is not resolved has e below 1e-6 < the accepted e: it counts as e = 0
  // (below the root) and is never the answer.
  auto restitution_of = [](double alpha, HertzDashpotCollision& c) {
    try {
      c = hertz_dashpot_collision(alpha);
      return c.restitution;
    } catch (const std::invalid_argument&) {
      c = HertzDashpotCollision{alpha, 0.0, 0.0, 0.0};
      return 0.0;
    }
  };
  double lo = 0.0, e_lo = law.unit.restitution - restitution;
  double hi = 1.0;
  HertzDashpotCollision c;
  double e = restitution_of(hi, c);
  for (int n = 0; e > restitution; ++n) {
    if (n > 60) throw std::runtime_error("UniformRestitutionHertzDashpot: no bracket for e");
    lo = hi;
    e_lo = e - restitution;
    hi *= 1.25;
    e = restitution_of(hi, c);
  }
  double e_hi = e - restitution;
  // The tolerance: e to 1e-13, below what the tests ask of the law (1e-12) and above the
  // integration's round-off.
  constexpr double kTolerance = 1e-13;
  int side = 0;
  for (int n = 0; n < 200; ++n) {
    const double mid = (lo * e_hi - hi * e_lo) / (e_hi - e_lo);
    const double g = restitution_of(mid, c) - restitution;
    if (std::abs(g) <= kTolerance || hi - lo <= 1e-15 * hi) {
      if (!(c.restitution > 0.0)) break;  // an unresolved α is never the answer
      law.unit = c;
      return law;
    }
    if (g > 0.0) {
      lo = mid;
      e_lo = g;
      if (side == -1) e_hi *= 0.5;
      side = -1;
    } else {
      hi = mid;
      e_hi = g;
      if (side == 1) e_lo *= 0.5;
      side = 1;
    }
  }
  throw std::runtime_error("UniformRestitutionHertzDashpot: alpha(e) did not converge for e = " +
                           std::to_string(restitution));
}

}  // namespace jamscale::sim
