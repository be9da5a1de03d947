#pragma once
/// \file force_network.hpp
/// Hard-particle force networks of packings: the equilibrium operator S, its rank and the space
/// of contact forces that balance every particle (the self-stresses), by SuiteSparseQR with a
/// dense twin for small networks. The algebra of paper Appendix C on that space is in
/// appendix_c.hpp; a non-negative least-squares solve (the third route to the forces) in nnls.hpp.
///
/// **The operator.** A network is a list of contacts c = (i, j), i < j, between N′ particles
/// (rattlers removed), each with its branch r_c = R_j − R_i (minimum image of the box, sheared
/// or not) and normal n_c = r_c/|r_c|. S is the N_c × D N′ matrix of contact_geometry.hpp,
///
///     (S δR)_c = n_c·(δR_j − δR_i),   (columns: particle q's D components at D q … D q + D − 1)
///
/// and Sᵀ f is the net force the contact forces f (f > 0 repulsive) put on the particles: a
/// force network balances when Sᵀ f = 0. The self-stress space is ker Sᵀ, of dimension
/// N_c − rank(S): 1 for an isostatic periodic packing at fixed box (N_c = D(N′ − 1) + 1), 2 for a
/// shear-jammed one (Appendix C), 0 for a rigid cluster with no redundant contact.
///
/// **The method.** The columns of one particle (the first of the network) are dropped before the
/// factorization: a rigid translation t gives S (1 ⊗ t) = 0, so they are minus the sum of the
/// others and the range of S — hence ker Sᵀ and the rank — is unchanged, while the exact
/// dependency of the translations is gone (a jammed packing's reduced S then has full column
/// rank and needs no rank decision at all). SuiteSparseQR factors the reduced S = Q R (Q in
/// Householder form, SPQR's default fill-reducing ordering); its rank estimate r is the number of
/// columns it keeps live, a column being dead when its norm at elimination is ≤ tol, with SPQR's
/// default tol = 20 (m + n) ε max_j ‖S_j‖₂ (SPQR_DEFAULT_TOL; the value used is returned). The
/// basis of ker Sᵀ is the last N_c − r columns of Q, formed by applying Q to unit vectors (qmult);
/// it is orthonormal to round-off. Rank detection is Heath's method, not a rank-revealing QR: the
/// residual ‖Sᵀ q‖ of every basis vector is therefore returned and must be checked (≲ 1e-12 on
/// the packings and lattices of the tests; a wrong rank shows up as a residual of order 1), and
/// self_stress_dense (the SVD, rank by σ_k > tol σ_max with the same kind of relative rule) is
/// the oracle the tests compare subspaces with.
///
/// **Sizes and time** (force_network_bench, one core). Forming the basis applies Q to
/// k = dim ker Sᵀ unit vectors (a dense N_c × k block), so the time grows with k. 2D packings
/// near jamming (k = 1–20): N′ ≈ 250, 1000, 4000 take about 1 ms, 7 ms, 0.1 s. Random networks
/// (all pairs within a cutoff: thousands of self-stresses) are the worst case: N′ = 3221 with
/// k = 2849 takes about 20 s, and the residual there grows to the tolerance (1e-10). The dense
/// twin (two-sided Jacobi SVD) is for N′ ≲ 300.
///
/// Library functions never print and never throw on a physical outcome (no contacts, a
/// non-repulsive network): those are reported in the results. Input errors (an index out of
/// range, i == j, a zero branch) throw std::invalid_argument; a failed SPQR call (out of
/// memory) throws std::runtime_error.

#include <Eigen/Core>
#include <Eigen/SparseCore>
#include <cstdint>
#include <vector>

#include "force_network/appendix_c.hpp"
#include "jamscale/sim/box.hpp"
#include "jamscale/sim/engine.hpp"
#include "jamscale/sim/vec.hpp"

namespace jamscale::sim {

/// The contacts of a network with the per-contact vectors of Appendix C. Particles are
/// renumbered 0 … N′−1 over the kept ones (`particle` maps back); contacts keep their order.
template <int D>
struct ContactNetwork {
  std::size_t particles = 0;            ///< N′
  std::vector<std::uint32_t> particle;  ///< original index of each kept particle (size N′)
  std::vector<std::size_t> source;      ///< index in the input contact list of each contact
  std::vector<std::uint32_t> i, j;      ///< renumbered ends, i < j in the original numbering
  VecArray<D> normal;                   ///< n_c
  Eigen::VectorXd r;                    ///< |r⟩: r_c = |r_c| (paper Eq. (A002))
  Eigen::VectorXd l;                    ///< |l⟩: l_c = (r_c·x̂)(n_c·ŷ) (paper Eq. (A001))
  Eigen::VectorXd force;                ///< the input contacts' forces (the true, soft ones)
  std::size_t rattlers = 0;             ///< particles removed as rattlers (0 under kKeep)
  std::size_t contacts() const { return source.size(); }
};

/// Which particles enter the network.
enum class RattlerRule {
  kRemove,  ///< iteratively remove particles with fewer than D + 1 contacts (coordination())
  kKeep,    ///< keep every particle that has a contact (hand-built clusters)
};

/// The network of a contact list of n particles, each contact's branch as given (Contact::branch).
template <int D>
ContactNetwork<D> contact_network(std::size_t n, const std::vector<Contact<D>>& contacts,
                                  RattlerRule rule = RattlerRule::kRemove);

/// The network of a packing: the branches recomputed from the positions by the box's minimum
/// image (its strain/tilt included), the contacts' forces kept. (A pair touching through two
/// images, in a box under two diameters wide, needs the other overload with its own branches.)
template <int D>
ContactNetwork<D> contact_network(const LeesEdwardsBox<D>& box, const VecArray<D>& position,
                                  const std::vector<Contact<D>>& contacts,
                                  RattlerRule rule = RattlerRule::kRemove);

/// S (N_c × D N′), sparse, 2D entries per row.
template <int D>
Eigen::SparseMatrix<double> equilibrium_matrix(const ContactNetwork<D>& network);

/// Sᵀ f: the net contact force on each particle, flattened like S's columns.
template <int D>
Eigen::VectorXd net_forces(const ContactNetwork<D>& network, const Eigen::VectorXd& f);

/// ker Sᵀ and what the factorization found.
struct SelfStressSpace {
  Eigen::Index contacts = 0;    ///< N_c (rows of S)
  Eigen::Index columns = 0;     ///< D N′ (columns of S, before the dropped particle)
  Eigen::Index rank = 0;        ///< rank of S
  double tolerance = 0.0;       ///< the rank tolerance used (absolute, on column norms / σ_k)
  Eigen::MatrixXd basis;        ///< N_c × (N_c − rank), orthonormal columns spanning ker Sᵀ
  double residual = 0.0;        ///< max over basis columns of ‖Sᵀ q‖ (q unit; 0 without any)
  double orthonormality = 0.0;  ///< max |QᵀQ − I| over the basis
  Eigen::Index dimension() const { return basis.cols(); }
};

/// By SuiteSparseQR (see the file comment). `tol` < 0: SPQR's default rule.
SelfStressSpace self_stress_spqr(const Eigen::SparseMatrix<double>& s, int dimension,
                                 double tol = -2.0);
/// The dense oracle: the SVD of S; rank = #{σ_k > rel_tol σ_max} (rel_tol < 0: the SPQR-like
/// rule 20 (m + n) ε), basis from the left singular vectors of the zero singular values.
SelfStressSpace self_stress_dense(const Eigen::MatrixXd& s, double rel_tol = -1.0);

/// ‖P1 − P2‖₂ of the orthogonal projectors onto span(a) and span(b) (orthonormal columns):
/// 0 for the same subspace, 1 when the dimensions differ.
double projector_distance(const Eigen::MatrixXd& a, const Eigen::MatrixXd& b);

/// The network of a packing with its self-stress space and stress measures.
template <int D>
struct ForceNetwork {
  ContactNetwork<D> network;
  SelfStressSpace space;
  double volume = 0.0;  ///< Ω
};

/// contact_network(box, position, contacts, rule) and self_stress_spqr of its S.
template <int D>
ForceNetwork<D> force_network(const LeesEdwardsBox<D>& box, const VecArray<D>& position,
                              const std::vector<Contact<D>>& contacts,
                              RattlerRule rule = RattlerRule::kRemove);

/// Appendix C on a packing's network: the basis from its contacts' (true, soft) forces, the
/// stress measures of those forces, and — when the space has dimension ≥ 2 — the Appendix C
/// quantities of (f1, f2) (f2 = the first complement column: say so when dimension > 2).
struct PackingAppendixC {
  ForceBasis basis;
  AppendixC quantities;  ///< valid only when basis.complement has a column and f1 ≥ 0
  double pressure = 0.0, sigma_xy = 0.0;  ///< of the true forces, Eqs. (A001)–(A002)
};
template <int D>
PackingAppendixC appendix_c_of(const ForceNetwork<D>& fn);

}  // namespace jamscale::sim
