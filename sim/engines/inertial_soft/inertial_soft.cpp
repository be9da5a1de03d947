#include "engines/inertial_soft/inertial_soft.hpp"

#include <Eigen/Eigenvalues>
#include <algorithm>
#include <cassert>
#include <cmath>
#include <cstring>
#include <istream>
#include <limits>
#include <ostream>
#include <sstream>

#include "jamscale/sim/pair_loop.hpp"
#include "jamscale/sim/state_io.hpp"

namespace jamscale::sim {

namespace {

constexpr const char* kName = "inertial-soft";

// Round-off per step in the pairs' relative-motion bound (compute_forces()): positions and their
// differences rounded to within a few ε L_max.
constexpr double kPairRoundOff = 8.0 * std::numeric_limits<double>::epsilon();

// Bit-for-bit equality of two power records (NaNs included): kick_and_powers() against powers().
template <class Powers>
[[maybe_unused]] bool same_powers(const Powers& a, const Powers& b) {
  auto same = [](double x, double y) { return std::memcmp(&x, &y, sizeof x) == 0; };
  return same(a.shear, b.shear) && same(a.dashpot, b.dashpot) && same(a.drag, b.drag) &&
         same(a.dashpot_dilation, b.dashpot_dilation) && same(a.virial, b.virial);
}

// Spectral radius of the scheme's step map on one pair (m ẍ = −k x − η ẋ), state (x, v, F).
double step_map_radius(double k, double eta, double m, double dt) {
  Eigen::Matrix3d a;
  for (int col = 0; col < 3; ++col) {
    const double x = col == 0, v = col == 1, f = col == 2;
    const double vh = v + 0.5 * dt * f / m;
    const double x1 = x + dt * vh;
    const double vp = vh + 0.5 * dt * f / m;
    const double f1 = -k * x1 - eta * vp;
    const double v1 = vh + 0.5 * dt * f1 / m;
    a.col(col) << x1, v1, f1;
  }
  return Eigen::EigenSolver<Eigen::Matrix3d>(a, false).eigenvalues().cwiseAbs().maxCoeff();
}

}  // namespace

double inertial_soft_stable_step(double stiffness, double damping_ratio, double reduced_mass) {
  const double w0 = std::sqrt(stiffness / reduced_mass);
  // The map depends on ω0 dt and ζ alone: computed with k = m = 1 (ω0 = 1), so that its entries
  // are of order one whatever k is (with k = 1e10 as given, the eigenvalues' round-off exceeded
  // the slack and every step looked unstable).
  const double eta = 2.0 * damping_ratio;
  // ρ ≤ 1 up to round-off of the eigenvalues (|λ| = 1 exactly for the undamped spring).
  constexpr double kRadiusSlack = 1e-9;
  auto stable = [&](double x) { return step_map_radius(1.0, eta, 1.0, x) <= 1.0 + kRadiusSlack; };
  double lo = 1e-3, hi = lo;
  while (stable(hi) && hi < 10.0) {
    lo = hi;
    hi *= 1.02;
  }
  for (int it = 0; it < 60; ++it) {
    const double mid = 0.5 * (lo + hi);
    (stable(mid) ? lo : hi) = mid;
  }
  return lo / w0;
}

double inertial_soft_contact_time(const InertialSoftParams& params, double reduced_mass) {
  if (params.hertz) {
    return UniformRestitutionHertzDashpot::from_restitution(params.stiffness, params.restitution)
        .contact_time_at_overlap(reduced_mass, params.max_overlap);
  }
  return UniformRestitutionSpringDashpot::from_restitution(params.stiffness, params.restitution)
      .contact_time(reduced_mass);
}

double inertial_soft_stable_step(const InertialSoftParams& params, double reduced_mass) {
  if (params.hertz) {
    const auto law =
        UniformRestitutionHertzDashpot::from_restitution(params.stiffness, params.restitution);
    const double k = law.tangent_stiffness(params.max_overlap);
    const double eta = law.dashpot(params.max_overlap, reduced_mass);
    return inertial_soft_stable_step(k, eta / (2.0 * std::sqrt(k * reduced_mass)), reduced_mass);
  }
  const auto law =
      UniformRestitutionSpringDashpot::from_restitution(params.stiffness, params.restitution);
  return inertial_soft_stable_step(params.stiffness, law.damping_ratio, reduced_mass);
}

std::string inertial_soft_step_problem(const InertialSoftParams& params, double reduced_mass) {
  namespace d = inertial_soft_defaults;
  const double tc = inertial_soft_contact_time(params, reduced_mass);
  const double dt = tc / params.contact_steps;
  const bool few = !(params.contact_steps >= double(d::kMinContactSteps));
  const double stable = inertial_soft_stable_step(params, reduced_mass);
  if (!few && dt <= 0.5 * stable) return "";
  std::ostringstream m;
  m << "[numerics] contact_steps = " << params.contact_steps;
  if (few) {
    m << " is below the minimum " << d::kMinContactSteps;
  } else {
    m << " gives a step above half the stable step";
  }
  m << ": accepted [" << std::max<double>(d::kMinContactSteps, std::ceil(2.0 * tc / stable))
    << ", 1e+08] (t_c = " << tc << " of the lightest pair"
    << (params.hertz ? ", a Hertzian collision whose largest overlap is numerics.max_overlap" : "")
    << ", dt = t_c/" << params.contact_steps << " = " << dt << "; the stable step is " << stable
    << " = t_c/" << tc / stable << ")";
  return m.str();
}

template <int D>
InertialSoft<D>::InertialSoft(Particles<D> particles, LeesEdwardsBox<D> box,
                              const InertialSoftParams& params)
    : particles_(std::move(particles)),
      box_(box),
      params_(params),
      law_{params.stiffness, 0.0},
      barostat_{params.target_pressure, params.pressure_relaxation_strain, params.shear_rate},
      cutoff_(*std::max_element(particles_.diameter.begin(), particles_.diameter.end())),
      neighbors_(cutoff_, params.skin) {
  namespace d = inertial_soft_defaults;
  const std::size_t n = particles_.size();
  if (n < 2)
    throw EngineError(EngineError::Kind::kInvalid, "inertial-soft: needs at least 2 particles");
  if (!(params.stiffness > 0.0) ||
      !(params.restitution >= d::kMinRestitution && params.restitution <= 1.0) ||
      !(params.drag >= 0.0) || !(params.shear_rate >= 0.0) ||
      !(params.friction >= 0.0 && std::isfinite(params.friction)) ||
      !(params.tangential_stiffness_ratio > 0.0 && params.tangential_stiffness_ratio <= 1.0) ||
      (params.pressure_control &&
       !(params.target_pressure > 0.0 && params.pressure_relaxation_strain > 0.0))) {
    std::ostringstream m;
    m << "inertial-soft: needs stiffness > 0, restitution in [" << d::kMinRestitution
      << ", 1], drag >= 0, shear rate >= 0, a finite friction >= 0, a tangential stiffness "
         "ratio in (0, 1] and, under pressure control, a target pressure and relaxation strain > "
         "0 (got "
      << params.stiffness << ", " << params.restitution << ", " << params.drag << ", "
      << params.shear_rate << ", " << params.friction << ", "
      << params.tangential_stiffness_ratio << ", " << params.target_pressure << ", "
      << params.pressure_relaxation_strain << ")";
    throw EngineError(EngineError::Kind::kInvalid, m.str());
  }
  if (params.hertz && params.friction > 0.0) {
    // k_t = r k needs k in force/length: Hertz's k is force/length^{3/2} (Mindlin's tangential
    // law, k_t ∝ √δ, is not built).
    throw EngineError(EngineError::Kind::kInvalid,
                      "inertial-soft: friction with Hertzian contacts is not built (the tangential "
                      "spring is linear: use contact_law = \"linear\")");
  }
  law_ = UniformRestitutionSpringDashpot::from_restitution(params.stiffness, params.restitution);
  if (params.hertz) {
    hertz_law_ = UniformRestitutionHertzDashpot::from_restitution(params.stiffness,
                                                                  params.restitution);
  }
  // The lightest pair (the two lightest particles) has the shortest contact time.
  std::vector<double> m = particles_.mass;
  std::partial_sort(m.begin(), m.begin() + 2, m.end());
  const double m_min = m[0] * m[1] / (m[0] + m[1]);
  lightest_pair_mass_ = m_min;
  tc_min_ = params.hertz ? hertz_law_.contact_time_at_overlap(m_min, params.max_overlap)
                         : law_.contact_time(m_min);
  if (const std::string why = inertial_soft_step_problem(params, m_min); !why.empty()) {
    throw EngineError(EngineError::Kind::kInvalid, "inertial-soft: " + why);
  }
  dt_ = tc_min_ / params.contact_steps;
  inverse_mass_.resize(n);
  for (std::size_t i = 0; i < n; ++i) inverse_mass_[i] = 1.0 / particles_.mass[i];
  const double jump = params_.shear_rate * box_.length(kGradient);
  for (std::size_t i = 0; i < n; ++i) {
    const int crossed = box_.wrap(particles_.position[i]);
    particles_.velocity[i][kFlow] -= crossed * jump;
  }
  // Each pair listed within its own d_ij + skin (neighbor_list.hpp): fewer pairs, the same contacts.
  neighbors_.set_pair_ranges(particles_.diameter);
  peculiar_into(peculiar_, particles_.velocity);
  compute_forces(peculiar_);
  settle_dilation(peculiar_);
  if (params_.friction > 0.0) start_friction();
  powers_ = powers(peculiar_);
  max_overlap_ = 0.0;
  for (const auto& c : contacts_) max_overlap_ = std::max(max_overlap_, c.overlap);
  overlap_limit_armed_ = max_overlap_ <= params_.max_overlap;
  start_interval();
}

template <int D>
std::string InertialSoft<D>::name() const {
  return kName;
}

template <int D>
Vec<D> InertialSoft<D>::peculiar(std::size_t i, const Vec<D>& v) const {
  Vec<D> u = v;
  u[kFlow] -= params_.shear_rate * particles_.position[i][kGradient];
  return u;
}

template <int D>
void InertialSoft<D>::peculiar_into(VecArray<D>& u, const VecArray<D>& v) const {
  // peculiar() over all particles, in place: the same subtraction, without building each vector
  // on the stack (a partial store there stalled the wide load that copies it out).
  u.resize(v.size());
  std::copy(v.begin(), v.end(), u.begin());
  const double rate = params_.shear_rate;
  for (std::size_t i = 0; i < u.size(); ++i) u[i][kFlow] -= rate * particles_.position[i][kGradient];
}

template <int D>
void InertialSoft<D>::compute_forces(const VecArray<D>& predicted_peculiar, double travel,
                                     BoundaryCrossings crossings, double peculiar_travel) {
  const std::size_t n = particles_.size();
  bool rebuilt = false;
  try {
    rebuilt = neighbors_.update(particles_.position, box_, travel, crossings);
  } catch (const std::invalid_argument& e) {
    throw EngineError(EngineError::Kind::kInvalid, std::string("inertial-soft: ") + e.what() +
                                                       ": too few particles for this box");
  }
  force_.assign(n, Vec<D>::Zero());
  contacts_.clear();
  const PairVelocities<D> vel{predicted_peculiar, params_.shear_rate};
  const auto& mass = particles_.mass;
  const auto& pairs = neighbors_.pairs();
  // Each listed pair's m_ij and linear η_ij = 2 ζ √(k m_ij), computed once per list build (the
  // same expressions as per contact before: the same numbers, without a division and a square
  // root per contact and step).
  const bool fresh_build = pair_law_builds_ != neighbors_.builds();
  if (fresh_build) {
    pair_mass_.resize(pairs.size());
    pair_damping_.resize(pairs.size());
    pair_contact2_.resize(pairs.size());
    const auto& dia = particles_.diameter;
    for (std::size_t k = 0; k < pairs.size(); ++k) {
      const std::uint32_t i = pairs[k].i, j = pairs[k].j;
      const double contact = 0.5 * (dia[i] + dia[j]);  // find_overlap()'s d_ij
      pair_contact2_[k] = contact * contact;
      pair_mass_[k] = mass[i] * mass[j] / (mass[i] + mass[j]);
      pair_damping_[k] = params_.hertz ? 0.0 : law_.pair(pair_mass_[k]).damping;
    }
    // The gaps |r_ij| − d_ij at the build (the positions are the build's: update() just built).
    pair_gap_.resize(pairs.size());
    for (std::size_t k = 0; k < pairs.size(); ++k) {
      const Vec<D> r = box_.minimum_image(particles_.position[pairs[k].j] -
                                          particles_.position[pairs[k].i]);
      pair_gap_[k] = r.norm() - std::sqrt(pair_contact2_[k]);
    }
    pair_law_builds_ = neighbors_.builds();
    candidate_level_ = -std::numeric_limits<double>::infinity();
    peculiar_travel_ = 0.0;
    strain_at_build_ = box_.strain();
    // The gaps are the build's only if update() built the list now (not after load_state()'s
    // build and a drift): only then does the list's own bound apply to them.
    gaps_at_build_ = rebuilt;
  } else {
    peculiar_travel_ += peculiar_travel + kPairRoundOff * box_.lengths().maxCoeff();
  }
  // The candidates: the listed pairs whose gap at the build is within a bound on how much their
  // separation can have shrunk since, in list order; no other listed pair can overlap. Two bounds,
  // the smaller taken: the list's own for any pair (NeighborList::separation_change_bound(), which
  // holds the particles' whole displacements), and one for a pair's relative motion. Over a drift
  // r_ij changes by dt (u_j − u_i + ε̇ r_y x̂) (pair_loop.hpp), whichever image and whether or not
  // one of them wraps, so |r_ij| has shrunk by at most 2 Σ dt |u|max + Δγ R, with R = d_max +
  // 2 skin ≥ |r_ij| of a listed pair while the list lives (listed within d_ij + skin, the list
  // rebuilt before any separation changes by more than the skin). Refreshed when the bound passes
  // the level they were chosen for, twice the bound then and a 64th of the skin (a few per list).
  const double relative = 2.0 * peculiar_travel_ + std::abs(box_.strain() - strain_at_build_) *
                                                       (cutoff_ + 2.0 * params_.skin);
  // The round-off of a candidate's reach (below): r² from coordinates rounded within a few ε L_max,
  // the clock's sum and the lower bound's own operations (a few ε R).
  const double reach_round_off =
      2.0 * kPairRoundOff * (box_.lengths().maxCoeff() + cutoff_ + 2.0 * params_.skin);
  if (const double change =
          gaps_at_build_ ? std::min(neighbors_.separation_change_bound(box_), relative) : relative;
      !(change <= candidate_level_)) {
    candidate_level_ = 2.0 * change + params_.skin / 64.0;
    // A candidate kept from the list's previous choice keeps its reach (both in list order);
    // a new one starts from its gap at the build (the bound's zero).
    previous_candidates_.swap(candidates_);
    previous_reach_.swap(candidate_reach_);
    candidates_.clear();
    candidate_reach_.clear();
    const std::size_t kept = fresh_build ? 0 : previous_candidates_.size();  // the same clock
    std::size_t old = 0;
    for (std::size_t k = 0; k < pairs.size(); ++k) {
      if (!(pair_gap_[k] > candidate_level_)) {
        // 1/(2 (d_ij + skin)), rounded down (relative 1e-6 ≫ a float's 6e-8): |r_ij| stays
        // below d_ij + 2 skin while the list lives (listed within d_ij + skin, rebuilt before
        // any separation changes by more than the skin), so |r_ij| + d_ij ≤ 2 (d_ij + skin).
        const float scale =
            float((1.0 - 1e-6) * 0.5 / (std::sqrt(pair_contact2_[k]) + params_.skin));
        candidates_.push_back(
            {pairs[k].i, pairs[k].j, std::uint32_t(k), scale, pair_contact2_[k]});
        while (old < kept && previous_candidates_[old].k < k) ++old;
        candidate_reach_.push_back(old < kept && previous_candidates_[old].k == k
                                       ? previous_reach_[old]
                                       : pair_gap_[k] - reach_round_off);
      }
    }
  }
  double energy = 0.0;
  double omega_sigma = 0.0, virial = 0.0, dashpot_dilation = 0.0;  // contact_sums_, as powers()
  // find_overlap() with the pair's d_ij² read from an array per listed pair (one load instead of
  // two diameters, an addition and two products per listed pair); the same numbers. (Reading the
  // positions and the box through locals as well was 4 % slower in 2D.)
  // Two passes: the overlap test of every candidate, without a branch (an overlapping candidate's
  // index is kept: under a tenth of the candidates, at random, so the branch of a single pass was
  // mispredicted and held the loads of the next pairs), then the forces of the overlapping ones,
  // their r_ij computed again by the same operations (the same numbers). !(r2 >= d_ij²) keeps a
  // NaN distance as a contact, as the single pass did (check_overlap() then stops the run).
  // Before the overlap test, a pass that skips every candidate its own reach says cannot overlap
  // yet. The reach is the value of the relative-motion bound above (the clock: it only grows
  // while the list lives, by a bound on each step's shrinking of any listed pair's separation) at
  // which the pair's separation could first have shrunk to d_ij: the gap at the build for a new
  // candidate, and after each test now + (r² − d²)/(2 (d_ij + skin)), a lower bound on the gap
  // |r_ij| − d_ij = (r² − d²)/(|r_ij| + d_ij) without a root (Candidate::reach_scale), each less
  // the round-off of r² and of the clock. An overlapping candidate's reach is below now: it is
  // tested at the next step again. The same candidates overlap as when every one was tested
  // (the same numbers; the debug build checks it below); a NaN reach is tested.
  overlapping_.resize(candidates_.size());
  tested_.resize(candidates_.size());
  std::size_t overlaps = 0;
  {
    const double now = relative;
    double* const reach = candidate_reach_.data();
    std::uint32_t* const tested = tested_.data();
    std::size_t due = 0;
    for (std::size_t q = 0; q < candidates_.size(); ++q) {
      tested[due] = std::uint32_t(q);
      due += !(reach[q] > now);
    }
    const LeesEdwardsBox<D> box = box_;
    const Vec<D>* const xp = particles_.position.data();
    const Candidate* const cp = candidates_.data();
    std::uint32_t* const out = overlapping_.data();
    for (std::size_t t = 0; t < due; ++t) {
      const std::uint32_t q = tested[t];
      const Vec<D> r = box.minimum_image(xp[cp[q].j] - xp[cp[q].i]);
      const double r2 = r.squaredNorm();
      out[overlaps] = q;
      overlaps += !(r2 >= cp[q].contact2);
      reach[q] = now + (r2 - cp[q].contact2) * double(cp[q].reach_scale) - reach_round_off;
    }
  }
#ifndef NDEBUG
  // The skip against the test of every candidate: the same overlapping set.
  {
    std::size_t all = 0, o = 0;
    for (std::size_t q = 0; q < candidates_.size(); ++q) {
      const auto& c = candidates_[q];
      const Vec<D> r = box_.minimum_image(particles_.position[c.j] - particles_.position[c.i]);
      if (!(r.squaredNorm() >= c.contact2)) {
        assert(o < overlaps && overlapping_[o] == q);
        ++all, ++o;
      }
    }
    assert(all == overlaps);
  }
#endif
  const auto& dia = particles_.diameter;
  PairOverlap<D> c;
  for (std::size_t o = 0; o < overlaps; ++o) {
    const Candidate& q = candidates_[overlapping_[o]];
    const std::uint32_t k = q.k;
    const Vec<D> r = box_.minimum_image(particles_.position[q.j] - particles_.position[q.i]);
    const double r2 = r.squaredNorm();
    const double dist = std::sqrt(r2);
    c = PairOverlap<D>{q.i, q.j, r, dist, 0.5 * (dia[q.i] + dia[q.j]) - dist};
    const double vn = normal_velocity(c, vel) + dilation_ * c.distance;
    double damping = 0.0, spring = 0.0;
    if (params_.hertz) {
      damping = hertz_law_.dashpot(c.overlap, pair_mass_[k]);
      spring = hertz_law_.spring(c.overlap);
      energy += hertz_law_.energy(c.overlap);
    } else {
      const LinearSpringDashpot pair{law_.stiffness, pair_damping_[k]};
      damping = pair.damping;
      spring = pair.stiffness * c.overlap;
      energy += pair.energy(c.overlap);
    }
    const double dashpot = -damping * vn;
    const double f = spring + dashpot;
    const Vec<D> fn = (f / c.distance) * c.branch;
    force_[c.i] -= fn;
    force_[c.j] += fn;
    omega_sigma -= f * c.branch[kFlow] * c.branch[kGradient] / c.distance;
    virial += f * c.distance;
    dashpot_dilation -= dashpot * c.distance;
    contacts_.push_back({c.i, c.j, c.branch, c.distance, c.overlap, f, dashpot, damping});
  }
  elastic_energy_ = energy;
  contact_sums_ = {omega_sigma, virial, dashpot_dilation};
  if (params_.drag > 0.0) {
    for (std::size_t i = 0; i < n; ++i) force_[i] -= params_.drag * predicted_peculiar[i];
  }
}

template <int D>
typename InertialSoft<D>::Powers InertialSoft<D>::powers(
    const VecArray<D>& predicted_peculiar) const {
  const std::size_t n = particles_.size();
  VecArray<D>& u = powers_scratch_;  // every step: no allocation after the first
  u.resize(n);
  peculiar_into(u, particles_.velocity);
  Powers p;
  // Ω σ = −Ω σ_xy: contact part −Σ f r_x r_y/r, kinetic part −Σ m u_x u_y.
  // d Ω p = Σ_c f r + Σ_i m |u|²; the dashpot's power −Σ f_d v_n with v_n = (shear part) + a r.
  double omega_sigma = 0.0, dashpot = 0.0, dashpot_dilation = 0.0, virial = 0.0;
  const PairVelocities<D> vel{u, params_.shear_rate};
  for (const auto& c : contacts_) {
    omega_sigma -= c.force * c.branch[kFlow] * c.branch[kGradient] / c.distance;
    virial += c.force * c.distance;
    const PairOverlap<D> g{c.i, c.j, c.branch, c.distance, c.overlap};
    dashpot -= c.dashpot_force * normal_velocity(g, vel);
    dashpot_dilation -= c.dashpot_force * c.distance;
  }
  double drag = 0.0;
  for (std::size_t i = 0; i < n; ++i) {
    omega_sigma -= particles_.mass[i] * u[i][kFlow] * u[i][kGradient];
    virial += particles_.mass[i] * u[i].squaredNorm();
    if (params_.drag > 0.0) drag += params_.drag * predicted_peculiar[i].dot(u[i]);
  }
  if (frictional_) omega_sigma -= tangential_shear_virial();
  p.shear = params_.shear_rate * omega_sigma;
  p.dashpot = dashpot;
  p.dashpot_dilation = dashpot_dilation;
  p.drag = drag;
  p.virial = virial;
  return p;
}

template <int D>
typename InertialSoft<D>::Powers InertialSoft<D>::kick_and_powers(
    double dt, const VecArray<D>& predicted_peculiar) {
  const std::size_t n = particles_.size();
  auto& v = particles_.velocity;
  const auto& x = particles_.position;
  const auto& mass = particles_.mass;
  const double rate = params_.shear_rate;
  VecArray<D>& u = powers_scratch_;
  u.resize(n);
  // powers()' sums in its order: the contacts' (contact_sums_), then the particles' in index order.
  // u is built in a register and stored whole (a partial store of u[i] followed by its load
  // stalls the load); local pointers, as the stores could otherwise alias the engine's members.
  double omega_sigma = contact_sums_.omega_sigma, virial = contact_sums_.virial;
  Vec<D>* const vp = v.data();
  Vec<D>* const up = u.data();
  const Vec<D>* const xp = x.data();
  const Vec<D>* const fp = force_.data();
  const double* const mp = mass.data();
  const double* const im = inverse_mass_.data();
  for (std::size_t i = 0; i < n; ++i) {
    const Vec<D> vi = vp[i] + (0.5 * dt * im[i]) * fp[i];
    vp[i] = vi;
    const Vec<D> ui = minus_flow<D>(vi, rate * xp[i][kGradient]);
    up[i] = ui;
    omega_sigma -= mp[i] * ui[kFlow] * ui[kGradient];
    virial += mp[i] * ui.squaredNorm();
  }
  double drag = 0.0;
  if (params_.drag > 0.0) {
    for (std::size_t i = 0; i < n; ++i) drag += params_.drag * predicted_peculiar[i].dot(u[i]);
  }
  double dashpot = 0.0;
  const PairVelocities<D> vel{u, rate};
  for (const auto& c : contacts_) {
    const PairOverlap<D> g{c.i, c.j, c.branch, c.distance, c.overlap};
    dashpot -= c.dashpot_force * normal_velocity(g, vel);
  }
  if (frictional_) omega_sigma -= tangential_shear_virial();
  Powers p;
  p.shear = rate * omega_sigma;
  p.dashpot = dashpot;
  p.dashpot_dilation = contact_sums_.dashpot_dilation;
  p.drag = drag;
  p.virial = virial;
  return p;
}

// The barostat law ė = (ε̇/Δγ_p)(p/p_t − 1) (barostat.hpp), with a = ė/d held over the next step,
// solved linearly implicitly for the two ways p depends on a itself:
//   - the dashpots see the dilation (v_n ∋ a r): p = p̂ − a B, B = Σ_c η_c r_c²/(d Ω), at once;
//   - the affine dilation over the step, ln λ = a dt, lowers p by a dt C, with C ≥ −dp/d ln λ,
//     C = [Σ_c k r_c² + 2 Σ_i m_i |u_i|²]/(d Ω) + d max(p̂, 0) (the affine bulk modulus, the
//     overlaps' −k δ r term left out, so C overestimates it).
// a = G (p̂/p_t − 1)/(1 + G (B + dt C)/p_t), G = ε̇/(d Δγ_p). An explicit a (from p̂ alone) is
// unstable once G B/p_t > 1 or G dt C/p_t > 2, which a dense flow reaches at κ ~ 1e3: the volume of
// an overdamped barostat relaxes faster than a collision (rate ~ ε̇ κ/Δγ_p). As dt → 0 this is the
// barostat law itself (the dt C term vanishes, and the B term is the law with p as applied).
template <int D>
void InertialSoft<D>::settle_dilation(const VecArray<D>& predicted_peculiar) {
  if (!params_.pressure_control) return;
  const double d = double(D), volume = box_.volume();
  const auto& mass = particles_.mass;
  double virial = 0.0, damping = 0.0, stiffness = 0.0, kinetic = 0.0;
  for (const auto& c : contacts_) {
    virial += c.force * c.distance;
    damping += c.damping * c.distance * c.distance;
    const double k = params_.hertz ? hertz_law_.tangent_stiffness(c.overlap) : params_.stiffness;
    stiffness += k * c.distance * c.distance;
  }
  for (std::size_t i = 0; i < particles_.size(); ++i) {
    kinetic += mass[i] * predicted_peculiar[i].squaredNorm();
  }
  const double b = damping / (d * volume);
  const double p_hat = (virial + kinetic) / (d * volume) + dilation_ * b;
  const double c_bulk = (stiffness + 2.0 * kinetic) / (d * volume) + d * std::max(p_hat, 0.0);
  const double g = params_.shear_rate / (d * params_.pressure_relaxation_strain);
  barostat_factor_ = 1.0 + g * (b + dt_ * c_bulk) / params_.target_pressure;
  const double a = g * (p_hat / params_.target_pressure - 1.0) / barostat_factor_;
  const double change = a - dilation_;
  dilation_ = a;
  if (change == 0.0) return;
  ContactSums sums;  // of the changed forces, as compute_forces() sums them
  for (auto& c : contacts_) {
    const double df = -c.damping * change * c.distance;  // the dashpot's −η (Δa) r
    c.force += df;
    c.dashpot_force += df;
    const Vec<D> fn = (df / c.distance) * c.branch;
    force_[c.i] -= fn;
    force_[c.j] += fn;
    sums.omega_sigma -= c.force * c.branch[kFlow] * c.branch[kGradient] / c.distance;
    sums.virial += c.force * c.distance;
    sums.dashpot_dilation -= c.dashpot_force * c.distance;
  }
  contact_sums_ = sums;
}

template <int D>
double InertialSoft<D>::pressure() const {
  return powers_.virial / (double(D) * box_.volume());
}

template <int D>
void InertialSoft<D>::dilate(double a, double tau) {
  if (a == 0.0) return;
  const double lambda = std::exp(a * tau);
  box_.scale(lambda);
  // Through local pointers and a local box (one_step()'s reason), and each vector built in
  // registers and stored whole: the peculiar velocity written into v[i] component by component
  // and read back whole stalled every iteration (a third of a pressure-controlled step).
  const LeesEdwardsBox<D> box = box_;
  const double shear = params_.shear_rate;
  const double jump = shear * box.length(kGradient);
  Vec<D>* const xp = particles_.position.data();
  Vec<D>* const vp = particles_.velocity.data();
  for (std::size_t i = 0; i < particles_.size(); ++i) {
    const Vec<D> u = minus_flow<D>(vp[i], shear * xp[i][kGradient]) / lambda;
    Vec<D> xi = xp[i] * lambda;
    const int crossed = box.wrap(xi);  // only by round-off at the upper edge
    xp[i] = xi;
    vp[i] = with_flow<D>(u, (u[kFlow] + shear * xi[kGradient]) - crossed * jump);
  }
}

template <int D>
double InertialSoft<D>::kinetic_energy() const {
  double e = 0.0;
  for (std::size_t i = 0; i < particles_.size(); ++i) {
    e += particles_.mass[i] * peculiar(i, particles_.velocity[i]).squaredNorm();
  }
  if (frictional_) return 0.5 * e + rotational_energy();
  return 0.5 * e;
}

template <int D>
void InertialSoft<D>::start_interval() {
  kinetic0_ = kinetic_energy();
  elastic0_ = elastic_energy_;
  time0_ = time_;
  strain0_ = box_.strain();
  shear_work_ = dashpot_work_ = drag_work_ = barostat_work_ = 0.0;
  friction_work_ = 0.0;
  interval_collisions_ = 0;
  interval_max_overlap_ = max_overlap_;
}

template <int D>
void InertialSoft<D>::one_step(double dt) {
  const std::size_t n = particles_.size();
  auto& x = particles_.position;
  auto& v = particles_.velocity;
  const double rate = dilation_;  // a, held over the step (pressure control; 0 at constant volume)
  // The loops read and write through local pointers and a local box: through the members, every
  // store could alias the arrays' own pointers, which were then reloaded each iteration.
  const double* const im = inverse_mass_.data();
  const Vec<D>* const f = force_.data();
  {
    Vec<D>* const vp = v.data();
    for (std::size_t i = 0; i < n; ++i) vp[i] += (0.5 * dt * im[i]) * f[i];
  }
  if (frictional_) kick_spins(0.5 * dt);
  dilate(rate, 0.5 * dt);
  box_.set_strain(box_.strain() + params_.shear_rate * dt);
  const double jump = params_.shear_rate * box_.length(kGradient);
  double speed2 = 0.0;  // max |V|² of the drift: dt |V|max bounds every displacement
  double peculiar2 = 0.0;  // max |u|² (compute_forces(): the pairs' relative motion)
  int crossings = 0;
  {
    const LeesEdwardsBox<D> box = box_;
    const double shear = params_.shear_rate;
    Vec<D>* const xp = x.data();
    Vec<D>* const vp = v.data();
    for (std::size_t i = 0; i < n; ++i) {
      speed2 = std::max(speed2, vp[i].squaredNorm());
      peculiar2 = std::max(peculiar2, minus_flow<D>(vp[i], shear * xp[i][kGradient]).squaredNorm());
      xp[i] += dt * vp[i];
      const int crossed = box.wrap(xp[i]);
      crossings |= crossed;
      // The total velocity jumps by ∓ε̇ L_y across the boundary (nothing to subtract otherwise).
      if (crossed != 0) vp[i][kFlow] -= crossed * jump;
    }
  }
  dilate(rate, 0.5 * dt);
  // The neighbour list skips its displacement check while the drifts' bounds allow it; a dilation
  // moves positions otherwise (no bound).
  const double travel =
      params_.pressure_control ? std::numeric_limits<double>::infinity() : dt * std::sqrt(speed2);
  // The predicted velocities Ṽ = V + dt F/(2m), kept only relative to the flow (as every use takes
  // them): ũ = Ṽ − ε̇ y x̂.
  peculiar_.resize(n);
  {
    const double shear = params_.shear_rate;
    const Vec<D>* const xp = x.data();
    const Vec<D>* const vp = v.data();
    Vec<D>* const pp = peculiar_.data();
    for (std::size_t i = 0; i < n; ++i) {
      pp[i] = minus_flow<D>(vp[i] + (0.5 * dt * im[i]) * f[i], shear * xp[i][kGradient]);
    }
  }
  previous_contacts_.swap(contacts_);
  compute_forces(peculiar_, travel,
                 crossings != 0 ? BoundaryCrossings::kSome : BoundaryCrossings::kNone,
                 params_.pressure_control ? std::numeric_limits<double>::infinity()
                                          : dt * std::sqrt(peculiar2));
  settle_dilation(peculiar_);  // a of the next step; the dashpots follow it
  // The Coulomb limit takes f_n as applied, after the dilation's change of the dashpots.
  const double slip = frictional_ ? apply_friction(dt) : 0.0;
  const Powers p = kick_and_powers(dt, peculiar_);
  if (frictional_) kick_spins(0.5 * dt);
  assert(same_powers(p, powers(peculiar_)));  // the slow twin, bit for bit
  // The trapezoids, with the step's own a at both ends (a changes between steps).
  const double dashpot = 0.5 * dt * (dashpot_power(powers_, rate) + dashpot_power(p, rate));
  shear_work_ += 0.5 * dt * (powers_.shear + p.shear);
  dashpot_work_ += dashpot;
  drag_work_ += 0.5 * dt * (powers_.drag + p.drag);
  barostat_work_ += 0.5 * dt * rate * (powers_.virial + p.virial);
  total_dissipated_ += dashpot + 0.5 * dt * (powers_.drag + p.drag);
  if (frictional_) {
    friction_work_ += slip;
    total_dissipated_ += slip;
  }
  powers_ = p;
  // Contacts created in this step: both lists are sorted by (i, j) (the pair loop's order).
  std::size_t a = 0;
  for (const auto& c : contacts_) {
    while (a < previous_contacts_.size() &&
           (previous_contacts_[a].i < c.i ||
            (previous_contacts_[a].i == c.i && previous_contacts_[a].j < c.j))) {
      ++a;
    }
    const bool existed = a < previous_contacts_.size() && previous_contacts_[a].i == c.i &&
                         previous_contacts_[a].j == c.j;
    if (!existed) ++interval_collisions_, ++collisions_;
  }
  time_ += dt;
  ++steps_;
  check_overlap();
}

template <int D>
void InertialSoft<D>::check_overlap() {
  max_overlap_ = 0.0;
  std::uint32_t wi = 0, wj = 0;
  for (const auto& c : contacts_) {
    if (c.overlap > max_overlap_) {
      max_overlap_ = c.overlap;
      wi = c.i;
      wj = c.j;
    }
  }
  if (!std::isfinite(powers_.shear) || !std::isfinite(powers_.dashpot) ||
      !std::isfinite(elastic_energy_)) {
    throw EngineError(EngineError::Kind::kUnstable, "inertial-soft: non-finite state at strain " +
                                                        std::to_string(box_.strain()) + ", time " +
                                                        std::to_string(time_));
  }
  interval_max_overlap_ = std::max(interval_max_overlap_, max_overlap_);
  if (!overlap_limit_armed_ && max_overlap_ <= params_.max_overlap) overlap_limit_armed_ = true;
  if (overlap_limit_armed_ && max_overlap_ > params_.max_overlap) {
    std::ostringstream msg;
    msg << "inertial-soft: overlap " << max_overlap_ << " d_s of particles " << wi << " and " << wj
        << " exceeds numerics.max_overlap = " << params_.max_overlap << " at strain "
        << box_.strain()
        << " (too fast a shear for this stiffness: raise stiffness or lower shear_rate)";
    throw EngineError(EngineError::Kind::kOverlap, msg.str());
  }
}

template <int D>
void InertialSoft<D>::advance_to_strain(double target) {
  if (!(params_.shear_rate > 0.0)) {
    throw EngineError(EngineError::Kind::kInvalid,
                      "inertial-soft: advance_to_strain needs a shear rate > 0");
  }
  start_interval();
  while (box_.strain() < target) {
    const double remaining = (target - box_.strain()) / params_.shear_rate;
    if (remaining <= dt_) {
      one_step(remaining);
      box_.set_strain(target);  // land exactly on the target despite round-off in the sum
      break;
    }
    one_step(dt_);
  }
}

template <int D>
void InertialSoft<D>::advance_time(double duration) {
  start_interval();
  const double end = time_ + duration;
  while (time_ < end) {
    const double remaining = end - time_;
    if (remaining <= dt_) {
      one_step(remaining);
      time_ = end;
      break;
    }
    one_step(dt_);
  }
}

template <int D>
typename InertialSoft<D>::EnergyBalance InertialSoft<D>::energy_balance() const {
  EnergyBalance b;
  b.shear_work = shear_work_;
  b.dashpot = dashpot_work_;
  b.drag = drag_work_;
  b.barostat_work = barostat_work_;
  const double kinetic = kinetic_energy();
  b.kinetic_change = kinetic - kinetic0_;
  b.elastic_change = elastic_energy_ - elastic0_;
  b.friction = friction_work_;
  b.residual = b.shear_work - b.barostat_work - b.kinetic_change - b.elastic_change - b.dashpot -
               b.drag - b.friction;
  // The work done on the particles, |W_shear| + |W_baro| (the barostat's may exceed the shear's
  // while the box relaxes); the energies and dissipations when no work was done.
  const double work = std::abs(b.shear_work) + std::abs(b.barostat_work);
  b.scale = work != 0.0 ? work
                        : kinetic0_ + elastic0_ + std::abs(b.dashpot) + std::abs(b.drag) +
                              std::abs(b.friction);
  return b;
}

template <int D>
Snapshot<D> InertialSoft<D>::snapshot(unsigned fields) const {
  const std::size_t n = particles_.size();
  Snapshot<D> s;
  s.strain = box_.strain();
  s.time = time_;
  s.shear_rate = params_.shear_rate;
  s.box = box_;
  s.diameter = particles_.diameter;
  s.drag = params_.drag;
  s.max_overlap = max_overlap_;
  s.volume_rate = volume_rate();
  if (fields & kPositions) s.position = particles_.position;
  if (fields & (kVelocities | kKineticStress)) {
    // u + ε̇ y x̂: under pressure control without the dilation's a r (the stream's other part),
    // so that a snapshot start takes back the same u (its a is the new run's own).
    s.velocity = particles_.velocity;
    s.nonaffine_velocity.resize(n);
    for (std::size_t i = 0; i < n; ++i)
      s.nonaffine_velocity[i] = peculiar(i, particles_.velocity[i]);
  }
  if (fields & (kMasses | kVelocities)) s.mass = particles_.mass;
  // The kinetic stress is part of the stress of an inertial engine: always filled.
  s.kinetic_stress = Mat<D>::Zero();
  for (std::size_t i = 0; i < n; ++i) {
    const Vec<D> u = peculiar(i, particles_.velocity[i]);
    s.kinetic_stress += particles_.mass[i] * u * u.transpose();
  }
  s.kinetic_stress /= box_.volume();
  // Contacts are always filled: the stress needs them and they are held (no cost).
  s.contacts.reserve(contacts_.size());
  for (const auto& c : contacts_) s.contacts.push_back({c.i, c.j, c.branch, c.force, c.overlap});
  std::size_t sliding = 0;
  if (frictional_) {
    s.tangential_forces.reserve(contacts_.size());
    for (const auto& t : tangential_) {
      s.tangential_forces.push_back(t.force);
      sliding += t.sliding;
    }
  }
  s.collisions = double(collisions_);
  s.dissipated_energy = total_dissipated_;
  // The interval's own measurements.
  const EnergyBalance b = energy_balance();
  const double dt = time_ - time0_, dg = box_.strain() - strain0_;
  const double nan = std::nan("");
  auto& o = s.engine_observables;
  o["energy_balance_residual"] = b.scale > 0.0 ? b.residual / b.scale : 0.0;
  o["power_dissipated_contacts"] = dt > 0.0 ? dashpot_work_ / (double(n) * dt) : nan;
  o["power_dissipated_drag"] = dt > 0.0 ? drag_work_ / (double(n) * dt) : nan;
  o["power_dissipated_friction"] = dt > 0.0 ? friction_work_ / (double(n) * dt) : nan;
  o["sliding_fraction"] = contacts_.empty() ? nan : double(sliding) / double(contacts_.size());
  o["collision_rate"] = dt > 0.0 ? 2.0 * double(interval_collisions_) / (double(n) * dt) : nan;
  o["collisions_per_strain"] =
      dg > 0.0 ? 2.0 * double(interval_collisions_) / (double(n) * dg) : nan;
  // The contacts' dissipation (dashpots and Coulomb slip; the drag's is not a collision's) per
  // contact created in the interval.
  o["energy_dissipated_per_collision"] =
      interval_collisions_ > 0 ? (dashpot_work_ + friction_work_) / double(interval_collisions_)
                               : nan;
  // Hertz: the contact of the lightest pair at the interval's largest overlap (the hardest
  // impact seen), which lasts at least as long as the step's reference t_c(max_overlap).
  o["contact_time_resolution"] =
      params_.hertz && interval_max_overlap_ > 0.0
          ? hertz_law_.contact_time_at_overlap(lightest_pair_mass_, interval_max_overlap_) / dt_
          : tc_min_ / dt_;
  return s;
}

template <int D>
std::map<std::string, double> InertialSoft<D>::counters() const {
  return {{"steps", double(steps_)},
          {"time", time_},
          {"step", dt_},
          {"shortest_contact_time", tc_min_},
          {"contact_steps", tc_min_ / dt_},
          {params_.hertz ? "hertz_damping" : "damping_ratio",
           params_.hertz ? hertz_law_.unit.damping : law_.damping_ratio},
          {"contacts_created", double(collisions_)},
          {"neighbor_list_builds", double(neighbors_.builds())},
          {"volume_rate", volume_rate()},
          {"barostat_implicit_factor", barostat_factor_}};
}

template <int D>
std::vector<std::string> InertialSoft<D>::components() const {
  std::vector<std::string> c{"lees-edwards-box",
                             params_.hertz ? "hertz-spring-dashpot" : "linear-spring-dashpot",
                             "verlet-list", "velocity-verlet-integrator"};
  c.push_back(neighbors_.uses_cells() ? "cell-list" : "all-pairs-list");
  if (params_.drag > 0.0) c.push_back("affine-drag");
  if (params_.pressure_control) c.push_back("isotropic-barostat");
  if (frictional_) c.push_back("coulomb-friction");
  return c;
}

template <int D>
void InertialSoft<D>::save_state(std::ostream& out) const {
  StateWriter w(out);
  write_configuration<D>(w, kName, particles_.position, particles_.diameter, box_);
  w.vec_array<D>(particles_.velocity);
  w.vec_array<D>(force_);
  w.value(static_cast<std::uint64_t>(contacts_.size()));
  for (const auto& c : contacts_) {
    w.value(c.i);
    w.value(c.j);
    w.vec<D>(c.branch);
    w.value(c.distance);
    w.value(c.overlap);
    w.value(c.force);
    w.value(c.dashpot_force);
    w.value(c.damping);
  }
  for (double x : {elastic_energy_, time_, powers_.shear, powers_.dashpot, powers_.drag,
                   powers_.dashpot_dilation, powers_.virial, dilation_, barostat_factor_, kinetic0_,
                   elastic0_, time0_, strain0_, shear_work_, dashpot_work_, drag_work_,
                   barostat_work_, total_dissipated_, max_overlap_, interval_max_overlap_}) {
    w.value(x);
  }
  w.value(interval_collisions_);
  w.value(steps_);
  w.value(collisions_);
  w.value(overlap_limit_armed_);
  if (frictional_) save_friction(w);
}

template <int D>
void InertialSoft<D>::load_state(std::istream& in) {
  StateReader r(in);
  try {
    read_configuration<D>(r, kName, particles_.position, particles_.diameter, box_);
    const std::size_t n = particles_.position.size();
    r.finite_vec_array<D>(particles_.velocity, "velocities");
    r.finite_vec_array<D>(force_, "forces");
    if (particles_.velocity.size() != n || force_.size() != n) {
      throw std::runtime_error("checkpoint: velocities or forces for another number of particles (corrupt)");
    }
    // Counts checked against the bytes left and indices against N before use: a corrupt
    // checkpoint is refused (fuzz/checkpoint_mutation_test.cpp).
    contacts_.resize(r.count(2 * sizeof(std::uint32_t) + (D + 5) * sizeof(double)));
    for (auto& c : contacts_) {
      c.i = r.value<std::uint32_t>();
      c.j = r.value<std::uint32_t>();
      if (c.i >= c.j || c.j >= n) {
        throw std::runtime_error("checkpoint: a contact of particles " + std::to_string(c.i) + " and " +
                                 std::to_string(c.j) + " of " + std::to_string(n) + " (corrupt)");
      }
      c.branch = r.vec<D>();
      c.distance = r.value<double>();
      c.overlap = r.value<double>();
      c.force = r.value<double>();
      c.dashpot_force = r.value<double>();
      c.damping = r.value<double>();
    }
    for (double* x : {&elastic_energy_, &time_, &powers_.shear, &powers_.dashpot, &powers_.drag,
                      &powers_.dashpot_dilation, &powers_.virial, &dilation_, &barostat_factor_,
                      &kinetic0_, &elastic0_, &time0_, &strain0_, &shear_work_, &dashpot_work_,
                      &drag_work_, &barostat_work_, &total_dissipated_, &max_overlap_,
                      &interval_max_overlap_}) {
      // A NaN or infinite dilation rate or time loaded, then blew the box up (the
      // checkpoint-inertial-soft fuzz target): every one of these is finite in a run.
      *x = r.finite("a time, rate or energy of the engine");
    }
    interval_collisions_ = r.value<std::uint64_t>();
    steps_ = r.value<std::uint64_t>();
    collisions_ = r.value<std::uint64_t>();
    overlap_limit_armed_ = r.value<bool>();
    if (frictional_) load_friction(r);
  } catch (const std::runtime_error& e) {
    throw EngineError(EngineError::Kind::kInvalid, e.what());
  }
  try {
    neighbors_.set_pair_ranges(particles_.diameter);
  } catch (const std::invalid_argument& e) {
    throw EngineError(EngineError::Kind::kInvalid, std::string("inertial-soft: checkpoint: ") + e.what());
  }
  neighbors_.build(particles_.position, box_);
}

// --- Friction (friction.hpp) ---------------------------------------------------------------------

template <int D>
void InertialSoft<D>::start_friction() {
  const std::size_t n = particles_.size();
  frictional_ = true;
  tangential_stiffness_ = params_.tangential_stiffness_ratio * params_.stiffness;
  spin_.assign(n, friction::affine_spin<D>(params_.shear_rate));
  torque_.assign(n, friction::zero_spin<D>());
  inverse_inertia_.resize(n);
  for (std::size_t i = 0; i < n; ++i) {
    const double d = particles_.diameter[i];
    inverse_inertia_[i] = 1.0 / (friction::inertia_factor<D>() * particles_.mass[i] * d * d);
  }
  tangential_.assign(contacts_.size(), friction::Tangential<D>{});
}

template <int D>
double InertialSoft<D>::apply_friction(double dt) {
  previous_tangential_.swap(tangential_);
  tangential_.assign(contacts_.size(), friction::Tangential<D>{});
  torque_.assign(particles_.size(), friction::zero_spin<D>());
  const auto& dia = particles_.diameter;
  const double kt = tangential_stiffness_;
  double slip = 0.0, energy = 0.0;
  // Both lists are sorted by (i, j): a merge finds each contact's previous state; a previous
  // contact passed over has opened and releases its spring energy as slip.
  std::size_t a = 0;
  auto before = [](const AppliedContact& p, const AppliedContact& c) {
    return p.i < c.i || (p.i == c.i && p.j < c.j);
  };
  auto release = [&](std::size_t k) {
    slip += 0.5 * kt * previous_tangential_[k].spring.squaredNorm();
  };
  for (std::size_t k = 0; k < contacts_.size(); ++k) {
    const AppliedContact& c = contacts_[k];
    while (a < previous_contacts_.size() && before(previous_contacts_[a], c)) release(a++);
    const bool existed = a < previous_contacts_.size() && previous_contacts_[a].i == c.i &&
                         previous_contacts_[a].j == c.j;
    if (!existed) continue;  // a new contact: ξ = 0, no force
    const AppliedContact& old = previous_contacts_[a];
    const Vec<D> n = c.branch / c.distance, n_old = old.branch / old.distance;
    const Vec<D> carried = friction::transport<D>(previous_tangential_[a].spring, n_old, n);
    const Vec<D> n_mid = (old.branch + c.branch).normalized();
    // The levers to the contact point, a = d/2 − δ/2 (a_i + a_j = |r_ij|), at the step's middle.
    const double half_overlap = 0.25 * (old.overlap + c.overlap);
    const double ai_mid = 0.5 * dia[c.i] - half_overlap, aj_mid = 0.5 * dia[c.j] - half_overlap;
    Vec<D> step = (c.branch - old.branch) -
                  dt * friction::cross<D>(ai_mid * spin_[c.i] + aj_mid * spin_[c.j], n_mid);
    step -= step.dot(n_mid) * n_mid;
    Vec<D> trial = carried + step;
    trial -= trial.dot(n) * n;
    const auto limited =
        friction::coulomb_limit<D>(carried, trial, kt, params_.friction, c.force);
    ++a;
    friction::Tangential<D>& t = tangential_[k];
    t.spring = limited.spring;
    t.force = -kt * limited.spring;
    t.sliding = limited.sliding;
    slip += limited.dissipated;
    energy += 0.5 * kt * limited.spring.squaredNorm();
    force_[c.i] -= t.force;
    force_[c.j] += t.force;
    // Torques of −f_t at a_i n on i and of f_t at −a_j n on j, a = d/2 − δ/2: the levers add up
    // to |r_ij|, so the pair's torques about the centre of mass cancel (angular momentum).
    const double ai = 0.5 * (dia[c.i] - c.overlap), aj = 0.5 * (dia[c.j] - c.overlap);
    torque_[c.i] -= friction::moment<D>(ai * n, t.force);
    torque_[c.j] -= friction::moment<D>(aj * n, t.force);
  }
  while (a < previous_contacts_.size()) release(a++);
  elastic_energy_ += energy;
  return slip;
}

template <int D>
void InertialSoft<D>::kick_spins(double half_dt) {
  for (std::size_t i = 0; i < spin_.size(); ++i) spin_[i] += (half_dt * inverse_inertia_[i]) * torque_[i];
}

template <int D>
double InertialSoft<D>::rotational_energy() const {
  double e = 0.0;
  for (std::size_t i = 0; i < spin_.size(); ++i) {
    e += friction::squared_norm<D>(spin_[i]) / inverse_inertia_[i];
  }
  return 0.5 * e;
}

template <int D>
double InertialSoft<D>::tangential_shear_virial() const {
  double s = 0.0;
  for (std::size_t k = 0; k < contacts_.size(); ++k) {
    s += tangential_[k].force[kFlow] * contacts_[k].branch[kGradient];
  }
  return s;
}

template <int D>
void InertialSoft<D>::save_friction(StateWriter& w) const {
  for (std::size_t i = 0; i < spin_.size(); ++i) {
    if constexpr (D == 2) {
      w.value(spin_[i]);
      w.value(torque_[i]);
    } else {
      w.vec<3>(spin_[i]);
      w.vec<3>(torque_[i]);
    }
  }
  for (const auto& t : tangential_) {
    w.vec<D>(t.spring);
    w.vec<D>(t.force);
    w.value(t.sliding);
  }
  w.value(friction_work_);
}

template <int D>
void InertialSoft<D>::load_friction(StateReader& r) {
  // The counts are the particles' and the contacts' just read (no count of their own).
  if (particles_.position.size() != spin_.size()) {
    throw std::runtime_error("checkpoint: positions for another number of particles (corrupt)");
  }
  for (std::size_t i = 0; i < spin_.size(); ++i) {
    if constexpr (D == 2) {
      spin_[i] = r.value<double>();
      torque_[i] = r.value<double>();
    } else {
      spin_[i] = r.vec<3>();
      torque_[i] = r.vec<3>();
    }
  }
  tangential_.resize(contacts_.size());
  for (auto& t : tangential_) {
    t.spring = r.vec<D>();
    t.force = r.vec<D>();
    t.sliding = r.value<bool>();
  }
  friction_work_ = r.value<double>();
}

template class InertialSoft<2>;
template class InertialSoft<3>;

}  // namespace jamscale::sim
