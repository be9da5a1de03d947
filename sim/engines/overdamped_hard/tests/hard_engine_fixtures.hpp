#pragma once
// Shared starting states of the overdamped-hard tests (unit and physics executables).
#include <boost/test/unit_test.hpp>
#include <cmath>
#include <string>

#include "engines/overdamped_hard/overdamped_hard.hpp"
#include "jamscale/sim/particles.hpp"
#include "minimize/remove_overlaps.hpp"

namespace hard_test {

namespace sim = jamscale::sim;

inline sim::OverdampedHardParams params(double rate, const std::string& solver = "cholmod") {
  sim::OverdampedHardParams p;
  p.drag = 2.0;
  p.shear_rate = rate;
  p.solver = solver;
  return p;
}

// A chain of `n` unit disks touching along the direction at angle `theta`, in a box of side 8
// (step_displacement: the engine's default unless given).
inline sim::OverdampedHard<2> chain(int n, double theta, double rate, const std::string& solver = "cholmod",
                                    double step_displacement = 0.0) {
  sim::Particles<2> p;
  p.resize(std::size_t(n));
  const sim::Vec<2> dir(std::cos(theta), std::sin(theta));
  for (int k = 0; k < n; ++k) p.position[std::size_t(k)] = sim::Vec<2>(4, 4) + (k - 0.5 * (n - 1)) * dir;
  auto prm = params(rate, solver);
  if (step_displacement > 0.0) prm.step_displacement = step_displacement;
  return sim::OverdampedHard<2>(p, sim::LeesEdwardsBox<2>(sim::Vec<2>(8, 8)), prm);
}

// A dense 2D flow's start: 64 bidisperse disks at φ = 0.80 without overlaps (seed 7).
struct DenseFlow {
  std::vector<double> d;
  sim::LeesEdwardsBox<2> box;
  sim::Particles<2> p;
};
inline DenseFlow dense_flow() {
  auto d = sim::make_diameters(64, sim::Dispersity::kBidisperse, 1.4, 7);
  auto box = sim::box_for_packing_fraction<2>(d, 0.80);
  auto p = sim::random_particles<2>(d, box, 1.0, 7);
  BOOST_REQUIRE(sim::remove_overlaps<2>(p, box, 1e-9) <= 1e-9);
  return {d, box, p};
}

}  // namespace hard_test
