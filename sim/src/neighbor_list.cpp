#include "jamscale/sim/neighbor_list.hpp"

#include <algorithm>
#include <array>
#include <cassert>
#include <cmath>
#include <limits>
#include <stdexcept>
#include <string>

namespace jamscale::sim {

namespace {
// Both rebuild tests keep a relative 1e-12 of the skin: the bound can be met exactly (a pair
// moving head-on at the largest displacement), and it is computed with round-off.
constexpr double kCompareMargin = 1e-12;
}  // namespace

template <int D>
std::vector<Pair> brute_force_pairs(const VecArray<D>& position, const LeesEdwardsBox<D>& box,
                                    double range) {
  std::vector<Pair> out;
  const double r2 = range * range;
  for (std::uint32_t i = 0; i < position.size(); ++i) {
    for (std::uint32_t j = i + 1; j < position.size(); ++j) {
      if (box.minimum_image(position[j] - position[i]).squaredNorm() < r2) out.push_back({i, j});
    }
  }
  return out;
}

template <int D>
NeighborList<D>::NeighborList(double cutoff, double skin) : cutoff_(cutoff), skin_(skin) {
  if (!(cutoff > 0.0) || !(skin > 0.0)) {
    throw std::invalid_argument("NeighborList: cutoff and skin must be > 0");
  }
}

template <int D>
void NeighborList<D>::set_pair_ranges(const std::vector<double>& diameter) {
  const double largest = diameter.empty() ? 0.0 : *std::max_element(diameter.begin(), diameter.end());
  if (!(largest <= cutoff_)) {
    throw std::invalid_argument("NeighborList: a diameter " + std::to_string(largest) +
                                " above the cutoff " + std::to_string(cutoff_));
  }
  half_diameter_.resize(diameter.size());
  for (std::size_t i = 0; i < diameter.size(); ++i) half_diameter_[i] = 0.5 * diameter[i];
}

template <int D>
bool NeighborList<D>::update(const VecArray<D>& position, const LeesEdwardsBox<D>& box) {
  travel_ = std::numeric_limits<double>::infinity();  // positions moved by an unknown amount
  return check_displacements(position, box);
}

template <int D>
bool NeighborList<D>::update(const VecArray<D>& position, const LeesEdwardsBox<D>& box,
                             double travel, BoundaryCrossings crossings) {
  // Round-off: each step rounds every coordinate of a position to within ε L_max (a
  // displacement's norm to within √3 ε L_max), which the bound gains per call (4 ε L_max); the
  // comparison itself keeps a relative 1e-12 of the skin.
  constexpr double kRoundOffPerCall = 4.0 * std::numeric_limits<double>::epsilon();
  travel_ += travel + kRoundOffPerCall * box.lengths().maxCoeff();
  crossed_ = crossed_ || crossings == BoundaryCrossings::kSome;
  strain_path_ += std::abs(box.strain() - last_strain_);
  last_strain_ = box.strain();
  if (builds_ != 0 && reference_.size() == position.size()) {
    if (separation_change_bound(box) < skin_ * (1.0 - kCompareMargin)) return false;
  }
  return check_displacements(position, box);
}

template <int D>
double NeighborList<D>::separation_change_bound(const LeesEdwardsBox<D>& box) const {
  const double s = std::abs(box.strain() - reference_strain_) * box.length(kGradient);
  const double dl = (box.lengths() - reference_lengths_).cwiseAbs().sum();
  // u ≤ travel_, plus, for a particle that crossed the y boundary, how far its image next to
  // where it was at the build has moved with the sheared images since the crossing: at most the
  // strain's path since the build times L_y (s itself while the strain only grows, as in every
  // engine that passes a travel; a strain that went back and forth would leave s short of it).
  const double u = travel_ + (crossed_ ? strain_path_ * box.length(kGradient) : 0.0);
  return 2.0 * u + s + dl;
}

template <int D>
bool NeighborList<D>::check_displacements(const VecArray<D>& position,
                                          const LeesEdwardsBox<D>& box) {
  if (builds_ == 0 || reference_.size() != position.size()) {
    build(position, box);
    return true;
  }
  double u2 = 0.0;
  for (std::size_t i = 0; i < position.size(); ++i) {
    u2 = std::max(u2, box.minimum_image(position[i] - reference_[i]).squaredNorm());
  }
  const double s = std::abs(box.strain() - reference_strain_) * box.length(kGradient);
  const double dl = (box.lengths() - reference_lengths_).cwiseAbs().sum();
  if (2.0 * std::sqrt(u2) + s + dl >= skin_ * (1.0 - kCompareMargin)) {
    build(position, box);
    return true;
  }
  // The measured u bounds the displacements from here on with the travel to come; a particle
  // that crossed keeps gaining an image shift as the strain moves on, which crossed_ and the
  // strain's path cover (separation_change_bound).
  travel_ = std::sqrt(u2);
  return false;
}

template <int D>
void NeighborList<D>::build(const VecArray<D>& position, const LeesEdwardsBox<D>& box) {
  const double r = range();
  const double t = box.tilt();
  const double shear_factor = std::sqrt(1.0 + t * t);
  for (int a = 0; a < D; ++a) {
    const double usable = box.length(a) / (a == kFlow ? shear_factor : 1.0);
    if (usable < 2.0 * r) {
      throw std::invalid_argument("box length " + std::to_string(box.length(a)) + " along axis " +
                                  std::to_string(a) + " is below twice the neighbour range " +
                                  std::to_string(r) + " (at tilt " + std::to_string(t) + ")");
    }
  }
  std::array<int, D> n{};
  bool cells = true;
  // Cells at least r wide; fewer, wider cells are as exact, so the grid is capped at 2^24 cells
  // (64 MiB of counts), far beyond any scene's: a box of 10^9 ranges (a corrupt checkpoint, found
  // by the checkpoint-inertial-soft fuzz target) asked for 7 GB, and its count overflowed an int.
  constexpr double kMaxCells = 0x1p24;
  std::array<double, D> wide{};
  for (int a = 0; a < D; ++a) {
    wide[a] = std::min(std::floor(box.length(a) / (r * (a == kFlow ? shear_factor : 1.0))), kMaxCells);
  }
  for (;;) {
    double total = 1.0;
    for (int a = 0; a < D; ++a) total *= wide[a];
    if (total <= kMaxCells) break;
    double& widest = *std::max_element(wide.begin(), wide.end());
    widest = std::floor(widest / 2.0);
  }
  for (int a = 0; a < D; ++a) {
    n[a] = static_cast<int>(wide[a]);
    cells = cells && n[a] >= 3;
  }
  uses_cells_ = cells;
  pairs_.clear();
  const bool per_pair = !half_diameter_.empty();
  if (per_pair && half_diameter_.size() != position.size()) {
    throw std::invalid_argument("NeighborList: pair ranges for " +
                                std::to_string(half_diameter_.size()) + " particles, positions of " +
                                std::to_string(position.size()));
  }
  if (!cells) {
    pairs_ = brute_force_pairs<D>(position, box, r);
    if (per_pair) {
      std::erase_if(pairs_, [&](const Pair& p) {
        const double rp = (half_diameter_[p.i] + skin_) + half_diameter_[p.j];  // as the cells
        return !(box.minimum_image(position[p.j] - position[p.i]).squaredNorm() < rp * rp);
      });
    }
  } else {
    const std::size_t np = position.size();
    int ncell = 1;
    for (int a = 0; a < D; ++a) ncell *= n[a];
    auto cell_coords = [&](const Vec<D>& p) {
      std::array<int, D> c{};
      for (int a = 0; a < D; ++a) {
        double s = a == kFlow ? (p[kFlow] - t * p[kGradient]) / box.length(kFlow)
                              : p[a] / box.length(a);
        s -= std::floor(s);
        c[a] = std::min(static_cast<int>(s * n[a]), n[a] - 1);
      }
      return c;
    };
    auto cell_index = [&](const std::array<int, D>& c) {
      int idx = 0;
      for (int a = D - 1; a >= 0; --a) idx = idx * n[a] + ((c[a] % n[a]) + n[a]) % n[a];
      return idx;
    };
    // Counting sort of particles by cell.
    std::vector<int> cell_of(np);
    cell_start_.assign(ncell + 1, 0);
    for (std::size_t i = 0; i < np; ++i) {
      cell_of[i] = cell_index(cell_coords(position[i]));
      ++cell_start_[cell_of[i] + 1];
    }
    for (int c = 0; c < ncell; ++c) cell_start_[c + 1] += cell_start_[c];
    cell_particles_.resize(np);
    std::vector<std::uint32_t> fill(cell_start_.begin(), cell_start_.end() - 1);
    for (std::uint32_t i = 0; i < np; ++i) cell_particles_[fill[cell_of[i]]++] = i;

    const double r2 = r * r;
    constexpr int kNeighbours = D == 2 ? 9 : 27;
    for (std::uint32_t i = 0; i < np; ++i) {
      const std::size_t first = pairs_.size();
      const auto ci = cell_coords(position[i]);
      const double ri = per_pair ? half_diameter_[i] + skin_ : 0.0;
      // The neighbouring cells' coordinates along each axis, ci − 1, ci, ci + 1 wrapped into
      // [0, n): cell_index()'s modulo by comparisons (two integer divisions per axis and cell were
      // most of a build's time).
      std::array<std::array<int, 3>, D> wrapped{};
      for (int a = 0; a < D; ++a) {
        for (int o = 0; o < 3; ++o) {
          int v = ci[a] + o - 1;
          if (v < 0) v += n[a];
          if (v >= n[a]) v -= n[a];
          wrapped[a][o] = v;
        }
      }
      for (int k = 0; k < kNeighbours; ++k) {
        std::array<int, D> offset{};
        int code = k;
        for (int a = 0; a < D; ++a) {
          offset[a] = code % 3;
          code /= 3;
        }
        int c = 0;
        for (int a = D - 1; a >= 0; --a) c = c * n[a] + wrapped[a][offset[a]];
        assert((c == [&] {
          std::array<int, D> cj = ci;
          for (int a = 0; a < D; ++a) cj[a] += offset[a] - 1;
          return cell_index(cj);
        }()));
        for (std::uint32_t q = cell_start_[c]; q < cell_start_[c + 1]; ++q) {
          const std::uint32_t j = cell_particles_[q];
          if (j <= i) continue;
          double range2 = r2;
          if (per_pair) range2 = (ri + half_diameter_[j]) * (ri + half_diameter_[j]);
          if (box.minimum_image(position[j] - position[i]).squaredNorm() < range2) {
            pairs_.push_back({i, j});
          }
        }
      }
      // The pairs of i are contiguous (i ascending): sorting each run by j sorts the list.
      std::sort(pairs_.begin() + std::ptrdiff_t(first), pairs_.end());
    }
  }
  // The engines merge on this order (sorted, i < j, no pair twice).
  assert(std::adjacent_find(pairs_.begin(), pairs_.end(),
                            [](const Pair& a, const Pair& b) { return !(a < b); }) == pairs_.end());
  reference_ = position;
  reference_strain_ = box.strain();
  reference_lengths_ = box.lengths();
  travel_ = 0.0;
  crossed_ = false;
  strain_path_ = 0.0;
  last_strain_ = box.strain();
  ++builds_;
}

template class NeighborList<2>;
template class NeighborList<3>;
template std::vector<Pair> brute_force_pairs<2>(const VecArray<2>&, const LeesEdwardsBox<2>&,
                                                double);
template std::vector<Pair> brute_force_pairs<3>(const VecArray<3>&, const LeesEdwardsBox<3>&,
                                                double);

}  // namespace jamscale::sim
