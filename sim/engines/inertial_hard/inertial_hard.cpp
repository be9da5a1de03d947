#include "engines/inertial_hard/inertial_hard.hpp"

#include <algorithm>
#include <cmath>
#include <istream>
#include <ostream>
#include <sstream>
#include <stdexcept>
#include <type_traits>

#include "engines/inertial_hard/lanes.hpp"
#include "jamscale/sim/state_io.hpp"

namespace jamscale::sim {

using namespace inertial_hard_lanes;

namespace {

constexpr const char* kName = "inertial-hard";
constexpr double kInf = std::numeric_limits<double>::infinity();
// A pair is at contact when |r|² ≤ σ² (1 + this): a few hundred ulps of round-off in the flights
// and the collision's position, far below any real separation after a collision (the partners
// recede at a finite speed, or slide at e = 0 and stay at contact).
constexpr double kContactRoundOff = 1e-12;
// Shell rebuilds without a collision after which the collision clock gives up: a dilute gas has
// a few rebuilds per collision time, so 1e5 means the particles no longer meet.
constexpr std::uint64_t kMaxRebuildsWithoutCollision = 100000;

// An unsheared run's contact window, in mean collision times of a particle (N Δt/(2 N_coll)).
constexpr double kUnshearedContactWindow = 4.0;

// The shell δ as a fraction of the skin s: δ < s/2 keeps an unlisted pair apart while both stay
// in their shells; 0.4 leaves the strain event at γ' = 0.11 (d_max = 1.4, s = 0.5), a global
// rebuild every 0.11 of strain, and halves the shell events of δ = s/4 (measured).
constexpr double kShellFraction = 0.4;
// Unsheared there is no strain event to pay for a wider shell, and an unlisted pair stays apart
// while δ < s/2: 0.48 leaves 0.04 s of margin and has fewer shell events than 0.4 (measured:
// docs/engines/inertial-hard.md § Costs).
constexpr double kUnshearedShellFraction = 0.48;

// The 3^D cell shifts (−1, 0, +1 per axis) of a cell's neighbourhood, itself included.
template <int D>
constexpr std::array<std::array<int, D>, kNeighbourCells<D>> cell_shifts() {
  std::array<std::array<int, D>, kNeighbourCells<D>> out{};
  for (int q = 0; q < kNeighbourCells<D>; ++q) {
    for (int a = 0, m = q; a < D; ++a, m /= 3) out[q][a] = m % 3 - 1;
  }
  return out;
}

std::string fmt(double x) {
  std::ostringstream s;
  s.precision(6);
  s << x;
  return s.str();
}

}  // namespace

template <int D>
InertialHard<D>::InertialHard(Particles<D> particles, LeesEdwardsBox<D> box,
                              const InertialHardParams& params)
    : particles_(std::move(particles)),
      box_(box),
      params_(params),
      list_(1.0, params.skin > 0.0 ? params.skin : 1.0) {
  const std::size_t n = particles_.size();
  if (n < 2)
    throw EngineError(EngineError::Kind::kInvalid, "inertial-hard: needs at least 2 particles");
  const auto& p = params;
  if (!(p.restitution >= 0.0 && p.restitution <= 1.0) || !(p.tc_duration >= 0.0) ||
      !(p.restitution_speed >= 0.0) || !std::isfinite(p.restitution_speed) ||
      !(p.shear_rate >= 0.0) || !std::isfinite(p.shear_rate) || !(p.skin > 0.0) ||
      !(p.contact_window > 0.0) || !(p.collapse_window > 0.0) ||
      !(p.collapse_fraction > 0.0 && p.collapse_fraction < 1.0) || !(p.max_collisions >= 1.0) ||
      !(p.max_overlap > 0.0)) {
    std::ostringstream m;
    m << "inertial-hard: needs restitution in [0, 1], tc_duration >= 0, a finite "
         "restitution_speed >= 0, shear rate >= 0, skin > 0, contact_window > 0, collapse_window "
         "> 0, collapse_fraction in (0, 1), max_collisions >= 1 and max_overlap > 0 (got "
      << p.restitution << ", " << p.tc_duration << ", " << p.restitution_speed << ", "
      << p.shear_rate << ", " << p.skin << ", " << p.contact_window << ", " << p.collapse_window
      << ", " << p.collapse_fraction << ", " << p.max_collisions << ", " << p.max_overlap << ")";
    throw EngineError(EngineError::Kind::kInvalid, m.str());
  }
  d_max_ = *std::max_element(particles_.diameter.begin(), particles_.diameter.end());
  shell_ = (p.shear_rate > 0.0 ? kShellFraction : kUnshearedShellFraction) * p.skin;
  // The strain event: q(γ) = √(1 + γ²/4) − γ/2 ≥ q_min = (d_max + 2δ)/(d_max + s) at γ ≤ 1/q − q.
  const double q = (d_max_ + 2.0 * shell_) / (d_max_ + p.skin);
  strain_limit_ = 1.0 / q - q;
  list_ = NeighborList<D>(d_max_, p.skin);
  strain_origin_ = box_.strain();
  for (int a = 0; a < D; ++a) inverse_length_[a] = 1.0 / box_.length(a);
  t_.assign(n, 0.0);
  disp_.assign(n, Vec<D>::Zero());
  centre_.assign(n, Centre{Vec<D>::Zero(), 0.0});
  y_ref_.assign(n, 0.0);
  event_id_.assign(n, 0);
  collisions_of_.assign(n, 0);
  last_collision_.assign(n, -kInf);
  partner_.assign(n, kNobody);
  window_count_.assign(n, 0);
  events_.assign(n, Event{kInf, 0, kNobody, 0, 0, EventType::kShell});
  if (p.event_queue != EventQueue::kHeap) calendar_.reset(n);
  if (p.event_queue != EventQueue::kCalendar) heap_.reset(n);
  // The recent collisions: 4 mean collision times (2 N collisions) unsheared, 4× margin; a
  // sheared run's ring grows to hold its window.
  recent_.resize(std::max<std::size_t>(64, 8 * n));
  for (auto& r : recent_) r = {kNobody, kNobody, -kInf, 0.0};
  for (std::size_t i = 0; i < n; ++i) {
    box_.wrap(particles_.position[i]);  // a start inside the box (its velocities are the caller's)
  }
  starting_ = true;
  rebuild();  // the pair list (and a first prediction), also for the overlap check below
  starting_ = false;
  // Hard particles cannot start overlapping: the first pair found (of the list, or all pairs).
  auto overlapping = [&](std::uint32_t i, std::uint32_t j) {
    const double sigma = 0.5 * (particles_.diameter[i] + particles_.diameter[j]);
    const double r = box_.minimum_image(particles_.position[j] - particles_.position[i]).norm();
    if (r <= sigma) {
      throw EngineError(EngineError::Kind::kOverlap,
                        "inertial-hard: particles " + std::to_string(i) + " and " +
                            std::to_string(j) + " overlap by " + fmt(sigma - r) +
                            " d_s at the start (hard particles must start apart)");
    }
  };
  if (nb_.size() == n) {
    for (std::uint32_t i = 0; i < n; ++i) {
      for (const std::uint32_t j : nb_[i]) {
        if (j > i) overlapping(i, j);
      }
    }
  } else {
    for (const auto& pr : brute_force_pairs<D>(particles_.position, box_, d_max_)) {
      overlapping(pr.i, pr.j);
    }
  }
}

template <int D>
std::string InertialHard<D>::name() const {
  return kName;
}

template <int D>
void InertialHard<D>::set_now(double t) {
  now_ = t;
  box_.set_strain(strain_at(t));
}

template <int D>
Vec<D> InertialHard<D>::position_now(std::uint32_t k) const {
  return particles_.position[k] + (now_ - t_[k]) * particles_.velocity[k];
}

template <int D>
void InertialHard<D>::advance_particle(std::uint32_t k) {
  const double tau = now_ - t_[k];
  if (tau == 0.0) return;
  Vec<D>& x = particles_.position[k];
  Vec<D>& v = particles_.velocity[k];
  const double rate = params_.shear_rate, m = particles_.mass[k];
  // ∫ m u uᵀ dt over the flight: u_x = u0x − ε̇ v_y τ', the other components constant.
  const double ux = v[kFlow] - rate * x[kGradient];
  const double a = -rate * v[kGradient];
  const double ix = ux * tau + 0.5 * a * tau * tau;                                       // ∫ u_x
  const double ixx = ux * ux * tau + ux * a * tau * tau + a * a * tau * tau * tau / 3.0;  // ∫ u_x²
  kinetic_(kFlow, kFlow) += m * ixx;
  for (int b = 0; b < D; ++b) {
    if (b == kFlow) continue;
    const double cross = m * v[b] * ix;
    kinetic_(kFlow, b) += cross;
    kinetic_(b, kFlow) += cross;
    for (int c = b; c < D; ++c) {
      if (c == kFlow) continue;
      const double bc = m * v[b] * v[c] * tau;
      kinetic_(b, c) += bc;
      if (c != b) kinetic_(c, b) += bc;
    }
  }
  x += tau * v;
  Vec<D> w = v;
  w[kFlow] -= rate * y_ref_[k];
  disp_[k] += tau * w;
  t_[k] = now_;
  const int crossed = box_.wrap(x);
  if (crossed != 0) {
    v[kFlow] -= crossed * rate * box_.length(kGradient);
    y_ref_[k] -= crossed * box_.length(kGradient);
  }
}

template <int D>
void InertialHard<D>::synchronise() {
  for (std::uint32_t k = 0; k < size(); ++k) advance_particle(k);
}

template <int D>
void InertialHard<D>::rebuild() {
  synchronise();
  const std::size_t n = size();
  ++rebuilds_;
  for (std::size_t k = 0; k < n; ++k) {
    disp_[k].setZero();
    y_ref_[k] = particles_.position[k][kGradient];
    centre_[k] = {particles_.position[k], now_};
  }
  if (params_.pair_search == PairSearch::kNeighborList) {
    rebuild_time_ = params_.shear_rate > 0.0 ? now_ + strain_limit_ / params_.shear_rate : kInf;
    global_time_ = now_;
    cells_ = build_cells();
    nb_.resize(n);
    for (auto& l : nb_) l.clear();
    if (cells_) {
      list_from_cells();
    } else {
      try {
        list_.build(particles_.position, box_);
      } catch (const std::invalid_argument& e) {
        throw EngineError(EngineError::Kind::kInvalid, std::string("inertial-hard: ") + e.what());
      }
      for (const auto& pr : list_.pairs()) {
        nb_[pr.i].push_back(pr.j);
        nb_[pr.j].push_back(pr.i);
      }
    }
  } else {
    // All pairs: the shell and strain events only re-predict (every pair is considered, but each
    // through its nearest image at the prediction; these events re-predict before another image
    // can come within reach, by the list's own argument).
    rebuild_time_ = params_.shear_rate > 0.0 ? now_ + strain_limit_ / params_.shear_rate : kInf;
  }
  // Every pair of the list (or all pairs) at a global rebuild: a missed collision shows here.
  if (!starting_ && (nb_.size() == n || params_.pair_search == PairSearch::kAllPairs)) {
    interval_overlap_ = std::max(interval_overlap_, max_overlap_now());
    max_overlap_ = std::max(max_overlap_, interval_overlap_);
    check_overlap();
  }
  clear_queue();
  for (std::uint32_t k = 0; k < n; ++k) predict(k);
}

template <int D>
bool InertialHard<D>::build_cells() {
  // Cells of width ≥ r √(1 + t²) along s_x for every tilt t the frame reaches before the next
  // global rebuild (|t| ≤ |tilt| + γ'_max), ≥ r along the others, r = d_max + s.
  const double r = d_max_ + params_.skin;
  cell_tilt_ = box_.tilt();
  const double t = std::abs(cell_tilt_) + (params_.shear_rate > 0.0 ? strain_limit_ : 0.0);
  int total = 1;
  for (int a = 0; a < D; ++a) {
    cell_count_[a] = static_cast<int>(
        std::floor(box_.length(a) / (r * (a == kFlow ? std::sqrt(1.0 + t * t) : 1.0))));
    if (cell_count_[a] < 3) return false;
    total *= cell_count_[a];
  }
  cell_members_.resize(total);
  for (auto& c : cell_members_) c.clear();
  fill_cell_neighbours();
  cell_of_.resize(size());
  for (std::uint32_t k = 0; k < size(); ++k) {
    cell_of_[k] = cell_index(particles_.position[k]);
    cell_members_[cell_of_[k]].push_back(k);
  }
  return true;
}

template <int D>
void InertialHard<D>::fill_cell_neighbours() {
  const std::size_t total = cell_members_.size();
  if (cell_neighbours_.size() == total * kNeighbourCells<D> && neighbours_count_ == cell_count_)
    return;
  cell_neighbours_.resize(total * kNeighbourCells<D>);
  for (std::size_t c = 0; c < total; ++c) {
    const auto around = neighbour_cells(static_cast<int>(c));
    std::copy(around.begin(), around.end(), cell_neighbours_.begin() + c * kNeighbourCells<D>);
  }
  neighbours_count_ = cell_count_;
}

template <int D>
void InertialHard<D>::list_from_cells() {
  // Every pair closer than d_max + s, found in the cells of the centres just built (the
  // positions now), each list in increasing order (as NeighborList's sorted pairs give it).
  const double r = d_max_ + params_.skin, r2 = r * r;
  std::array<double, D> il{}, len{};
  for (int a = 0; a < D; ++a) il[a] = inverse_length_[a], len[a] = box_.length(a);
  const double offset = box_.offset();
  for (std::uint32_t k = 0; k < size(); ++k) {
    std::size_t kept = 0;
    std::array<double, D> xk{};
    for (int a = 0; a < D; ++a) xk[a] = particles_.position[k][a];
    const int* around = &cell_neighbours_[std::size_t(cell_of_[k]) * kNeighbourCells<D>];
    for (int q = 0; q < kNeighbourCells<D>; ++q) {
      const int index = around[q];
      // The candidates j > k, kept without a branch (a coin flip each).
      const auto& cell = cell_members_[index];
      if (candidates_.size() < kept + cell.size()) candidates_.resize(2 * (kept + cell.size()));
      for (const std::uint32_t j : cell) {
        candidates_[kept] = j;
        kept += j > k ? 1 : 0;
      }
    }
    // Those closer than d_max + s, kept without a branch too, in the same order.
    std::size_t found = 0;
    for (std::size_t q = 0; q < kept; ++q) {
      const std::uint32_t j = candidates_[q];
      std::array<double, D> dr{};
      for (int a = 0; a < D; ++a) dr[a] = particles_.position[j][a] - xk[a];
      candidates_[found] = j;
      found += image_norm2<D>(dr, il, len, offset) < r2 ? 1 : 0;
    }
    for (std::size_t q = 0; q < found; ++q) {
      const std::uint32_t j = candidates_[q];
      nb_[k].push_back(j);
      nb_[j].push_back(k);
    }
  }
  for (auto& l : nb_) std::sort(l.begin(), l.end());
}

template <int D>
std::array<int, kNeighbourCells<D>> InertialHard<D>::neighbour_cells(int cell) const {
  static constexpr auto kCellShift = cell_shifts<D>();
  std::array<int, D> c{};
  for (int a = 0, rest = cell; a < D; ++a) {
    c[a] = rest % cell_count_[a];
    rest /= cell_count_[a];
  }
  std::array<int, kNeighbourCells<D>> out{};
  for (int q = 0; q < kNeighbourCells<D>; ++q) {
    int index = 0;
    for (int a = D - 1; a >= 0; --a) {
      const int m = cell_count_[a];
      int ca = c[a] + kCellShift[q][a];
      ca = ca < 0 ? ca + m : (ca >= m ? ca - m : ca);
      index = index * m + ca;
    }
    out[q] = index;
  }
  return out;
}

template <int D>
int InertialHard<D>::cell_index(const Vec<D>& centre) const {
  // The sheared frame's coordinates at now_ (a centre is placed when it is set, at now_).
  const double tilt = cell_tilt_ + params_.shear_rate * (now_ - global_time_);
  int index = 0;
  for (int a = D - 1; a >= 0; --a) {
    double s = a == kFlow ? (centre[kFlow] - tilt * centre[kGradient]) * inverse_length_[kFlow]
                          : centre[a] * inverse_length_[a];
    s -= std::floor(s);
    const int c = std::min(static_cast<int>(s * cell_count_[a]), cell_count_[a] - 1);
    index = index * cell_count_[a] + c;
  }
  return index;
}

template <int D>
void InertialHard<D>::local_rebuild(std::uint32_t k) {
  advance_particle(k);
  disp_[k].setZero();
  y_ref_[k] = particles_.position[k][kGradient];
  centre_[k] = {particles_.position[k], now_};
  for (const std::uint32_t j : nb_[k]) {
    auto& l = nb_[j];
    const auto at = std::find(l.begin(), l.end(), k);
    *at = l.back();
    l.pop_back();
  }
  nb_[k].clear();
  auto& old_cell = cell_members_[cell_of_[k]];
  *std::find(old_cell.begin(), old_cell.end(), k) = old_cell.back();
  old_cell.pop_back();
  const Vec<D>& centre = particles_.position[k];
  cell_of_[k] = cell_index(centre);
  cell_members_[cell_of_[k]].push_back(k);
  // Every centre in the 3^D cells around the centre's.
  const double r = d_max_ + params_.skin, r2 = r * r;
  const double rate = params_.shear_rate;
  std::array<double, D> il{}, len{}, ck{};
  for (int a = 0; a < D; ++a) {
    il[a] = inverse_length_[a], len[a] = box_.length(a), ck[a] = centre[a];
  }
  const double offset = box_.offset();
  std::size_t found = 0;
  const int* around = &cell_neighbours_[std::size_t(cell_of_[k]) * kNeighbourCells<D>];
  // The members of the 3^D cells in their order, then those closer than d_max + s kept in place
  // without a branch (in the same order).
  std::size_t total = 0;
  for (int q = 0; q < kNeighbourCells<D>; ++q) {
    const auto& cell = cell_members_[around[q]];
    if (candidates_.size() < total + cell.size()) candidates_.resize(2 * (total + cell.size()));
    std::copy(cell.begin(), cell.end(), candidates_.begin() + std::ptrdiff_t(total));
    total += cell.size();
  }
  // Unsheared, the convection term is ±0 (rate 0): left out, the same decisions.
  auto scan = [&](auto sheared) {
    std::size_t q = 0;
#if defined(__SSE2__)
    // Two centres at a time in SSE2 lanes, each lane image_norm2's operations in their order (as
    // in predict()); a candidate is read before any is written at or after `found`.
    for (; q + 2 <= total; q += 2) {
      const std::uint32_t j0 = candidates_[q], j1 = candidates_[q + 1];
      const Centre &c0 = centre_[j0], &c1 = centre_[j1];
      __m128d dr[D];
      for (int a = 0; a < D; ++a)
        dr[a] = _mm_sub_pd(_mm_setr_pd(c0.x[a], c1.x[a]), _mm_set1_pd(ck[a]));
      if constexpr (decltype(sheared)::value) {
        const __m128d age = _mm_sub_pd(_mm_set1_pd(now_), _mm_setr_pd(c0.time, c1.time));
        dr[kFlow] =
            _mm_add_pd(dr[kFlow], _mm_mul_pd(_mm_mul_pd(_mm_set1_pd(rate), age),
                                             _mm_setr_pd(c0.x[kGradient], c1.x[kGradient])));
      }
      const __m128d d2 = image_norm2_lanes<D>(dr, il, len, offset);
      const int close = _mm_movemask_pd(_mm_cmplt_pd(d2, _mm_set1_pd(r2)));
      candidates_[found] = j0;
      found += j0 != k && (close & 1) ? 1 : 0;
      candidates_[found] = j1;
      found += j1 != k && (close & 2) ? 1 : 0;
    }
#endif
    for (; q < total; ++q) {
      const std::uint32_t j = candidates_[q];
      // j's centre now: where it was set, convected by the affine flow since (in the image it
      // was set in; the minimum image below takes care of the others).
      const Centre& cj = centre_[j];
      std::array<double, D> dr{};
      for (int a = 0; a < D; ++a) dr[a] = cj.x[a] - ck[a];
      if constexpr (decltype(sheared)::value) {
        dr[kFlow] += rate * (now_ - cj.time) * cj.x[kGradient];
      }
      candidates_[found] = j;
      found += j != k && image_norm2<D>(dr, il, len, offset) < r2 ? 1 : 0;
    }
  };
  if (rate != 0.0) {
    scan(std::true_type{});
  } else {
    scan(std::false_type{});
  }
  for (std::size_t q = 0; q < found; ++q) {
    const std::uint32_t j = candidates_[q];
    nb_[k].push_back(j);
    nb_[j].push_back(k);
  }
  predict(k);
}

template <int D>
Vec<D> InertialHard<D>::separation(std::uint32_t i, std::uint32_t j, int& image) const {
  Vec<D> dr = position_now(j) - position_now(i);
  const double ny = box_detail::round_nearest(dr[kGradient] * inverse_length_[kGradient]);
  dr[kGradient] -= ny * box_.length(kGradient);
  dr[kFlow] -= ny * box_.offset();
  for (int a = 0; a < D; ++a) {
    if (a == kGradient) continue;
    dr[a] -= box_detail::round_nearest(dr[a] * inverse_length_[a]) * box_.length(a);
  }
  image = static_cast<int>(ny);
  return dr;
}

template <int D>
double InertialHard<D>::collision_delay(std::uint32_t i, std::uint32_t j) const {
  int image = 0;
  const Vec<D> r = separation(i, j, image);
  Vec<D> v = particles_.velocity[j] - particles_.velocity[i];
  v[kFlow] -= image * params_.shear_rate * box_.length(kGradient);
  const double b = r.dot(v);
  if (b >= 0.0) return kInf;  // receding: never
  const double sigma = 0.5 * (particles_.diameter[i] + particles_.diameter[j]);
  const double c = r.squaredNorm() - sigma * sigma;
  if (c <= 0.0) return 0.0;  // approaching and touching (or overlapping by round-off): now
  const double disc = b * b - v.squaredNorm() * c;
  if (disc <= 0.0) return kInf;  // misses
  return c / (-b + std::sqrt(disc));
}

template <int D>
double InertialHard<D>::shell_delay(std::uint32_t k) const {
  // In plain doubles (as the prediction loop: no trip through the stack), Eigen's order.
  std::array<double, D> w{}, d{};
  for (int q = 0; q < D; ++q) w[q] = particles_.velocity[k][q];
  w[kFlow] -= params_.shear_rate * y_ref_[k];
  const double tau = now_ - t_[k];
  for (int q = 0; q < D; ++q) d[q] = disp_[k][q] + tau * w[q];
  double a = w[0] * w[0], b = d[0] * w[0], d2 = d[0] * d[0];
  for (int q = 1; q < D; ++q) a += w[q] * w[q], b += d[q] * w[q], d2 += d[q] * d[q];
  if (a == 0.0) return kInf;
  const double c = d2 - shell_ * shell_;
  if (c >= 0.0) return 0.0;
  const double disc = std::sqrt(b * b - a * c);
  return b <= 0.0 ? (-b + disc) / a : -c / (b + disc);
}

template <int D>
bool InertialHard<D>::at_contact(std::uint32_t i, std::uint32_t j) const {
  int image = 0;
  const Vec<D> r = separation(i, j, image);
  const double sigma = 0.5 * (particles_.diameter[i] + particles_.diameter[j]);
  // Within round-off of σ² (the flights since the collision are O(1) ulps of r).
  return r.squaredNorm() <= sigma * sigma * (1.0 + kContactRoundOff);
}

template <int D>
void InertialHard<D>::predict(std::uint32_t k) {
  Event e{kInf, k, kNobody, ++event_id_[k], 0, EventType::kShell};
  e.time = now_ + shell_delay(k);
  if (params_.pair_search == PairSearch::kNeighborList) {
    // collision_delay(k, j) and at_contact(k, j) for each listed j, with k's position, velocity
    // and the box's terms hoisted (the same floating-point operations, so the same numbers).
    // In plain doubles: Eigen's small vectors went through the stack here (a store-forwarding
    // stall); the sums are Eigen's order, ((x0 + x1) + x2), so the numbers are the same.
    const Vec<D> xk_vec = position_now(k);
    std::array<double, D> xk{}, vk{}, il{}, len{};
    for (int a = 0; a < D; ++a) {
      xk[a] = xk_vec[a];
      vk[a] = particles_.velocity[k][a];
      il[a] = inverse_length_[a];
      len[a] = box_.length(a);
    }
    const double dk = particles_.diameter[k];
    const double offset = box_.offset(), rate = params_.shear_rate;
    const std::uint32_t last = partner_[k];
    static_assert(sizeof(Vec<D>) == D * sizeof(double), "packed positions and velocities");
    const double* pos = particles_.position.data()->data();
    const double* vel = particles_.velocity.data()->data();
    // Two passes: the first, without a data-dependent branch, keeps the approaching pairs
    // (b < 0: half of them, at random, a mispredicted branch each in a single pass); the second
    // solves for their contact, in the list's order.
    const auto& list = nb_[k];
    if (approach_.size() < list.size()) approach_.resize(list.size());
    std::size_t m = 0;
    // Without shear and a box offset the image terms ny·offset and image·ε̇·L_y are ±0, which
    // change no sum (b, r², v² keep their values, a zero b its test): left out.
    auto approaching = [&](auto sheared) {
      std::size_t first = 0;
#if defined(__SSE2__)
      const __m128d now2 = _mm_set1_pd(now_), shell_time = _mm_set1_pd(e.time);
      // Two partners at a time in the two lanes of SSE2, each lane the scalar loop's operations
      // in its order (IEEE arithmetic per lane, copysign by the sign bit, the truncation to a
      // 32-bit integer: |r/L| is O(1)), so the same numbers; the rest in the scalar loop.
      for (; first + 2 <= list.size(); first += 2) {
        const std::uint32_t j0 = list[first], j1 = list[first + 1];
        alignas(16) double bs[2], r2s[2], v2s[2];
        pair_terms_lanes<D, decltype(sheared)::value>(
            pos + std::size_t(D) * j0, t_[j0], vel + std::size_t(D) * j0, pos + std::size_t(D) * j1,
            t_[j1], vel + std::size_t(D) * j1, xk, vk, now_, il, len, offset, rate, bs, r2s, v2s);
        // Kept: approaching (b < 0) and either touching (c ≤ 0) or not rejected by the second
        // pass's bound with the shell event's time for the event found so far (a later bound
        // than any the second pass uses, so everything it keeps is kept), without a branch.
        const __m128d b = _mm_load_pd(bs);
        const __m128d sigma = _mm_mul_pd(
            _mm_set1_pd(0.5), _mm_add_pd(_mm_set1_pd(dk), _mm_setr_pd(particles_.diameter[j0],
                                                                      particles_.diameter[j1])));
        const __m128d c = _mm_sub_pd(_mm_load_pd(r2s), _mm_mul_pd(sigma, sigma));
        const __m128d until = _mm_sub_pd(
            _mm_min_pd(_mm_setr_pd(events_[j0].time, events_[j1].time), shell_time), now2);
        const __m128d bound = _mm_mul_pd(
            _mm_mul_pd(_mm_set1_pd(1.0 + 1e-9), _mm_mul_pd(_mm_set1_pd(-2.0), b)), until);
        const __m128d zero = _mm_setzero_pd();
        const int keep = _mm_movemask_pd(_mm_and_pd(
            _mm_cmplt_pd(b, zero), _mm_or_pd(_mm_cmple_pd(c, zero), _mm_cmplt_pd(c, bound))));
        approach_[m] = {bs[0], r2s[0], v2s[0], j0};
        m += std::size_t(keep & 1);
        approach_[m] = {bs[1], r2s[1], v2s[1], j1};
        m += std::size_t(keep >> 1);
      }
#endif
      for (std::size_t q = first; q < list.size(); ++q) {
        const std::uint32_t j = list[q];
        const auto [b, r2, v2] = pair_terms<D, decltype(sheared)::value>(
            pos + std::size_t(D) * j, t_[j], vel + std::size_t(D) * j, xk, vk, now_, il, len,
            offset, rate);
        approach_[m] = {b, r2, v2, j};
        m += b < 0.0 ? 1 : 0;  // receding (b ≥ 0): never
      }
    };
    if (rate != 0.0 || offset != 0.0) {
      approaching(std::true_type{});
    } else {
      approaching(std::false_type{});
    }
    for (std::size_t q = 0; q < m; ++q) {
      const auto [b, r2, v2, j] = approach_[q];
      const double sigma = 0.5 * (dk + particles_.diameter[j]);
      // Just collided with each other and still touching: see consider() below.
      if (last == j && partner_[j] == k && r2 <= sigma * sigma * (1.0 + kContactRoundOff)) {
        continue;
      }
      const double c = r2 - sigma * sigma;
      // Only a collision no later than j's own scheduled event: every event re-predicts its
      // particle, so if j's comes first, j predicts this pair again then (and j's velocity may
      // have changed by then). Unscheduled, j's time is +inf.
      const double tj = events_[j].time;
      double dt = 0.0;  // approaching and touching (or overlapping by round-off): now
      if (c > 0.0) {
        // τ ≥ c/(−2b) (the root's denominator is at most −2b): a pair that cannot come before
        // the event found so far (or j's) is rejected before the square root; the margin 1e-9
        // keeps the test on the safe side of the round-off of τ, so what is kept is what was kept.
        if (c >= (1.0 + 1e-9) * (-2.0 * b) * (std::min(e.time, tj) - now_)) continue;
        const double disc = b * b - v2 * c;
        if (disc <= 0.0) continue;  // misses
        dt = c / (-b + std::sqrt(disc));
      }
      if (now_ + dt < e.time && now_ + dt <= tj) {
        e.time = now_ + dt;
        e.j = j;
        e.partner = collisions_of_[j];
        e.type = EventType::kCollision;
      }
    }
  } else {
    auto consider = [&](std::uint32_t j) {
      if (partner_[k] == j && partner_[j] == k && at_contact(k, j)) {
        // Just collided with each other and still touching: only round-off could make them
        // "approach" (at e = 0 they slide), so no new collision in this image; a later approach
        // through another periodic image is predicted as usual once they have separated.
        return;
      }
      const double dt = collision_delay(k, j);
      if (now_ + dt < e.time) {
        e.time = now_ + dt;
        e.j = j;
        e.partner = collisions_of_[j];
        e.type = EventType::kCollision;
      }
    };
    for (std::uint32_t j = 0; j < size(); ++j) {
      if (j != k) consider(j);
    }
  }
  if (e.time == kInf) {
    events_[k].time = kInf;  // what its partners' predictions read
    unschedule(k);
    return;
  }
  schedule(e);
}

template <int D>
void InertialHard<D>::schedule(const Event& e) {
  events_[e.i] = e;
  if (params_.event_queue != EventQueue::kHeap) calendar_.set(e.i, e.time);
  if (params_.event_queue != EventQueue::kCalendar) heap_.set(e.i, e.time);
}

template <int D>
void InertialHard<D>::unschedule(std::uint32_t k) {
  if (params_.event_queue != EventQueue::kHeap) calendar_.erase(k);
  if (params_.event_queue != EventQueue::kCalendar) heap_.erase(k);
}

template <int D>
bool InertialHard<D>::queue_empty() const {
  return params_.event_queue == EventQueue::kHeap ? heap_.empty() : calendar_.empty();
}

template <int D>
void InertialHard<D>::clear_queue() {
  if (params_.event_queue != EventQueue::kHeap) calendar_.clear();
  if (params_.event_queue != EventQueue::kCalendar) heap_.clear();
}

template <int D>
std::uint32_t InertialHard<D>::next_event() {
  switch (params_.event_queue) {
    case EventQueue::kCalendar:
      return calendar_.top();
    case EventQueue::kHeap:
      return heap_.top();
    case EventQueue::kChecked:
      break;
  }
  const std::uint32_t k = calendar_.top(), h = heap_.top();
  if (k != h || calendar_.size() != heap_.size()) {
    std::ostringstream m;
    m.precision(17);
    m << "inertial-hard: the calendar's next event (particle " << k << " at " << calendar_.time(k)
      << ", " << calendar_.size() << " queued) is not the heap's (particle " << h << " at "
      << heap_.time(h) << ", " << heap_.size() << ") at time " << now_;
    throw std::logic_error(m.str());
  }
  return k;
}

template <int D>
void InertialHard<D>::collide(std::uint32_t i, std::uint32_t j) {
  advance_particle(i);
  advance_particle(j);
  int image = 0;
  const Vec<D> r = separation(i, j, image);
  Vec<D> v = particles_.velocity[j] - particles_.velocity[i];
  v[kFlow] -= image * params_.shear_rate * box_.length(kGradient);
  const double distance = r.norm();
  const Vec<D> n = r / distance;
  interval_overlap_ = std::max(interval_overlap_,
                               0.5 * (particles_.diameter[i] + particles_.diameter[j]) - distance);
  // g_n from b = r·v as the prediction computed it, so that its sign is the prediction's (v·n
  // can round to ≥ 0 where r·v < 0 at a vanishing normal velocity, and the pair would be
  // predicted again at once, for ever).
  const double gn = r.dot(v) / distance;
  if (!(gn < 0.0)) {
    // Receding at the predicted contact (the particles were moved since): no collision.
    ++grazing_;
    predict(i);
    predict(j);
    return;
  }
  const bool tc = params_.tc_duration > 0.0 && (now_ - last_collision_[i] < params_.tc_duration ||
                                                now_ - last_collision_[j] < params_.tc_duration);
  double e = tc ? 1.0 : params_.restitution;
  if (!tc && params_.restitution_speed > 0.0 && -gn < params_.restitution_speed) {
    e = 1.0 - (1.0 - params_.restitution) * std::pow(-gn / params_.restitution_speed, 0.75);
  }
  if (tc) ++tc_elastic_;
  const double mi = particles_.mass[i], mj = particles_.mass[j];
  const double mij = mi * mj / (mi + mj);
  const double impulse = -(1.0 + e) * mij * gn;  // on j along n
  particles_.velocity[i] -= (impulse / mi) * n;
  particles_.velocity[j] += (impulse / mj) * n;
  collisional_ += (impulse * r) * n.transpose();
  collision_work_ -= params_.shear_rate * r[kGradient] * impulse * n[kFlow];
  const double q = 0.5 * mij * (1.0 - e * e) * gn * gn;
  dissipated_ += q;
  total_dissipated_ += q;
  if (recording_) {
    Vec<D> v1 = particles_.velocity[j] - particles_.velocity[i];
    v1[kFlow] -= image * params_.shear_rate * box_.length(kGradient);
    log_.push_back({std::min(i, j), std::max(i, j), now_, gn, v1.dot(n), image});
  }
  last_collision_[i] = last_collision_[j] = now_;
  partner_[i] = j;
  partner_[j] = i;
  ++collisions_of_[i];
  ++collisions_of_[j];
  ++collisions_;
  ++interval_collisions_;
  record_recent({std::min(i, j), std::max(i, j), now_, impulse});
  ++window_count_[i];
  ++window_count_[j];
  ++window_collisions_;
  check_collapse();
  if (double(collisions_) > params_.max_collisions) {
    std::ostringstream m;
    m << "inertial-hard: [numerics] max_collisions = " << params_.max_collisions
      << " reached at strain " << box_.strain() << " (time " << now_ << ")";
    const double done = box_.strain() - strain_origin_;
    if (params_.run_strain > 0.0 && done > 0.0) {
      m << "; at " << double(collisions_) / done << " collisions per unit strain the run to strain "
        << params_.run_strain << " would take about "
        << double(collisions_) * params_.run_strain / done << " collisions";
    }
    m << ": lower the strain or raise max_collisions";
    throw EngineError(EngineError::Kind::kInvalid, m.str());
  }
  predict(i);
  predict(j);
}

template <int D>
double InertialHard<D>::contact_window_time() const {
  if (params_.shear_rate > 0.0) return params_.contact_window / params_.shear_rate;
  const double dt = now_ - time0_;
  if (interval_collisions_ == 0 || !(dt > 0.0)) return 0.0;
  return kUnshearedContactWindow * double(size()) * dt / (2.0 * double(interval_collisions_));
}

template <int D>
void InertialHard<D>::record_recent(const RecentCollision& c) {
  const std::size_t n = recent_.size();
  // The entry to be overwritten is the oldest: the ring doubles if it is still in the window.
  if (params_.shear_rate > 0.0 && recent_next_ >= n &&
      recent_[recent_next_ % n].time >= now_ - contact_window_time()) {
    std::vector<RecentCollision> grown(2 * n, RecentCollision{kNobody, kNobody, -kInf, 0.0});
    for (std::uint64_t k = recent_next_ - n; k < recent_next_; ++k)
      grown[k % (2 * n)] = recent_[k % n];
    recent_.swap(grown);
  }
  recent_[recent_next_ % recent_.size()] = c;
  ++recent_next_;
}

template <int D>
void InertialHard<D>::check_collapse() {
  if (double(window_collisions_) < 0.5 * params_.collapse_window * double(size())) return;
  const double duration = now_ - window_start_;
  if (window_duration_ >= 0.0 &&
      (duration == 0.0 || duration < params_.collapse_fraction * window_duration_)) {
    // The particles with the most collisions in the window.
    std::vector<std::uint32_t> order(size());
    for (std::uint32_t k = 0; k < size(); ++k) order[k] = k;
    const std::size_t shown = std::min<std::size_t>(6, size());
    std::partial_sort(order.begin(), order.begin() + shown, order.end(),
                      [&](std::uint32_t a, std::uint32_t b) {
                        return window_count_[a] > window_count_[b] ||
                               (window_count_[a] == window_count_[b] && a < b);
                      });
    std::ostringstream m;
    m << "inertial-hard: inelastic collapse at strain " << box_.strain() << " (time " << now_
      << ", " << collisions_per_particle() << " collisions per particle): " << window_collisions_
      << " collisions in a time " << duration << ", below " << params_.collapse_fraction
      << " of the previous window's " << window_duration_ << "; particles (collisions in the "
      << "window):";
    for (std::size_t a = 0; a < shown && window_count_[order[a]] > 0; ++a) {
      m << (a ? ", " : " ") << order[a] << " (" << window_count_[order[a]] << ")";
    }
    m << " (restitution " << params_.restitution
      << "; the TC model, [model] tc_duration > 0, or a velocity-dependent restitution, "
         "[model] restitution_speed > 0, prevents it)";
    throw EngineError(EngineError::Kind::kCollapse, m.str());
  }
  window_duration_ = duration;
  window_start_ = now_;
  window_collisions_ = 0;
  std::fill(window_count_.begin(), window_count_.end(), 0u);
}

template <int D>
void InertialHard<D>::run(double t_stop, std::uint64_t collision_target) {
  for (;;) {
    const std::uint32_t top = queue_empty() ? kNobody : next_event();
    const double next = top == kNobody ? kInf : events_[top].time;
    // (rebuild_time_ is infinite without shear: never an event, also when t_stop is.)
    if (std::isfinite(rebuild_time_) && rebuild_time_ <= next && rebuild_time_ <= t_stop) {
      set_now(rebuild_time_);
      ++strain_events_;
      rebuild();
      continue;
    }
    if (next > t_stop) break;
    if (next == kInf) {
      throw EngineError(EngineError::Kind::kInvalid,
                        "inertial-hard: no collision is left to happen (every pair recedes) at "
                        "time " +
                            fmt(now_) + ": the collision clock cannot advance");
    }
    // The entry stays at the top: every branch below re-predicts e.i (a collision both
    // partners, a shell event or a re-prediction e.i, a global rebuild everyone), which replaces
    // it in place instead of a removal and an insertion.
    const Event e = events_[top];
    set_now(e.time);
    if (e.type == EventType::kShell) {
      ++shell_events_;
      // On the collision clock nothing else bounds the loop: particles that only recede.
      if (t_stop == kInf && ++rebuilds_without_collision_ > kMaxRebuildsWithoutCollision) {
        throw EngineError(EngineError::Kind::kInvalid,
                          "inertial-hard: no collision in " +
                              std::to_string(kMaxRebuildsWithoutCollision) +
                              " neighbour-list rebuilds (the particles recede) at time " +
                              fmt(now_) + ": the collision clock cannot advance");
      }
      if (params_.pair_search == PairSearch::kAllPairs) {
        advance_particle(e.i);
        disp_[e.i].setZero();
        y_ref_[e.i] = particles_.position[e.i][kGradient];
        predict(e.i);
      } else if (cells_) {
        local_rebuild(e.i);
      } else {
        rebuild();
      }
      continue;
    }
    if (collisions_of_[e.j] != e.partner) {
      ++repredictions_;
      predict(e.i);
      continue;
    }
    rebuilds_without_collision_ = 0;
    collide(e.i, e.j);
    if (collisions_ >= collision_target) break;
  }
}

template <int D>
double InertialHard<D>::kinetic_energy() const {
  double e = 0.0;
  for (std::size_t k = 0; k < size(); ++k) {
    Vec<D> u = particles_.velocity[k];
    u[kFlow] -= params_.shear_rate * particles_.position[k][kGradient];
    e += particles_.mass[k] * u.squaredNorm();
  }
  return 0.5 * e;
}

template <int D>
void InertialHard<D>::start_interval() {
  kinetic0_ = kinetic_energy();
  time0_ = now_;
  strain0_ = box_.strain();
  collisional_.setZero();
  kinetic_.setZero();
  collision_work_ = dissipated_ = 0.0;
  interval_collisions_ = 0;
  interval_overlap_ = 0.0;
  if (needs_rebuild_) {
    set_now(now_);
    rebuild();
    needs_rebuild_ = false;
  }
}

template <int D>
void InertialHard<D>::finish_interval(double t_end) {
  set_now(t_end);
  synchronise();
  // Every listed pair at the sample too (O(N z)): a collision lost between the global rebuilds
  // (none in an unsheared run) shows here, not only the colliding pairs' overlaps.
  interval_overlap_ = std::max(interval_overlap_, max_overlap_now());
  max_overlap_ = interval_overlap_;
  check_overlap();
}

template <int D>
void InertialHard<D>::check_overlap() const {
  if (max_overlap_ > params_.max_overlap) {
    throw EngineError(EngineError::Kind::kOverlap,
                      "inertial-hard: overlap " + fmt(max_overlap_) +
                          " d_s above [numerics] "
                          "max_overlap = " +
                          fmt(params_.max_overlap) + " at strain " + fmt(box_.strain()) +
                          " (lost collisions: a bug, or round-off at e = 0)");
  }
}

template <int D>
double InertialHard<D>::max_overlap_now() const {
  double worst = 0.0;
  auto check = [&](std::uint32_t i, std::uint32_t j) {
    const double sigma = 0.5 * (particles_.diameter[i] + particles_.diameter[j]);
    const double r2 =
        box_.minimum_image(particles_.position[j] - particles_.position[i]).squaredNorm();
    if (r2 < sigma * sigma) worst = std::max(worst, sigma - std::sqrt(r2));
  };
  if (params_.pair_search == PairSearch::kNeighborList && nb_.size() == size()) {
    // A cheap filter first (the minimum image by multiplications, image_norm2): a pair farther
    // than σ (1 + 5e-7) there is farther than σ by box_.minimum_image too (they differ by
    // round-off), so only the near ones are measured as before (the same number).
    std::array<double, D> il{}, len{};
    for (int a = 0; a < D; ++a) il[a] = inverse_length_[a], len[a] = box_.length(a);
    const double offset = box_.offset();
    for (std::uint32_t i = 0; i < size(); ++i) {
      // Each pair once: the partners j > i, kept without a branch (a coin flip each), in order.
      const auto& all = nb_[i];
      if (later_.size() < all.size()) later_.resize(2 * all.size());
      std::size_t kept = 0;
      for (const std::uint32_t j : all) {
        later_[kept] = j;
        kept += j > i ? 1 : 0;
      }
      const std::uint32_t* list = later_.data();
      std::size_t q = 0;
#if defined(__SSE2__)
      // Two pairs at a time (image_norm2 in SSE2 lanes, the same numbers).
      const double* xi = particles_.position[i].data();
      const double di = particles_.diameter[i];
      for (; q + 2 <= kept; q += 2) {
        const std::uint32_t j0 = list[q], j1 = list[q + 1];
        const double* x0 = particles_.position[j0].data();
        const double* x1 = particles_.position[j1].data();
        __m128d dr[D];
        for (int a = 0; a < D; ++a)
          dr[a] = _mm_sub_pd(_mm_setr_pd(x0[a], x1[a]), _mm_set1_pd(xi[a]));
        const __m128d sigma = _mm_mul_pd(
            _mm_set1_pd(0.5), _mm_add_pd(_mm_set1_pd(di), _mm_setr_pd(particles_.diameter[j0],
                                                                      particles_.diameter[j1])));
        const __m128d bound = _mm_mul_pd(_mm_mul_pd(sigma, sigma), _mm_set1_pd(1.0 + 1e-6));
        __m128d d2;
        if (offset == 0.0) {
          // No image shift, and both positions in [0, L) (synchronised, wrapped): along each
          // axis the nearest image is min(|d|, L − |d|), the magnitude of image_norm2's d − n L
          // (exact: L − |d| by Sterbenz's lemma) except within an ulp of |d| = L/2, far beyond
          // σ (the list's box is at least twice its range): the same pairs pass.
          d2 = _mm_setzero_pd();
          for (int a = 0; a < D; ++a) {
            const __m128d d = _mm_andnot_pd(_mm_set1_pd(-0.0), dr[a]);
            const __m128d m = _mm_min_pd(d, _mm_sub_pd(_mm_set1_pd(len[a]), d));
            d2 = a == 0 ? _mm_mul_pd(m, m) : _mm_add_pd(d2, _mm_mul_pd(m, m));
          }
        } else {
          d2 = image_norm2_lanes<D>(dr, il, len, offset);
        }
        const int near = _mm_movemask_pd(_mm_cmplt_pd(d2, bound));
        if (near & 1) check(i, j0);
        if (near & 2) check(i, j1);
      }
#endif
      for (; q < kept; ++q) {
        const std::uint32_t j = list[q];
        const double sigma = 0.5 * (particles_.diameter[i] + particles_.diameter[j]);
        std::array<double, D> dr{};
        for (int a = 0; a < D; ++a) dr[a] = particles_.position[j][a] - particles_.position[i][a];
        if (image_norm2<D>(dr, il, len, offset) < sigma * sigma * (1.0 + 1e-6)) check(i, j);
      }
    }
  } else {
    for (const auto& pr : brute_force_pairs<D>(particles_.position, box_, d_max_))
      check(pr.i, pr.j);
  }
  return worst;
}

template <int D>
void InertialHard<D>::advance_to_strain(double target) {
  if (!(params_.shear_rate > 0.0)) {
    throw EngineError(EngineError::Kind::kInvalid,
                      "inertial-hard: advance_to_strain needs a shear rate > 0 (unsheared runs "
                      "advance on the collision clock)");
  }
  start_interval();
  const double t_stop = (target - strain_origin_) / params_.shear_rate;
  run(t_stop, std::numeric_limits<std::uint64_t>::max());
  finish_interval(t_stop);
  box_.set_strain(target);  // exactly on the target despite round-off in the time
}

template <int D>
void InertialHard<D>::advance_to_collisions(double target) {
  start_interval();
  const double needed = std::ceil(0.5 * target * double(size()) - 1e-9);
  if (needed > double(collisions_)) run(kInf, std::uint64_t(needed));
  finish_interval(now_);
}

template <int D>
void InertialHard<D>::advance_time(double duration) {
  start_interval();
  const double t_stop = now_ + duration;
  run(t_stop, std::numeric_limits<std::uint64_t>::max());
  finish_interval(t_stop);
}

template <int D>
typename InertialHard<D>::EnergyBalance InertialHard<D>::energy_balance() const {
  EnergyBalance b;
  b.shear_work = -params_.shear_rate * kinetic_(kFlow, kGradient) + collision_work_;
  b.dissipated = dissipated_;
  b.kinetic_change = kinetic_energy() - kinetic0_;
  b.residual = b.shear_work - b.dissipated - b.kinetic_change;
  b.scale = b.shear_work != 0.0 ? std::abs(b.shear_work) : kinetic0_ + b.dissipated;
  return b;
}

template <int D>
Snapshot<D> InertialHard<D>::snapshot(unsigned fields) const {
  const std::size_t n = size();
  const double rate = params_.shear_rate, volume = box_.volume();
  Snapshot<D> s;
  s.strain = box_.strain();
  s.time = now_;
  s.shear_rate = rate;
  s.box = box_;
  s.diameter = particles_.diameter;
  s.max_overlap = max_overlap_;
  if (fields & kPositions) s.position = particles_.position;
  VecArray<D> u(n);
  for (std::size_t k = 0; k < n; ++k) {
    u[k] = particles_.velocity[k];
    u[k][kFlow] -= rate * particles_.position[k][kGradient];
  }
  if (fields & (kVelocities | kKineticStress)) {
    s.velocity = particles_.velocity;
    s.nonaffine_velocity = u;
  }
  if (fields & (kMasses | kVelocities)) s.mass = particles_.mass;
  s.kinetic_stress = Mat<D>::Zero();
  for (std::size_t k = 0; k < n; ++k)
    s.kinetic_stress += particles_.mass[k] * u[k] * u[k].transpose();
  s.kinetic_stress /= volume;
  s.collisions = double(collisions_);
  s.dissipated_energy = total_dissipated_;
  const double dt = now_ - time0_, dg = box_.strain() - strain0_;
  const double nan = std::nan("");
  const double nc = double(interval_collisions_);
  // Contacts: the pairs that collided within contact_window mean collision times before now,
  // each with its mean force over the window (its impulses / the window).
  if (interval_collisions_ > 0 && dt > 0.0) {
    const double window = contact_window_time();
    std::vector<RecentCollision> in;
    const std::uint64_t held = std::min<std::uint64_t>(recent_next_, recent_.size());
    for (std::uint64_t a = 0; a < held; ++a) {
      const auto& c = recent_[(recent_next_ - 1 - a) % recent_.size()];
      if (c.time < now_ - window) break;
      in.push_back(c);
    }
    std::sort(in.begin(), in.end(), [](const RecentCollision& a, const RecentCollision& b) {
      return a.i < b.i || (a.i == b.i && a.j < b.j);
    });
    for (std::size_t a = 0; a < in.size();) {
      double impulse = 0.0;
      std::size_t b = a;
      for (; b < in.size() && in[b].i == in[a].i && in[b].j == in[a].j; ++b)
        impulse += in[b].impulse;
      const auto i = in[a].i, j = in[a].j;
      const Vec<D> r = box_.minimum_image(particles_.position[j] - particles_.position[i]);
      const double sigma = 0.5 * (particles_.diameter[i] + particles_.diameter[j]);
      s.contacts.push_back({i, j, r, impulse / window, sigma - r.norm()});
      a = b;
    }
  }
  auto& o = s.engine_observables;
  const Mat<D> sigma =
      dt > 0.0 ? Mat<D>((collisional_ + kinetic_) / (volume * dt)) : Mat<D>(Mat<D>::Zero());
  const double p = sigma.trace() / D, shear = -sigma(kFlow, kGradient);
  const double temperature = dt > 0.0 ? kinetic_.trace() / (double(D) * double(n) * dt) : nan;
  o["pressure"] = dt > 0.0 ? p : nan;
  o["shear_stress"] = dt > 0.0 ? shear : nan;
  o["mu"] = p > 0.0 ? shear / p : nan;
  o["number_density"] = double(n) / volume;
  o["compressibility_factor"] =
      dt > 0.0 && temperature > 0.0 ? p * volume / (double(n) * temperature) : nan;
  o["collision_rate"] = dt > 0.0 ? 2.0 * nc / (double(n) * dt) : nan;
  o["collisions_per_strain"] = dg > 0.0 ? 2.0 * nc / (double(n) * dg) : nan;
  o["energy_dissipated_per_collision"] = nc > 0.0 ? dissipated_ / nc : nan;
  const EnergyBalance b = energy_balance();
  o["energy_balance_residual"] = b.scale > 0.0 ? b.residual / b.scale : 0.0;
  if (p > 0.0) {
    const double rho = particles_.mass[0] / particle_volume<D>(particles_.diameter[0]);
    o["inertial_number"] = rate * mean_diameter(particles_.diameter) * std::sqrt(rho / p);
  }
  return s;
}

template <int D>
std::map<std::string, double> InertialHard<D>::counters() const {
  return {{"collisions", double(collisions_)},
          {"tc_elastic_collisions", double(tc_elastic_)},
          {"shell_events", double(shell_events_)},
          {"strain_events", double(strain_events_)},
          {"stale_events", double(stale_events_)},
          {"repredictions", double(repredictions_)},
          {"grazing_events", double(grazing_)},
          {"neighbor_list_builds", double(rebuilds_)},
          {"time", now_},
          {"dissipated_energy", total_dissipated_}};
}

template <int D>
std::vector<std::string> InertialHard<D>::components() const {
  std::vector<std::string> c{"lees-edwards-box", "event-driven-hard-collisions",
                             params_.event_queue == EventQueue::kHeap ? "binary-heap-event-queue"
                                                                      : "calendar-event-queue"};
  if (params_.pair_search == PairSearch::kNeighborList) {
    c.push_back("verlet-list");
    c.push_back(list_.builds() == 0 || list_.uses_cells() ? "cell-list" : "all-pairs-list");
  } else {
    c.push_back("all-pairs-prediction");
  }
  if (params_.tc_duration > 0.0) c.push_back("tc-model");
  if (params_.restitution_speed > 0.0) c.push_back("velocity-dependent-restitution");
  return c;
}

template <int D>
void InertialHard<D>::save_state(std::ostream& out) const {
  StateWriter w(out);
  write_configuration<D>(w, kName, particles_.position, particles_.diameter, box_);
  w.vec_array<D>(particles_.velocity);
  w.vector(last_collision_);
  w.value(static_cast<std::uint64_t>(partner_.size()));
  for (auto k : partner_) w.value(k);
  for (auto k : window_count_) w.value(k);
  for (double x : {now_, strain_origin_, kinetic0_, time0_, strain0_, collision_work_, dissipated_,
                   window_start_, window_duration_, total_dissipated_, max_overlap_}) {
    w.value(x);
  }
  for (int a = 0; a < D; ++a) {
    for (int b = 0; b < D; ++b) w.value(collisional_(a, b)), w.value(kinetic_(a, b));
  }
  for (std::uint64_t x :
       {interval_collisions_, window_collisions_, recent_next_, collisions_, tc_elastic_,
        shell_events_, strain_events_, stale_events_, repredictions_, grazing_, rebuilds_}) {
    w.value(x);
  }
  w.value(static_cast<std::uint64_t>(recent_.size()));
  for (const auto& r : recent_) w.value(r.i), w.value(r.j), w.value(r.time), w.value(r.impulse);
  // The event machinery as it stands (the lists, shells, cells and the heap), so that a run
  // continues with the same numbers whether or not it is resumed from here.
  w.value(needs_rebuild_);
  w.value(cells_);
  for (double x : {rebuild_time_, global_time_, cell_tilt_}) w.value(x);
  w.value(rebuilds_without_collision_);
  w.vec_array<D>(disp_);
  w.vector(y_ref_);
  for (const auto& c : centre_) {
    for (int a = 0; a < D; ++a) w.value(c.x[a]);
    w.value(c.time);
  }
  for (std::size_t k = 0; k < size(); ++k) w.value(event_id_[k]), w.value(collisions_of_[k]);
  auto lists = [&](const std::vector<std::vector<std::uint32_t>>& v) {
    w.value(static_cast<std::uint64_t>(v.size()));
    for (const auto& l : v) {
      w.value(static_cast<std::uint64_t>(l.size()));
      for (auto x : l) w.value(x);
    }
  };
  lists(nb_);
  lists(cell_members_);
  for (int a = 0; a < D; ++a) w.value(cell_count_[a]);
  w.value(static_cast<std::uint64_t>(cell_of_.size()));
  for (int c : cell_of_) w.value(c);
  // The scheduled events, in particle order (the queue is rebuilt from them on load; its pops
  // depend only on the events' (time, particle) order, not on how it holds them).
  std::vector<Event> queued;
  for (std::uint32_t k = 0; k < size(); ++k) {
    const bool in =
        params_.event_queue == EventQueue::kHeap ? heap_.contains(k) : calendar_.contains(k);
    if (in) queued.push_back(events_[k]);
  }
  w.value(static_cast<std::uint64_t>(queued.size()));
  for (const auto& e : queued) {
    w.value(e.time), w.value(e.i), w.value(e.j), w.value(e.id), w.value(e.partner);
    w.value(static_cast<std::uint8_t>(e.type));
  }
}

template <int D>
void InertialHard<D>::load_state(std::istream& in) {
  StateReader r(in);
  try {
    read_configuration<D>(r, kName, particles_.position, particles_.diameter, box_);
    r.finite_vec_array<D>(particles_.velocity, "velocities");
    r.vector(last_collision_);
    if (r.value<std::uint64_t>() != size() || last_collision_.size() != size() ||
        particles_.velocity.size() != size()) {
      throw std::runtime_error("checkpoint: particle count differs from the scene");
    }
    for (auto& k : partner_) k = r.value<std::uint32_t>();
    for (auto& k : window_count_) k = r.value<std::uint32_t>();
    for (double* x :
         {&now_, &strain_origin_, &kinetic0_, &time0_, &strain0_, &collision_work_, &dissipated_,
          &window_start_, &window_duration_, &total_dissipated_, &max_overlap_}) {
      *x = r.finite("a time, strain or energy of the engine");
    }
    for (int a = 0; a < D; ++a) {
      for (int b = 0; b < D; ++b) {
        collisional_(a, b) = r.finite("the collisional stress");
        kinetic_(a, b) = r.finite("the kinetic stress");
      }
    }
    for (std::uint64_t* x : {&interval_collisions_, &window_collisions_, &recent_next_,
                             &collisions_, &tc_elastic_, &shell_events_, &strain_events_,
                             &stale_events_, &repredictions_, &grazing_, &rebuilds_}) {
      *x = r.value<std::uint64_t>();
    }
    recent_.resize(r.count(2 * sizeof(std::uint32_t) + 2 * sizeof(double)));
    if (recent_.empty())
      throw std::runtime_error("checkpoint: an empty ring of recent collisions (corrupt)");
    for (auto& c : recent_) {
      c.i = r.value<std::uint32_t>();
      c.j = r.value<std::uint32_t>();
      c.time = r.value<double>();
      c.impulse = r.value<double>();
      const bool empty = c.i == kNobody && c.j == kNobody;  // a slot of the ring not yet used
      if (!empty && (c.i >= size() || c.j >= size() || c.i == c.j)) {
        throw std::runtime_error("checkpoint: a recent collision names particles " +
                                 std::to_string(c.i) + " and " + std::to_string(c.j) + " of " +
                                 std::to_string(size()) + " (corrupt)");
      }
    }
  } catch (const std::runtime_error& e) {
    throw EngineError(EngineError::Kind::kInvalid, e.what());
  }
  std::fill(t_.begin(), t_.end(), now_);
  try {
    needs_rebuild_ = r.value<bool>();
    cells_ = r.value<bool>();
    rebuild_time_ = r.not_nan("the list's rebuild time");  // +inf: never (unsheared)
    global_time_ = r.finite("the time of the last global update");
    cell_tilt_ = r.finite("the cells' tilt");
    // The box's strain is the strain at the state's time (a sample's target, to the round-off of
    // (target − origin)/ε̇ · ε̇, a few 1e-16 relative; 1e-9 leaves seven orders of margin): a time
    // far from it would put the box at a strain no run reaches.
    if (params_.shear_rate > 0.0 &&
        !(std::abs(box_.strain() - strain_at(now_)) <= 1e-9 * (1.0 + std::abs(box_.strain())))) {
      throw std::runtime_error("checkpoint: the time " + fmt(now_) + " is not the box's strain " +
                               fmt(box_.strain()) + " (corrupt)");
    }
    // What every saved state holds (a sample ends at now_ after every event and rebuild up to
    // it): a clock that stepped back would drift every particle backwards, and a rebuild time in
    // the past would be taken again and again without the clock moving.
    if (!(rebuild_time_ > now_) || !(global_time_ <= now_)) {
      throw std::runtime_error("checkpoint: a list rebuild time " + fmt(rebuild_time_) +
                               " or last global update " + fmt(global_time_) +
                               " not after and before the time " + fmt(now_) + " (corrupt)");
    }
    rebuilds_without_collision_ = r.value<std::uint64_t>();
    r.finite_vec_array<D>(disp_, "displacements since the list was built");
    r.vector(y_ref_);
    if (disp_.size() != size() || y_ref_.size() != size()) {
      throw std::runtime_error("checkpoint: particle count differs from the scene");
    }
    for (auto& c : centre_) {
      for (int a = 0; a < D; ++a) c.x[a] = r.finite("a shell centre");
      c.time = r.finite("a shell centre's time");
    }
    for (std::size_t k = 0; k < size(); ++k) {
      event_id_[k] = r.value<std::uint64_t>();
      collisions_of_[k] = r.value<std::uint64_t>();
    }
    // Every count checked against the bytes left (StateReader::count) and every particle index
    // against N before it is used: a corrupt checkpoint is refused, never read out of bounds
    // (fuzz/checkpoint_mutation_test.cpp).
    const auto corrupt = [&](const std::string& what) {
      return std::runtime_error("checkpoint: " + what + " (corrupt)");
    };
    auto lists = [&](std::vector<std::vector<std::uint32_t>>& v) {
      v.assign(r.count(sizeof(std::uint64_t)), {});
      for (auto& l : v) {
        l.resize(r.count(sizeof(std::uint32_t)));
        for (auto& x : l) {
          x = r.value<std::uint32_t>();
          if (x >= size())
            throw corrupt("a list names particle " + std::to_string(x) + " of " +
                          std::to_string(size()));
        }
      }
    };
    lists(nb_);
    if (nb_.size() != size())
      throw corrupt(std::to_string(nb_.size()) + " neighbour lists for " + std::to_string(size()) +
                    " particles");
    lists(cell_members_);
    for (int a = 0; a < D; ++a) cell_count_[a] = r.value<int>();
    cell_of_.resize(r.count(sizeof(int)));
    for (int& c : cell_of_) c = r.value<int>();
    if (cells_) {  // the cells are in use: their layout as build_cells() makes it
      std::uint64_t total = 1;
      for (int a = 0; a < D; ++a) {
        if (cell_count_[a] < 3 || cell_count_[a] > (1 << 20))
          throw corrupt("a cell count of " + std::to_string(cell_count_[a]));
        total *= static_cast<std::uint64_t>(cell_count_[a]);
      }
      if (cell_members_.size() != total || cell_of_.size() != size())
        throw corrupt("a cell layout that does not match its counts");
      for (const int c : cell_of_) {
        if (c < 0 || static_cast<std::uint64_t>(c) >= total)
          throw corrupt("a particle in cell " + std::to_string(c));
      }
      fill_cell_neighbours();
    }
    std::vector<Event> queued(
        r.count(sizeof(double) + 2 * sizeof(std::uint32_t) + 2 * sizeof(std::uint64_t) + 1));
    for (auto& e : queued) {
      e.time = r.value<double>();
      e.i = r.value<std::uint32_t>();
      e.j = r.value<std::uint32_t>();
      e.id = r.value<std::uint64_t>();
      e.partner = r.value<std::uint64_t>();
      const auto type = r.value<std::uint8_t>();
      // A collision names its partner (run() indexes by it); a shell event may name nobody.
      const bool collision = type == static_cast<std::uint8_t>(EventType::kCollision);
      if (type > static_cast<std::uint8_t>(EventType::kShell) ||
          (e.j >= size() && (collision || e.j != kNobody))) {
        throw corrupt("an event of type " + std::to_string(type) + " with partner " +
                      std::to_string(e.j));
      }
      e.type = static_cast<EventType>(type);
    }
    // One entry per particle (its latest prediction): drop any stale one (a state from the
    // lazily invalidated heap of older builds), then queue them. The queue's pops depend only
    // on the (time, particle) order of its events, so the run continues as it would have.
    clear_queue();
    // An unscheduled particle's event time is +inf (predict() bounds its partners' collisions
    // by it), as in the run that saved this.
    for (auto& e : events_) e.time = kInf;
    for (const Event& e : queued) {
      if (e.i >= size() || e.id != event_id_[e.i]) continue;
      // The latest prediction of a particle comes after the time of the state (the sample took
      // every event up to it); one before it would set the clock back.
      if (!(e.time > now_)) {
        throw corrupt("particle " + std::to_string(e.i) + "'s event at time " + fmt(e.time) +
                      ", not after the state's time " + fmt(now_));
      }
      schedule(e);
    }
  } catch (const std::runtime_error& e) {
    throw EngineError(EngineError::Kind::kInvalid, e.what());
  }
  // The box's strain is the saved one (a target exactly); the events are predicted anew at the
  // start of the next advance, as in the run that saved this.
}

template class InertialHard<2>;
template class InertialHard<3>;

}  // namespace jamscale::sim
