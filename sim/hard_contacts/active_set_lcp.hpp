#pragma once
/// \file active_set_lcp.hpp
/// The contact forces of hard particles: the linear complementarity problem on the touching pairs
///
///     f_c ≥ 0,   ḣ_c ≥ 0,   f_c ḣ_c = 0,     ḣ = S U + g (+ a ė),   U = W Sᵀ f,
///
/// with g_c the closing rate the imposed flow gives the pair (the affine rate ε̇ n_x r_y for the
/// overdamped engine), W the particles' mobility (contact_geometry.hpp; its relative weights are
/// those the FactorCache's solver factors with, ContactSolver::set_weights) and, under pressure
/// control, the box dilation rate ė as one more degree of freedom with drag ξ_Ω and column
/// a_c = |r_c|/d: ξ_Ω ė = a·f − Ω p_t (barostat.hpp).
///
/// Solved by an active set: on the active contacts ḣ = 0 gives
///
///     (S W Sᵀ + a aᵀ/ξ_Ω) f = −g + a Ω p_t/ξ_Ω;
///
/// a negative force leaves the set, a touching pair that would close joins it, until both
/// conditions hold. The first pivot rule is greedy (drop the most negative force, else join the
/// fastest closing pair); after nt iterations it is Murty's least-index rule (flip the violated
/// pair of lowest index), which terminates for a positive definite operator where greedy rules
/// can cycle; after 2 nt + 50 the operator itself is regularized (A + βI, counted) for sets that
/// carry states of self-stress, where the problem has no unique solution.
///
/// Each set is solved with the factor the FactorCache holds (the rank-one dilation term by
/// Sherman–Morrison): a fresh factor's P b where the pivots are clear, polished by conjugate
/// gradients on the exact operator once the set looks settled; a stale one (normals a step old)
/// or the restoration's as CG's preconditioner; a regularized one for a singular set. Where stale
/// factors serve between events, CG on a solve's later sets starts from the previous set's forces
/// (one contact in or out: most forces barely move) rather than from P b.
///
/// Limits (EngineError): kJammed when the closing rates stay incompatible with a singular network;
/// kUnstable when the set does not settle or the forces are not finite.

#include <Eigen/Core>
#include <string>
#include <vector>

#include "hard_contacts/contact_geometry.hpp"
#include "hard_contacts/factor_cache.hpp"
#include "hard_contacts/hard_contact_counters.hpp"

namespace jamscale::sim {

/// The box dilation as a degree of freedom of the force solve (pressure control).
struct DilationDof {
  bool on = false;
  double drag = 0.0;   ///< ξ_Ω (Barostat::dilation_drag)
  double drive = 0.0;  ///< Ω p_t
};

template <int D>
struct LcpInput {
  const std::vector<Pair>& touching;          ///< sorted
  const std::vector<Vec<D>>& normal;          ///< n_c of `touching`
  const std::vector<double>& imposed_rate;    ///< g_c of `touching`
  const std::vector<double>& dilation_column; ///< a_c = |r_c|/d of `touching`
  const std::vector<Pair>& warm_start;        ///< the set to start from (sorted; any pairs)
  std::size_t particles;
};

struct LcpSettings {
  double drag = 1.0;        ///< ξ of W = diag(ω_i/ξ); the ω_i are the solver's (set_weights)
  DilationDof dilation;
  double force_floor = 0.0;  ///< the force scale of a solution without forces (ξ ε̇ d_s)
  double rate_floor = 0.0;   ///< the rate scale of a state at rest (ε̇ d_s)
  double strain = 0.0;       ///< for messages
  std::string engine = "hard contacts";  ///< for messages
};

template <int D>
struct LcpSolution {
  std::vector<std::size_t> active;  ///< indices into `touching`, ascending
  std::vector<double> force;        ///< f_c ≥ 0 on `active`
  VecArray<D> response;             ///< U = W Sᵀ f
  double volume_rate = 0.0;         ///< ė
  double min_rate = 0.0;            ///< min ḣ over the touching pairs (≥ −tolerance)
};

template <int D>
class ActiveSetLcp {
 public:
  ActiveSetLcp(FactorCache<D>& cache, HardContactCounters& counters) : cache_(cache), counters_(counters) {}
  /// Solves from in.warm_start; the cache's factor is left as the last set's.
  void solve(const LcpInput<D>& in, const LcpSettings& settings, LcpSolution<D>& out);

 private:
  /// How a set's linear system is solved (the order they are tried in).
  enum class Attempt {
    kStaleFactor,                ///< CG preconditioned by a stale or restored factor moved to the set
    kFreshFactor,                ///< this solve's factor (made, or moved by row updates), or a regularized one
    kRegularizedAfterCgFailure,  ///< an exact factor whose polish failed: solved as a singular set
  };
  /// The choice of the next set.
  struct Pivot {
    std::size_t drop, join;  ///< the violated pair to drop or join (nt: none)
    bool retry = false;      ///< solve the same set again (kRegularizedAfterCgFailure)
  };
  void warm_start();
  void gather_set();
  void solve_set(int iteration, bool regularize_lcp);
  void factor_fresh(int iteration, bool regularize_lcp);
  void precondition_rhs();
  bool start_from_previous_set();
  Pivot check_and_polish(bool least_index, bool regularize_lcp);
  void record(LcpSolution<D>& out);
  void apply(const Eigen::VectorXd& x, Eigen::VectorXd& out);
  void precondition(const Eigen::VectorXd& r, Eigen::VectorXd& out);
  [[noreturn]] void throw_jammed(std::size_t contacts) const;

  FactorCache<D>& cache_;
  HardContactCounters& counters_;
  const LcpInput<D>* in_ = nullptr;
  const LcpSettings* set_ = nullptr;
  // The state of one solve.
  std::size_t nt_ = 0;
  bool restored_ = false;          ///< the solve began with the restoration's factor
  bool exact_cg_failed_ = false;   ///< the last set's exact factor did not polish
  bool regularize_lcp_ = false;    ///< the operator is A + βI (after cycling)
  bool polished_ = true;           ///< f has been polished by CG on the exact operator
  bool inconsistent_ = false;      ///< CG on a regularized factor did not converge
  double beta_ = 0.0, denom_ = 1.0, edot_ = 0.0, fmax_ = 0.0, min_rate_ = 0.0;
  std::vector<char> on_;
  std::vector<std::size_t> idx_;
  std::vector<std::size_t> idx_prev_;  ///< the previous set of this solve (ascending; empty: none)
  Eigen::VectorXd f_prev_;             ///< its forces
  std::vector<SolverContact<D>> contacts_;
  std::vector<Pair> pairs_;
  Eigen::VectorXd b_, u_, z_, f_;
  VecArray<D> work_;  ///< apply()'s
  VecArray<D> U_;     ///< the response to f_
};

}  // namespace jamscale::sim
