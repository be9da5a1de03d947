// The gap restoration: overlaps closed by the smallest W⁻¹-weighted displacement, contacts
// returned to the gaps they are held at (clamped to the window), and the factor it leaves.
#include <boost/test/unit_test.hpp>
#include <cmath>

#include "hard_contacts/gap_restoration.hpp"

namespace sim = jamscale::sim;
namespace tt = boost::test_tools;

namespace {

// The restoration stops at gap errors ≤ kRestorationTolerance; a last Newton step leaves far
// less (second order): the tolerance itself bounds what the checks see.
constexpr double kGapTolerance = sim::kRestorationTolerance;

struct Setup {
  sim::FactorCache<2> cache{sim::make_contact_solver<2>("cholmod"), sim::FactorPolicy::kFresh};
  sim::HardContactCounters counters;
  sim::RestorationSettings settings;
  sim::LeesEdwardsBox<2> box{sim::Vec<2>(10, 10)};
  Setup() {
    settings.drag = 2.0;
    settings.max_overlap = 1e-8;
    settings.contact_gap = 1e-6;
  }
  double gap(const sim::VecArray<2>& x, std::uint32_t i, std::uint32_t j) const {
    return box.minimum_image(x[j] - x[i]).norm() - 1.0;
  }
};

}  // namespace

BOOST_AUTO_TEST_SUITE(gap_restoration)

BOOST_AUTO_TEST_CASE(two_overlapping_disks_separate_in_proportion_to_their_weights) {
  // Unit disks overlapping by 1e-4 along x, relative weights 1 and 3 (the second three times as
  // mobile): the gap closes to zero with the second moving three quarters of the way.
  Setup s;
  s.cache.solver().set_weights({1.0, 3.0});
  const std::vector<sim::Pair> pairs{{0, 1}};
  s.cache.set_pattern(pairs, 2);
  sim::VecArray<2> x{sim::Vec<2>(4, 5), sim::Vec<2>(4.9999, 5)};
  const sim::VecArray<2> x0 = x;
  sim::GapRestoration<2>(s.cache, s.counters).restore(pairs, {}, {1.0, 1.0}, x, s.box, s.settings);
  BOOST_TEST(std::abs(s.gap(x, 0, 1)) <= kGapTolerance);
  const double d0 = x0[0][0] - x[0][0], d1 = x[1][0] - x0[1][0];
  BOOST_TEST(d1 == 3.0 * d0, tt::tolerance(1e-6));  // to the second-order terms of the Newton steps
  BOOST_TEST(d0 + d1 == 1e-4, tt::tolerance(1e-6));
  BOOST_TEST(x[0][1] == 5.0);  // along the normal only
  BOOST_TEST(s.counters.projections >= 1u);
  BOOST_TEST(s.counters.largest_gap_restored == 1e-4, tt::tolerance(1e-9));
  BOOST_TEST((s.cache.state() == sim::FactorState::kRestored));  // its own factor, of this configuration
}

BOOST_AUTO_TEST_CASE(a_held_contact_returns_to_its_gap_clamped_to_the_contact_window) {
  // A chain of three: (0,1) held at 5e-7 (inside the window), (1,2) held at 1e-3 (beyond it:
  // clamped to contact_gap = 1e-6), both displaced by a step.
  Setup s;
  const std::vector<sim::Pair> pairs{{0, 1}, {1, 2}};
  s.cache.set_pattern(pairs, 3);
  sim::VecArray<2> x{sim::Vec<2>(3, 5), sim::Vec<2>(4.00002, 5.00001), sim::Vec<2>(4.99997, 5.0)};
  const sim::HeldGaps held{{{0, 1}, 5e-7}, {{1, 2}, 1e-3}};
  sim::GapRestoration<2>(s.cache, s.counters).restore(pairs, held, {1.0, 1.0, 1.0}, x, s.box, s.settings);
  BOOST_TEST(std::abs(s.gap(x, 0, 1) - 5e-7) <= kGapTolerance);
  BOOST_TEST(std::abs(s.gap(x, 1, 2) - 1e-6) <= kGapTolerance);
  BOOST_TEST(s.counters.inexact_restorations == 0u);
}

BOOST_AUTO_TEST_CASE(gaps_that_cannot_close_together_are_left_within_the_budget_and_counted) {
  // Three disks on a line in a periodic box of length 3: the three contacts carry a state of
  // self-stress (their gaps sum to L − 3 whatever the particles do). With the gaps summing to
  // −6e-9 (within the budget of 1e-8 but not zero) no displacement closes them all: the
  // restoration spreads the error and counts an inexact restoration.
  Setup s;
  s.box = sim::LeesEdwardsBox<2>(sim::Vec<2>(3.0 - 6e-9, 10));
  const std::vector<sim::Pair> pairs{{0, 1}, {0, 2}, {1, 2}};
  s.cache.set_pattern(pairs, 3);
  sim::VecArray<2> x{sim::Vec<2>(0.5, 5), sim::Vec<2>(1.5, 5), sim::Vec<2>(2.5 - 6e-9, 5)};
  sim::GapRestoration<2>(s.cache, s.counters).restore(pairs, {}, {1.0, 1.0, 1.0}, x, s.box, s.settings);
  BOOST_TEST(s.counters.inexact_restorations == 1u);
  for (const auto& p : pairs) BOOST_TEST(s.gap(x, p.i, p.j) >= -s.settings.max_overlap);
  BOOST_TEST((s.cache.state() != sim::FactorState::kRestored));
}

BOOST_AUTO_TEST_CASE(with_the_box_scale_as_a_coordinate_a_state_of_self_stress_is_restored) {
  // The ring of the case above under pressure control: the box scale closes what no particle
  // displacement can, the box growing by the 6e-9 the gaps lacked (all three close to zero).
  Setup s;
  s.settings.box_scale = true;
  s.box = sim::LeesEdwardsBox<2>(sim::Vec<2>(3.0 - 6e-9, 10));
  const std::vector<sim::Pair> pairs{{0, 1}, {0, 2}, {1, 2}};
  s.cache.set_pattern(pairs, 3);
  sim::VecArray<2> x{sim::Vec<2>(0.5, 5), sim::Vec<2>(1.5, 5), sim::Vec<2>(2.5 - 6e-9, 5)};
  sim::GapRestoration<2>(s.cache, s.counters).restore(pairs, {}, {1.0, 1.0, 1.0}, x, s.box, s.settings);
  BOOST_TEST(s.counters.inexact_restorations == 0u);
  for (const auto& p : pairs) BOOST_TEST(std::abs(s.gap(x, p.i, p.j)) <= kGapTolerance);
  BOOST_TEST(std::abs(s.box.lengths()[0] - 3.0) <= 3 * kGapTolerance);
}

BOOST_AUTO_TEST_SUITE_END()
