// Lawson–Hanson NNLS on hand problems and its KKT conditions on a random one; on a soft packing
// relaxed by FIRE just above jamming (isostatic: one self-stress), the forces three ways — the
// soft f = kδ, the SPQR null space, NNLS — agree.
#include <boost/test/unit_test.hpp>
#include <cmath>
#include <random>

#include "force_network/appendix_c.hpp"
#include "force_network/force_network.hpp"
#include "force_network/nnls.hpp"
#include "force_network/tests/networks.hpp"

namespace sim = jamscale::sim;
namespace fx = network_fixtures;

namespace {
// Solutions of small well-conditioned problems: round-off of a QR solve.
constexpr double kExact = 1e-12;
}  // namespace

BOOST_AUTO_TEST_SUITE(nnls)

BOOST_AUTO_TEST_CASE(nnls_of_the_identity_clips_negative_entries) {
  // min |x − b|, x ≥ 0 is x = max(b, 0).
  Eigen::VectorXd b(4);
  b << 1.0, -2.0, 0.5, -0.1;
  const auto r = sim::nnls(Eigen::MatrixXd::Identity(4, 4), b);
  BOOST_TEST(r.converged);
  Eigen::VectorXd expected(4);
  expected << 1.0, 0.0, 0.5, 0.0;
  BOOST_TEST((r.x - expected).norm() <= kExact);
}

BOOST_AUTO_TEST_CASE(nnls_of_a_two_column_problem_is_the_hand_solution) {
  // A = [[1, 1], [1, −1]], b = (0, 2): the free solution (1, −1) is infeasible; with x₂ = 0,
  // min (x₁)² + (x₁ − 2)² gives x₁ = 1, and the gradient of x₂, Aᵀ(b − A x) = (0, −2)₂ ≤ 0.
  Eigen::MatrixXd a(2, 2);
  a << 1, 1, 1, -1;
  const auto r = sim::nnls(a, Eigen::Vector2d(0, 2));
  BOOST_TEST(r.converged);
  BOOST_TEST(std::abs(r.x[0] - 1.0) <= kExact);
  BOOST_TEST(r.x[1] == 0.0);
}

BOOST_AUTO_TEST_CASE(nnls_of_a_random_problem_meets_the_kkt_conditions) {
  std::mt19937_64 rng(7);
  std::normal_distribution<double> normal;
  Eigen::MatrixXd a(30, 20);
  Eigen::VectorXd b(30);
  for (auto& x : a.reshaped()) x = normal(rng);
  for (auto& x : b) x = normal(rng);
  const auto r = sim::nnls(a, b);
  BOOST_TEST_REQUIRE(r.converged);
  const Eigen::VectorXd w = a.transpose() * (b - a * r.x);
  // Stationarity on the passive set and non-positive gradient on the active one, to the
  // round-off of Aᵀ r with |A| ~ 25, |b| ~ 5.
  constexpr double kGradient = 1e-10;
  int passive = 0;
  for (Eigen::Index k = 0; k < 20; ++k) {
    BOOST_TEST(r.x[k] >= 0.0);
    if (r.x[k] > 0.0) {
      ++passive;
      BOOST_TEST(std::abs(w[k]) <= kGradient, "passive " << k);
    } else {
      BOOST_TEST(w[k] <= kGradient, "active " << k);
    }
  }
  BOOST_TEST(passive > 0);
  BOOST_TEST(passive < 20);  // some constraint binds: the problem tests the active set
}

namespace {

// One soft packing of n bidisperse particles at fixed box, bisected in φ to 1e-4 above jamming
// and relaxed to a largest net force of kFireResidual (overlaps ~1e-5: p/k ~ 1e-5). When it is
// isostatic (N_c = D(N′ − 1) + 1: one self-stress) its forces are compared three ways: the soft
// f = kδ, the SPQR null space, NNLS. Returns whether it was isostatic.
template <int D>
bool forces_agree_three_ways(std::size_t n, std::uint64_t seed) {
  constexpr double kFireResidual = 1e-14;
  const auto packing = fx::packing_near_jamming<D>(n, seed, 1e-4, kFireResidual);
  const auto fn = sim::force_network<D>(packing.box, packing.position, packing.contacts);
  const auto& net = fn.network;
  const std::string what = std::to_string(D) + "D seed " + std::to_string(seed);
  BOOST_TEST_MESSAGE(what << ": N' = " << net.particles << ", N_c = " << net.contacts()
                          << ", dim ker S^T = " << fn.space.dimension());
  // A jammed packing at fixed box has no floppy mode but the translations: every contact beyond
  // D(N′ − 1) is one self-stress, isostatic or not.
  BOOST_TEST(
      fn.space.dimension() == Eigen::Index(net.contacts()) - D * Eigen::Index(net.particles - 1),
      what);
  if (net.particles == 0 || net.contacts() != D * (net.particles - 1) + 1) return false;
  BOOST_TEST_REQUIRE(fn.space.dimension() == 1, what);  // isostatic: exactly one self-stress
  BOOST_TEST(fn.space.residual <= 1e-12, what);         // the module's promise on packings
  const auto iso = sim::isostatic_forces(fn.space.basis);
  BOOST_TEST(iso.repulsive, what << ": " << iso.verdict);
  // The soft forces balance with the same normals up to FIRE's residual, relative to the
  // typical force; a factor 100 for the conditioning of S on a few tens of contacts.
  const double soft_vs_hard = 100.0 * kFireResidual / net.force.mean();
  const auto basis = sim::force_basis(fn.space.basis, net.force, net.l);
  BOOST_TEST(basis.angle <= soft_vs_hard, what);
  BOOST_TEST((basis.f1 - iso.f).norm() <= soft_vs_hard, what);
  // NNLS with ⟨f|r⟩ = D Ω p of the soft packing: the same vector, scaled.
  const double norm = net.force.dot(net.r);
  const auto nn = sim::nonnegative_forces(sim::equilibrium_matrix<D>(net), net.r, norm);
  BOOST_TEST(nn.converged, what);
  // Round-off of the QR solves on a matrix with entries ≤ 1 and a modest condition number.
  constexpr double kNnlsVsNullSpace = 1e-10;
  const Eigen::VectorXd hard = iso.f * (norm / iso.f.dot(net.r));
  BOOST_TEST((nn.x - hard).norm() <= kNnlsVsNullSpace * hard.norm(), what);
  BOOST_TEST_MESSAGE(what << ": angle " << basis.angle << ", mean f " << net.force.mean()
                          << ", NNLS " << (nn.x - hard).norm() / hard.norm() << " in "
                          << nn.iterations << " iterations, residual " << fn.space.residual);
  return true;
}

}  // namespace

BOOST_AUTO_TEST_CASE(isostatic_soft_packing_forces_agree_three_ways_2d) {
  // Seeds 1–4 of 16 disks (24 spheres below): the comparison needs at least one isostatic one.
  int isostatic = 0;
  for (std::uint64_t seed = 1; seed <= 4; ++seed) isostatic += forces_agree_three_ways<2>(16, seed);
  BOOST_TEST(isostatic >= 1);
}

BOOST_AUTO_TEST_CASE(isostatic_soft_packing_forces_agree_three_ways_3d) {
  int isostatic = 0;
  for (std::uint64_t seed = 1; seed <= 4; ++seed) isostatic += forces_agree_three_ways<3>(24, seed);
  BOOST_TEST(isostatic >= 1);
}

BOOST_AUTO_TEST_SUITE_END()
