// The equilibrium operator S and its self-stress space ker Sᵀ: hand-counted lattices and
// clusters, SuiteSparseQR against the dense SVD on random networks in 2D and 3D, and the stress
// measures of the network against contact_stress.
#include <boost/test/unit_test.hpp>
#include <cmath>

#include "force_network/appendix_c.hpp"
#include "force_network/force_network.hpp"
#include "force_network/tests/networks.hpp"
#include "jamscale/sim/observables.hpp"

namespace sim = jamscale::sim;
namespace fx = network_fixtures;

namespace {

// Residual ‖Sᵀ q‖ of a unit self-stress: round-off of sums of ≤ 2·12 products of unit normals
// with entries of a unit vector, far below the 1e-12 the module promises on packings.
constexpr double kResidual = 1e-12;
// ‖P_spqr − P_dense‖₂ of two bases of the same space: round-off over a gap of order 1 between the
// zero and the smallest non-zero singular value of these small networks.
constexpr double kSameSubspace = 1e-10;
// Entries of hand-computed vectors (√2, √3 and their inverses): a few ulps.
constexpr double kExact = 1e-13;

template <int D>
sim::SelfStressSpace spqr_space(const sim::ContactNetwork<D>& net) {
  return sim::self_stress_spqr(sim::equilibrium_matrix<D>(net), D);
}

template <int D>
void check_against_dense(const sim::ContactNetwork<D>& net, const std::string& what) {
  const auto s = sim::equilibrium_matrix<D>(net);
  const auto sparse = sim::self_stress_spqr(s, D);
  const auto dense = sim::self_stress_dense(Eigen::MatrixXd(s));
  BOOST_TEST(sparse.rank == dense.rank, what);
  BOOST_TEST(sparse.dimension() == dense.dimension(), what);
  BOOST_TEST(sim::projector_distance(sparse.basis, dense.basis) <= kSameSubspace, what);
  BOOST_TEST(sparse.residual <= kResidual, what);
  BOOST_TEST(dense.residual <= kResidual, what << ": " << dense.residual << " rank " << dense.rank);
  BOOST_TEST(sparse.orthonormality <= kResidual, what);
}

}  // namespace

BOOST_AUTO_TEST_SUITE(force_network)

BOOST_AUTO_TEST_CASE(square_lattice_has_one_self_stress_per_row_and_column) {
  // L × L unit disks, periodic: 2N contacts; each row (column) of contacts is a closed line
  // along x (y), one self-stress each: dim ker Sᵀ = 2L, rank = 2N − 2L (the floppy modes are
  // the rigid slides of each row along x and of each column along y).
  const int L = 5;
  const auto lattice = fx::cubic_lattice<2>(L);
  const auto net = sim::contact_network<2>(lattice.box, lattice.position, lattice.contacts);
  BOOST_TEST(net.particles == std::size_t(L * L));
  BOOST_TEST(net.contacts() == std::size_t(2 * L * L));
  const auto space = spqr_space<2>(net);
  BOOST_TEST(space.dimension() == 2 * L);
  BOOST_TEST(space.rank == 2 * L * L - 2 * L);
  BOOST_TEST(space.residual <= kResidual);
  // The uniform compression f_c = 1 is a self-stress: its projection on the space is itself.
  const Eigen::VectorXd uniform = Eigen::VectorXd::Ones(Eigen::Index(net.contacts()));
  const Eigen::VectorXd projected = space.basis * (space.basis.transpose() * uniform);
  BOOST_TEST((projected - uniform).norm() <= kExact * uniform.norm() * 10);
  check_against_dense<2>(net, "square lattice");
}

BOOST_AUTO_TEST_CASE(simple_cubic_lattice_has_one_self_stress_per_line) {
  // L³ spheres, 3N contacts, one self-stress per line of contacts along each axis: 3L² of them.
  const int L = 3;
  const auto lattice = fx::cubic_lattice<3>(L);
  const auto net = sim::contact_network<3>(lattice.box, lattice.position, lattice.contacts);
  BOOST_TEST(net.contacts() == std::size_t(3 * L * L * L));
  const auto space = spqr_space<3>(net);
  BOOST_TEST(space.dimension() == 3 * L * L);
  BOOST_TEST(space.rank == 3 * L * L * L - 3 * L * L);
  check_against_dense<3>(net, "simple cubic lattice");
}

BOOST_AUTO_TEST_CASE(triangular_lattice_is_rigid_with_n_plus_two_self_stresses) {
  // Lx × Ly disks, 3N contacts; the periodic triangular lattice has no floppy mode but the two
  // translations (its dynamical matrix vanishes only at q = 0): rank = 2N − 2, so
  // dim ker Sᵀ = 3N − (2N − 2) = N + 2.
  const auto lattice = fx::triangular_lattice(4, 4);
  const std::size_t n = 16;
  const auto net = sim::contact_network<2>(lattice.box, lattice.position, lattice.contacts);
  BOOST_TEST(net.contacts() == 3 * n);
  const auto space = spqr_space<2>(net);
  BOOST_TEST(space.rank == Eigen::Index(2 * n - 2));
  BOOST_TEST(space.dimension() == Eigen::Index(n + 2));
  check_against_dense<2>(net, "triangular lattice");
}

BOOST_AUTO_TEST_CASE(triangle_of_three_disks_has_no_self_stress) {
  // Three unit disks in mutual contact: 3 contacts, 6 coordinates, 3 rigid motions (two
  // translations, a rotation): rank 3, dim ker Sᵀ = 0, no force network without external load.
  const double h = std::sqrt(3.0) / 2.0;
  const sim::LeesEdwardsBox<2> box(sim::Vec<2>(20.0, 20.0));
  const sim::VecArray<2> x = {sim::Vec<2>(5, 5), sim::Vec<2>(6, 5), sim::Vec<2>(5.5, 5 + h)};
  const auto contacts = fx::pairs_within<2>(box, x, 1.0 + 1e-9);
  BOOST_TEST(contacts.size() == 3u);
  // Each disk has two contacts (< D + 1 = 3): all three are rattlers unless kept.
  BOOST_TEST(sim::contact_network<2>(box, x, contacts).contacts() == 0u);
  const auto net = sim::contact_network<2>(box, x, contacts, sim::RattlerRule::kKeep);
  const auto space = spqr_space<2>(net);
  BOOST_TEST(space.rank == 3);
  BOOST_TEST(space.dimension() == 0);
  BOOST_TEST(sim::isostatic_forces(space.basis).verdict.find("dimension 0") != std::string::npos);
  check_against_dense<2>(net, "triangle");
}

BOOST_AUTO_TEST_CASE(hub_and_rim_cluster_has_one_mixed_sign_self_stress) {
  // A small disk at the origin touching three unit disks at 120°, which touch each other: 6
  // contacts, 8 coordinates − 3 rigid motions = rank 5, one self-stress. Balance of an outer disk
  // along its radius: spoke force f_s plus two rim forces at 30° from the radius,
  // f_s + 2 cos 30° f_r = 0, so f_s = −√3 f_r: spokes and rim have opposite signs.
  const double R = 1.0 / std::sqrt(3.0);  // centre distance of the outer disks, rim side 1
  sim::VecArray<2> x = {sim::Vec<2>(10, 10)};
  for (int k = 0; k < 3; ++k) {
    const double a = 2.0 * M_PI * k / 3.0;
    x.push_back(sim::Vec<2>(10 + R * std::cos(a), 10 + R * std::sin(a)));
  }
  const sim::LeesEdwardsBox<2> box(sim::Vec<2>(20.0, 20.0));
  const auto contacts = fx::pairs_within<2>(box, x, 1.0 + 1e-9);
  BOOST_TEST(contacts.size() == 6u);
  const auto net = sim::contact_network<2>(box, x, contacts);  // every disk has 3 contacts
  BOOST_TEST(net.particles == 4u);
  const auto space = spqr_space<2>(net);
  BOOST_TEST(space.rank == 5);
  BOOST_TEST(space.dimension() == 1);
  const auto forces = sim::isostatic_forces(space.basis);
  BOOST_TEST(!forces.repulsive);
  BOOST_TEST(forces.verdict.find("not a repulsive network") == 0u);
  // Normalized: 3 f_r² + 3 · 3 f_r² = 1, |f_r| = 1/√12, |f_s| = √3/√12 = 1/2; Σ f > 0 puts the
  // positive sign on the spokes (3 · 1/2 > 3/√12).
  for (std::size_t c = 0; c < net.contacts(); ++c) {
    const bool spoke = net.particle[net.i[c]] == 0;
    const double expected = spoke ? 0.5 : -1.0 / std::sqrt(12.0);
    BOOST_TEST(std::abs(forces.f[Eigen::Index(c)] - expected) <= kExact, "contact " << c);
  }
  check_against_dense<2>(net, "hub and rim");
}

BOOST_AUTO_TEST_CASE(two_disks_touching_through_the_periodic_boundary_are_a_repulsive_chain) {
  // Two unit disks in a box of length 2 along x touch twice, through both images (branches +x̂
  // and −x̂): force balance f_a n_a + f_b n_b = 0 gives f_a = f_b, the one self-stress (1, 1)/√2,
  // repulsive. Its pressure with f = 1: p = ⟨f|r⟩/(D Ω) = (1 + 1)/(2 · 2 · 3) = 1/6.
  const double omega = 2.0 * 3.0;
  std::vector<sim::Contact<2>> contacts = {{0, 1, sim::Vec<2>(1, 0), 1.0, 0.0},
                                           {0, 1, sim::Vec<2>(-1, 0), 1.0, 0.0}};
  const auto net = sim::contact_network<2>(2, contacts, sim::RattlerRule::kKeep);
  const auto space = spqr_space<2>(net);
  BOOST_TEST(space.dimension() == 1);
  const auto forces = sim::isostatic_forces(space.basis);
  BOOST_TEST(forces.repulsive);
  BOOST_TEST(std::abs(forces.f[0] - 1.0 / std::sqrt(2.0)) <= kExact);
  BOOST_TEST(std::abs(forces.f[1] - 1.0 / std::sqrt(2.0)) <= kExact);
  BOOST_TEST(std::abs(sim::network_pressure(net.force, net.r, omega, 2) - 1.0 / 6.0) <= kExact);
  check_against_dense<2>(net, "two-disk chain");
}

BOOST_AUTO_TEST_CASE(spqr_and_dense_svd_find_the_same_space_on_random_networks) {
  // All pairs within a cutoff of random points, rattlers removed: floppy modes and self-stresses
  // both present, in sheared and unsheared boxes. z ≈ π r_c² (2D), (4π/3) r_c³ (3D).
  for (std::uint64_t seed = 1; seed <= 4; ++seed) {
    const double strain = 0.15 * double(seed);
    const auto c2 = fx::random_network<2>(60, 1.25, strain, seed);
    const auto n2 = sim::contact_network<2>(c2.box, c2.position, c2.contacts);
    BOOST_TEST_REQUIRE(n2.contacts() > 0u);
    check_against_dense<2>(n2, "2D seed " + std::to_string(seed));
    const auto c3 = fx::random_network<3>(60, 1.2, strain, seed);
    const auto n3 = sim::contact_network<3>(c3.box, c3.position, c3.contacts);
    BOOST_TEST_REQUIRE(n3.contacts() > 0u);
    check_against_dense<3>(n3, "3D seed " + std::to_string(seed));
  }
}

BOOST_AUTO_TEST_CASE(network_stress_measures_equal_contact_stress) {
  // p = ⟨f|r⟩/(D Ω) = tr σ/D and ⟨f|l⟩/Ω = σ_xy of observables' contact_stress, for random
  // forces on a random network in a sheared box (no rattler removal, so every contact counts).
  const auto c = fx::random_network<2>(50, 1.3, 0.37, 11);
  std::mt19937_64 rng(5);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  auto contacts = c.contacts;
  for (auto& k : contacts) k.force = u(rng);
  const auto net = sim::contact_network<2>(c.box, c.position, contacts, sim::RattlerRule::kKeep);
  const double omega = c.box.volume();
  const sim::Mat<2> sigma = sim::contact_stress<2>(contacts, omega);
  const double tol = kExact * sigma.norm();
  BOOST_TEST(std::abs(sim::network_pressure(net.force, net.r, omega, 2) - sigma.trace() / 2) <=
             tol);
  BOOST_TEST(std::abs(sim::network_sigma_xy(net.force, net.l, omega) - sigma(0, 1)) <= tol);
  // The branches recomputed from the positions in the sheared box are the pairs' own.
  for (std::size_t k = 0; k < net.contacts(); ++k) {
    BOOST_TEST(std::abs(net.r[Eigen::Index(k)] - contacts[net.source[k]].branch.norm()) <= kExact);
  }
}

BOOST_AUTO_TEST_CASE(an_empty_contact_list_gives_an_empty_network_not_an_error) {
  const auto net = sim::contact_network<2>(8, {});
  BOOST_TEST(net.contacts() == 0u);
  BOOST_TEST(net.rattlers == 8u);
  const auto space = spqr_space<2>(net);
  BOOST_TEST(space.dimension() == 0);
}

BOOST_AUTO_TEST_CASE(a_contact_joining_a_particle_to_itself_is_rejected) {
  const std::vector<sim::Contact<2>> bad = {{1, 1, sim::Vec<2>(1, 0), 1.0, 0.0}};
  BOOST_CHECK_THROW(sim::contact_network<2>(3, bad), std::invalid_argument);
}

BOOST_AUTO_TEST_SUITE_END()
