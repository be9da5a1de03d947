#pragma once
/// \file contact_classes.hpp
/// The two classes of contacts whose weak forces define θe (extended) and θ_ℓ (localized), by two
/// rules, on a packing's network (rattlers removed; force_network.hpp):
///
/// **Buckler rule** (Charbonneau, Corwin, Parisi & Zamponi, PRL 114, 125504 (2015)): a particle
/// with exactly D + 1 contacts is a buckler; a contact is localized when one of its two particles
/// is a buckler, extended otherwise.
///
/// **Response rule** (Lerner, Düring & Wyart, Soft Matter 9, 8252 (2013)): open contact c (drop
/// its constraint) and take the floppy mode this creates: the displacement δR (with the box's
/// strains as extra coordinates) that opens c by a unit gap and keeps every other contact closed,
///
///     (S δR)_c' + ε r_c' [+ γ l_c'] = δ_cc'   for every contact c',
///
/// ε the box's isotropic strain (δr = ε r, so a gap grows by ε |r_c|: the column |r⟩) and γ its
/// simple shear (the gap grows by γ (r_c·x̂)(n_c·ŷ): the column |l⟩ of Appendix C). The box's
/// freedoms make the system square exactly when the network is isostatic: at fixed box an
/// isostatic periodic packing (N_c = D(N′−1) + 1, one self-stress f > 0) cannot open one contact
/// with all others closed (Σ f_c (S δR)_c = 0 for every δR), and the volume, which f loads
/// (⟨f|r⟩ > 0), is the one coordinate that frees it. A shear-jammed network (N_c = D(N′−1) + 2)
/// needs the shear too. So the freedoms are chosen by the count: N_c − D(N′−1) = 1 → volume,
/// = 2 → volume and shear; any other count (hyperstatic: opening one contact alone is then
/// impossible; hypostatic: not rigid) is reported as not isostatic and not classified.
///
/// **The solve.** E = [S without the first particle's columns (a translation gauge, as in
/// force_network.hpp) | r | l] is N_c × N_c; SuiteSparseQR factors it once (the factorization is
/// reused across contacts) and the responses are the columns of E⁻¹, solved in blocks of
/// right-hand sides (unit vectors): one factorization plus N_c triangular solves, not N_c
/// factorizations. A rank-deficient E (a floppy network) is reported, not solved.
///
/// **The extent.** The particles' displacements δR_i (the non-affine part: the box strain is
/// separate) with the mean translation removed (the gauge that minimizes Σ|δR|²), and
///   - participation = (Σ|δR_k|²)² / (N′ Σ|δR_k|⁴) ∈ [1/N′, 1]; N_eff = N′ · participation is
///     the number of particles that carry the motion;
///   - pair_fraction = (|δR_i|² + |δR_j|²)/Σ_k |δR_k|², the share of the two particles of c
///     (reported, not used by the rule).
/// A localized (buckling) response moves a few particles, N_eff = O(1) whatever N′; an extended
/// one spreads, N_eff ∝ N′. The threshold sits halfway between on the log scale: localized when
/// N_eff < N′^{1/2} (localized_exponent). On the test packings (N′ = 64 and 256, 2D) the weak
/// contacts (f < ⟨f⟩/10) are bimodal in ln N_eff / ln N′, one peak below 0.3, one at 0.7–0.8,
/// few contacts near 1/2; over all contacts the extended peak dominates, with a tail to small
/// N_eff and no second peak (contact_classes_test, response_rule_survey).

#include <Eigen/Core>
#include <cstddef>
#include <cstdint>
#include <string>
#include <vector>

#include "force_network/force_network.hpp"
#include "jamscale/sim/vec.hpp"

namespace jamscale::sim {

enum class ContactClass : std::uint8_t { kExtended, kLocalized };

/// The number of contacts of each of the network's particles.
template <int D>
std::vector<std::size_t> contacts_per_particle(const ContactNetwork<D>& network);

/// The buckler rule: localized when particle i or j of the contact has exactly D + 1 contacts.
template <int D>
std::vector<ContactClass> buckler_classes(const ContactNetwork<D>& network);

/// The box strains the response rule adds to the particles' coordinates.
enum class BoxFreedom { kVolume, kVolumeAndShear };

enum class ResponseStatus {
  kSolved,
  kNotIsostatic,  ///< N_c − D(N′−1) is neither 1 nor 2: the rule does not apply
  kSingular,      ///< E is rank deficient: the network has a floppy mode of its own
};

/// The response to opening one contact (see the file comment).
template <int D>
struct OpeningResponse {
  VecArray<D> displacement;  ///< δR_i, i < N′, mean translation removed
  double dilation = 0.0;     ///< ε
  double shear = 0.0;        ///< γ (0 under BoxFreedom::kVolume)
};

/// What the response rule found on a network.
struct ContactResponses {
  ResponseStatus status = ResponseStatus::kSolved;
  std::string message;  ///< why not kSolved
  BoxFreedom freedom = BoxFreedom::kVolume;
  std::vector<double> pair_fraction;  ///< per contact
  std::vector<double> participation;  ///< per contact
  /// ε of each response. By virtual work, Σ_c' f_c' (E u)_c' = f_c for the self-stress f
  /// (Sᵀ f = 0), so ε_c ⟨f|r⟩ = f_c: the dilations are the hard forces up to one factor (and a
  /// check of the solve). Under kVolumeAndShear the same holds with f the self-stress that
  /// ⟨f|l⟩ = 0 picks.
  std::vector<double> dilation;
  std::vector<ContactClass> classes;  ///< N_eff < N′^localized_exponent: kLocalized
  double residual = 0.0;  ///< max over c of ‖E u_c − e_c‖_∞ (the unit opening, others closed)
};

struct ResponseOptions {
  double localized_exponent = 0.5;  ///< localized when N_eff < N′^localized_exponent
  Eigen::Index block = 256;         ///< right-hand sides per solve (memory N_c × block)
};

/// The response rule on every contact of the network.
template <int D>
ContactResponses response_classes(const ContactNetwork<D>& network,
                                  const ResponseOptions& options = {});

/// The response to opening contact c alone (one factorization, one solve: for tests and
/// figures). Throws std::invalid_argument when c is out of range or the network is not
/// isostatic or singular (the status response_classes would report).
template <int D>
OpeningResponse<D> opening_response(const ContactNetwork<D>& network, std::size_t c);

/// The fraction of contacts two classifications put in the same class (same length, > 0).
double classification_agreement(const std::vector<ContactClass>& a,
                                const std::vector<ContactClass>& b);

}  // namespace jamscale::sim
