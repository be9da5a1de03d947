#pragma once
/// \file neighbor_list.hpp
/// A cell list feeding a Verlet list with a skin, correct across the sheared Lees–Edwards boundary
/// at any strain, and its brute-force O(N²) oracle.
///
/// Cells live in sheared fractional coordinates s_x = (x − t y)/L_x, s_y = y/L_y (t the tilt), in
/// which the Lees–Edwards box is plainly periodic. For a true separation |dr| < r,
/// |Δs_x L_x| = |dx − t dy| ≤ √(1+t²) |dr|, so cells of width ≥ r √(1+t²) along s_x and ≥ r along
/// the other axes put every pair within r in neighbouring cells. With fewer than 3 cells along an
/// axis the list is built from all pairs (reported by uses_cells()).
///
/// Rebuild rule: the list holds all pairs closer than cutoff + skin at the last build. A pair's
/// separation has since changed by at most 2 u + s + Σ|ΔL_a|, where u is the largest particle
/// displacement (minimum image of r − r_ref), s = |Δγ| L_y the shift of the sheared images and ΔL
/// the change of the box lengths; the list is rebuilt before that bound exceeds the skin. Why:
/// with y_i = r_i + n_i (offset, L_y) (n_i the particle's net crossings of the y boundary since the
/// build, the image vector at the current strain), the minimum image of r_j − r_i is that of
/// y_j − y_i, and u measures |y_i − y_i(build)| exactly (a wrap moves r_i by an image vector of the
/// current strain, which the minimum image removes); y_j − y_i changes by at most 2 u and the image
/// vector between the pair's images by at most s (+ ΔL). A crossing adds no error to u: the s in
/// the bound is the pair's image shift, as LAMMPS adds the corner displacement of a deforming box.
///
/// Per-pair ranges (set_pair_ranges()): a pair is listed when closer than d_ij + skin, d_ij =
/// (d_i + d_j)/2 its own contact distance, instead of cutoff + skin for every pair. The rule above
/// stays valid: a pair not listed was farther than d_ij + skin, so it cannot have come closer than
/// d_ij (overlap) before its separation changed by more than the skin. The overlapping pairs, and
/// their order, are those of the uniform range (fewer non-overlapping pairs are listed).
///
/// Pairs are stored sorted, (i, j) with i < j in lexicographic order, so that sums over pairs do
/// not depend on when the list was built (bit-identical restarts).

#include <cstdint>
#include <vector>

#include "jamscale/sim/box.hpp"
#include "jamscale/sim/vec.hpp"

namespace jamscale::sim {

struct Pair {
  std::uint32_t i, j;  ///< i < j
  friend bool operator==(const Pair&, const Pair&) = default;
  friend auto operator<=>(const Pair&, const Pair&) = default;
};

/// Every pair with minimum-image distance < range (the oracle), sorted.
template <int D>
std::vector<Pair> brute_force_pairs(const VecArray<D>& position, const LeesEdwardsBox<D>& box,
                                    double range);

/// Whether a particle crossed the sheared y boundary (NeighborList::update with a travel bound).
enum class BoundaryCrossings { kNone, kSome };

template <int D>
class NeighborList {
 public:
  /// cutoff: the largest interaction distance (largest contact distance); skin > 0.
  NeighborList(double cutoff, double skin);
  /// From the next build on, lists a pair within (d_i + d_j)/2 + skin (see the file comment).
  /// Throws std::invalid_argument if a contact distance exceeds the cutoff.
  void set_pair_ranges(const std::vector<double>& diameter);

  /// Rebuilds the list if the rebuild rule requires it; returns true if it did.
  bool update(const VecArray<D>& position, const LeesEdwardsBox<D>& box);
  /// The same rule, given `travel`: a bound on how far any particle has moved since the previous
  /// update (+inf if unknown), and whether a particle crossed the sheared y boundary in that time.
  /// While the bound T on u that these give (the sum of the travels since the last build or the
  /// last displacement check, + the strain's path since the build times L_y after a crossing:
  /// s while the strain only grows) satisfies the rule (with a margin for round-off), the check
  /// over the particles is skipped: it would not rebuild. The list, and when it is rebuilt, are
  /// those of update().
  bool update(const VecArray<D>& position, const LeesEdwardsBox<D>& box, double travel,
              BoundaryCrossings crossings);
  /// After update(…, travel, crossings): a bound on how much the separation of every pair has
  /// changed since the last build, the rule's 2 u + s + Σ|ΔL| with u bounded by T (+inf if
  /// unknown). A listed pair whose gap |r_ij| − d_ij at the build exceeds it cannot overlap.
  double separation_change_bound(const LeesEdwardsBox<D>& box) const;
  /// Rebuilds unconditionally. Throws std::invalid_argument if the box is smaller than twice the
  /// list range (minimum image would be ambiguous).
  void build(const VecArray<D>& position, const LeesEdwardsBox<D>& box);

  const std::vector<Pair>& pairs() const { return pairs_; }
  double cutoff() const { return cutoff_; }
  double skin() const { return skin_; }
  double range() const { return cutoff_ + skin_; }
  std::uint64_t builds() const { return builds_; }
  bool uses_cells() const { return uses_cells_; }

 private:
  double cutoff_, skin_;
  std::vector<Pair> pairs_;
  VecArray<D> reference_;
  double reference_strain_ = 0.0;
  Vec<D> reference_lengths_ = Vec<D>::Zero();
  std::uint64_t builds_ = 0;
  /// Σ travel since the last build or displacement check (update(…, travel, …); +inf if unknown).
  double travel_ = 0.0;
  bool crossed_ = false;      ///< a particle crossed the sheared boundary since the last build
  double strain_path_ = 0.0;  ///< Σ |Δγ| over update(…, travel, …) calls since the last build
  double last_strain_ = 0.0;  ///< the strain at the last build or update(…, travel, …)
  bool uses_cells_ = false;
  std::vector<double> half_diameter_;  ///< d_i/2 (set_pair_ranges(); empty: uniform range)
  // Cell storage (reused between builds).
  std::vector<std::uint32_t> cell_start_, cell_particles_;

  /// The rebuild rule's check over the particles (update()).
  bool check_displacements(const VecArray<D>& position, const LeesEdwardsBox<D>& box);
};

}  // namespace jamscale::sim
