// FIRE (minimize/fire.hpp): it converges on a bowl to the tolerance asked, the minimum it finds
// does not depend on where or how it starts, and it says so when it does not converge.
#include <boost/test/unit_test.hpp>
#include <algorithm>
#include <cmath>
#include <limits>

#include "jamscale/sim/neighbor_list.hpp"
#include "jamscale/sim/pair_loop.hpp"
#include "jamscale/sim/particles.hpp"
#include "minimize/fire.hpp"

namespace sim = jamscale::sim;

namespace {

// U = Σ_i Σ_a ½ k_a (x_ia − c_ia)² with k = (1, 100) (2D) or (1, 10, 100) (3D): an anisotropic
// bowl whose condition number of 100 is what makes steepest descent crawl. Residual: the largest
// |F_i| = k_a |x_ia − c_ia|, so |x_ia − c_ia| ≤ residual/k_min = residual at convergence.
template <int D>
struct Bowl {
  sim::Vec<D> stiffness;
  sim::VecArray<D> centre;
  sim::FireProblem<D> problem() const {
    sim::FireProblem<D> p;
    p.evaluate = [this](const sim::VecArray<D>& x, sim::VecArray<D>& f) {
      double worst = 0.0;
      for (std::size_t i = 0; i < x.size(); ++i) {
        f[i] = -stiffness.cwiseProduct(x[i] - centre[i]);
        worst = std::max(worst, f[i].norm());
      }
      return worst;
    };
    return p;
  }
};

template <int D>
Bowl<D> make_bowl() {
  Bowl<D> b;
  if constexpr (D == 2) {
    b.stiffness = sim::Vec<D>(1.0, 100.0);
  } else {
    b.stiffness = sim::Vec<D>(1.0, 10.0, 100.0);
  }
  for (int i = 0; i < 3; ++i) b.centre.push_back(sim::Vec<D>::Constant(0.5 * i - 1.0));
  return b;
}

template <int D>
sim::VecArray<D> start(double scale) {
  sim::VecArray<D> x;
  for (int i = 0; i < 3; ++i) x.push_back(sim::Vec<D>::LinSpaced(scale * (i + 1), -scale * i));
  return x;
}

template <int D>
void check_bowl_converges() {
  const Bowl<D> bowl = make_bowl<D>();
  constexpr double kTolerance = 1e-10;  // largest force at the end
  sim::VecArray<D> x = start<D>(3.0);
  const sim::FireResult r = sim::fire_minimize<D>(x, bowl.problem(), kTolerance);
  BOOST_TEST_REQUIRE(r.converged(), "D=" << D << ": " << sim::to_string(r.status));
  BOOST_TEST(r.residual <= kTolerance);
  BOOST_TEST(r.iterations > 0);
  // |F_ia| = k_a |x_ia − c_ia| ≤ residual, and k_a ≥ 1: each coordinate within the tolerance.
  for (std::size_t i = 0; i < x.size(); ++i) {
    BOOST_TEST((x[i] - bowl.centre[i]).cwiseAbs().maxCoeff() <= kTolerance, "D=" << D << " i=" << i);
  }
}

// FIRE on the harmonic overlap energy of a packing through the pair loop, as the quasistatic
// engine will use it: residual = the largest net force on a particle.
template <int D>
sim::FireProblem<D> harmonic_packing(const sim::Particles<D>& p, const sim::LeesEdwardsBox<D>& box,
                                     sim::NeighborList<D>& list, double stiffness) {
  sim::FireProblem<D> problem;
  problem.evaluate = [&p, &box, &list, stiffness](const sim::VecArray<D>& x, sim::VecArray<D>& f) {
    list.update(x, box);
    sim::accumulate_pair_forces<D>(list.pairs(), x, p.diameter, box,
                                   sim::HarmonicRepulsion{stiffness}, f);
    double worst = 0.0;
    for (const auto& fi : f) worst = std::max(worst, fi.norm());
    return worst;
  };
  problem.wrap = [&box](sim::Vec<D>& r) { box.wrap(r); };
  return problem;
}

}  // namespace

BOOST_AUTO_TEST_SUITE(fire)

BOOST_AUTO_TEST_CASE(two_overlapping_soft_disks_relax_to_contact) {
  // Unit disks 0.8 apart, harmonic k = 1: U = 0 at and beyond contact. FIRE stops at the first
  // state whose force k δ is ≤ tolerance: an overlap of at most tolerance/k, or a gap that the
  // inertia of the last steps carried the pair into (less than the 0.2 they were pushed apart by).
  constexpr double kTolerance = 1e-10;
  sim::Particles<2> p;
  p.resize(2);
  p.position[0] = sim::Vec<2>(4.6, 3.0);
  p.position[1] = sim::Vec<2>(5.4, 3.0);
  const sim::LeesEdwardsBox<2> box(sim::Vec<2>(10, 10));
  sim::NeighborList<2> list(1.0, 0.3);
  const auto r = sim::fire_minimize<2>(p.position, harmonic_packing<2>(p, box, list, 1.0), kTolerance);
  BOOST_TEST_REQUIRE(r.converged(), sim::to_string(r.status));
  const double overlap = 1.0 - (p.position[1] - p.position[0]).norm();
  BOOST_TEST(overlap <= kTolerance);
  BOOST_TEST(overlap > -0.2);
  // Equal and opposite forces: the midpoint stays at x = 5 up to the round-off of the updates.
  constexpr double kMirror = 1e-14;
  BOOST_TEST(std::abs(0.5 * (p.position[0][0] + p.position[1][0]) - 5.0) < kMirror);
}

BOOST_AUTO_TEST_CASE(a_jammed_soft_packing_is_brought_to_force_balance) {
  // φ = 0.9 > φ_J ≈ 0.84 (2D bidisperse): the minimum has overlaps and a positive pressure, and
  // every particle's net force vanishes to the tolerance.
  constexpr double kTolerance = 1e-9;
  const auto d = sim::make_diameters(64, sim::Dispersity::kBidisperse, 1.4, 7);
  const auto box = sim::box_for_packing_fraction<2>(d, 0.9);
  sim::Particles<2> p = sim::random_particles<2>(d, box, 1.0, 7);
  sim::NeighborList<2> list(1.4, 0.3);
  const auto r = sim::fire_minimize<2>(p.position, harmonic_packing<2>(p, box, list, 1.0), kTolerance);
  BOOST_TEST_REQUIRE(r.converged(), sim::to_string(r.status) << " after " << r.iterations);
  list.update(p.position, box);
  sim::VecArray<2> f(p.size(), sim::Vec<2>::Zero());
  const auto sums = sim::accumulate_pair_forces<2>(list.pairs(), p.position, p.diameter, box,
                                                   sim::HarmonicRepulsion{1.0}, f);
  BOOST_TEST(sums.virial > 0.0);
  for (const auto& fi : f) BOOST_TEST(fi.norm() <= kTolerance);
}

BOOST_AUTO_TEST_CASE(an_anisotropic_quadratic_bowl_is_minimized_to_the_tolerance) {
  check_bowl_converges<2>();
  check_bowl_converges<3>();
}

BOOST_AUTO_TEST_CASE(fire_2_minimizes_the_anisotropic_bowl_to_the_tolerance_too) {
  // The FIRE 2.0 rules (half step back when the power turns, the initial delay, dt_min) reach
  // the same minimum, each coordinate within the tolerance as for the original rules.
  for (double dt_max : {0.05, 0.15}) {
    const Bowl<2> bowl = make_bowl<2>();
    constexpr double kTolerance = 1e-10;
    sim::VecArray<2> x = start<2>(3.0);
    const sim::FireResult r = sim::fire_minimize<2>(x, bowl.problem(), kTolerance, sim::fire2_params(0.01, dt_max));
    BOOST_TEST_REQUIRE(r.converged(), "dt_max " << dt_max << ": " << sim::to_string(r.status));
    for (std::size_t i = 0; i < x.size(); ++i) {
      BOOST_TEST((x[i] - bowl.centre[i]).cwiseAbs().maxCoeff() <= kTolerance);
    }
  }
}

BOOST_AUTO_TEST_CASE(the_minimum_found_does_not_depend_on_the_start_or_the_first_step) {
  const Bowl<2> bowl = make_bowl<2>();
  constexpr double kTolerance = 1e-10;
  // Each run ends within kTolerance of the centre (previous test), so two runs agree to 2×.
  constexpr double kAgreement = 2 * kTolerance;
  sim::VecArray<2> a = start<2>(3.0), b = start<2>(-20.0);
  sim::FireParams slow;
  slow.dt_start = 0.01;
  BOOST_TEST_REQUIRE(sim::fire_minimize<2>(a, bowl.problem(), kTolerance).converged());
  BOOST_TEST_REQUIRE(sim::fire_minimize<2>(b, bowl.problem(), kTolerance, slow).converged());
  for (std::size_t i = 0; i < a.size(); ++i) {
    BOOST_TEST((a[i] - b[i]).cwiseAbs().maxCoeff() <= kAgreement, "i=" << i);
  }
}

BOOST_AUTO_TEST_CASE(a_state_already_within_the_tolerance_is_left_as_it_is) {
  const Bowl<2> bowl = make_bowl<2>();
  sim::VecArray<2> x = bowl.centre;
  const sim::FireResult r = sim::fire_minimize<2>(x, bowl.problem(), 1e-12);
  BOOST_TEST(r.converged());
  BOOST_TEST(r.iterations == 0);
  for (std::size_t i = 0; i < x.size(); ++i) BOOST_TEST((x[i].array() == bowl.centre[i].array()).all());
}

BOOST_AUTO_TEST_CASE(running_out_of_iterations_is_reported_with_the_last_residual) {
  // A constant force F = x̂ (U = −x): no minimum, the residual |F| = 1 never falls.
  sim::FireProblem<2> p;
  p.evaluate = [](const sim::VecArray<2>&, sim::VecArray<2>& f) {
    f[0] = sim::Vec<2>(1.0, 0.0);
    return 1.0;
  };
  sim::FireParams prm;
  prm.max_iterations = 50;
  sim::VecArray<2> x(1, sim::Vec<2>::Zero());
  const sim::FireResult r = sim::fire_minimize<2>(x, p, 1e-6, prm);
  BOOST_TEST((r.status == sim::FireStatus::kMaxIterations));
  BOOST_TEST(!r.converged());
  BOOST_TEST(r.iterations == 50);
  BOOST_TEST(r.residual == 1.0);
  BOOST_TEST(sim::to_string(r.status) == "max-iterations");
  BOOST_TEST(x[0][0] > 0.0);  // it moved downhill all along
}

BOOST_AUTO_TEST_CASE(a_non_finite_force_stops_the_minimization_with_its_status) {
  // The force is finite at x = 0 and NaN once x has moved: the second evaluation stops it.
  sim::FireProblem<2> p;
  p.evaluate = [](const sim::VecArray<2>& x, sim::VecArray<2>& f) {
    f[0] = x[0][0] == 0.0 ? sim::Vec<2>(1.0, 0.0)
                          : sim::Vec<2>::Constant(std::numeric_limits<double>::quiet_NaN());
    return f[0].norm();
  };
  sim::VecArray<2> x(1, sim::Vec<2>::Zero());
  const sim::FireResult r = sim::fire_minimize<2>(x, p, 1e-6);
  BOOST_TEST((r.status == sim::FireStatus::kNonFinite));
  BOOST_TEST(r.iterations == 1);
  BOOST_TEST(sim::to_string(r.status) == "non-finite");
}

BOOST_AUTO_TEST_CASE(the_wrap_maps_every_move_back_into_the_domain) {
  // A bowl centred outside [0, 1) with a periodic wrap: every evaluation sees wrapped coordinates.
  sim::FireProblem<2> p;
  bool inside = true;
  p.evaluate = [&](const sim::VecArray<2>& x, sim::VecArray<2>& f) {
    inside = inside && (x[0].array() >= 0.0).all() && (x[0].array() < 1.0).all();
    f[0] = sim::Vec<2>(5.0, 5.0) - x[0];
    return f[0].norm();
  };
  p.wrap = [](sim::Vec<2>& r) { r = r.array() - r.array().floor(); };
  sim::FireParams prm;
  prm.max_iterations = 100;
  sim::VecArray<2> x(1, sim::Vec<2>(0.5, 0.5));
  sim::fire_minimize<2>(x, p, 1e-6, prm);
  BOOST_TEST(inside);
}

BOOST_AUTO_TEST_SUITE_END()
