// The numerical stack the engines will use, as Debian 12 ships it: CHOLMOD factorization and its
// Modify module (row add/delete, the hard engine's performance lever), SPQR null spaces (force
// networks), Eigen dense solves (the reference solver). Hand-computable cases.
#include <SuiteSparseQR.hpp>
#include <boost/test/unit_test.hpp>
#include <cholmod.h>
#include <Eigen/Dense>
#include <cmath>

namespace {

// Round-off of a direct solve of a well-conditioned 3×3 system.
constexpr double kSolveTolerance = 1e-12;

struct Cholmod {
  cholmod_common c;
  Cholmod() { cholmod_start(&c); }
  ~Cholmod() { cholmod_finish(&c); }
};

// The SPD matrix [[4,1,0],[1,3,1],[0,1,2]] in CHOLMOD's symmetric (lower) storage.
cholmod_sparse* test_matrix(cholmod_common* c) {
  cholmod_triplet* t = cholmod_allocate_triplet(3, 3, 5, -1, CHOLMOD_REAL, c);
  auto* i = static_cast<int*>(t->i);
  auto* j = static_cast<int*>(t->j);
  auto* x = static_cast<double*>(t->x);
  const int ii[] = {0, 1, 1, 2, 2}, jj[] = {0, 0, 1, 1, 2};
  const double xx[] = {4, 1, 3, 1, 2};
  for (int k = 0; k < 5; ++k) {
    i[k] = ii[k];
    j[k] = jj[k];
    x[k] = xx[k];
  }
  t->nnz = 5;
  cholmod_sparse* a = cholmod_triplet_to_sparse(t, 5, c);
  cholmod_free_triplet(&t, c);
  return a;
}

}  // namespace

BOOST_AUTO_TEST_SUITE(numerical_stack)

BOOST_AUTO_TEST_CASE(cholmod_solves_a_hand_computable_system) {
  Cholmod cm;
  cholmod_sparse* a = test_matrix(&cm.c);
  // A x = b with x = (1, 2, 3): b = (6, 10, 8).
  cholmod_dense* b = cholmod_zeros(3, 1, CHOLMOD_REAL, &cm.c);
  const double bb[] = {6, 10, 8};
  for (int k = 0; k < 3; ++k) static_cast<double*>(b->x)[k] = bb[k];
  cholmod_factor* l = cholmod_analyze(a, &cm.c);
  BOOST_REQUIRE(cholmod_factorize(a, l, &cm.c));
  BOOST_REQUIRE(cm.c.status == CHOLMOD_OK);
  cholmod_dense* x = cholmod_solve(CHOLMOD_A, l, b, &cm.c);
  for (int k = 0; k < 3; ++k) {
    BOOST_TEST(std::abs(static_cast<double*>(x->x)[k] - (k + 1)) < kSolveTolerance);
  }
  cholmod_free_dense(&x, &cm.c);
  cholmod_free_dense(&b, &cm.c);
  cholmod_free_factor(&l, &cm.c);
  cholmod_free_sparse(&a, &cm.c);
}

BOOST_AUTO_TEST_CASE(cholmod_modify_deletes_a_row_from_a_factor) {
  Cholmod cm;
  // Natural ordering, so that row k of the factor is row k of the matrix.
  cm.c.nmethods = 1;
  cm.c.method[0].ordering = CHOLMOD_NATURAL;
  cm.c.postorder = false;
  cholmod_sparse* a = test_matrix(&cm.c);
  cholmod_factor* l = cholmod_analyze(a, &cm.c);
  BOOST_REQUIRE(cholmod_factorize(a, l, &cm.c));
  // rowdel works on a simplicial LDLᵀ factor.
  BOOST_REQUIRE(cholmod_change_factor(CHOLMOD_REAL, false, false, true, true, l, &cm.c));
  // Deleting row/column 0 leaves the factor of [[1,0,0],[0,3,1],[0,1,2]]:
  // with b = (7, 5, 5) the solution is x = (7, 1, 2).
  BOOST_REQUIRE(cholmod_rowdel(0, nullptr, l, &cm.c));
  cholmod_dense* b = cholmod_zeros(3, 1, CHOLMOD_REAL, &cm.c);
  const double bb[] = {7, 5, 5};
  for (int i = 0; i < 3; ++i) static_cast<double*>(b->x)[i] = bb[i];
  cholmod_dense* x = cholmod_solve(CHOLMOD_A, l, b, &cm.c);
  const double expected[] = {7, 1, 2};
  for (int i = 0; i < 3; ++i) {
    BOOST_TEST(std::abs(static_cast<double*>(x->x)[i] - expected[i]) < kSolveTolerance);
  }
  BOOST_TEST(cm.c.status == CHOLMOD_OK);
  cholmod_free_dense(&x, &cm.c);
  cholmod_free_dense(&b, &cm.c);
  cholmod_free_factor(&l, &cm.c);
  cholmod_free_sparse(&a, &cm.c);
}

BOOST_AUTO_TEST_CASE(spqr_finds_the_rank_of_a_rank_deficient_matrix) {
  // SPQR works with the long-integer CHOLMOD interface (cholmod_l_*).
  cholmod_common cc;
  cholmod_l_start(&cc);
  // A ring of three rods in 1D: M = [[1,-1,0],[0,1,-1],[-1,0,1]] has rank 2 (null vector (1,1,1)).
  cholmod_dense* m = cholmod_l_zeros(3, 3, CHOLMOD_REAL, &cc);
  const double rows[3][3] = {{1, -1, 0}, {0, 1, -1}, {-1, 0, 1}};
  auto* x = static_cast<double*>(m->x);
  for (int r = 0; r < 3; ++r)
    for (int c = 0; c < 3; ++c) x[r + 3 * c] = rows[r][c];
  cholmod_sparse* s = cholmod_l_dense_to_sparse(m, true, &cc);
  cholmod_sparse *q = nullptr, *r = nullptr;
  SuiteSparse_long* e = nullptr;
  const SuiteSparse_long rank = SuiteSparseQR<double>(SPQR_ORDERING_DEFAULT, SPQR_DEFAULT_TOL, 0,
                                                      s, &q, &r, &e, &cc);
  BOOST_TEST(rank == 2);
  BOOST_TEST(cc.status == CHOLMOD_OK);
  cholmod_l_free_sparse(&q, &cc);
  cholmod_l_free_sparse(&r, &cc);
  cholmod_l_free(3, sizeof(SuiteSparse_long), e, &cc);
  cholmod_l_free_sparse(&s, &cc);
  cholmod_l_free_dense(&m, &cc);
  cholmod_l_finish(&cc);
}

BOOST_AUTO_TEST_CASE(eigen_dense_solve_matches_the_hand_solution) {
  Eigen::Matrix3d a;
  a << 4, 1, 0, 1, 3, 1, 0, 1, 2;
  const Eigen::Vector3d x = a.ldlt().solve(Eigen::Vector3d(6, 10, 8));
  BOOST_TEST((x - Eigen::Vector3d(1, 2, 3)).norm() < kSolveTolerance);
}

BOOST_AUTO_TEST_SUITE_END()
