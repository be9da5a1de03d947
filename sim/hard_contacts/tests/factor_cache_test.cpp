// The factor cache's states and transitions (factor_cache.hpp): what each operation leaves, and
// what a factor may serve in each state.
#include <boost/test/unit_test.hpp>

#include "hard_contacts/factor_cache.hpp"

namespace sim = jamscale::sim;
using S = sim::FactorState;

namespace {

// Three disks on a line along x: the contacts (0,1), (1,2) are independent; with (0,2) added they
// carry a state of self-stress (row (0,2) = row (0,1) + row (1,2)).
const std::vector<sim::Pair> kPairs{{0, 1}, {0, 2}, {1, 2}};
const sim::Vec<2> kX(1, 0);
const std::vector<sim::SolverContact<2>> kChain{{0, 1, kX}, {1, 2, kX}};
const std::vector<sim::Pair> kChainPairs{{0, 1}, {1, 2}};
const std::vector<sim::SolverContact<2>> kLoop{{0, 1, kX}, {0, 2, kX}, {1, 2, kX}};

sim::FactorCache<2> cache(sim::FactorPolicy policy = sim::FactorPolicy::kFresh) {
  sim::FactorCache<2> c(sim::make_contact_solver<2>("cholmod"), policy);
  c.set_pattern(kPairs, 3);
  return c;
}

}  // namespace

BOOST_AUTO_TEST_SUITE(factor_cache)

BOOST_AUTO_TEST_CASE(a_new_pattern_holds_no_factor) {
  auto c = cache();
  BOOST_TEST((c.state() == S::kNone));
  BOOST_TEST(!c.exact());
  BOOST_REQUIRE(c.factor_exact(kChain, kChainPairs, 3, 1.0, S::kFresh));
  c.set_pattern(kPairs, 3);
  BOOST_TEST((c.state() == S::kNone));
}

BOOST_AUTO_TEST_CASE(a_force_solve_ages_a_fresh_factor_and_reports_a_restored_one) {
  auto c = cache();
  BOOST_REQUIRE(c.factor_exact(kChain, kChainPairs, 3, 1.0, S::kFresh));
  BOOST_TEST((c.state() == S::kFresh));
  BOOST_TEST((c.factored() == kChainPairs));
  BOOST_TEST(!c.begin_force_solve());
  BOOST_TEST((c.state() == S::kStale));
  BOOST_REQUIRE(c.factor_exact(kChain, kChainPairs, 3, 1.0, S::kRestored));
  BOOST_TEST(c.begin_force_solve());  // the restoration's factor: it serves the solve's first set
  BOOST_TEST((c.state() == S::kStale));
  BOOST_TEST(c.exact());
}

BOOST_AUTO_TEST_CASE(a_restoration_ages_the_factors_of_earlier_solves_and_an_inexact_one_its_own) {
  auto c = cache();
  BOOST_REQUIRE(c.factor_exact(kChain, kChainPairs, 3, 1.0, S::kFresh));
  c.begin_restoration();
  BOOST_TEST((c.state() == S::kStale));
  BOOST_REQUIRE(c.factor_exact(kChain, kChainPairs, 3, 1.0, S::kRestored));
  c.end_restoration_inexact();
  BOOST_TEST((c.state() == S::kStale));
}

BOOST_AUTO_TEST_CASE(a_set_with_a_state_of_self_stress_leaves_no_exact_factor) {
  auto c = cache();
  BOOST_TEST(!c.factor_exact(kLoop, kPairs, 3, 1.0, S::kFresh));
  BOOST_TEST((c.state() == S::kNone));
  c.factor_regularized(kLoop, 3, 1.0, 1e-10);
  BOOST_TEST((c.state() == S::kRegularized));
  BOOST_TEST(!c.exact());  // a regularized factor serves no other set
}

BOOST_AUTO_TEST_CASE(row_updates_keep_the_state_and_a_singular_update_drops_the_factor) {
  auto c = cache();
  BOOST_REQUIRE(c.factor_exact(kChain, kChainPairs, 3, 1.0, S::kFresh));
  const std::vector<sim::SolverContact<2>> one{{0, 1, kX}};
  BOOST_TEST(c.move_to(one, {{0, 1}}));
  BOOST_TEST((c.state() == S::kFresh));
  BOOST_TEST((c.factored() == std::vector<sim::Pair>{{0, 1}}));
  BOOST_TEST(c.move_to(kChain, kChainPairs));
  BOOST_TEST(!c.move_to(kLoop, kPairs));  // the row addition closes the state of self-stress
  BOOST_TEST((c.state() == S::kNone));
}

BOOST_AUTO_TEST_CASE(the_sherman_morrison_pair_serves_until_the_factor_changes) {
  auto c = cache();
  BOOST_REQUIRE(c.factor_exact(kChain, kChainPairs, 3, 1.0, S::kFresh));
  Eigen::VectorXd z(2), v(2), gz, gv;
  z << 1, 2;
  v << 3, 4;
  c.keep_sherman_morrison(z, v);
  BOOST_TEST(c.sherman_morrison_for(kChainPairs, gz, gv));
  BOOST_TEST(gz == z);
  BOOST_TEST(!c.sherman_morrison_for({{0, 1}}, gz, gv));  // of other pairs
  BOOST_REQUIRE(c.move_to({{0, 1, kX}}, {{0, 1}}));
  BOOST_REQUIRE(c.move_to(kChain, kChainPairs));  // back to the same pairs, but another factor
  BOOST_TEST(!c.sherman_morrison_for(kChainPairs, gz, gv));
}

BOOST_AUTO_TEST_CASE(the_policy_says_whether_stale_factors_serve_between_events) {
  BOOST_TEST(!cache(sim::FactorPolicy::kFresh).reuse_between_events());
  BOOST_TEST(cache(sim::FactorPolicy::kReuse).reuse_between_events());
  // kAuto: only where a factorization takes more than kReuseFlopsPerEntry per entry (3 pairs: few).
  BOOST_TEST(!cache(sim::FactorPolicy::kAuto).reuse_between_events());
  BOOST_TEST((sim::factor_policy_named("reuse") == sim::FactorPolicy::kReuse));
  BOOST_TEST((sim::factor_policy_named("fresh") == sim::FactorPolicy::kFresh));
  BOOST_TEST((sim::factor_policy_named("auto") == sim::FactorPolicy::kAuto));
}

BOOST_AUTO_TEST_CASE(cover_extends_the_pattern_only_for_a_missing_pair) {
  auto c = cache();
  BOOST_REQUIRE(c.factor_exact(kChain, kChainPairs, 3, 1.0, S::kFresh));
  BOOST_TEST(!c.cover(kChainPairs, kPairs, 3));
  BOOST_TEST((c.state() == S::kFresh));
  c.set_pattern(kChainPairs, 3);
  BOOST_TEST(c.cover(kPairs, kPairs, 3));
  BOOST_TEST((c.pattern() == kPairs));
  BOOST_TEST((c.state() == S::kNone));
}

BOOST_AUTO_TEST_SUITE_END()
