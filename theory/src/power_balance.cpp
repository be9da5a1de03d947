#include "jamscale/theory/power_balance.hpp"

#include <cmath>
#include <numbers>
#include <string>

#include "jamscale/theory/exponents.hpp"
#include "jamscale/theory/theta.hpp"
#include "number_format.hpp"

namespace jamscale::theory {
namespace {

double require_positive(const char* name, double x) {
  if (!std::isfinite(x) || x <= 0.0) {
    throw TheoryError(std::string(name) + " = " + format_number(x) +
                      " must be finite and > 0");
  }
  return x;
}

double require_open_unit(const char* name, double x) {
  if (!std::isfinite(x) || x <= 0.0 || x >= 1.0) {
    throw TheoryError(std::string(name) + " = " + format_number(x) + " must be in (0, 1)");
  }
  return x;
}

}  // namespace

double particle_volume(int dimension, double diameter) {
  require_positive("diameter", diameter);
  switch (dimension) {
    case 2: return std::numbers::pi * diameter * diameter / 4.0;
    case 3: return std::numbers::pi * diameter * diameter * diameter / 6.0;
    default:
      throw TheoryError("dimension = " + std::to_string(dimension) + " must be 2 or 3");
  }
}

double lever_from_delta_phi(double theta_e, double delta_phi, double amplitude) {
  require_open_unit("delta_phi", delta_phi);
  require_positive("lever amplitude", amplitude);
  return amplitude * std::pow(delta_phi, lever_vs_dphi(theta_e));
}

PowerBalance::PowerBalance(const PowerBalanceParams& params, double lever)
    : params_(params), lever_(require_positive("lever", lever)) {
  require_positive("eta0", params.eta0);
  require_positive("density", params.density);
  require_positive("c1", params.c1);
  require_positive("c2", params.c2);
  require_open_unit("packing_fraction", params.packing_fraction);
  const double v = particle_volume(params.dimension, params.diameter);
  mass_ = params.mass ? require_positive("mass", *params.mass) : params.density * v;
  number_density_ = params.packing_fraction / v;
}

double PowerBalance::check_rate(double strain_rate) const {
  return require_positive("strain_rate", strain_rate);
}

Dissipation PowerBalance::dissipation(double strain_rate) const {
  check_rate(strain_rate);
  const double D = params_.diameter;
  const double vr = lever_ * strain_rate * D;  // V_r = 𝓛 ε̇ D (Eq. (1))
  const double eps_v = 1.0 / (lever_ * lever_);  // Eq. (7), unit prefactor (absorbed in C2)
  return {params_.c1 * params_.eta0 * std::pow(D, params_.dimension - 2) * vr * vr,
          params_.c2 * mass_ * strain_rate * vr * vr / eps_v};
}

double PowerBalance::crossover_rate() const {
  return params_.c1 * params_.eta0 * std::pow(params_.diameter, params_.dimension - 2) /
         (params_.c2 * mass_ * lever_ * lever_);
}

double PowerBalance::crossover_stress() const {
  return shear_stress(crossover_rate());
}

double PowerBalance::viscous_plateau() const {
  return number_density_ * params_.c1 * std::pow(params_.diameter, params_.dimension) * lever_ *
         lever_;
}

double PowerBalance::shear_stress(double strain_rate) const {
  const Dissipation p = dissipation(strain_rate);
  return number_density_ * (p.viscous + p.collisional) / strain_rate;
}

double PowerBalance::viscosity_ratio(double strain_rate) const {
  return shear_stress(strain_rate) / (params_.eta0 * strain_rate);
}

double PowerBalance::scaling_function(double x) {
  if (!std::isfinite(x) || x < 0.0) {
    throw TheoryError("x = " + format_number(x) + " must be finite and >= 0");
  }
  return 1.0 + x;
}

}  // namespace jamscale::theory
