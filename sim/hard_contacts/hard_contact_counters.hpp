#pragma once
/// \file hard_contact_counters.hpp
/// What the force solve (active_set_lcp.hpp) and the gap restoration (gap_restoration.hpp)
/// count, in one place; an engine keeps one of these and reports it (its names there).

#include <cstdint>

namespace jamscale::sim {

struct HardContactCounters {
  // The force solve.
  std::uint64_t active_set_iterations = 0;  ///< sets tried (one contact in or out each)
  std::uint64_t active_set_solves = 0;      ///< linear solves of a set (one per iteration)
  std::uint64_t refinements = 0;            ///< conjugate-gradient iterations (forces and restoration)
  std::uint64_t regularized_solves = 0;     ///< sets with a state of self-stress, solved on A + βI's factor
  std::uint64_t regularized_active_sets = 0;  ///< solves whose set cycled onto the regularized operator
  std::uint64_t stale_factor_solves = 0;    ///< sets preconditioned by a factor of earlier normals
  std::uint64_t stale_factor_failures = 0;  ///< ... whose CG needed a fresh factor after all
  std::uint64_t exact_factor_cg_failures = 0;  ///< exact factors whose polish failed: solved regularized
  // The gap restoration.
  std::uint64_t projections = 0;                 ///< Newton passes
  std::uint64_t inexact_restorations = 0;        ///< restorations left within the budget, not closed
  std::uint64_t restoration_factorizations = 0;  ///< factorizations the restoration made
  double largest_gap_restored = 0.0;             ///< the largest gap error a restoration started from
};

}  // namespace jamscale::sim
