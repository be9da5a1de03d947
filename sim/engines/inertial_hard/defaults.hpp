#pragma once
/// \file defaults.hpp
/// The defaults and limits of inertial-hard's scene keys: the one place they live. The
/// descriptor (descriptor.cpp) declares them as the scenes' defaults and InertialHardParams
/// starts from them, so a scene without the key and an engine built in code run alike.

namespace jamscale::sim::inertial_hard_defaults {

inline constexpr double kRestitution = 0.5;  ///< [model] restitution e (PHYSICS.md: 0.5 is common)
inline constexpr double kDensity = 1.0;      ///< [model] density ρ
inline constexpr double kTcDuration = 0.0;   ///< [model] tc_duration t_c (0: the TC model is off)
/// [model] restitution_speed v0 (0: e is the same at every impact speed).
inline constexpr double kRestitutionSpeed = 0.0;
/// [numerics] skin: the neighbour shell, d_s. Pairs closer than d_max + skin are listed; a
/// particle's shell event fires when it has moved 0.4 skin from its reference (relative to the
/// affine flow), and the strain event when the affine deformation alone could close the rest
/// (inertial_hard.hpp). 0.5: measured fastest of 0.3, 0.5, 0.7 (docs/engines/inertial-hard.md).
inline constexpr double kSkin = 0.5;
/// [numerics] contact_window: pairs that collided within this strain before a sample are its
/// "contacts" (z, rattlers, lever) in a sheared run. 0.01: the affine flow moves neighbours by
/// 1e-2 d in it (the network seen is the instantaneous one), while a pair of a dense flow's
/// network (≳ 100 collisions per particle per strain) collides in it again and again. A time in
/// mean collision times is no scale in dense inelastic flows: their collisions concentrate in
/// clusters that collide at a very high rate (unsheared runs use 4 mean collision times).
inline constexpr double kContactWindow = 0.01;
/// [numerics] collapse_window: the collisions per particle, 2 N_coll/N, of the window of the
/// inelastic-collapse check (10: 5 N collisions, long enough that the window's duration
/// fluctuates by ~1/√(5N) ≪ 1 in a steady or cooling flow).
inline constexpr double kCollapseWindow = 10.0;
/// [numerics] collapse_fraction: a window that passes in less than this fraction of the
/// previous window's time is a collapse. 1e-6: a homogeneous cooling at e = 0 slows its
/// collisions (T falls at most e^{−5} per window, the rate ∝ √T), a compression speeds them up by
/// far less than 1e6 within 10 collisions per particle, while a collapsing cluster passes any
/// number of collisions in a vanishing time (its time stops at the round-off of t).
inline constexpr double kCollapseFraction = 1e-6;
/// [numerics] max_collisions: the run budget. 1e11 collisions are about a day of one core (a
/// few 1e6 collisions/s, docs/engines/inertial-hard.md § Costs); a scene past it is most likely
/// a slip, and one that is meant raises the key.
inline constexpr double kMaxCollisions = 1e11;
/// [numerics] max_overlap: the hard-sphere overlap budget (PHYSICS.md § Traps: 1e-8 D).
inline constexpr double kMaxOverlap = 1e-8;

}  // namespace jamscale::sim::inertial_hard_defaults
