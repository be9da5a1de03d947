#pragma once
/// \file box.hpp
/// A periodic Lees–Edwards box under simple shear (INTERFACE.md § Conventions): flow along x,
/// gradient along y. The image of the box above (below) is shifted along x by +(−) the offset
/// δ = γ L_y (taken modulo L_x) and moves with ε̇ L_y. Lengths can change (pressure control).
///
/// Invariants: lengths > 0; positions handed to wrap() end up in [0, L) componentwise; the offset
/// is kept in [−L_x/2, L_x/2), so the tilt t = δ/L_y satisfies |t| ≤ L_x/(2 L_y).

#include <cassert>
#include <cmath>
#include <stdexcept>
#include <string>

#include "jamscale/sim/engine_error.hpp"
#include "jamscale/sim/vec.hpp"

namespace jamscale::sim {

namespace box_detail {
// std::round and std::floor without the libm call that baseline x86-64 (no SSE4.1 rounding
// instruction) makes of them: they sit in the innermost pair loops of every engine. Exact for
// |x| < 2^62, far beyond the few box lengths the arguments here span; round(x) differs from
// std::round only where x + 0.5 rounds up in floating point (x = 0.5 − 2⁻⁵⁴: a pair exactly
// half a box apart, whose image is either).
inline double round_nearest(double x) {
  return static_cast<double>(static_cast<long long>(x >= 0.0 ? x + 0.5 : x - 0.5));
}
// Round to nearest (ties to even) for |x| < 2^51, branch-free and without a conversion to an
// integer: adding 1.5·2^52 leaves no fraction bits, so the sum is rounded by the FPU's default
// round-to-nearest mode, and the subtraction is exact. It equals round_nearest(x) except at ties
// (x within an ulp of k + 1/2, where round_nearest rounds away from zero); the minimum image uses
// it, where a tie is a separation of exactly half a box length: along x or z its two images are
// equally near; along y (sheared) they differ in x by the offset and the choice is arbitrary, but
// such a pair is beyond every list range. The compiler may not fold (x + c) − c unless told that
// floating point is associative (-ffast-math, -Ofast), which would silently break every minimum
// image: such a build is refused below.
#if defined(__FAST_MATH__)
#error "box.hpp: the minimum image needs IEEE arithmetic (round_nearest_even); build without -ffast-math / -Ofast"
#endif
inline double round_nearest_even(double x) {
  constexpr double kMagic = 6755399441055744.0;  // 1.5 · 2^52
  return (x + kMagic) - kMagic;
}
inline double round_down(double x) {
  const double t = static_cast<double>(static_cast<long long>(x));
  return t > x ? t - 1.0 : t;
}
}  // namespace box_detail

template <int D>
class LeesEdwardsBox {
 public:
  LeesEdwardsBox() = default;
  /// `offset_origin`: the image offset at strain 0, for a run that starts from a snapshot taken
  /// in a sheared cell (offset = γ L_y + origin, modulo L_x).
  explicit LeesEdwardsBox(const Vec<D>& lengths, double strain = 0.0, double offset_origin = 0.0)
      : lengths_(lengths), inverse_lengths_(lengths.cwiseInverse()), offset_origin_(offset_origin) {
    if (!std::isfinite(offset_origin)) throw std::invalid_argument("LeesEdwardsBox: offset origin must be finite");
    for (int a = 0; a < D; ++a) {
      if (!(lengths[a] > 0.0) || !std::isfinite(lengths[a])) {
        throw std::invalid_argument("LeesEdwardsBox: lengths must be finite and > 0");
      }
    }
    set_strain(strain);
  }

  const Vec<D>& lengths() const { return lengths_; }
  double length(int axis) const { return lengths_[axis]; }
  double volume() const { return lengths_.prod(); }
  /// Accumulated shear strain γ (unbounded).
  double strain() const { return strain_; }
  /// Image offset along x of the box above, in [−L_x/2, L_x/2).
  double offset() const { return offset_; }
  /// Image offset at strain 0 (0 unless the run started from a sheared snapshot).
  double offset_origin() const { return offset_origin_; }
  /// Tilt t = offset / L_y.
  double tilt() const { return offset_ / lengths_[kGradient]; }

  void set_strain(double strain) {
    strain_ = strain;
    const double lx = lengths_[kFlow];
    double d = std::fmod(strain * lengths_[kGradient] + offset_origin_, lx);
    if (d >= 0.5 * lx) d -= lx;
    if (d < -0.5 * lx) d += lx;
    offset_ = d;
  }

  /// Rescales every length by `factor` (> 0), keeping the strain. Positions are the caller's. A
  /// factor that is not finite and positive, or lengths it would make 0 or infinite, is a
  /// barostat that has blown up (EngineError kUnstable; found by the checkpoint fuzz target of
  /// inertial-soft), not a box.
  void scale(double factor) {
    const Vec<D> scaled = lengths_ * factor;
    if (!(std::isfinite(factor) && factor > 0.0) || !(scaled.minCoeff() > 0.0) || !std::isfinite(scaled.maxCoeff())) {
      throw EngineError(EngineError::Kind::kUnstable, "the box scaled by a factor " + std::to_string(factor) +
                                                          " (the barostat has blown up)");
    }
    lengths_ = scaled;
    inverse_lengths_ = lengths_.cwiseInverse();
    offset_origin_ *= factor;
    set_strain(strain_);
  }

  /// Minimum-image separation r_j − r_i given dr = r_j − r_i (unwrapped difference of positions in
  /// the box): first across the sheared y boundary, then x and z. The image number n_a =
  /// round(dr_a/L_a) is taken as round_nearest_even(dr_a · (1/L_a)) (stored inverse lengths, no
  /// division, no branch: it sits in every pair loop); the result dr_a − n_a L_a is then the same
  /// number as with round(dr_a/L_a) except where dr_a/L_a is within an ulp or two of k + 1/2,
  /// i.e. a pair half a box apart along an axis, farther than any list range (neighbor_list.hpp
  /// refuses a box below twice the range): either image is taken (round_nearest_even's comment).
  Vec<D> minimum_image(Vec<D> dr) const {
    const double ly = lengths_[kGradient];
    const double ny = box_detail::round_nearest_even(dr[kGradient] * inverse_lengths_[kGradient]);
    dr[kGradient] -= ny * ly;
    dr[kFlow] -= ny * offset_;
    for (int a = 0; a < D; ++a) {
      if (a == kGradient) continue;
      dr[a] -= box_detail::round_nearest_even(dr[a] * inverse_lengths_[a]) * lengths_[a];
    }
    return dr;
  }

  /// Puts r back into [0, L): crossing the y boundary shifts x by ∓offset (and returns the number
  /// of crossings, +1 for leaving through the top) so the caller can shift velocities by ∓ε̇ L_y.
  int wrap(Vec<D>& r) const {
    // Already inside (most calls, every step): the general path would subtract 0 · L and
    // 0 · offset, leaving r as it is (up to the sign of a zero coordinate). This test is inlined
    // into the engines' drift loops, the rest is not (the call was 7 % of a 3D step).
    bool inside = true;
    // Bitwise on purpose (no branch per coordinate); clang would ask for && (its asan-fast and
    // fuzz builds printed that in every object instantiating wrap).
#if defined(__clang__)
#pragma clang diagnostic push
#pragma clang diagnostic ignored "-Wbitwise-instead-of-logical"
#endif
    for (int a = 0; a < D; ++a) inside = inside & (r[a] >= 0.0) & (r[a] < lengths_[a]);
#if defined(__clang__)
#pragma clang diagnostic pop
#endif
    if (inside) return 0;
    return wrap_outside(r);
  }

 private:
  /// wrap() of a position outside [0, L) (or not a number).
  [[gnu::noinline]] int wrap_outside(Vec<D>& r) const {
    // A particle 2^31 box lengths away has not crossed the boundary but blown up (the crossings
    // returned are an int, round_down's cast is undefined from 2^63, and from 2^52 box lengths a
    // double holds no position inside the box); so has a NaN. Refused as such (found by the
    // checkpoint fuzz targets, advancing a state of huge velocities).
    for (int a = 0; a < D; ++a) {
      if (!(std::abs(r[a]) * inverse_lengths_[a] < 0x1p31)) {
        throw EngineError(EngineError::Kind::kUnstable,
                          "a particle at " + std::to_string(r[a]) + " along axis " + std::to_string(a) +
                              ", beyond 2^31 box lengths (the state has blown up)");
      }
    }
    const double ly = lengths_[kGradient];
    double ny = box_detail::round_down(r[kGradient] / ly);
    r[kGradient] -= ny * ly;
    // Round-off at the upper edge (y just below 0, so that y + L_y rounds to L_y): the particle
    // is at y = 0 of the image one up, i.e. it crossed once fewer. Counted before x is shifted:
    // shifting x by the offset of a crossing that did not happen (and the caller's velocity
    // jump) moved a particle by up to L_x/2 in one step (review r10).
    if (r[kGradient] >= ly) {
      r[kGradient] -= ly;
      ny += 1.0;
    }
    r[kFlow] -= ny * offset_;
    for (int a = 0; a < D; ++a) {
      if (a == kGradient) continue;
      r[a] -= box_detail::round_down(r[a] / lengths_[a]) * lengths_[a];
      if (r[a] >= lengths_[a]) r[a] -= lengths_[a];  // round-off at the upper edge
    }
#ifndef NDEBUG
    // In [0, L) up to the round-off of r − floor(r/L) L (which can leave −ε for r just below a
    // multiple of L); a NaN fails it.
    for (int a = 0; a < D; ++a) assert(r[a] >= -1e-12 * lengths_[a] && r[a] < lengths_[a]);
#endif
    return static_cast<int>(ny);
  }

 public:
  /// Affine velocity V_aff(r) = ε̇ y x̂ (y measured from the bottom of the box).
  Vec<D> affine_velocity(const Vec<D>& r, double shear_rate) const {
    Vec<D> v = Vec<D>::Zero();
    v[kFlow] = shear_rate * r[kGradient];
    return v;
  }

 private:
  Vec<D> lengths_ = Vec<D>::Ones();
  Vec<D> inverse_lengths_ = Vec<D>::Ones();  ///< 1/L_a (minimum_image())
  double strain_ = 0.0;
  double offset_origin_ = 0.0;
  double offset_ = 0.0;
};

}  // namespace jamscale::sim
