// Profile-likelihood intervals of the critical power-law fit (profile_likelihood.hpp).

#include "jamscale/analysis/profile_likelihood.hpp"

#include <algorithm>
#include <cmath>
#include <functional>

#include "fit_points.hpp"
#include "jamscale/analysis/error.hpp"

namespace jamscale::analysis {
namespace {

constexpr double kRunawaySpans = 100;  // as the critical fit: x_c further than this is a runaway
constexpr int kBisections = 60;        // each halves the bracket: far below any error bar
constexpr int kExponentSteps = 160;    // steps of σ_b/4 on each side: 40 σ
constexpr int kCriticalSteps = 400;    // log-spaced distances to the edge on each side of x_c
constexpr double kDistanceLo = -6, kDistanceHi = 2;  // log10 of |x_c − x_edge| / span
constexpr int kDistanceGrid = 161;                   // grid of t for the min over x_c at fixed b
constexpr int kGoldenSteps = 60;

void require_free_fit(const PowerLawFit& fit) {
  if (fit.critical != CriticalPoint::kFree || !fit.converged()) {
    throw AnalysisError("profile likelihood: needs a converged fit with x_c free");
  }
}

// The edge of the data nearest to x_c and the side of x_c (+1 above the data).
struct Geometry {
  double edge, side, span;
};
Geometry geometry(const detail::FitPoints& p, double x_c) {
  const auto [lo, hi] = std::minmax_element(p.x.begin(), p.x.end());
  const double side = x_c > *hi ? 1.0 : -1.0;
  return {side > 0 ? *hi : *lo, side, *hi - *lo};
}

// χ² at (b, x_c) with ln A at its optimum (a weighted mean).
double chi2_at(const detail::FitPoints& p, double b, double x_c) {
  double sw = 0, swr = 0;
  for (std::size_t i = 0; i < p.size(); ++i) {
    const double r = p.v[i] - b * std::log(std::abs(p.x[i] - x_c));
    sw += p.w[i];
    swr += p.w[i] * r;
  }
  const double log_a = swr / sw;
  double chi2 = 0;
  for (std::size_t i = 0; i < p.size(); ++i) {
    const double r = p.v[i] - log_a - b * std::log(std::abs(p.x[i] - x_c));
    chi2 += p.w[i] * r * r;
  }
  return chi2;
}

// min over x_c of χ²(b, x_c), x_c = edge + side·span·10^t.
double chi2_profile_b(const detail::FitPoints& p, const Geometry& g, double b) {
  auto f = [&](double t) { return chi2_at(p, b, g.edge + g.side * g.span * std::pow(10.0, t)); };
  int best = 0;
  double best_f = std::numeric_limits<double>::infinity();
  const double dt = (kDistanceHi - kDistanceLo) / (kDistanceGrid - 1);
  for (int k = 0; k < kDistanceGrid; ++k) {
    const double v = f(kDistanceLo + dt * k);
    if (v < best_f) {
      best_f = v;
      best = k;
    }
  }
  // Golden section on the bracket around the best grid point.
  double a = kDistanceLo + dt * std::max(0, best - 1),
         c = kDistanceLo + dt * std::min(kDistanceGrid - 1, best + 1);
  const double phi = (std::sqrt(5.0) - 1) / 2;
  double x1 = c - phi * (c - a), x2 = a + phi * (c - a);
  double f1 = f(x1), f2 = f(x2);
  for (int k = 0; k < kGoldenSteps; ++k) {
    if (f1 < f2) {
      c = x2;
      x2 = x1;
      f2 = f1;
      x1 = c - phi * (c - a);
      f1 = f(x1);
    } else {
      a = x1;
      x1 = x2;
      f1 = f2;
      x2 = a + phi * (c - a);
      f2 = f(x2);
    }
  }
  return std::min({best_f, f1, f2});
}

// Walks from `start` by `step` until excess(θ) > 0 (θ leaves the interval), then bisects.
// Returns {end, bounded}.
std::pair<double, bool> crossing(const std::function<double(double)>& excess, double start,
                                 const std::function<double(int)>& at, int steps) {
  double inside = start;
  for (int k = 1; k <= steps; ++k) {
    const double theta = at(k);
    const double e = excess(theta);
    if (!std::isfinite(e)) return {inside, false};
    if (e > 0) {
      double a = inside, b = theta;
      for (int j = 0; j < kBisections; ++j) {
        const double m = 0.5 * (a + b);
        (excess(m) > 0 ? b : a) = m;
      }
      return {0.5 * (a + b), true};
    }
    inside = theta;
  }
  return {inside, false};
}

}  // namespace

double ProfileInterval::half_width() const {
  return bounded() ? 0.5 * (hi - lo) : std::numeric_limits<double>::infinity();
}

ProfileInterval profile_exponent(const FitData& data, const PowerLawFit& fit,
                                 const FitWindow& window) {
  require_free_fit(fit);
  const detail::FitPoints p = detail::select_points(data, window);
  const Geometry g = geometry(p, fit.x_c);
  ProfileInterval out;
  out.delta_chi2 = fit.error_scale * fit.error_scale;
  const double chi2_min = std::min(fit.chi2, chi2_profile_b(p, g, fit.exponent));
  auto excess = [&](double b) { return chi2_profile_b(p, g, b) - chi2_min - out.delta_chi2; };
  const double step = 0.25 * (fit.exponent_error > 0 && std::isfinite(fit.exponent_error)
                                  ? fit.exponent_error
                                  : 0.01 * std::max(1.0, std::abs(fit.exponent)));
  for (const double dir : {-1.0, 1.0}) {
    const auto [end, bounded] = crossing(
        excess, fit.exponent, [&](int k) { return fit.exponent + dir * step * k; }, kExponentSteps);
    (dir < 0 ? out.lo : out.hi) = end;
    (dir < 0 ? out.lo_bounded : out.hi_bounded) = bounded;
  }
  return out;
}

ProfileInterval profile_critical_value(const FitData& data, const PowerLawFit& fit,
                                       const FitWindow& window) {
  require_free_fit(fit);
  const detail::FitPoints p = detail::select_points(data, window);
  const Geometry g = geometry(p, fit.x_c);
  ProfileInterval out;
  out.delta_chi2 = fit.error_scale * fit.error_scale;
  const double d0 = std::abs(fit.x_c - g.edge);  // > 0: x_c lies outside the data
  auto chi2 = [&](double d) {
    return fit_power_law_fixed_critical(data, g.edge + g.side * d, window).chi2;
  };
  const double chi2_min = std::min(fit.chi2, chi2(d0));
  auto excess = [&](double d) { return chi2(d) - chi2_min - out.delta_chi2; };
  // Distances log-spaced from d0 down to 1e-9 of it (towards the edge) and up to the runaway limit.
  const double far = kRunawaySpans * g.span;
  const auto towards = crossing(
      excess, d0, [&](int k) { return d0 * std::pow(1e-9, double(k) / kCriticalSteps); },
      kCriticalSteps);
  const auto away =
      far > d0 ? crossing(
                     excess, d0,
                     [&](int k) { return d0 * std::pow(far / d0, double(k) / kCriticalSteps); },
                     kCriticalSteps)
               : std::pair<double, bool>{d0, false};
  const double x_towards = g.edge + g.side * towards.first, x_away = g.edge + g.side * away.first;
  // Towards the edge is downward in x when x_c lies above the data.
  if (g.side > 0) {
    out.lo = x_towards;
    out.lo_bounded = towards.second;
    out.hi = x_away;
    out.hi_bounded = away.second;
  } else {
    out.lo = x_away;
    out.lo_bounded = away.second;
    out.hi = x_towards;
    out.hi_bounded = towards.second;
  }
  return out;
}

}  // namespace jamscale::analysis
