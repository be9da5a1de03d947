// The active-set LCP against brute-force enumeration: for a handful of contacts every one of the
// 2^m active sets is solved densely and the one that satisfies f ≥ 0, ḣ ≥ 0, f ḣ = 0 kept; the
// active-set solver must find its forces. Uniform and non-uniform weights, with and without the
// box dilation, both back ends, 2D and 3D, cold and warm starts.
#include <boost/test/unit_test.hpp>
#include <cmath>
#include <random>

#include "hard_contacts/active_set_lcp.hpp"
#include "hard_contacts/tests/dense_reference.hpp"

namespace sim = jamscale::sim;
namespace ref = hard_reference;

namespace {

// Complementarity accepted by the enumeration, relative to the scale of f and ḣ: round-off of a
// dense solve of a well-conditioned 8×8 system, far below any violation that decides a set.
constexpr double kEnumerationTolerance = 1e-12;
// Forces of the two solvers: the active-set solver stops at ‖r‖ ≤ 1e-10 ‖b‖ (its polish) on
// operators of condition ≲ 1e3 here: 1e-9 of the largest force.
constexpr double kForceAgreement = 1e-9;


// The forces of the LCP M f + q ≥ 0, f ≥ 0, complementary, by trying every active set.
Eigen::VectorXd enumerate(const Eigen::MatrixXd& m, const Eigen::VectorXd& q, int& solutions) {
  const auto nc = int(q.size());
  Eigen::VectorXd best;
  solutions = 0;
  const double scale = std::max(1.0, q.cwiseAbs().maxCoeff());
  for (unsigned mask = 0; mask < (1u << nc); ++mask) {
    std::vector<int> on;
    for (int k = 0; k < nc; ++k) {
      if (mask & (1u << k)) on.push_back(k);
    }
    Eigen::VectorXd f = Eigen::VectorXd::Zero(nc);
    if (!on.empty()) {
      Eigen::MatrixXd ma(on.size(), on.size());
      Eigen::VectorXd qa(on.size());
      for (std::size_t a = 0; a < on.size(); ++a) {
        qa[Eigen::Index(a)] = q[on[a]];
        for (std::size_t b = 0; b < on.size(); ++b) ma(Eigen::Index(a), Eigen::Index(b)) = m(on[a], on[b]);
      }
      const Eigen::VectorXd fa = ma.ldlt().solve(-qa);
      for (std::size_t a = 0; a < on.size(); ++a) f[on[a]] = fa[Eigen::Index(a)];
    }
    const Eigen::VectorXd w = m * f + q;
    const double tol = kEnumerationTolerance * std::max(scale, f.cwiseAbs().maxCoeff());
    if (f.minCoeff() >= -tol && w.minCoeff() >= -tol) {
      if (solutions == 0) best = f;
      ++solutions;
    }
  }
  return best;
}

template <int D>
void check_problem(const std::string& backend, bool weighted, bool dilation, bool warm, std::mt19937_64& rng,
                   bool stale = false) {
  const std::size_t n = 6, m = 7;
  const double drag = 1.5;
  const auto contacts = ref::random_contacts<D>(n, m, rng);
  const sim::RelativeWeights w = weighted ? ref::random_weights(n, rng) : sim::RelativeWeights{};
  std::uniform_real_distribution<double> u(-1.0, 1.0), len(0.5, 1.5);
  std::vector<sim::Pair> touching;
  std::vector<sim::Vec<D>> normal;
  std::vector<double> g(m), a(m);
  for (std::size_t c = 0; c < m; ++c) {
    touching.push_back({contacts[c].i, contacts[c].j});
    normal.push_back(contacts[c].normal);
    g[c] = u(rng);
    a[c] = len(rng) / D;
  }
  sim::LcpSettings s;
  s.drag = drag;
  s.force_floor = 1.0;
  s.rate_floor = 1.0;
  s.dilation = {dilation, 2.0, 0.7};
  // The reference: M = S W Sᵀ (+ a aᵀ/ξ_Ω), q = g (− a Ω p_t/ξ_Ω), since ξ_Ω ė = a·f − Ω p_t.
  Eigen::MatrixXd mm = ref::contact_operator<D>(contacts, n, drag, w);
  const Eigen::Map<const Eigen::VectorXd> av(a.data(), Eigen::Index(m));
  Eigen::VectorXd q = Eigen::Map<const Eigen::VectorXd>(g.data(), Eigen::Index(m));
  if (dilation) {
    mm += av * av.transpose() / s.dilation.drag;
    q -= av * (s.dilation.drive / s.dilation.drag);
  }
  int solutions = 0;
  const Eigen::VectorXd expected = enumerate(mm, q, solutions);
  BOOST_REQUIRE_MESSAGE(solutions == 1, solutions << " complementary sets (a positive definite M has one)");

  sim::FactorCache<D> cache(sim::make_contact_solver<D>(backend),
                            stale ? sim::FactorPolicy::kReuse : sim::FactorPolicy::kFresh);
  cache.solver().set_weights(w);
  cache.set_pattern(touching, n);
  if (stale) {
    // A factor of every pair with normals a step old (turned by ~1e-2): every set is solved by
    // CG on it, moved by row updates, each after the first from the previous set's forces.
    std::normal_distribution<double> turn(0.0, 1e-2);
    std::vector<sim::SolverContact<D>> old = contacts;
    for (auto& c : old) {
      for (int k = 0; k < D; ++k) c.normal[k] += turn(rng);
      c.normal.normalize();
    }
    BOOST_REQUIRE(cache.factor_exact(old, touching, n, drag, sim::FactorState::kFresh));
  }
  sim::HardContactCounters counters;
  std::vector<sim::Pair> warm_start;
  if (warm) {  // any set: here every other pair
    for (std::size_t c = 0; c < m; c += 2) warm_start.push_back(touching[c]);
  }
  sim::LcpSolution<D> out;
  sim::ActiveSetLcp<D>(cache, counters).solve({touching, normal, g, a, warm_start, n}, s, out);
  Eigen::VectorXd f = Eigen::VectorXd::Zero(Eigen::Index(m));
  for (std::size_t k = 0; k < out.active.size(); ++k) f[Eigen::Index(out.active[k])] = out.force[k];
  const double fscale = std::max(1.0, expected.cwiseAbs().maxCoeff());
  BOOST_TEST((f - expected).cwiseAbs().maxCoeff() <= kForceAgreement * fscale,
             backend << (weighted ? " weighted" : "") << (dilation ? " dilation" : "") << ": " << f.transpose()
                     << " against " << expected.transpose());
  // The response and the dilation rate follow from the forces.
  const Eigen::VectorXd wsf = ref::mobility<D>(w, n, drag) * ref::contact_matrix<D>(contacts, n).transpose() * expected;
  for (std::size_t p = 0; p < n; ++p) {
    BOOST_TEST((out.response[p] - wsf.segment<D>(Eigen::Index(D * p))).norm() <= kForceAgreement * fscale);
  }
  if (dilation) {
    const double edot = (av.dot(expected) - s.dilation.drive) / s.dilation.drag;
    BOOST_TEST(std::abs(out.volume_rate - edot) <= kForceAgreement * fscale);
  }
  BOOST_TEST(out.min_rate >= -kForceAgreement * fscale);
  BOOST_TEST(counters.active_set_iterations >= 1u);
  if (stale) BOOST_TEST(counters.stale_factor_solves >= 1u);
  BOOST_TEST_MESSAGE("active " << out.active.size() << " of " << m << ", iterations " << counters.active_set_iterations);
}

}  // namespace

BOOST_AUTO_TEST_SUITE(active_set_lcp)

BOOST_AUTO_TEST_CASE(the_forces_are_those_of_the_one_complementary_set_of_all_2_to_the_m) {
  std::mt19937_64 rng(11);
  for (int trial = 0; trial < 6; ++trial) {
    for (const char* backend : {"cholmod", "dense"}) {
      for (const bool weighted : {false, true}) {
        for (const bool dilation : {false, true}) {
          check_problem<2>(backend, weighted, dilation, trial % 2 == 1, rng);
          check_problem<3>(backend, weighted, dilation, trial % 2 == 0, rng);
        }
      }
    }
  }
}

BOOST_AUTO_TEST_CASE(sets_solved_on_a_stale_factor_from_the_previous_sets_forces_find_the_same_forces) {
  std::mt19937_64 rng(13);
  for (int trial = 0; trial < 6; ++trial) {
    for (const bool dilation : {false, true}) {
      check_problem<2>("cholmod", trial % 3 == 2, dilation, trial % 2 == 1, rng, true);
      check_problem<3>("cholmod", trial % 3 == 1, dilation, trial % 2 == 0, rng, true);
    }
  }
}

BOOST_AUTO_TEST_CASE(pairs_that_all_open_carry_no_force) {
  // Every pair separating (g > 0): the empty set is the solution, U = 0, ḣ = g.
  const std::vector<sim::Pair> touching{{0, 1}, {1, 2}};
  const std::vector<sim::Vec<2>> normal{sim::Vec<2>(1, 0), sim::Vec<2>(0, 1)};
  const std::vector<double> g{0.5, 0.25}, a{0.5, 0.5};
  sim::FactorCache<2> cache(sim::make_contact_solver<2>("cholmod"), sim::FactorPolicy::kFresh);
  cache.set_pattern(touching, 3);
  sim::HardContactCounters counters;
  sim::LcpSettings s;
  s.force_floor = s.rate_floor = 1.0;
  sim::LcpSolution<2> out;
  sim::ActiveSetLcp<2>(cache, counters).solve({touching, normal, g, a, touching, 3}, s, out);
  BOOST_TEST(out.active.empty());
  BOOST_TEST(out.min_rate == 0.25);
}

BOOST_AUTO_TEST_SUITE_END()
