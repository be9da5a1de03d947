#pragma once
/// \file barostat.hpp
/// The barostat every engine under pressure control uses: an isotropic dilation of the box whose
/// rate relaxes the pressure p towards the target p_t over a strain Δγ_p,
///
///     ė ≡ d ln Ω / dt = (ε̇ / Δγ_p) (p / p_t − 1),
///
/// which is the overdamped law ξ_Ω ė = Ω (p − p_t) with the dilation drag ξ_Ω = Ω p_t Δγ_p / ε̇.
/// An explicit engine (overdamped-soft, DEM) evaluates volume_rate(p) from the pressure of the
/// current state; an engine with exact contact forces (overdamped-hard) treats ė as one more
/// degree of freedom with drag dilation_drag(Ω) and solves it together with the forces. The power
/// the barostat takes out of the flow, ξ_Ω ė² + p_t Ω ė, enters the power balance
/// (power_balance_terms()).
///
/// The particles follow the dilation affinely: every length scales by exp(ė dt / d).

namespace jamscale::sim {

struct Barostat {
  double target_pressure = 0.0;     ///< p_t > 0
  double relaxation_strain = 0.05;  ///< Δγ_p > 0 (numerics.pressure_relaxation_strain)
  double shear_rate = 0.0;          ///< ε̇ > 0 of the flow it accompanies

  /// ė for the pressure p of the current state (explicit engines).
  double volume_rate(double pressure) const {
    return shear_rate / relaxation_strain * (pressure / target_pressure - 1.0);
  }
  /// ξ_Ω = Ω p_t Δγ_p / ε̇ for a box of volume Ω (implicit engines).
  double dilation_drag(double volume) const {
    return volume * target_pressure * relaxation_strain / shear_rate;
  }
  /// The power the barostat absorbs at dilation rate ė in a box of volume Ω: the dissipation of
  /// the dilation drag, ξ_Ω ė², and the work against the target pressure, p_t Ω ė. Injected
  /// power Ω σ ε̇ equals the particles' dissipation plus these two.
  struct PowerTerms {
    double damping, work;
  };
  PowerTerms power_balance_terms(double volume, double volume_rate) const {
    return {dilation_drag(volume) * volume_rate * volume_rate, target_pressure * volume * volume_rate};
  }
};

}  // namespace jamscale::sim
