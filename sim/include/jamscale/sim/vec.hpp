#pragma once
/// \file vec.hpp
/// Geometry is dimension-generic at compile time: Vec<D> is an Eigen fixed-size vector, D = 2 or 3.
/// One contiguous array per property (std::vector<Vec<D>>), no particle objects.

#include <Eigen/Core>
#include <vector>

namespace jamscale::sim {

template <int D>
using Vec = Eigen::Matrix<double, D, 1>;

template <int D>
using Mat = Eigen::Matrix<double, D, D>;

template <int D>
using VecArray = std::vector<Vec<D>, Eigen::aligned_allocator<Vec<D>>>;

/// Flow direction x (index 0), gradient direction y (index 1), vorticity z (index 2, 3D).
inline constexpr int kFlow = 0;
inline constexpr int kGradient = 1;

/// v with its component A replaced by x, built from the components: `v[A] = x` (or `+=`) on a
/// vector held in registers goes through the stack, a partial store that the next wide load of
/// the vector waits on (a failed store forwarding, measured in the engines' hot loops).
template <int A, int D>
Vec<D> with_component(const Vec<D>& v, double x) {
  static_assert(0 <= A && A < D);
  if constexpr (D == 2) {
    return Vec<2>(A == 0 ? x : v[0], A == 1 ? x : v[1]);
  } else {
    return Vec<3>(A == 0 ? x : v[0], A == 1 ? x : v[1], A == 2 ? x : v[2]);
  }
}

/// v with its flow component replaced by `flow` (with_component()'s reason).
template <int D>
Vec<D> with_flow(const Vec<D>& v, double flow) {
  return with_component<kFlow, D>(v, flow);
}

/// v − s x̂ (with_component()'s reason).
template <int D>
Vec<D> minus_flow(const Vec<D>& v, double s) {
  return with_flow<D>(v, v[kFlow] - s);
}

}  // namespace jamscale::sim
