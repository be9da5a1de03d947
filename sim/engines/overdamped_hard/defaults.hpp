#pragma once
/// \file defaults.hpp
/// The defaults of overdamped-hard's scene keys: the one place they live. The descriptor
/// (descriptor.cpp) declares them as the scenes' defaults and OverdampedHardParams starts from
/// them, so a scene without the key and an engine built in code run alike. Their reasons are
/// the doc strings in descriptor.cpp.

namespace jamscale::sim::overdamped_hard_defaults {

inline constexpr double kDrag = 1.0;                        ///< [model] drag ξ
inline constexpr double kStepDisplacement = 3e-3;           ///< [numerics] step_displacement, d_s
inline constexpr double kContactGap = 1e-6;                 ///< [numerics] contact_gap, d_s
inline constexpr double kSkin = 0.3;                        ///< [numerics] skin, d_s
inline constexpr double kMaxOverlap = 1e-8;                 ///< [numerics] max_overlap, d_s
inline constexpr double kPressureRelaxationStrain = 0.05;   ///< [numerics] pressure_relaxation_strain
inline constexpr const char* kSolver = "cholmod";           ///< [numerics] solver
inline constexpr const char* kFactor = "auto";              ///< [numerics] factor

}  // namespace jamscale::sim::overdamped_hard_defaults
