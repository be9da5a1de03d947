// overdamped-hard (Affine Solvent Model): hand-computed one- and two-contact cases, the sparse
// (CHOLMOD) solver against the dense reference force by force, exact power balance, the overlap
// budget, and the limits it names.
#include <boost/test/unit_test.hpp>
#include <cmath>
#include <map>
#include <numbers>
#include <sstream>

#include "engines/overdamped_hard/overdamped_hard.hpp"
#include "engines/overdamped_hard/tests/hard_engine_fixtures.hpp"
#include "jamscale/sim/state_io.hpp"
#include "jamscale/sim/particles.hpp"
#include "minimize/remove_overlaps.hpp"

namespace sim = jamscale::sim;
namespace tt = boost::test_tools;

namespace {

// Double round-off through one 2×2 solve.
constexpr double kRoundOff = 1e-13;

using hard_test::chain;
using hard_test::dense_flow;
using hard_test::params;

}  // namespace

BOOST_AUTO_TEST_SUITE(overdamped_hard)

BOOST_AUTO_TEST_CASE(two_disks_in_the_compressive_quadrant_carry_xi_rate_over_four) {
  // n at 135°: the affine flow closes the pair at g = ε̇ n_x r_y = −ε̇/2; S Sᵀ/ξ = 2/ξ, so
  // f = ξ ε̇/4 and U_1 = −U_0 = (f/ξ) n.
  const double rate = 1e-3, xi = 2.0, theta = 0.75 * std::numbers::pi;
  for (const char* solver : {"cholmod", "dense"}) {
    auto e = chain(2, theta, rate, solver);
    const auto& s = e.solve_now();
    BOOST_REQUIRE_EQUAL(s.active.size(), 1u);
    BOOST_TEST(s.force[0] == xi * rate / 4, tt::tolerance(kRoundOff));
    const sim::Vec<2> n(std::cos(theta), std::sin(theta));
    BOOST_TEST((s.nonaffine[1] - (rate / 4) * n).norm() < kRoundOff * rate);
    BOOST_TEST((s.nonaffine[0] + s.nonaffine[1]).norm() < kRoundOff * rate);
    // Power balance: Ω σ ε̇ = ξ Σ|U|² (= 2 ξ (ε̇/4)² here).
    const double injected = 64.0 * s.shear_stress * rate;
    BOOST_TEST(injected == xi * 2 * std::pow(rate / 4, 2), tt::tolerance(kRoundOff));
  }
}

BOOST_AUTO_TEST_CASE(two_disks_in_the_extensional_quadrant_separate_without_force) {
  auto e = chain(2, 0.25 * std::numbers::pi, 1e-3);
  BOOST_TEST(e.solve_now().active.empty());
  e.advance_to_strain(0.01);
  BOOST_TEST(e.solve_now().max_overlap == 0.0);
}

BOOST_AUTO_TEST_CASE(a_chain_of_three_shares_the_load_equally) {
  // Two contacts along the same 135° normal sharing the middle disk: S Sᵀ/ξ = [[2, −1], [−1, 2]]/ξ
  // and b = (ε̇/2, ε̇/2), so f = ξ ε̇/2 on both; the middle disk does not move.
  const double rate = 1e-3, xi = 2.0;
  auto e = chain(3, 0.75 * std::numbers::pi, rate);
  const auto& s = e.solve_now();
  BOOST_REQUIRE_EQUAL(s.active.size(), 2u);
  BOOST_TEST(s.force[0] == xi * rate / 2, tt::tolerance(kRoundOff));
  BOOST_TEST(s.force[1] == xi * rate / 2, tt::tolerance(kRoundOff));
  BOOST_TEST(s.nonaffine[1].norm() < kRoundOff * rate);
}

BOOST_AUTO_TEST_CASE(a_rattler_beside_a_loaded_chain_carries_no_force_and_follows_the_flow) {
  // The 3-chain of the case above plus a fourth disk at (1, 1), far from it: the rattler has no
  // row in the factor, no force and no non-affine velocity; the chain's forces are unchanged.
  const double rate = 1e-3, xi = 2.0, theta = 0.75 * std::numbers::pi;
  for (const char* solver : {"cholmod", "dense"}) {
    sim::Particles<2> p;
    p.resize(4);
    const sim::Vec<2> dir(std::cos(theta), std::sin(theta));
    for (int k = 0; k < 3; ++k) p.position[std::size_t(k)] = sim::Vec<2>(4, 4) + (k - 1.0) * dir;
    p.position[3] = sim::Vec<2>(1, 1);
    sim::OverdampedHard<2> e(p, sim::LeesEdwardsBox<2>(sim::Vec<2>(8, 8)), params(rate, solver));
    const auto& s = e.solve_now();
    BOOST_REQUIRE_EQUAL(s.active.size(), 2u);
    for (double f : s.force) BOOST_TEST(f == xi * rate / 2, tt::tolerance(kRoundOff));
    BOOST_TEST(s.nonaffine[3].norm() == 0.0);
    e.advance_to_strain(0.01);
    BOOST_TEST(e.counters().at("power_balance_residual_max") <= 1e-12);
  }
}

BOOST_AUTO_TEST_CASE(a_rotating_pair_opens_when_its_force_reaches_zero) {
  // The pair rotates with the flow from 135° towards 180°, where g = 0: the force falls to zero
  // and the contact opens, then the pair separates. Strain to rotate 135° → ~180°: O(1).
  auto e = chain(2, 0.75 * std::numbers::pi, 1.0);
  e.advance_to_strain(3.0);
  const auto c = e.counters();
  BOOST_TEST(c.at("contacts_opened") >= 1.0);
  BOOST_TEST(e.solve_now().active.empty());
  BOOST_TEST(c.at("power_balance_residual_max") <= 1e-12);
}

BOOST_AUTO_TEST_CASE(a_contact_keeps_the_gap_it_joined_at_anywhere_in_the_contact_window) {
  // A pair 8e-7 apart (inside contact_gap = 1e-6, above the landing gap contact_gap/2) in the
  // compressive quadrant is a loaded contact; over the steps it stays at 8e-7 to the restoration
  // tolerance. Pulling it to contact_gap/2 instead (the rule before) moved it 3e-7 shut, and in a
  // nearly rigid network that pushed a third pair into overlap along a state of self-stress
  // (N = 1024, 𝓙 = 1e-3 stopped at strain 0.021 so).
  sim::Particles<2> p;
  p.resize(2);
  const sim::Vec<2> n(-std::sqrt(0.5), std::sqrt(0.5));  // 135°
  const double gap = 8e-7;
  p.position[0] = sim::Vec<2>(4, 4) - 0.5 * (1.0 + gap) * n;
  p.position[1] = sim::Vec<2>(4, 4) + 0.5 * (1.0 + gap) * n;
  sim::OverdampedHard<2> e(p, sim::LeesEdwardsBox<2>(sim::Vec<2>(8, 8)), params(1.0));
  BOOST_REQUIRE_EQUAL(e.solve_now().active.size(), 1u);
  for (const double gamma : {1e-3, 0.01, 0.1}) {
    e.advance_to_strain(gamma);
    BOOST_REQUIRE_EQUAL(e.solve_now().active.size(), 1u);
    const double h = e.box().minimum_image(e.positions()[1] - e.positions()[0]).norm() - 1.0;
    // 1e-10: the restoration's gap tolerance (kProjectionTolerance).
    BOOST_TEST(std::abs(h - gap) <= 1e-10, "gap at γ = " << gamma << ": " << h);
  }
}

BOOST_AUTO_TEST_CASE(contacts_of_a_flow_keep_their_gaps_over_hundreds_of_steps) {
  // Every contact loaded throughout 0.02 … 0.3 strain of a dense flow (N = 64, φ = 0.80; 2888
  // steps, 58 of the 93 contacts at 0.02) ends at the gap it had at 0.02, to twice the
  // restoration tolerance (kProjectionTolerance = 1e-10 each way): the targets are the gaps the
  // contacts joined at, so the errors a restoration leaves do not add up from step to step.
  // Measured: 4.3e-12 at worst; with each step's target the gap the last restoration left (the
  // rule before), 3.8e-10.
  const auto [d, box, p] = dense_flow();
  sim::OverdampedHard<2> e(p, box, params(1.0));
  e.advance_to_strain(0.02);
  auto gap = [&e, &d = d](const sim::Pair& c) {
    return e.box().minimum_image(e.positions()[c.j] - e.positions()[c.i]).norm() - 0.5 * (d[c.i] + d[c.j]);
  };
  std::map<std::pair<std::uint32_t, std::uint32_t>, double> start;
  for (const auto& c : e.solve_now().active) start[{c.i, c.j}] = gap(c);
  const double steps0 = e.counters().at("steps");
  auto kept = start;  // those active at every step since
  while (e.strain() < 0.3) {
    e.advance_to_strain(e.strain() + 1e-4);  // a few steps
    std::map<std::pair<std::uint32_t, std::uint32_t>, double> now;
    for (const auto& c : e.solve_now().active) {
      if (kept.count({c.i, c.j})) now[{c.i, c.j}] = gap(c);
    }
    for (auto it = kept.begin(); it != kept.end();) it = now.count(it->first) ? std::next(it) : kept.erase(it);
    if (e.strain() >= 0.3) {
      BOOST_REQUIRE_GE(kept.size(), 10u);  // measured: 58
      for (const auto& [c, h] : now) {
        BOOST_TEST(std::abs(h - start[c]) <= 2e-10, "pair " << c.first << "–" << c.second << ": " << start[c] << " → " << h);
      }
    }
  }
  BOOST_TEST(e.counters().at("steps") - steps0 >= 1000.0);  // measured: 2888
}

BOOST_AUTO_TEST_CASE(state_round_trips_bit_identically) {
  // The checkpoint carries what the next steps depend on, the held gaps included: a copy loaded
  // from it takes the same steps to the last bit.
  const auto [d, box, p] = dense_flow();
  sim::OverdampedHard<2> a(p, box, params(1.0));
  a.advance_to_strain(0.02);
  std::stringstream state;
  a.save_state(state);
  sim::OverdampedHard<2> b(sim::random_particles<2>(d, box, 1.0, 99), box, params(1.0));
  b.load_state(state);
  a.advance_to_strain(0.04);
  b.advance_to_strain(0.04);
  BOOST_TEST(a.counters().at("steps") == b.counters().at("steps"));
  for (std::size_t i = 0; i < d.size(); ++i) {
    BOOST_TEST((a.positions()[i].array() == b.positions()[i].array()).all(), "particle " << i);
  }
}

// The positional layout of the checkpoints of the builds before the named fields, written field
// by field: the configuration, the time, the warm start and the pattern, the 16 counters in
// their old order, the largest power residual and restored gap, the trace flag, and (from the
// builds that held gaps) the held gaps. `counter` gives the value of the k-th counter.
template <class Counter>
std::string legacy_checkpoint(const sim::OverdampedHard<2>& e, const std::vector<double>& d, double time,
                              Counter counter, bool with_held_gaps) {
  std::stringstream out;
  sim::StateWriter w(out);
  sim::write_configuration<2>(w, "overdamped-hard", e.positions(), d, e.box());
  w.value(time);
  w.value(std::uint64_t(0));  // warm start: empty
  w.value(std::uint64_t(0));  // pattern: empty
  for (int k = 0; k < 16; ++k) w.value(std::uint64_t(counter(k)));
  w.value(0.0);    // power_balance_residual_max
  w.value(0.0);    // largest_gap_restored
  w.value(false);  // closed_since_trace
  if (with_held_gaps) {
    w.tag("held-gaps");
    w.value(std::uint64_t(0));
  }
  return out.str();
}

BOOST_AUTO_TEST_CASE(a_checkpoint_of_the_positional_layout_loads_each_counter_under_its_name) {
  // The names of the old layout's 16 counters, in its order (active_set_solves is not reported).
  const std::vector<std::string> old_order = {
      "steps", "closing_steps", "projections", "active_set_iterations", "active_set_solves",
      "contacts_opened", "contacts_closed", "refinements", "regularized_solves", "inexact_restorations",
      "retried_steps", "regularized_active_sets", "stale_factor_solves", "stale_factor_failures",
      "restoration_factorizations", "exact_factor_cg_failures"};
  const auto [d, box, p] = dense_flow();
  for (const bool held : {false, true}) {
    sim::OverdampedHard<2> a(p, box, params(1.0));
    std::stringstream old(legacy_checkpoint(a, d, 0.5, [](int k) { return 100 + k; }, held) + "next");
    sim::OverdampedHard<2> b(p, box, params(1.0));
    b.load_state(old);
    std::string rest;
    old >> rest;
    BOOST_TEST(rest == "next");  // nothing beyond the engine's state was read
    const auto c = b.counters();
    for (std::size_t k = 0; k < old_order.size(); ++k) {
      if (old_order[k] == "active_set_solves") continue;
      BOOST_TEST(c.at(old_order[k]) == double(100 + k), old_order[k]);
    }
    BOOST_TEST(c.at("time") == 0.5);
  }
}

BOOST_AUTO_TEST_CASE(a_checkpoint_from_before_the_held_gaps_continues_as_a_fresh_engine_would) {
  // A positional checkpoint of a fresh state (no warm start, no pattern, no held gaps: the
  // contacts are held at their gaps at the next step, as those builds did) takes the steps of an
  // engine that never checkpointed, to the last bit.
  const auto [d, box, p] = dense_flow();
  sim::OverdampedHard<2> a(p, box, params(1.0));
  std::stringstream old(legacy_checkpoint(a, d, 0.0, [](int) { return 0; }, false));
  sim::OverdampedHard<2> b(sim::random_particles<2>(d, box, 1.0, 99), box, params(1.0));
  b.load_state(old);
  a.advance_to_strain(0.02);
  b.advance_to_strain(0.02);
  auto ca = a.counters(), cb = b.counters();
  // b built its neighbour list once more (in its constructor, before the checkpoint replaced it).
  BOOST_TEST(cb.at("neighbor_list_builds") == ca.at("neighbor_list_builds") + 1);
  ca.erase("neighbor_list_builds");
  cb.erase("neighbor_list_builds");
  BOOST_TEST(ca == cb);
  for (std::size_t i = 0; i < d.size(); ++i) {
    BOOST_TEST((a.positions()[i].array() == b.positions()[i].array()).all(), "particle " << i);
  }
  BOOST_TEST(b.solve_now().max_overlap <= 1e-8);
}

BOOST_AUTO_TEST_CASE(a_checkpoint_with_a_field_out_of_place_is_refused_with_its_name) {
  // The named layout: each field behind its name, so a reader that expects another field says so
  // instead of reading the bytes as that field.
  const auto [d, box, p] = dense_flow();
  sim::OverdampedHard<2> a(p, box, params(1.0));
  a.advance_to_strain(0.005);
  std::stringstream state;
  a.save_state(state);
  std::string bytes = state.str();
  const auto at = bytes.find("closing_steps");
  BOOST_REQUIRE(at != std::string::npos);
  bytes.replace(at, 13, "closing_stepz");
  std::stringstream bad(bytes);
  sim::OverdampedHard<2> b(p, box, params(1.0));
  try {
    b.load_state(bad);
    BOOST_FAIL("a corrupt checkpoint loaded");
  } catch (const sim::EngineError& e) {
    BOOST_TEST(std::string(e.what()).find("closing_steps") != std::string::npos, e.what());
  }
}

BOOST_AUTO_TEST_CASE(a_pair_encounter_follows_the_exact_two_body_solution) {
  // The dilute limit is a sequence of such encounters. In contact, the pair turns with the
  // tangential part of the affine flow, dθ/dγ = −sin²θ, so cot θ = cot θ₀ + γ; the force is
  // f = −ξ ε̇ d cos θ sin θ / 2 and vanishes at θ = 90°: from θ₀ = 135° the contact opens at
  // γ = 1 exactly, with f(γ) = (ξ ε̇ d / 2)(1 − γ)/(1 + (1 − γ)²) before. Forward Euler with
  // step_displacement = 1e-3 is first order: 2e-3 on cot θ (absolute) and on f/f₀ leaves it a
  // margin of a few (measured below 3e-4 on cot θ; at the default 3e-3 the errors are 8.5e-4 on
  // cot θ and 1.6e-3 on f/f₀, first order indeed).
  const double rate = 1.0, xi = 2.0;
  auto e = chain(2, 0.75 * std::numbers::pi, rate, "cholmod", 1e-3);
  for (const double gamma : {0.25, 0.5, 0.75, 0.9}) {
    e.advance_to_strain(gamma);
    const auto& s = e.solve_now();
    BOOST_REQUIRE_EQUAL(s.active.size(), 1u);
    const sim::Vec<2> r = e.box().minimum_image(e.positions()[1] - e.positions()[0]);
    BOOST_TEST(std::abs(r[0] / r[1] - (gamma - 1.0)) <= 2e-3, "cot θ at γ = " << gamma << ": " << r[0] / r[1]);
    const double exact = 0.5 * xi * rate * (1.0 - gamma) / (1.0 + (1.0 - gamma) * (1.0 - gamma));
    BOOST_TEST(std::abs(s.force[0] - exact) <= 2e-3 * xi * rate / 4, "f at γ = " << gamma);
  }
  e.advance_to_strain(1.01);
  BOOST_TEST(e.solve_now().active.empty());
  BOOST_TEST(e.counters().at("contacts_opened") == 1.0);
}

BOOST_AUTO_TEST_CASE(cholmod_agrees_with_the_dense_reference_force_by_force) {
  // A flowing 2D state (N = 64, φ = 0.80 after a strain of 0.2): the same configuration solved by
  // both back ends gives the same active set, and forces and velocities equal to round-off
  // amplified by the conditioning (1e-9 relative allowed; measured ~1e-13).
  const auto [d, box, p] = dense_flow();
  sim::OverdampedHard<2> sparse(p, box, params(1.0, "cholmod"));
  sparse.advance_to_strain(0.2);
  sim::Particles<2> q = p;
  q.position = sparse.positions();
  sim::OverdampedHard<2> dense(q, sparse.box(), params(1.0, "dense"));
  const auto& a = sparse.solve_now();
  const auto& b = dense.solve_now();
  BOOST_REQUIRE(a.active.size() > 10u);  // a real network, not a trivial case
  BOOST_REQUIRE((a.active == b.active));
  double fmax = 0.0;
  for (double f : a.force) fmax = std::max(fmax, f);
  for (std::size_t k = 0; k < a.force.size(); ++k) {
    BOOST_TEST(std::abs(a.force[k] - b.force[k]) <= 1e-9 * fmax, "contact " << k);
  }
  double umax = 0.0;
  for (const auto& u : a.nonaffine) umax = std::max(umax, u.norm());
  for (std::size_t i = 0; i < a.nonaffine.size(); ++i) {
    BOOST_TEST((a.nonaffine[i] - b.nonaffine[i]).norm() <= 1e-9 * umax, "particle " << i);
  }
}

BOOST_AUTO_TEST_CASE(a_stale_factor_with_cg_follows_the_same_trajectory_as_fresh_factors) {
  // numerics.factor = "reuse" preconditions CG with the previous factor between events; the
  // solution is the same to the CG tolerance (1e-13 of the residual), so over a strain of 0.02
  // (a few hundred steps) the positions agree to 1e-8 d_s, far below any physical scale.
  const auto [d, box, p] = dense_flow();
  auto fresh_p = params(1.0);
  auto reuse_p = params(1.0);
  fresh_p.factor = sim::OverdampedHardParams::Factor::kFresh;
  reuse_p.factor = sim::OverdampedHardParams::Factor::kReuse;
  sim::OverdampedHard<2> fresh(p, box, fresh_p), reuse(p, box, reuse_p);
  fresh.advance_to_strain(0.02);
  reuse.advance_to_strain(0.02);
  BOOST_TEST(reuse.counters().at("stale_factor_solves") > 0.0);
  double worst = 0.0;
  for (std::size_t i = 0; i < d.size(); ++i) {
    worst = std::max(worst, fresh.box().minimum_image(fresh.positions()[i] - reuse.positions()[i]).norm());
  }
  BOOST_TEST(worst < 1e-8);
}

template <int D>
void power_balance_and_overlaps(bool pressure) {
  const std::size_t n = D == 2 ? 64 : 128;
  const auto d = sim::make_diameters(n, sim::Dispersity::kBidisperse, 1.4, 11);
  auto box = sim::box_for_packing_fraction<D>(d, D == 2 ? 0.78 : 0.55);
  auto p = sim::random_particles<D>(d, box, 1.0, 11);
  BOOST_REQUIRE(sim::remove_overlaps<D>(p, box, 1e-9) <= 1e-9);
  auto prm = params(1.0);
  prm.pressure_control = pressure;
  prm.target_pressure = 10.0;  // J = ξ ε̇/p = 0.2
  sim::OverdampedHard<D> e(p, box, prm);
  for (int k = 1; k <= 20; ++k) {
    e.advance_to_strain(0.01 * k);
    const auto& s = e.solve_now();
    BOOST_TEST(s.max_overlap <= prm.max_overlap);
    for (double f : s.force) BOOST_TEST(f >= 0.0);
    // Loaded contacts do not move apart or together: ḣ ≥ −1e-9 on every touching pair (the
    // solver's rate tolerance is 1e-10 of ε̇ d_s + max|U|, here ~1e-9 with ε̇ = 1).
    BOOST_TEST(s.min_active_gap_rate >= -1e-9);
  }
  // The identity of every step (injected = dissipated, with the barostat terms under pressure).
  BOOST_TEST(e.counters().at("power_balance_residual_max") <= 1e-9);
  BOOST_TEST(e.counters().at("contacts_closed") > 0.0);
}

BOOST_AUTO_TEST_CASE(power_balance_holds_to_1e_9_and_overlaps_stay_in_budget) {
  power_balance_and_overlaps<2>(false);
  power_balance_and_overlaps<2>(true);
  power_balance_and_overlaps<3>(false);
}

BOOST_AUTO_TEST_CASE(a_periodic_force_chain_is_reported_as_jammed) {
  // A close-packed triangular crystal commensurate with the box (4 × 4 unit disks): the contacts
  // along 120° are compressed by the shear and form straight chains closed through the periodic
  // box, each carrying a state of self-stress. S Sᵀ is singular: a jammed outcome, not a NaN.
  sim::Particles<2> p;
  p.resize(16);
  const double h = std::sqrt(3.0) / 2;
  for (int r = 0; r < 4; ++r) {
    for (int c = 0; c < 4; ++c) p.position[std::size_t(4 * r + c)] = sim::Vec<2>(c + 0.5 * (r % 2), r * h);
  }
  for (const char* solver : {"cholmod", "dense"}) {
    sim::OverdampedHard<2> e(p, sim::LeesEdwardsBox<2>(sim::Vec<2>(4, 4 * h)), params(1.0, solver));
    try {
      e.solve_now();
      BOOST_ERROR(solver << ": solved a state of self-stress");
    } catch (const sim::EngineError& err) {
      BOOST_TEST((err.kind() == sim::EngineError::Kind::kJammed), solver << ": " << err.what());
      BOOST_TEST(std::string(err.what()).find("self-stress") != std::string::npos, err.what());
    }
  }
}

BOOST_AUTO_TEST_CASE(a_state_above_jamming_cannot_be_relaxed_to_zero_overlap) {
  // The hard engine never starts on overlaps: above phi_J the relaxation reports what is left.
  const auto d = sim::make_diameters(64, sim::Dispersity::kBidisperse, 1.4, 5);
  auto box = sim::box_for_packing_fraction<2>(d, 0.88);
  auto p = sim::random_particles<2>(d, box, 1.0, 5);
  BOOST_TEST(sim::remove_overlaps<2>(p, box, 1e-9, 20000) > 1e-9);
}

BOOST_AUTO_TEST_CASE(an_overlap_beyond_the_budget_stops_with_the_pair_named) {
  sim::Particles<2> p;
  p.resize(2);
  p.position[0] = sim::Vec<2>(4, 4);
  p.position[1] = sim::Vec<2>(4.999, 4);  // overlap 1e-3
  sim::OverdampedHard<2> e(p, sim::LeesEdwardsBox<2>(sim::Vec<2>(8, 8)), params(1.0));
  try {
    e.advance_to_strain(0.01);
    BOOST_FAIL("ran on an overlap of 1e-3");
  } catch (const sim::EngineError& err) {
    BOOST_TEST((err.kind() == sim::EngineError::Kind::kOverlap));
    BOOST_TEST(std::string(err.what()).find("particles 0 and 1") != std::string::npos, err.what());
  }
}

BOOST_AUTO_TEST_CASE(a_skin_thinner_than_the_pairs_it_must_keep_listed_is_refused) {
  // The solver's pattern window (0.015 d_s at the default contact gap) and a step's landing reach
  // (3e-3 (2 + (1 + 2 skin)/1) d_s here) must stay listed: a skin of 0.012 cannot keep them,
  // 0.05 can.
  sim::Particles<2> p;
  p.resize(2);
  p.position[0] = sim::Vec<2>(2, 2);
  p.position[1] = sim::Vec<2>(5, 4);
  auto prm = params(1.0);
  prm.skin = 0.012;
  try {
    sim::OverdampedHard<2> e(p, sim::LeesEdwardsBox<2>(sim::Vec<2>(8, 8)), prm);
    BOOST_FAIL("accepted a skin of 0.012");
  } catch (const sim::EngineError& err) {
    BOOST_TEST((err.kind() == sim::EngineError::Kind::kInvalid));
    BOOST_TEST(std::string(err.what()).find("skin = 0.012") != std::string::npos, err.what());
    BOOST_TEST(std::string(err.what()).find("too thin") != std::string::npos, err.what());
  }
  prm.skin = 0.05;
  sim::OverdampedHard<2> e(p, sim::LeesEdwardsBox<2>(sim::Vec<2>(8, 8)), prm);
  e.advance_to_strain(0.01);
  BOOST_TEST(e.strain() >= 0.01 - 1e-12);
}

BOOST_AUTO_TEST_SUITE_END()
