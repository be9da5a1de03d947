// Random packings of the quasistatic engine near the hard limit: 64 bidisperse disks and 64
// bidisperse spheres at p/k = 1e-6 and 1e-9 converge and, rattlers removed iteratively, carry
// exactly the isostatic count D(N′ − 1) + 1 of contacts (+ 2 when jammed in the shear too); far
// above the hard limit they carry more.
#include <boost/test/unit_test.hpp>
#include <cmath>

#include "engines/quasistatic/quasistatic.hpp"

namespace sim = jamscale::sim;

namespace {

template <int D>
sim::Packing<D> random_packing(std::size_t n, double pressure_over_stiffness, std::uint64_t seed,
                               sim::PackingProtocol protocol = sim::PackingProtocol::kCompress,
                               double target_mu = 0.0) {
  const auto diameters = sim::make_diameters(n, sim::Dispersity::kBidisperse, 1.4, seed);
  const auto box = sim::box_for_packing_fraction<D>(diameters, D == 2 ? 0.80 : 0.58);
  const auto particles = sim::random_particles<D>(diameters, box, 1.0, seed);
  sim::QuasistaticParams q;
  q.target_pressure = pressure_over_stiffness;
  q.protocol = protocol;
  q.target_shear_stress = target_mu * pressure_over_stiffness;
  return sim::make_packing<D>(particles, box, q);
}

template <int D>
void check_isostatic(double pressure_over_stiffness,
                     sim::PackingProtocol protocol = sim::PackingProtocol::kCompress, double target_mu = 0.0) {
  for (std::uint64_t seed : {1u, 2u}) {
    const auto p = random_packing<D>(64, pressure_over_stiffness, seed, protocol, target_mu);
    BOOST_TEST_INFO(D << "D, p/k = " << pressure_over_stiffness << ", seed " << seed << ": " << p.message);
    BOOST_TEST(p.converged());
    BOOST_TEST(p.residual_force <= sim::QuasistaticParams{}.force_tolerance);
    BOOST_TEST(p.pressure_error <= sim::QuasistaticParams{}.pressure_tolerance);
    BOOST_TEST(p.non_rattlers() > 0u);
    BOOST_TEST(p.backbone_contacts() == p.isostatic_contacts());
    BOOST_TEST(p.isostatic_contacts() ==
               D * (p.non_rattlers() - 1) + (protocol == sim::PackingProtocol::kShearJam ? 2 : 1));
    if (protocol == sim::PackingProtocol::kShearJam) {
      // |σ − σ_t|/p ≤ pressure_tolerance is part of convergence; μ = σ/p at P = p(1 ± 1e-9).
      BOOST_TEST(std::abs(p.shear_stress / p.pressure - target_mu) <= 2 * sim::QuasistaticParams{}.pressure_tolerance);
    }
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

BOOST_AUTO_TEST_CASE(shear_jammed_packings_carry_one_contact_more_than_isotropic_ones) {
  // Jammed in the volume and the cell's shear: N_c = D(N′ − 1) + 2 exactly, at μ = 0 and at a
  // target μ = 0.05.
  check_isostatic<2>(1e-6, sim::PackingProtocol::kShearJam);
  check_isostatic<2>(1e-9, sim::PackingProtocol::kShearJam);
  check_isostatic<2>(1e-6, sim::PackingProtocol::kShearJam, 0.05);
  check_isostatic<3>(1e-6, sim::PackingProtocol::kShearJam);
}

BOOST_AUTO_TEST_CASE(a_stress_ramp_stays_shear_jammed_and_records_the_first_contact_opening) {
  // 64 disks at p/k = 1e-6, the target μ raised by 2e-3 per step to 0.05: every step converges
  // at its μ with N_c = 2(N′ − 1) + 2 (a contact that opens is replaced, the packing re-jams),
  // and within that range seed 1 opens a contact (at μ = 0.022 when this test was written).
  const auto diameters = sim::make_diameters(64, sim::Dispersity::kBidisperse, 1.4, 1);
  const auto box = sim::box_for_packing_fraction<2>(diameters, 0.80);
  sim::QuasistaticParams q;
  q.target_pressure = 1e-6;
  q.protocol = sim::PackingProtocol::kStressRamp;
  q.stress_ratio_step = 2e-3;
  q.stress_ratio_max = 0.05;
  const auto p = sim::make_packing<2>(sim::random_particles<2>(diameters, box, 1.0, 1), box, q);
  BOOST_TEST(p.converged());
  BOOST_TEST(p.ramp.size() == 25u);
  bool opened = false;
  for (const auto& r : p.ramp) {
    BOOST_TEST_INFO("target μ " << r.target_mu);
    BOOST_TEST(r.status == "converged");
    BOOST_TEST(std::abs(r.mu - r.target_mu) <= 2 * q.pressure_tolerance);
    BOOST_TEST(r.contacts == 2 * (r.non_rattlers - 1) + 2);
    opened = opened || r.opened > 0;
  }
  BOOST_TEST(opened);
}

BOOST_AUTO_TEST_CASE(a_packing_far_above_the_hard_limit_has_more_contacts_than_isostatic) {
  // Δz ∝ (p/k)^{1/2}: at p/k = 1e-2 the 256 disks of seed 1 carry 64 contacts beyond the count.
  const auto p = random_packing<2>(256, 1e-2, 1);
  BOOST_TEST(p.converged());
  BOOST_TEST(p.backbone_contacts() > p.isostatic_contacts());
}

BOOST_AUTO_TEST_SUITE_END()
