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

}  // namespace jamscale::sim
