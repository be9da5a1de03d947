// Contact laws (contact_law.hpp): hand-computable values, f = −dU/dr, and the restitution of the
// linear spring–dashpot recovered from an integrated head-on collision.
#include <boost/test/unit_test.hpp>
#include <cmath>
#include <numbers>

#include "jamscale/sim/contact_law.hpp"
#include "jamscale/sim/neighbor_list.hpp"
#include "jamscale/sim/pair_loop.hpp"

namespace sim = jamscale::sim;
namespace tt = boost::test_tools;

namespace {

// Round-off of a handful of floating-point operations on numbers of order one.
constexpr double kRoundOff = 1e-14;

// −dU/dr by a central difference of step h in r = d − δ: truncation h² U'''/6 ≈ 1e-12 of f at
// δ ≥ 0.01 with h = 1e-6, round-off ε U/h ≈ 1e-10 of f; 1e-8 of f bounds both.
constexpr double kFiniteDifferenceStep = 1e-6;
constexpr double kFiniteDifference = 1e-8;

template <class Law>
double minus_dU_dr(const Law& law, double contact, double r) {
  const double h = kFiniteDifferenceStep;
  return -(law.energy(contact - (r + h)) - law.energy(contact - (r - h))) / (2 * h);
}

// Outcome of one head-on collision of two particles integrated with velocity Verlet.
struct Collision {
  double restitution;  ///< −(relative normal velocity after)/(before)
  double duration;     ///< time in contact
};

// Two disks of diameter 1 and masses m1, m2, approaching along x at relative speed 1, through
// the pair loop (so its velocity coupling is exercised), with dt = t_c/steps_per_contact.
// Velocity Verlet with a velocity-dependent force: the force at the new positions is evaluated
// with the half-step velocities (first order in dt for the dashpot).
Collision collide(const sim::LinearSpringDashpot& law, double m1, double m2,
                  int steps_per_contact) {
  const double m_eff = m1 * m2 / (m1 + m2);
  const double dt = law.contact_time(m_eff) / steps_per_contact;
  const sim::LeesEdwardsBox<2> box(sim::Vec<2>(20, 20));
  const std::vector<double> diameter{1.0, 1.0};
  const std::vector<sim::Pair> pairs{{0, 1}};
  const double mass[2] = {m1, m2};
  sim::VecArray<2> x{sim::Vec<2>(9.0, 10.0), sim::Vec<2>(10.05, 10.0)};
  sim::VecArray<2> v{sim::Vec<2>(m2 / (m1 + m2), 0.0), sim::Vec<2>(-m1 / (m1 + m2), 0.0)};
  auto forces = [&](const sim::VecArray<2>& vel) {
    sim::VecArray<2> f(2, sim::Vec<2>::Zero());
    const sim::PairVelocities<2> pv{vel, 0.0};
    sim::accumulate_pair_forces<2>(pairs, x, diameter, box, law, pv, f);
    return f;
  };
  sim::VecArray<2> f = forces(v);
  double in_contact = 0.0;
  const double before = v[1][0] - v[0][0];
  for (int step = 0; step < 20 * steps_per_contact; ++step) {
    for (int i = 0; i < 2; ++i) {
      v[i] += (0.5 * dt / mass[i]) * f[i];
      x[i] += dt * v[i];
    }
    f = forces(v);
    for (int i = 0; i < 2; ++i) v[i] += (0.5 * dt / mass[i]) * f[i];
    const bool touching = (x[1] - x[0]).norm() < 1.0;
    if (touching) in_contact += dt;
    if (!touching && in_contact > 0.0) break;
  }
  return {-(v[1][0] - v[0][0]) / before, in_contact};
}

}  // namespace

BOOST_AUTO_TEST_SUITE(contact_laws)

BOOST_AUTO_TEST_CASE(harmonic_force_and_energy_by_hand) {
  const sim::HarmonicRepulsion law{2.0};
  BOOST_TEST(law.force(0.1) == 0.2, tt::tolerance(kRoundOff));      // 2 · 0.1
  BOOST_TEST(law.energy(0.1) == 0.01, tt::tolerance(kRoundOff));    // ½ · 2 · 0.01
}

BOOST_AUTO_TEST_CASE(hertz_force_and_energy_by_hand) {
  const sim::HertzRepulsion law{2.0};
  // δ = 0.04: δ^{1/2} = 0.2, f = 2 · 0.04 · 0.2 = 0.016, U = 0.4 · 2 · 0.0016 · 0.2 = 2.56e-4.
  BOOST_TEST(law.force(0.04) == 0.016, tt::tolerance(kRoundOff));
  BOOST_TEST(law.energy(0.04) == 2.56e-4, tt::tolerance(kRoundOff));
}

BOOST_AUTO_TEST_CASE(elastic_forces_are_minus_the_derivative_of_the_energy_in_r) {
  const double contact = 1.2;
  for (const double overlap : {0.01, 0.1, 0.3}) {
    const double r = contact - overlap;
    const sim::HertzRepulsion hertz{3.0};
    const sim::HarmonicRepulsion harmonic{3.0};
    BOOST_TEST(hertz.force(overlap) == minus_dU_dr(hertz, contact, r),
               tt::tolerance(kFiniteDifference));
    BOOST_TEST(harmonic.force(overlap) == minus_dU_dr(harmonic, contact, r),
               tt::tolerance(kFiniteDifference));
  }
}

BOOST_AUTO_TEST_CASE(spring_dashpot_force_by_hand) {
  // k = 10, γ_n = 2, δ = 0.1, approaching at v_n = −0.5: f = 10 · 0.1 − 2 · (−0.5) = 2.
  const sim::LinearSpringDashpot law{10.0, 2.0};
  BOOST_TEST(law.force(0.1, -0.5) == 2.0, tt::tolerance(kRoundOff));
  // Separating at v_n = +1 the dashpot pulls: 1 − 2 = −1 (not clipped, see the header).
  BOOST_TEST(law.force(0.1, 1.0) == -1.0, tt::tolerance(kRoundOff));
}

BOOST_AUTO_TEST_CASE(damping_from_restitution_by_hand) {
  // e = 0.5: ln e = −0.693147, β = 0.693147/√(π² + 0.480453) = 0.693147/3.217151 = 0.215454;
  // k = 4, m_eff = 0.25: γ_n = 2 β √(m_eff k) = 2 β.
  // Half a unit in the sixth printed digit of the hand values.
  constexpr double kPrinted = 5e-6;
  const auto law = sim::LinearSpringDashpot::from_restitution(4.0, 0.5, 0.25);
  BOOST_TEST(law.damping == 2 * 0.215454, tt::tolerance(kPrinted));
  BOOST_TEST(law.restitution(0.25) == 0.5, tt::tolerance(kRoundOff));
  BOOST_TEST(sim::LinearSpringDashpot::damping_ratio_for_restitution(1.0) == 0.0);
  // Contact time π/(ω_0 √(1 − β²)), ω_0 = √(k/m_eff) = 4: π/(4 · 0.976514) = 0.804288.
  BOOST_TEST(law.contact_time(0.25) == 0.804288, tt::tolerance(kPrinted));
  BOOST_CHECK_THROW(sim::LinearSpringDashpot::from_restitution(1.0, 0.0, 1.0),
                    std::invalid_argument);
  BOOST_CHECK_THROW(sim::LinearSpringDashpot::from_restitution(1.0, 1.5, 1.0),
                    std::invalid_argument);
}

BOOST_AUTO_TEST_CASE(a_head_on_collision_has_the_restitution_the_damping_was_built_for) {
  // Masses 1 and 2 (m_eff = 2/3), k = 100, 2000 steps per contact time. The integrated e
  // deviates from the formula by the first-order error of the half-step velocity in the dashpot
  // and by the step that straddles the start and the end of the contact: O(dt/t_c) = O(5e-4) in
  // the relative speed, and it halves with dt. 1e-3 (absolute, on e) is twice that order.
  constexpr double kIntegration = 1e-3;
  // Contact duration: the first and the last step are cut, ±1 step = 5e-4 t_c each.
  constexpr double kDuration = 2.0 / 2000;
  const double m1 = 1.0, m2 = 2.0, m_eff = m1 * m2 / (m1 + m2);
  for (const double e : {0.05, 0.5, 0.99}) {
    const auto law = sim::LinearSpringDashpot::from_restitution(100.0, e, m_eff);
    const Collision c = collide(law, m1, m2, 2000);
    BOOST_TEST(std::abs(c.restitution - e) <= kIntegration,
               "e = " << e << ": integrated " << c.restitution);
    BOOST_TEST(std::abs(c.duration / law.contact_time(m_eff) - 1.0) <= kDuration, "e = " << e);
  }
}

BOOST_AUTO_TEST_SUITE_END()
