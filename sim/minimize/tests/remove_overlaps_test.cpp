// remove_overlaps (minimize/remove_overlaps.hpp): FIRE on the overlaps of hard particles.
#include <boost/test/unit_test.hpp>
#include <algorithm>
#include <cmath>

#include "jamscale/sim/neighbor_list.hpp"
#include "minimize/remove_overlaps.hpp"

namespace sim = jamscale::sim;

namespace {

// The relaxation written out as one plain loop (FIRE's standard parameters, the same overshoot
// of a tenth of the tolerance): the slow, obviously correct twin that remove_overlaps, built
// from the FIRE component, must reproduce bit for bit.
template <int D>
double plain_fire_relaxation(sim::Particles<D>& particles, const sim::LeesEdwardsBox<D>& box,
                             double tolerance, int max_iterations) {
  const double cutoff = *std::max_element(particles.diameter.begin(), particles.diameter.end());
  sim::NeighborList<D> list(cutoff, 0.3);
  const std::size_t n = particles.size();
  sim::VecArray<D> force(n), vel(n, sim::Vec<D>::Zero());
  double dt = 0.1, alpha = 0.1, worst = 0.0;
  int since_negative = 0;
  for (int it = 0; it < max_iterations; ++it) {
    list.update(particles.position, box);
    std::fill(force.begin(), force.end(), sim::Vec<D>::Zero());
    worst = 0.0;
    for (const sim::Pair& p : list.pairs()) {
      const sim::Vec<D> r = box.minimum_image(particles.position[p.j] - particles.position[p.i]);
      const double contact = 0.5 * (particles.diameter[p.i] + particles.diameter[p.j]);
      const double dist = r.norm();
      if (dist >= contact) continue;
      const double overlap = contact - dist;
      worst = std::max(worst, overlap);
      const sim::Vec<D> f = ((overlap + 0.1 * tolerance) / dist) * r;
      force[p.i] -= f;
      force[p.j] += f;
    }
    if (worst <= tolerance) return worst;
    double power = 0.0, vnorm = 0.0, fnorm = 0.0;
    for (std::size_t i = 0; i < n; ++i) {
      power += force[i].dot(vel[i]);
      vnorm += vel[i].squaredNorm();
      fnorm += force[i].squaredNorm();
    }
    vnorm = std::sqrt(vnorm);
    fnorm = std::sqrt(fnorm);
    if (power > 0.0) {
      for (std::size_t i = 0; i < n; ++i) {
        vel[i] = (1 - alpha) * vel[i] + (fnorm > 0 ? alpha * vnorm / fnorm : 0.0) * force[i];
      }
      if (++since_negative > 5) {
        dt = std::min(dt * 1.1, 0.5);
        alpha *= 0.99;
      }
    } else {
      since_negative = 0;
      dt *= 0.5;
      alpha = 0.1;
      std::fill(vel.begin(), vel.end(), sim::Vec<D>::Zero());
    }
    for (std::size_t i = 0; i < n; ++i) {
      vel[i] += dt * force[i];
      particles.position[i] += dt * vel[i];
      box.wrap(particles.position[i]);
    }
  }
  return worst;
}

template <int D>
void check_matches_plain_loop(double phi, int max_iterations) {
  const auto d = sim::make_diameters(D == 2 ? 64 : 125, sim::Dispersity::kBidisperse, 1.4, 3);
  sim::LeesEdwardsBox<D> box = sim::box_for_packing_fraction<D>(d, phi);
  box.set_strain(0.3);  // a tilted cell: the relaxation works across the sheared boundary
  sim::Particles<D> a = sim::random_particles<D>(d, box, 1.0, 3), b = a;
  const double left_a = sim::remove_overlaps<D>(a, box, 1e-6, max_iterations);
  const double left_b = plain_fire_relaxation<D>(b, box, 1e-6, max_iterations);
  BOOST_TEST(left_a == left_b, "D=" << D << " phi=" << phi);
  for (std::size_t i = 0; i < a.size(); ++i) {
    BOOST_TEST((a.position[i].array() == b.position[i].array()).all(), "D=" << D << " i=" << i);
  }
}

}  // namespace

BOOST_AUTO_TEST_SUITE(remove_overlaps)

BOOST_AUTO_TEST_CASE(two_overlapping_disks_are_pushed_apart_along_their_line_of_centres) {
  // Unit disks 0.8 apart (overlap 0.2) along x: equal and opposite pushes keep their midpoint
  // x = 5 and their y; they end between contact and contact + the tolerance's overshoot.
  constexpr double kTolerance = 1e-9;
  sim::Particles<2> p;
  p.resize(2);
  p.position[0] = sim::Vec<2>(4.6, 3.0);
  p.position[1] = sim::Vec<2>(5.4, 3.0);
  const sim::LeesEdwardsBox<2> box(sim::Vec<2>(10, 10));
  const double left = sim::remove_overlaps<2>(p, box, kTolerance);
  BOOST_TEST(left <= kTolerance);
  const double gap = (p.position[1] - p.position[0]).norm() - 1.0;
  BOOST_TEST(gap >= -kTolerance);
  // FIRE's last step carries the pair past contact by at most one step of the overshoot push,
  // dt_max · |v| with |v| ≤ the push ~ δ ≤ 0.2: well under 0.1 d_s.
  BOOST_TEST(gap < 0.1);
  // Round-off: the two updates are mirror images, a few ulps of 5 apart at most.
  constexpr double kMirror = 1e-14;
  BOOST_TEST(std::abs(0.5 * (p.position[0][0] + p.position[1][0]) - 5.0) < kMirror);
  BOOST_TEST(p.position[0][1] == 3.0);
  BOOST_TEST(p.position[1][1] == 3.0);
}

BOOST_AUTO_TEST_CASE(a_dense_random_state_relaxes_to_the_tolerance) {
  const auto d = sim::make_diameters(64, sim::Dispersity::kBidisperse, 1.4, 5);
  const auto box = sim::box_for_packing_fraction<2>(d, 0.7);
  sim::Particles<2> p = sim::random_particles<2>(d, box, 1.0, 5);
  BOOST_TEST(sim::remove_overlaps<2>(p, box, 1e-9) <= 1e-9);
  for (const sim::Pair& q : sim::brute_force_pairs<2>(p.position, box, 1.4)) {
    const double dist = box.minimum_image(p.position[q.j] - p.position[q.i]).norm();
    BOOST_TEST(dist >= 0.5 * (p.diameter[q.i] + p.diameter[q.j]) - 1e-9, q.i << "-" << q.j);
  }
}

BOOST_AUTO_TEST_CASE(a_jammed_state_keeps_its_overlap_and_says_so_by_the_value) {
  // φ = 0.9 in 2D is above jamming (φ_J ≈ 0.84): the overlap energy has no zero to find.
  const auto d = sim::make_diameters(64, sim::Dispersity::kBidisperse, 1.4, 5);
  const auto box = sim::box_for_packing_fraction<2>(d, 0.9);
  sim::Particles<2> p = sim::random_particles<2>(d, box, 1.0, 5);
  BOOST_TEST(sim::remove_overlaps<2>(p, box, 1e-6, 2000) > 1e-6);
}

BOOST_AUTO_TEST_CASE(the_relaxation_is_the_plain_fire_loop_bit_for_bit) {
  check_matches_plain_loop<2>(0.75, 200000);  // converges
  check_matches_plain_loop<2>(0.9, 500);      // runs out of iterations
  check_matches_plain_loop<3>(0.55, 200000);
}

BOOST_AUTO_TEST_SUITE_END()
