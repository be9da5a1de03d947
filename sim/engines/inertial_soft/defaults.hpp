#pragma once
/// \file defaults.hpp
/// The defaults and limits of inertial-soft's scene keys: the one place they live. The
/// descriptor (descriptor.cpp) declares them as the scenes' defaults and InertialSoftParams
/// starts from them, so a scene without the key and an engine built in code run alike.

namespace jamscale::sim::inertial_soft_defaults {

inline constexpr double kStiffness = 1e4;    ///< [model] stiffness k (κ = k/p ~ 1e4 at p ~ 1)
inline constexpr double kRestitution = 0.5;  ///< [model] restitution e (PHYSICS.md: 0.5 is common)
inline constexpr double kDensity = 1.0;      ///< [model] density ρ
inline constexpr double kDrag = 0.0;         ///< [model] drag ξ (0: dry granular)
inline constexpr double kFriction = 0.0;     ///< [model] friction μ_p (0: frictionless)
/// [model] tangential_stiffness_ratio k_t/k: 2/7 gives homogeneous spheres equal normal and
/// tangential (sticking) frequencies, ω_t² = (1 + m_ij Σ a²/I) k_t/m_ij = (7/2) k_t/m_ij
/// (Schäfer, Dippel & Wolf 1996); disks: (3) k_t/m_ij, so ω_t/ω_n = √(6/7) at 2/7.
inline constexpr double kTangentialStiffnessRatio = 2.0 / 7.0;
inline constexpr long kContactSteps = 50;    ///< [numerics] contact_steps, t_c/dt
inline constexpr double kSkin = 0.3;         ///< [numerics] skin, d_s
inline constexpr double kMaxOverlap = 0.3;   ///< [numerics] max_overlap, d_s
/// [numerics] pressure_relaxation_strain Δγ_p: the overdamped engines' value (the barostat is
/// theirs, barostat.hpp).
inline constexpr double kPressureRelaxationStrain = 0.05;
/// [numerics] max_steps: the run budget, refused before it starts above it. 1e9 steps are about
/// a day of one core at N = 1000 (1.3–2.1e7 particle-steps/s measured,
/// docs/engines/inertial-soft.md § Costs: 1e4–2e4 steps/s); a scene past it is most likely a slip
/// (an inertial number or a stiffness orders of magnitude off), and one that is meant raises the
/// key.
inline constexpr double kMaxSteps = 1e9;

/// Fewest steps per contact accepted: at 20 the error of e of a binary collision is 1 % at
/// e = 0.5 (measured, −1.0e-2), and the step is at most half the stable step of the scheme for
/// every accepted e (t_c/dt_stable ≤ 10.0, at e = kMinRestitution; inertial_soft_stable_step()).
/// Hertzian contacts can need more (t_c/dt_stable = 14.7 at e = 0.01): a step above half the
/// stable step is refused for either law (inertial_soft_step_problem()).
inline constexpr long kMinContactSteps = 20;
/// Smallest restitution accepted. e → 0 is critical damping (ζ → 1): t_c = √(π² + ln² e)/ω0
/// grows without bound (at e = 0 the contact never ends), while the explicit dashpot's stable
/// step shrinks towards 0.47/ω0, so t_c/dt_stable grows: 2.4 at e = 0.5, 6.7 at 0.05, 10.0 at
/// 0.01, 19.6 at 1e-4. Below 0.01 the fewest steps (20) would exceed half the stable step, and the
/// relative error of e at the default 50 steps is already 4 % at e = 0.01 (measured).
inline constexpr double kMinRestitution = 0.01;

}  // namespace jamscale::sim::inertial_soft_defaults
