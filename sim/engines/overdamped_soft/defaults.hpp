#pragma once
/// \file defaults.hpp
/// The defaults of overdamped-soft's scene keys: the one place they live. The descriptor
/// (descriptor.cpp) declares them as the scenes' defaults and OverdampedSoftParams starts from
/// them, so a scene without the key and an engine built in code run alike. Their reasons are
/// the doc strings in descriptor.cpp.

namespace jamscale::sim::overdamped_soft_defaults {

inline constexpr double kDrag = 1.0;                        ///< [model] drag ξ
inline constexpr double kStiffness = 1.0;                   ///< [model] stiffness k
inline constexpr double kTolerance = 1e-6;                  ///< [numerics] tolerance, d_s
inline constexpr double kSkin = 0.3;                        ///< [numerics] skin, d_s
inline constexpr double kMaxOverlap = 0.3;                  ///< [numerics] max_overlap, d_s
inline constexpr double kPressureRelaxationStrain = 0.05;   ///< [numerics] pressure_relaxation_strain

}  // namespace jamscale::sim::overdamped_soft_defaults
