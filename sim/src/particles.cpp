#include "jamscale/sim/particles.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>
#include <numeric>
#include <stdexcept>

#include "jamscale/sim/rng.hpp"

namespace jamscale::sim {

template <int D>
double particle_volume(double diameter) {
  if constexpr (D == 2) {
    return std::numbers::pi * diameter * diameter / 4.0;
  } else {
    return std::numbers::pi * diameter * diameter * diameter / 6.0;
  }
}

std::vector<double> make_diameters(std::size_t n, Dispersity dispersity, double size_ratio,
                                   std::uint64_t seed) {
  std::vector<double> d(n, 1.0);
  switch (dispersity) {
    case Dispersity::kMonodisperse:
      break;
    case Dispersity::kBidisperse: {
      // Exactly n/2 small ones: rank particles by a keyed random number, the first half is small.
      std::vector<std::pair<std::uint64_t, std::size_t>> keys(n);
      for (std::size_t i = 0; i < n; ++i) {
        keys[i] = {CounterRng(seed, RngStream::kDiameters, i).next(), i};
      }
      std::sort(keys.begin(), keys.end());
      for (std::size_t k = n / 2; k < n; ++k) d[keys[k].second] = size_ratio;
      break;
    }
    case Dispersity::kPolydisperse:
      for (std::size_t i = 0; i < n; ++i) {
        d[i] = 1.0 + (size_ratio - 1.0) * CounterRng(seed, RngStream::kDiameters, i).uniform();
      }
      break;
  }
  return d;
}

double mean_diameter(const std::vector<double>& diameters) {
  return std::accumulate(diameters.begin(), diameters.end(), 0.0) /
         static_cast<double>(diameters.size());
}

template <int D>
double packing_fraction(const std::vector<double>& diameters, const LeesEdwardsBox<D>& box) {
  double v = 0.0;
  for (double d : diameters) v += particle_volume<D>(d);
  return v / box.volume();
}

template <int D>
LeesEdwardsBox<D> box_for_packing_fraction(const std::vector<double>& diameters, double phi) {
  if (!(phi > 0.0 && phi < 1.0)) throw std::invalid_argument("packing fraction must be in (0, 1)");
  double v = 0.0;
  for (double d : diameters) v += particle_volume<D>(d);
  return LeesEdwardsBox<D>(Vec<D>::Constant(std::pow(v / phi, 1.0 / D)));
}

template <int D>
Particles<D> random_particles(const std::vector<double>& diameters, const LeesEdwardsBox<D>& box,
                              double density, std::uint64_t seed) {
  Particles<D> p;
  p.resize(diameters.size());
  p.diameter = diameters;
  for (std::size_t i = 0; i < p.size(); ++i) {
    CounterRng rng(seed, RngStream::kInitialPositions, i);
    for (int a = 0; a < D; ++a) p.position[i][a] = rng.uniform() * box.length(a);
    p.mass[i] = density * particle_volume<D>(diameters[i]);
  }
  return p;
}

#define JAMSCALE_INSTANTIATE(D)                                                              \
  template double particle_volume<D>(double);                                                \
  template double packing_fraction<D>(const std::vector<double>&, const LeesEdwardsBox<D>&); \
  template LeesEdwardsBox<D> box_for_packing_fraction<D>(const std::vector<double>&, double); \
  template Particles<D> random_particles<D>(const std::vector<double>&,                      \
                                            const LeesEdwardsBox<D>&, double, std::uint64_t);
JAMSCALE_INSTANTIATE(2)
JAMSCALE_INSTANTIATE(3)
#undef JAMSCALE_INSTANTIATE

}  // namespace jamscale::sim
