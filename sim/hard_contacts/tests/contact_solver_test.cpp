// The contact-space solver: CHOLMOD's pattern factor, moved between contact sets by row additions
// and deletions, against the dense reference, solve by solve; singular sets are reported.
#include <boost/test/unit_test.hpp>
#include <algorithm>
#include <cmath>
#include <random>

#include <Eigen/Geometry>

#include "hard_contacts/contact_solver.hpp"
#include "hard_contacts/tests/dense_reference.hpp"

namespace sim = jamscale::sim;

namespace {

// A random network on n particles: every candidate pair gets a random unit normal. Tree-like
// (at most two contacts per new particle), so every subset is free of states of self-stress.
struct Network {
  std::vector<sim::Pair> pairs;
  std::vector<sim::Vec<2>> normal;
};

Network network(std::uint32_t n, std::mt19937_64& rng) {
  Network w;
  std::uniform_real_distribution<double> angle(0.0, 6.283185307179586);
  for (std::uint32_t j = 1; j < n; ++j) {
    std::uniform_int_distribution<std::uint32_t> pick(0, j - 1);
    const std::uint32_t a = pick(rng), b = pick(rng);
    for (std::uint32_t i : {a, b}) {
      if (std::find(w.pairs.begin(), w.pairs.end(), sim::Pair{i, j}) != w.pairs.end()) continue;
      w.pairs.push_back({i, j});
    }
  }
  std::sort(w.pairs.begin(), w.pairs.end());
  for (std::size_t k = 0; k < w.pairs.size(); ++k) {
    const double t = angle(rng);
    w.normal.emplace_back(std::cos(t), std::sin(t));
  }
  return w;
}

std::vector<sim::SolverContact<2>> subset(const Network& w, const std::vector<char>& on,
                                          std::mt19937_64& rng) {
  std::vector<sim::SolverContact<2>> c;
  for (std::size_t k = 0; k < w.pairs.size(); ++k) {
    if (on[k]) c.push_back({w.pairs[k].i, w.pairs[k].j, w.normal[k]});
  }
  std::shuffle(c.begin(), c.end(), rng);  // solve() follows the order given
  return c;
}

// Forty contact sets, each one to three candidates from the last (row deletions and additions;
// every eighth one factored afresh with rotated normals), each solved by the sparse solver and
// the dense reference.
void check_row_updates(Network w, std::uint32_t n, std::mt19937_64& rng) {
  auto sparse = sim::make_contact_solver<2>("cholmod");
  auto dense = sim::make_contact_solver<2>("dense");
  sparse->set_pattern(w.pairs, n);
  std::vector<char> on(w.pairs.size(), 0);
  std::bernoulli_distribution half(0.5);
  for (auto& x : on) x = half(rng);
  const double drag = 2.0;
  auto contacts = subset(w, on, rng);
  BOOST_REQUIRE(sparse->factor(contacts, n, drag));
  std::uniform_int_distribution<std::size_t> any(0, w.pairs.size() - 1);
  for (int round = 0; round < 40; ++round) {
    BOOST_REQUIRE(dense->factor(contacts, n, drag));
    Eigen::VectorXd b = Eigen::VectorXd::Random(Eigen::Index(contacts.size())), xs, xd;
    sparse->solve(b, xs);
    dense->solve(b, xd);
    // Round-off through a factor of condition ~1e3 (a random tree network): 1e-10 relative.
    BOOST_TEST((xs - xd).norm() <= 1e-10 * xd.norm(), "round " << round << ": " << (xs - xd).norm());
    // Two right-hand sides in one pass give each one's solve (the same operations per column:
    // 1e-14 allows for a different order of the sums).
    const Eigen::VectorXd b2 = Eigen::VectorXd::Random(b.size());
    Eigen::VectorXd y1, y2, x2;
    sparse->solve2(b, b2, y1, y2);
    sparse->solve(b2, x2);
    BOOST_TEST((y1 - xs).norm() <= 1e-14 * xs.norm(), "round " << round);
    BOOST_TEST((y2 - x2).norm() <= 1e-14 * x2.norm(), "round " << round);
    // Next set: flip one to three candidates (deletions and additions).
    const int flips = 1 + round % 3;
    for (int f = 0; f < flips; ++f) on[any(rng)] ^= 1;
    if (round % 8 == 7) {
      // Every eighth set: all normals rotate (the next instant) and the set is factored afresh
      // in the factor that the row updates have reshaped.
      for (auto& v : w.normal) v = Eigen::Rotation2Dd(0.01 * round) * v;
      contacts = subset(w, on, rng);
      BOOST_REQUIRE(sparse->factor(contacts, n, drag));
    } else {
      contacts = subset(w, on, rng);
      BOOST_REQUIRE(sparse->update(contacts));
    }
  }
  BOOST_TEST(sparse->analyses() == 1u);
  BOOST_TEST(sparse->factorizations() == 6u);
  BOOST_TEST(sparse->row_updates() >= 40u);
}

}  // namespace

BOOST_AUTO_TEST_SUITE(contact_solver)

BOOST_AUTO_TEST_CASE(row_updates_agree_with_the_dense_reference_at_every_set) {
  std::mt19937_64 rng(7);
  const std::uint32_t n = 60;
  check_row_updates(network(n, rng), n, rng);
}

template <int D>
void check_weighted(const std::string& backend, std::mt19937_64& rng) {
  // S W Sᵀ + βI with relative weights over a factor 25, against the operator formed densely from
  // S (dense_reference.hpp), at a factorization and after row updates to other sets.
  namespace ref = hard_reference;
  const std::size_t n = 20;
  const double drag = 1.7;
  const auto all = ref::random_contacts<D>(n, 2 * n, rng);
  std::vector<sim::Pair> pairs;
  for (const auto& c : all) pairs.push_back({c.i, c.j});
  const sim::RelativeWeights w = ref::random_weights(n, rng);
  auto solver = sim::make_contact_solver<D>(backend);
  solver->set_weights(w);
  BOOST_TEST(solver->weights() == w);
  solver->set_pattern(pairs, n);
  std::bernoulli_distribution keep(0.6);
  for (int round = 0; round < 6; ++round) {
    std::vector<sim::SolverContact<D>> set;
    for (const auto& c : all) {
      if (keep(rng)) set.push_back(c);
    }
    const double beta = round == 5 ? 1e-3 : 0.0;
    if (round == 0 || round == 5) {
      BOOST_REQUIRE(solver->factor(set, n, drag, beta));
    } else {
      BOOST_REQUIRE(solver->update(set));
    }
    const Eigen::MatrixXd a = ref::contact_operator<D>(set, n, drag, w, beta);
    const Eigen::VectorXd b = Eigen::VectorXd::Random(Eigen::Index(set.size()));
    Eigen::VectorXd x;
    solver->solve(b, x);
    // Round-off through factors of condition ≲ 1e4 (random networks, weights over 25): 1e-10.
    BOOST_TEST((a * x - b).norm() <= 1e-10 * b.norm(), backend << " round " << round);
  }
}

BOOST_AUTO_TEST_CASE(non_uniform_weights_factor_s_w_s_transpose_as_the_dense_operator) {
  std::mt19937_64 rng(17);
  for (const char* backend : {"cholmod", "dense"}) {
    check_weighted<2>(backend, rng);
    check_weighted<3>(backend, rng);
  }
}

BOOST_AUTO_TEST_CASE(contacts_at_right_angles_keep_their_place_in_the_factor) {
  // A square grid of 5 × 5 disks, contacts along x and y: two contacts at a particle are at right
  // angles (coupling exactly 0) or collinear (±1). The exact zeros are structural entries of
  // S Sᵀ, which the factorization keeps, so that the row updates after it find them.
  Network w;
  const std::uint32_t side = 5;
  for (std::uint32_t i = 0; i < side * side; ++i) {
    if (i % side + 1 < side) {
      w.pairs.push_back({i, i + 1});
      w.normal.emplace_back(1.0, 0.0);
    }
    if (i + side < side * side) {
      w.pairs.push_back({i, i + side});
      w.normal.emplace_back(0.0, 1.0);
    }
  }
  std::mt19937_64 rng(3);
  check_row_updates(w, side * side, rng);
}

BOOST_AUTO_TEST_CASE(a_contact_outside_the_pattern_extends_it) {
  std::mt19937_64 rng(3);
  const Network w = network(20, rng);
  auto sparse = sim::make_contact_solver<2>("cholmod");
  std::vector<sim::Pair> part(w.pairs.begin(), w.pairs.begin() + 5);
  sparse->set_pattern(part, 20);
  std::vector<char> on(w.pairs.size(), 1);
  const auto contacts = subset(w, on, rng);
  BOOST_REQUIRE(sparse->update(contacts));  // no factor yet: factors, extending the pattern
  BOOST_TEST(sparse->analyses() == 2u);
  auto dense = sim::make_contact_solver<2>("dense");
  BOOST_REQUIRE(dense->factor(contacts, 20, 1.0));
  const Eigen::VectorXd b = Eigen::VectorXd::Ones(Eigen::Index(contacts.size()));
  Eigen::VectorXd xs, xd;
  sparse->solve(b, xs);
  dense->solve(b, xd);
  BOOST_TEST((xs - xd).norm() <= 1e-10 * xd.norm());
}

BOOST_AUTO_TEST_CASE(a_row_addition_that_closes_a_state_of_self_stress_is_reported_singular) {
  // Three collinear disks 0–1–2 with contacts 0-1 and 1-2 along x: adding 0-2 along x closes a
  // state of self-stress (S Sᵀ of the three is singular).
  const std::vector<sim::Pair> pairs{{0, 1}, {0, 2}, {1, 2}};
  const sim::Vec<2> x(1.0, 0.0);
  for (const std::string kind : {"cholmod", "dense"}) {
    auto s = sim::make_contact_solver<2>(kind);
    s->set_pattern(pairs, 3);
    BOOST_REQUIRE(s->factor({{0, 1, x}, {1, 2, x}}, 3, 1.0));
    BOOST_TEST(!s->update({{0, 1, x}, {1, 2, x}, {0, 2, x}}), kind);
    BOOST_TEST(s->rcond() < sim::kSingularRcond, kind);
    // Regularized, the same set factors (the engine's fallback).
    BOOST_TEST(s->factor({{0, 1, x}, {1, 2, x}, {0, 2, x}}, 3, 1.0, 1e-8), kind);
  }
}

BOOST_AUTO_TEST_CASE(a_dense_3d_factor_agrees_with_the_dense_operator_through_row_updates) {
  // A random network (no geometry: its contact graph has no small separators) of 400 particles
  // and 1120 contacts in 3D, whose factor is dense (about 225 flops per entry of L, above the 80
  // where the numeric factorization is cholmod_factorize's and not FixedPatternLdl's, as in 3D
  // flows). Solves after factorizations, after row deletions and additions, and of a regularized
  // factorization, against the operator formed from S.
  namespace ref = hard_reference;
  std::mt19937_64 rng(29);
  const std::size_t n = 400;
  const double drag = 1.3;
  const auto all = ref::random_contacts<3>(n, 14 * n / 5, rng);
  std::vector<sim::Pair> pairs;
  for (const auto& c : all) pairs.push_back({c.i, c.j});
  auto solver = sim::make_contact_solver<3>("cholmod");
  solver->set_pattern(pairs, n);
  std::bernoulli_distribution keep(0.8);
  for (int round = 0; round < 8; ++round) {
    std::vector<sim::SolverContact<3>> set;
    for (const auto& c : all) {
      if (round == 0 || keep(rng)) set.push_back(c);
    }
    const double beta = round == 7 ? 1e-3 : 0.0;
    if (round % 3 == 0 || round == 7) {
      BOOST_REQUIRE(solver->factor(set, n, drag, beta));
    } else {
      BOOST_REQUIRE(solver->update(set));
    }
    if (round == 0) BOOST_REQUIRE_MESSAGE(solver->flops_per_entry() > 80.0, solver->flops_per_entry());
    const Eigen::VectorXd b = Eigen::VectorXd::Random(Eigen::Index(set.size()));
    Eigen::VectorXd x;
    solver->solve(b, x);
    // (S Sᵀ/ξ + βI) x from the dense S, product by product.
    const Eigen::MatrixXd s = ref::contact_matrix<3>(set, n);
    const Eigen::VectorXd ax = s * (s.transpose() * x) / drag + beta * x;
    // Round-off through factors of a random network (condition ≲ 1e5): 1e-9 relative.
    BOOST_TEST((ax - b).norm() <= 1e-9 * b.norm(), "round " << round << ": " << (ax - b).norm());
  }
  BOOST_TEST(solver->analyses() == 1u);
}

BOOST_AUTO_TEST_SUITE_END()
