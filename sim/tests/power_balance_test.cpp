// Physics: in the overdamped soft model the elastic energy obeys dE/dt = P_injected − P_dissipated
// exactly, with P_injected = Ω σ ε̇ − p Ω d lnΩ/dt and P_dissipated = ξ Σ |u_i|². Checked by a
// finite difference of E over a short, well-resolved interval, at constant volume and pressure.
#include <boost/test/unit_test.hpp>
#include <cmath>

#include "jamscale/sim/observables.hpp"
#include "engines/overdamped_soft/overdamped_soft.hpp"

namespace sim = jamscale::sim;

namespace {

template <int D>
double elastic_energy(const sim::Snapshot<D>& s, double k) {
  double e = 0;
  for (const auto& c : s.contacts) e += 0.5 * k * c.overlap * c.overlap;
  return e;
}

template <int D>
void check_energy_balance(bool pressure_control, double phi) {
  const auto d = sim::make_diameters(D == 2 ? 128 : 250, sim::Dispersity::kBidisperse, 1.4, 9);
  const auto box = sim::box_for_packing_fraction<D>(d, phi);
  sim::OverdampedSoftParams prm;
  prm.shear_rate = 1e-2;
  prm.stiffness = 1.0;
  prm.tolerance = 1e-9;  // the finite difference needs an accurate trajectory
  prm.pressure_control = pressure_control;
  prm.target_pressure = 2e-2;
  sim::OverdampedSoft<D> e(sim::random_particles<D>(d, box, 1.0, 9), box, prm);
  e.advance_to_strain(0.02);  // t = 2 ξ/k: past the violent initial relaxation
  const unsigned f = sim::kContacts | sim::kVelocities;
  const auto s0 = e.snapshot(f);
  const double dgamma = 1e-4;
  e.advance_to_strain(0.02 + dgamma);
  const auto s1 = e.snapshot(f);
  const double n = double(d.size());
  auto net = [&](const sim::Snapshot<D>& s) {
    const auto o = sim::instantaneous_observables<D>(s);
    return n * (o.at("power_injected") - o.at("power_dissipated"));
  };
  const double de_dt = (elastic_energy(s1, 1.0) - elastic_energy(s0, 1.0)) / (s1.time - s0.time);
  const double trapezoid = 0.5 * (net(s0) + net(s1));
  const double scale = n * sim::instantaneous_observables<D>(s0).at("power_dissipated");
  // Trapezoid rule over Δt: O(Δt²) error; with Δγ = 1e-4 it is far below 1% of the dissipation.
  BOOST_TEST(std::abs(de_dt - trapezoid) < 1e-2 * scale,
             "D=" << D << (pressure_control ? " pressure" : " volume") << ": dE/dt = " << de_dt
                  << ", P_in - P_diss = " << trapezoid << ", P_diss = " << scale);
}

}  // namespace

BOOST_AUTO_TEST_CASE(elastic_energy_changes_by_injected_minus_dissipated_power) {
  check_energy_balance<2>(false, 0.82);
  check_energy_balance<2>(true, 0.80);
  check_energy_balance<3>(false, 0.62);
  check_energy_balance<3>(true, 0.58);
}
