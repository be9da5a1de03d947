#pragma once
/// \file observables.hpp
/// Observables from a snapshot (names as in INTERFACE.md). All lengths in d_s; D in the
/// dimensionless numbers is the mean diameter ⟨d⟩.

#include <cstdint>
#include <map>
#include <string>
#include <vector>
#include <cmath>
#include <array>

#include "jamscale/sim/engine.hpp"

namespace jamscale::sim {

/// Contact stress σ_ab = (1/Ω) Σ_c f_c r_ca n_cb (INTERFACE.md § Conventions; paper Eq. (A000)).
template <int D>
Mat<D> contact_stress(const std::vector<Contact<D>>& contacts, double volume);

/// Non-rattlers: particles left after iteratively removing those with fewer than D+1 contacts.
template <int D>
struct Coordination {
  std::vector<bool> rattler;
  std::size_t backbone_contacts = 0;  ///< contacts between non-rattlers
  double z = 0.0;                     ///< 2 N_c' / N' (0 when every particle rattles)
  double rattler_fraction = 0.0;
};
template <int D>
Coordination<D> coordination(std::size_t n, const std::vector<Contact<D>>& contacts);

/// Every scalar observable of INTERFACE.md that one snapshot determines (the keys are the
/// observable names). Needs kVelocities | kContacts.
template <int D>
std::map<std::string, double> instantaneous_observables(const Snapshot<D>& s);

/// C(Δγ) = ⟨V_r^α(γ)·V_r^α(γ+Δγ)⟩ / ⟨|V_r^α(γ)|²⟩ over the pairs α in contact at γ (each sample
/// is an origin; V_r = u_j − u_i, u the non-affine velocity), accumulated in `blocks` blocks of
/// origins so that ε_v gets a block error. Lags are multiples of the sampling interval.
class VelocityCorrelation {
 public:
  VelocityCorrelation(std::size_t max_lag, std::size_t blocks, std::size_t expected_origins);
  template <int D>
  void add_sample(const Snapshot<D>& s);
  /// C at each lag (lag 0 = 1), over all blocks.
  std::vector<double> correlation() const;
  /// C at each lag for one block.
  std::vector<double> block_correlation(std::size_t block) const;
  std::size_t blocks() const { return num_.size(); }
  std::size_t max_lag() const { return max_lag_; }
  /// The lag (in samples, interpolated linearly) at which C first falls below `fraction`;
  /// negative if it does not within max_lag.
  static double crossing(const std::vector<double>& c, double fraction);

  void save(std::ostream& out) const;
  void load(std::istream& in);

 private:
  struct Origin {
    std::size_t index;
    std::vector<std::uint32_t> i, j;
    std::vector<double> vr;  ///< flattened D components per pair
  };
  std::size_t max_lag_, expected_origins_;
  std::size_t samples_ = 0;
  std::vector<Origin> origins_;  ///< the last max_lag+1 origins
  std::vector<std::vector<double>> num_, den_;  ///< [block][lag]
};

/// Transverse velocity correlation along the flow direction (Olsson & Teitel 2007):
/// C_⊥(x) = ⟨u_y(R) u_y(R + x x̂)⟩ / ⟨u_y²⟩ over pairs in a strip |Δy|, |Δz| < strip, binned in
/// |Δx| up to L_x/2. ℓ_c is the position of its first minimum.
class TransverseCorrelation {
 public:
  TransverseCorrelation(double bin_width, double strip, std::size_t blocks,
                        std::size_t expected_samples);
  template <int D>
  void add_sample(const Snapshot<D>& s);
  std::vector<double> correlation() const;
  std::vector<double> block_correlation(std::size_t block) const;
  std::size_t blocks() const { return num_.size(); }
  double bin_width() const { return bin_width_; }
  /// Position of the first local minimum of c (bin centres), negative if none.
  double first_minimum(const std::vector<double>& c) const;

  void save(std::ostream& out) const;
  void load(std::istream& in);

 private:
  double bin_width_, strip_;
  std::size_t expected_samples_;
  std::size_t samples_ = 0;
  std::vector<std::vector<double>> num_, count_;  ///< [block][bin]
  std::vector<double> norm_, norm_count_;         ///< [block]: Σ u_y², N
};

/// −d𝓛/dγ against 𝓛 between collisions (paper Eq. (20), d𝓛/dγ ∼ −𝓛³; Fig. 6b): consecutive
/// trace points of one collision-free segment give a finite-difference rate at the geometric mean
/// lever; rates are binned in log 𝓛 (`bins_per_decade`), each bin keeping n, Σ(−rate), Σ rate²
/// and Σ 𝓛 (the bin's lever is the mean of its samples, not its centre: no binning bias).
/// exponent() fits log⟨−d𝓛/dγ⟩ against log 𝓛 over the bins with at least `min_count` rates and a
/// positive mean (weighted least squares, weights from each bin's standard error).
class LeverRateHistogram {
 public:
  explicit LeverRateHistogram(int bins_per_decade = 8, std::size_t min_count = 20)
      : per_decade_(bins_per_decade), min_count_(min_count) {}
  void add(const std::vector<LeverTracePoint>& trace);
  struct Bin {
    double lever;  ///< mean lever of the bin's rates
    double rate, rate_error;  ///< mean of −d𝓛/dγ and its standard error
    std::size_t count;
  };
  std::vector<Bin> bins() const;
  struct Fit {
    double exponent = std::nan(""), error = std::nan("");
    std::size_t bins = 0;
  };
  Fit exponent() const;
  std::size_t segments_rates() const { return rates_; }
  void save(std::ostream& out) const;
  void load(std::istream& in);

 private:
  int per_decade_;
  std::size_t min_count_;
  std::map<int, std::array<double, 4>> sums_;  ///< bin → {n, Σ(−rate), Σ rate², Σ 𝓛}
  std::size_t rates_ = 0;
  bool have_last_ = false;
  LeverTracePoint last_{};
};

}  // namespace jamscale::sim
