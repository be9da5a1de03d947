// Random packings of the quasistatic engine near the hard limit: 64 bidisperse disks and 64
// bidisperse spheres at p/k = 1e-6 and 1e-9 converge and, rattlers removed iteratively, carry
// exactly the isostatic count D(N′ − 1) + 1 of contacts; far above the hard limit they carry more.
#include <boost/test/unit_test.hpp>

#include "engines/quasistatic/quasistatic.hpp"

namespace sim = jamscale::sim;

namespace {

template <int D>
sim::Packing<D> random_packing(std::size_t n, double pressure_over_stiffness, std::uint64_t seed) {
  const auto diameters = sim::make_diameters(n, sim::Dispersity::kBidisperse, 1.4, seed);
  const auto box = sim::box_for_packing_fraction<D>(diameters, D == 2 ? 0.80 : 0.58);
  const auto particles = sim::random_particles<D>(diameters, box, 1.0, seed);
  sim::QuasistaticParams q;
  q.target_pressure = pressure_over_stiffness;
  return sim::make_packing<D>(particles, box, q);
}

template <int D>
void check_isostatic(double pressure_over_stiffness) {
  for (std::uint64_t seed : {1u, 2u}) {
    const auto p = random_packing<D>(64, pressure_over_stiffness, seed);
    BOOST_TEST_INFO(D << "D, p/k = " << pressure_over_stiffness << ", seed " << seed << ": " << p.message);
    BOOST_TEST(p.converged());
    BOOST_TEST(p.residual_force <= sim::QuasistaticParams{}.force_tolerance);
    BOOST_TEST(p.pressure_error <= sim::QuasistaticParams{}.pressure_tolerance);
    BOOST_TEST(p.non_rattlers() > 0u);
    BOOST_TEST(p.backbone_contacts() == p.isostatic_contacts());
  }
}

}  // namespace

BOOST_AUTO_TEST_SUITE(quasistatic_physics)

BOOST_AUTO_TEST_CASE(random_disk_packings_near_the_hard_limit_are_exactly_isostatic) {
  check_isostatic<2>(1e-6);
  check_isostatic<2>(1e-9);
}

BOOST_AUTO_TEST_CASE(random_sphere_packings_near_the_hard_limit_are_exactly_isostatic) {
  check_isostatic<3>(1e-6);
  check_isostatic<3>(1e-9);
}

BOOST_AUTO_TEST_CASE(a_packing_far_above_the_hard_limit_has_more_contacts_than_isostatic) {
  // Δz ∝ (p/k)^{1/2}: at p/k = 1e-2 the 256 disks of seed 1 carry 64 contacts beyond the count.
  const auto p = random_packing<2>(256, 1e-2, 1);
  BOOST_TEST(p.converged());
  BOOST_TEST(p.backbone_contacts() > p.isostatic_contacts());
}

BOOST_AUTO_TEST_SUITE_END()
