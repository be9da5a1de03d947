#include "engines/overdamped_hard/overdamped_hard.hpp"

#include <algorithm>
#include <cassert>
#include <cmath>
#include <limits>
#include <sstream>
#include <string>

#include "jamscale/sim/state_io.hpp"

namespace jamscale::sim {

namespace {

constexpr const char* kName = "overdamped-hard";
// The solver's pattern: the pairs with gaps below this (units of d_s) when it is set. Wide enough
// that a pair takes several steps to cross it and close (a step moves a particle by at most
// step_displacement = 3e-3 non-affinely), so analyses are rare against events; narrow enough that
// the pattern adds little fill beyond the contacts, whose candidates not in contact are explicit
// zeros in every factor and solve (docs/benchmarks.md has the measurements that chose it).
constexpr double kPatternWindow = 0.015;
// The window at this smallest diameter and contact gap (at least twice the gap).
double pattern_window_of(double d_small, double contact_gap) {
  return std::max(kPatternWindow * d_small, 2.0 * contact_gap);
}
// Shorter retries of a step whose restoration failed (a quarter each: second-order gap errors
// shrink sixteenfold), before the engine gives up.
constexpr int kMaxStepRetries = 6;
// The checkpoint layout with named fields (the layout before it had them positional).
constexpr const char* kNamedFields = "named-fields";

std::string pair_text(std::uint32_t i, std::uint32_t j) {
  return "particles " + std::to_string(i) + " and " + std::to_string(j);
}

}  // namespace

// One row per counter: its name (a key of counters(), i.e. of summary.json's events, and of the
// checkpoint) and its field. The order is the checkpoint's.
template <int D>
struct OverdampedHard<D>::CounterRow {
  const char* name;
  bool reported;  ///< a key of counters() (active_set_solves equals active_set_iterations)
  std::uint64_t& (*field)(Counters&);
};

template <int D>
const typename OverdampedHard<D>::CounterRow OverdampedHard<D>::kCounterTable[] = {
    {"steps", true, [](Counters& c) -> std::uint64_t& { return c.steps; }},
    {"closing_steps", true, [](Counters& c) -> std::uint64_t& { return c.closing_steps; }},
    {"projections", true, [](Counters& c) -> std::uint64_t& { return c.contact.projections; }},
    {"active_set_iterations", true, [](Counters& c) -> std::uint64_t& { return c.contact.active_set_iterations; }},
    {"active_set_solves", false, [](Counters& c) -> std::uint64_t& { return c.contact.active_set_solves; }},
    {"contacts_opened", true, [](Counters& c) -> std::uint64_t& { return c.contacts_opened; }},
    {"contacts_closed", true, [](Counters& c) -> std::uint64_t& { return c.contacts_closed; }},
    {"refinements", true, [](Counters& c) -> std::uint64_t& { return c.contact.refinements; }},
    {"regularized_solves", true, [](Counters& c) -> std::uint64_t& { return c.contact.regularized_solves; }},
    {"inexact_restorations", true, [](Counters& c) -> std::uint64_t& { return c.contact.inexact_restorations; }},
    {"retried_steps", true, [](Counters& c) -> std::uint64_t& { return c.retried_steps; }},
    {"regularized_active_sets", true,
     [](Counters& c) -> std::uint64_t& { return c.contact.regularized_active_sets; }},
    {"stale_factor_solves", true, [](Counters& c) -> std::uint64_t& { return c.contact.stale_factor_solves; }},
    {"stale_factor_failures", true, [](Counters& c) -> std::uint64_t& { return c.contact.stale_factor_failures; }},
    {"restoration_factorizations", true,
     [](Counters& c) -> std::uint64_t& { return c.contact.restoration_factorizations; }},
    {"exact_factor_cg_failures", true,
     [](Counters& c) -> std::uint64_t& { return c.contact.exact_factor_cg_failures; }},
};

double listed_gap_guard(const OverdampedHardParams& params, double d_small, double d_max) {
  const double reach = landing_reach(params.step_displacement, d_small, d_max, params.skin);
  return std::max(pattern_window_of(d_small, params.contact_gap), reach + 0.5 * params.contact_gap);
}

template <int D>
OverdampedHard<D>::OverdampedHard(Particles<D> particles, LeesEdwardsBox<D> box, const OverdampedHardParams& params)
    : particles_(std::move(particles)),
      box_(box),
      params_(params),
      barostat_{params.target_pressure, params.pressure_relaxation_strain, params.shear_rate},
      cutoff_(*std::max_element(particles_.diameter.begin(), particles_.diameter.end())),
      neighbors_(cutoff_, params.skin),
      cache_(make_contact_solver<D>(params.solver), params.factor) {
  if (!(params.shear_rate > 0.0)) {
    throw EngineError(EngineError::Kind::kInvalid, "overdamped-hard: shear rate must be > 0");
  }
  if (params.pressure_control && !(params.target_pressure > 0.0)) {
    throw EngineError(EngineError::Kind::kInvalid, "overdamped-hard: target pressure must be > 0");
  }
  d_small_ = *std::min_element(particles_.diameter.begin(), particles_.diameter.end());
  d_mean_ = mean_diameter(particles_.diameter);
  lcp_settings_.drag = params.drag;
  lcp_settings_.dilation.on = params.pressure_control;
  lcp_settings_.force_floor = params.drag * params.shear_rate * d_small_;
  lcp_settings_.rate_floor = params.shear_rate * d_small_;
  lcp_settings_.engine = kName;
  restoration_settings_.drag = params.drag;
  restoration_settings_.box_scale = params.pressure_control;
  restoration_settings_.max_overlap = params.max_overlap;
  restoration_settings_.contact_gap = params.contact_gap;
  restoration_settings_.d_small = d_small_;
  restoration_settings_.engine = kName;
  // The contact solver's pattern, the touching pairs and the landing search read only listed
  // pairs: every pair within `guard` of contact must be listed at every step, not only the
  // overlapping ones the list's rule guarantees. A list of cutoff d_max + guard and skin
  // skin − guard has the same range and is rebuilt before any pair not listed can come within
  // d_max + guard.
  const double guard = listed_gap_guard(params, d_small_, cutoff_);
  if (!(guard < params.skin)) {
    std::ostringstream m;
    m << "overdamped-hard: [numerics] skin = " << params.skin << " is too thin: the pairs within " << guard
      << " d_s of contact (the contact pattern's window, a step's landing reach) must stay listed; accepted: skin > "
      << guard << " (or a smaller step_displacement)";
    throw EngineError(EngineError::Kind::kInvalid, m.str());
  }
  neighbors_ = NeighborList<D>(cutoff_ + guard, params.skin - guard);
  for (auto& r : particles_.position) box_.wrap(r);
  try {
    neighbors_.build(particles_.position, box_);
  } catch (const std::invalid_argument& e) {
    throw EngineError(EngineError::Kind::kInvalid,
                      std::string("overdamped-hard: ") + e.what() + ": too few particles for this box");
  }
}

template <int D>
double OverdampedHard<D>::pattern_window() const {
  return pattern_window_of(d_small_, params_.contact_gap);
}

template <int D>
void OverdampedHard<D>::geometry(ContactGeometry<D>& g) const {
  neighbors_.update(particles_.position, box_);
  scan_contacts<D>(neighbors_.pairs(), particles_.position, particles_.diameter, box_, pattern_window(),
                   params_.contact_gap, g, near_);
  // The solver's pattern must hold every touching pair; when one has come from beyond the window
  // the pattern is set again to the pairs now within it (one symbolic analysis).
  cache_.cover(g.touching, near_, particles_.size());
}

template <int D>
const typename OverdampedHard<D>::Solution& OverdampedHard<D>::solve_now() const {
  if (!solution_valid_) {
    ContactGeometry<D> g;
    geometry(g);
    solve_at(g);
  }
  return solution_;
}

template <int D>
const typename OverdampedHard<D>::Solution& OverdampedHard<D>::solve_at(const ContactGeometry<D>& g) const {
  const std::size_t nt = g.touching.size();
  const double rate = params_.shear_rate;
  const double omega = box_.volume();
  // The complementarity problem's data: normals, affine closing rates g_c = ε̇ n_x r_y, and the
  // dilation columns a_c = |r_c|/d.
  std::vector<Vec<D>> normal(nt);
  std::vector<double> g_aff(nt), a(nt);
  for (std::size_t t = 0; t < nt; ++t) {
    const double len = g.r[t].norm();
    normal[t] = g.r[t] / len;
    g_aff[t] = rate * normal[t][kFlow] * g.r[t][kGradient];
    a[t] = len / D;
  }
  if (params_.pressure_control) {
    lcp_settings_.dilation.drag = barostat_.dilation_drag(omega);
    lcp_settings_.dilation.drive = omega * params_.target_pressure;
  }
  lcp_settings_.strain = box_.strain();
  LcpSolution<D> lcp;
  ActiveSetLcp<D>(cache_, counters_.contact)
      .solve({g.touching, normal, g_aff, a, active_, particles_.size()}, lcp_settings_, lcp);
  Solution& s = solution_;
  const std::size_t na = lcp.active.size();
  s.active.resize(na);
  s.branch.resize(na);
  s.force = std::move(lcp.force);
  double virial = 0.0, shear = 0.0;
  for (std::size_t k = 0; k < na; ++k) {
    const std::size_t t = lcp.active[k];
    s.active[k] = g.touching[t];
    s.branch[k] = g.r[t];
    virial += s.force[k] * g.r[t].norm();
    shear -= s.force[k] * g.r[t][kFlow] * normal[t][kGradient];
  }
  s.nonaffine = std::move(lcp.response);
  s.volume_rate = lcp.volume_rate;
  s.pressure = virial / (D * omega);
  s.shear_stress = shear / omega;
  s.max_overlap = std::max(0.0, -g.min_gap);
  s.min_active_gap_rate = lcp.min_rate;
  s.worst_i = g.worst_i;
  s.worst_j = g.worst_j;
  active_ = s.active;
  solution_valid_ = true;
  return s;
}

template <int D>
void OverdampedHard<D>::fail_overlap(double overlap, std::uint32_t i, std::uint32_t j) const {
  std::ostringstream m;
  m << "overdamped-hard: overlap " << overlap << " d_s of " << pair_text(i, j)
    << " exceeds numerics.max_overlap = " << params_.max_overlap << " at strain " << box_.strain()
    << " (lower numerics.step_displacement, or start from a state without overlaps)";
  throw EngineError(EngineError::Kind::kOverlap, m.str());
}

template <int D>
void OverdampedHard<D>::project(const std::vector<Pair>& pairs, const HeldGaps& held) {
  GapRestoration<D>(cache_, counters_.contact)
      .restore(pairs, held, particles_.diameter, particles_.position, box_, restoration_settings_);
}

template <int D>
void OverdampedHard<D>::check_power_balance(const Solution& s) {
  // Power balance of this instant (constant volume: Ω σ ε̇ = ξ Σ|U|²; under pressure control the
  // barostat adds ξ_Ω ė² + p_t Ω ė). Relative to the largest of its terms: while the box compacts
  // p_t Ω ė < 0 cancels most of the rest, and the cancelling sum is no scale for round-off.
  const double omega = box_.volume();
  double diss = 0.0;
  for (const auto& v : s.nonaffine) diss += params_.drag * v.squaredNorm();
  const double inj = omega * s.shear_stress * params_.shear_rate;
  double scale = std::max(std::abs(inj), diss);
  if (params_.pressure_control) {
    const Barostat::PowerTerms p = barostat_.power_balance_terms(omega, s.volume_rate);
    diss += p.damping + p.work;
    scale = std::max({scale, p.damping, std::abs(p.work)});
  }
  if (scale > 0) max_power_residual_ = std::max(max_power_residual_, std::abs(inj - diss) / scale);
}

template <int D>
void OverdampedHard<D>::trace_point(const Solution& s) {
  double u2 = 0.0;
  for (const auto& v : s.nonaffine) u2 += v.squaredNorm();
  trace_.push_back({box_.strain(), std::sqrt(u2 / double(particles_.size())) / (params_.shear_rate * d_mean_),
                    closed_since_trace_});
  closed_since_trace_ = false;
}

template <int D>
Landing OverdampedHard<D>::plan_step(const Solution& s, double max_dt) const {
  const double rate = params_.shear_rate;
  double umax = 0.0;
  for (const auto& v : s.nonaffine) umax = std::max(umax, v.norm());
  const double dt = params_.step_displacement * d_small_ / (umax + rate * cutoff_ + std::abs(s.volume_rate) * cutoff_);
  // Where the pattern window holds the landing reach (the default: 0.010 against 0.015 d_s), the
  // pairs within it at the last geometry (this configuration's) are the only candidates, and the
  // same landing is found as over the whole list, for a fraction of the pairs.
  const double reach = landing_reach(params_.step_displacement, d_small_, cutoff_, params_.skin);
  const std::vector<Pair>& candidates =
      reach + 0.5 * params_.contact_gap < pattern_window() ? near_ : neighbors_.pairs();
  Landing landing = first_closing<D>(candidates, particles_.position, particles_.diameter, box_, s.nonaffine, rate,
                                     s.volume_rate / D, params_.contact_gap, dt);
  if (landing.dt >= max_dt) {
    landing.dt = max_dt;
    landing.closing = false;
  }
  return landing;
}

template <int D>
bool OverdampedHard<D>::step_targets(const Solution& s, HeldGaps& held, HeldGaps& now) const {
  // The target gaps: those the contacts joined at (held_), the current gap for the pairs that
  // joined at this solve. Both lists sorted: a merge.
  const auto& restore = s.active;
  held.resize(restore.size());
  now.resize(restore.size());
  bool rejoined = false;  // a target differs from the gap the contact has now
  for (std::size_t k = 0, q = 0; k < restore.size(); ++k) {
    const Pair& p = restore[k];
    now[k] = {p, s.branch[k].norm() - 0.5 * (particles_.diameter[p.i] + particles_.diameter[p.j])};
    while (q < held_.size() && held_[q].first < p) ++q;
    held[k] = q < held_.size() && held_[q].first == p ? held_[q] : now[k];
    rejoined = rejoined || held[k].second != now[k].second;
  }
  return rejoined;
}

template <int D>
void OverdampedHard<D>::restore_new_overlaps(std::vector<Pair>& pairs, const HeldGaps& held, ContactGeometry<D>& g) {
  for (int round = 1;; ++round) {
    geometry(g);
    std::vector<Pair> joined;  // pairs (sorted) stays searchable while this is filled
    for (std::size_t t = 0; t < g.touching.size(); ++t) {
      if (g.gap[t] < -kRestorationTolerance && !std::binary_search(pairs.begin(), pairs.end(), g.touching[t])) {
        joined.push_back(g.touching[t]);
      }
    }
    const std::size_t added = joined.size();
    if (added == 0) return;
    // Usually none: a sorted merge of the few that joined.
    std::sort(joined.begin(), joined.end());
    pairs.insert(pairs.end(), joined.begin(), joined.end());
    std::inplace_merge(pairs.begin(), pairs.end() - std::ptrdiff_t(added), pairs.end());
    if (round > kMaxRestorationPasses) {
      throw RestoreFailure("overdamped-hard: restoring the contacts keeps creating overlaps at strain " +
                           std::to_string(box_.strain()));
    }
    project(pairs, held);
  }
}

template <int D>
double OverdampedHard<D>::advance_and_restore(const Solution& s, double dt, HeldGaps& held, HeldGaps& now,
                                              bool rejoined, ContactGeometry<D>& g) {
  const double rate = params_.shear_rate;
  const double dil = s.volume_rate / D;
  const VecArray<D> nonaffine = s.nonaffine;  // s is invalidated by the geometry below
  const std::vector<Pair> restore = s.active;
  const VecArray<D> position0 = particles_.position;
  const LeesEdwardsBox<D> box0 = box_;
  for (int attempt = 0;; ++attempt) {
    try {
      // Forward Euler: affine shear, non-affine motion and dilation.
      const double scale = std::exp(dil * dt);
      for (std::size_t i = 0; i < particles_.size(); ++i) {
        Vec<D>& r = particles_.position[i];
        const Vec<D> v = box_.affine_velocity(r, rate) + nonaffine[i];
        r = scale * r + dt * v;
      }
      box_.scale(scale);
      box_.set_strain(box_.strain() + rate * dt);
      for (auto& r : particles_.position) box_.wrap(r);
      // The step's contacts are restored first, without looking at the configuration before (no
      // pair overlaps after the Euler step in nearly every step); then the pairs the Euler step
      // or the restoration pushed into overlap join them.
      std::vector<Pair> pairs = restore;
      project(pairs, held);
      restore_new_overlaps(pairs, held, g);
      return dt;
    } catch (const RestoreFailure& e) {
      if (attempt == kMaxStepRetries) throw EngineError(EngineError::Kind::kUnstable, e.what());
      particles_.position = position0;
      box_ = box0;
      ++counters_.retried_steps;
      // The gaps the contacts joined at can be out of reach together where they carry a state
      // of self-stress (the network has moved since): the step is first retried with the gaps
      // they have now as targets, which the configuration satisfies, then shorter.
      if (rejoined) {
        held = now;
        rejoined = false;
      } else {
        dt *= 0.25;
      }
    }
  }
}

template <int D>
void OverdampedHard<D>::step(double max_dt) {
  const Solution& s = solve_now();
  assert(s.nonaffine.size() == particles_.size() && s.force.size() == s.active.size());
  if (s.max_overlap > params_.max_overlap) fail_overlap(s.max_overlap, s.worst_i, s.worst_j);
  check_power_balance(s);
  if (trace_on_) trace_point(s);
  Landing landing = plan_step(s, max_dt);
  const std::vector<Pair> before = active_;
  HeldGaps held, now;
  const bool rejoined = step_targets(s, held, now);
  const std::uint64_t inexact_before = counters_.contact.inexact_restorations;
  solution_valid_ = false;
  ContactGeometry<D> g;  // of the configuration the step ends in: the next solve's
  const double dt = advance_and_restore(s, landing.dt, held, now, rejoined, g);
  // An inexact restoration (gaps that cannot all close together) leaves its pairs where it could:
  // they are held there from now on, rather than pulled at again every step.
  if (counters_.contact.inexact_restorations == inexact_before) {
    held_ = std::move(held);
  } else {
    held_.clear();
  }
  if (landing.closing && dt < max_dt) ++counters_.closing_steps;
  time_ += dt;
  ++counters_.steps;
  if (!std::isfinite(box_.strain()) || !std::isfinite(particles_.position[0][0])) {
    throw EngineError(EngineError::Kind::kUnstable, "overdamped-hard: non-finite state at strain " +
                                                        std::to_string(box_.strain()));
  }
  // Events: the active set of the next solve (from the last geometry of the step, the
  // configuration it ends in) against this one. The pair the step landed joins the warm start:
  // it ends touching and loaded in most closing steps, which saves the active-set iteration that
  // would find it.
  assert(std::is_sorted(active_.begin(), active_.end()));
  if (landing.closing) {
    const auto at = std::lower_bound(active_.begin(), active_.end(), landing.pair);
    if (at == active_.end() || !(*at == landing.pair)) active_.insert(at, landing.pair);
  }
  const Solution& next = solve_at(g);
  std::vector<Pair> diff;
  std::set_difference(before.begin(), before.end(), next.active.begin(), next.active.end(), std::back_inserter(diff));
  counters_.contacts_opened += diff.size();
  diff.clear();
  std::set_difference(next.active.begin(), next.active.end(), before.begin(), before.end(), std::back_inserter(diff));
  counters_.contacts_closed += diff.size();
  if (!diff.empty()) closed_since_trace_ = true;
}

template <int D>
void OverdampedHard<D>::advance_to_strain(double target) {
  while (box_.strain() < target) {
    const double remaining = (target - box_.strain()) / params_.shear_rate;
    step(remaining);
    if (target - box_.strain() <= 1e-14 * std::max(1.0, std::abs(target))) {
      box_.set_strain(target);  // land exactly on the target despite round-off in the sum
      solution_valid_ = false;
      break;
    }
  }
}

template <int D>
Snapshot<D> OverdampedHard<D>::snapshot(unsigned fields) const {
  Snapshot<D> out;
  out.strain = box_.strain();
  out.time = time_;
  out.shear_rate = params_.shear_rate;
  out.box = box_;
  out.diameter = particles_.diameter;
  out.drag = params_.drag;
  if (fields & kPositions) out.position = particles_.position;
  if (fields == kPositions) return out;  // no solve: also usable on a jammed state
  const Solution& s = solve_now();
  out.max_overlap = s.max_overlap;
  out.volume_rate = s.volume_rate;
  if (fields & kVelocities) {
    out.nonaffine_velocity = s.nonaffine;
    out.velocity.resize(particles_.size());
    const double dil = s.volume_rate / D;
    for (std::size_t i = 0; i < particles_.size(); ++i) {
      out.velocity[i] = box_.affine_velocity(particles_.position[i], params_.shear_rate) +
                        dil * particles_.position[i] + s.nonaffine[i];
    }
  }
  if (fields & kContacts) {
    const auto& d = particles_.diameter;
    for (std::size_t k = 0; k < s.active.size(); ++k) {
      if (!(s.force[k] > 0.0)) continue;
      const Pair& p = s.active[k];
      const double overlap = 0.5 * (d[p.i] + d[p.j]) - s.branch[k].norm();
      out.contacts.push_back({p.i, p.j, s.branch[k], s.force[k], std::max(0.0, overlap)});
    }
  }
  return out;
}

template <int D>
std::map<std::string, double> OverdampedHard<D>::counters() const {
  std::map<std::string, double> out;
  for (const CounterRow& row : kCounterTable) {
    if (row.reported) out[row.name] = double(row.field(counters_));
  }
  const ContactSolver<D>& solver = cache_.solver();
  out["factorizations"] = double(solver.factorizations());
  out["symbolic_analyses"] = double(solver.analyses());
  out["row_updates"] = double(solver.row_updates());
  out["solves"] = double(solver.solves());
  out["factor_flops_per_entry"] = solver.flops_per_entry();
  out["largest_gap_restored"] = counters_.contact.largest_gap_restored;
  out["power_balance_residual_max"] = max_power_residual_;
  out["neighbor_list_builds"] = double(neighbors_.builds());
  out["time"] = time_;
  return out;
}

template <int D>
std::vector<std::string> OverdampedHard<D>::components() const {
  std::vector<std::string> c{"lees-edwards-box", "verlet-list", "hard-contact-solver",
                             cache_.solver().name() == "cholmod" ? "cholmod-contact-factor" : "dense-contact-factor",
                             "event-bounded-euler-integrator", "gap-projection"};
  c.push_back(neighbors_.uses_cells() ? "cell-list" : "all-pairs-list");
  if (params_.pressure_control) c.push_back("implicit-dilation-barostat");
  return c;
}

// ---------------------------------------------------------------------------------------------
// The checkpoint. After the configuration, the fields of checkpoint_fields() in its order, each
// preceded by its name (a mismatch is reported, not read as another field). Checkpoints of
// earlier builds have the same fields in the same order without names, the held gaps (appended
// later) behind their name and optional.

template <int D>
template <class Self, class Pattern, class Visit>
void OverdampedHard<D>::checkpoint_fields(Self& self, Pattern& pattern, Visit&& visit) {
  visit("time", self.time_);
  // The warm start of the next solve and the solver's pattern: after restart_point() the run
  // continues from exactly these, resumed or not.
  visit("warm_start", self.active_);
  visit("pattern", pattern);
  for (const CounterRow& row : kCounterTable) visit(row.name, row.field(self.counters_));
  visit("power_balance_residual_max", self.max_power_residual_);
  visit("largest_gap_restored", self.counters_.contact.largest_gap_restored);
  visit("closed_since_trace", self.closed_since_trace_);
  visit("held-gaps", self.held_);
}

namespace {

struct FieldWriter {
  StateWriter& w;
  template <class T>
  void operator()(const char* name, const T& x) {
    w.tag(name);
    w.value(x);
  }
  void operator()(const char* name, const std::vector<Pair>& list) {
    w.tag(name);
    w.value(static_cast<std::uint64_t>(list.size()));
    for (const Pair& p : list) {
      w.value(p.i);
      w.value(p.j);
    }
  }
  void operator()(const char* name, const HeldGaps& held) {
    w.tag(name);
    w.value(static_cast<std::uint64_t>(held.size()));
    for (const auto& [p, gap] : held) {
      w.value(p.i);
      w.value(p.j);
      w.value(gap);
    }
  }
};

// Reads the fields in either layout (named: each behind its name; legacy: positional, the held
// gaps optional), checking what a corrupt checkpoint would break.
struct FieldReader {
  StateReader& r;
  bool named;
  std::size_t n;  ///< particles
  bool present(const char* name, bool optional_in_legacy = false) {
    if (named) {
      r.expect_tag(name);
      return true;
    }
    return !optional_in_legacy || r.optional_tag(name);
  }
  void check_pair(const Pair& p) const {
    if (p.i >= p.j || p.j >= n) {
      throw EngineError(EngineError::Kind::kInvalid,
                        "overdamped-hard: checkpoint names pair " + pair_text(p.i, p.j) + " of " + std::to_string(n));
    }
  }
  template <class T>
  void operator()(const char* name, T& x) {
    present(name);
    x = r.value<T>();
  }
  void operator()(const char* name, std::vector<Pair>& list) {
    present(name);
    list.resize(r.count(2 * sizeof(std::uint32_t)));  // checked against the bytes left
    // Both lists (the solver's pattern, the warm start's active set) are sorted sets of pairs, as
    // FactorCache::cover and ActiveSetLcp::warm_start assert: an unsorted one loaded, then aborted
    // the next step (found by the checkpoint-overdamped-hard fuzz target).
    for (std::size_t k = 0; k < list.size(); ++k) {
      Pair& p = list[k];
      p.i = r.value<std::uint32_t>();
      p.j = r.value<std::uint32_t>();
      check_pair(p);
      if (k > 0 && !(list[k - 1] < p)) {
        throw EngineError(EngineError::Kind::kInvalid, std::string("overdamped-hard: checkpoint's ") + name +
                                                           " has pair " + pair_text(p.i, p.j) + " out of order (corrupt)");
      }
    }
  }
  void operator()(const char* name, HeldGaps& held) {
    // Checkpoints written before the held gaps were kept lack them: the contacts are then held at
    // their gaps at the next step, as those builds did.
    held.clear();
    if (!present(name, true)) return;
    const auto count = r.count(2 * sizeof(std::uint32_t) + sizeof(double));
    // A contact per pair of neighbours: far fewer than 64 per particle in any packing.
    if (count > 64 * std::uint64_t(n)) {
      throw EngineError(EngineError::Kind::kInvalid, "overdamped-hard: checkpoint holds " + std::to_string(count) +
                                                         " held gaps for " + std::to_string(n) + " particles (corrupt)");
    }
    held.resize(count);
    for (std::size_t k = 0; k < held.size(); ++k) {
      auto& [p, gap] = held[k];
      p.i = r.value<std::uint32_t>();
      p.j = r.value<std::uint32_t>();
      gap = r.value<double>();
      const bool ordered = k == 0 || held[k - 1].first < p;  // sorted by pair, as saved
      if (p.i >= p.j || p.j >= n || !std::isfinite(gap) || !ordered) {
        throw EngineError(EngineError::Kind::kInvalid,
                          "overdamped-hard: checkpoint holds pair " + pair_text(p.i, p.j) + " of " + std::to_string(n) +
                              " at a gap of " + std::to_string(gap) + " (pairs in range, in order, gaps finite)");
      }
    }
  }
};

}  // namespace

template <int D>
void OverdampedHard<D>::save_state(std::ostream& out) const {
  StateWriter w(out);
  write_configuration<D>(w, kName, particles_.position, particles_.diameter, box_);
  w.tag(kNamedFields);
  const std::vector<Pair> pattern = cache_.pattern();
  checkpoint_fields(*this, pattern, FieldWriter{w});
}

template <int D>
void OverdampedHard<D>::restart_point() {
  solution_valid_ = false;
  cache_.restart(cache_.pattern(), particles_.size());
}

template <int D>
void OverdampedHard<D>::load_state(std::istream& in) {
  StateReader r(in);
  try {
    read_configuration<D>(r, kName, particles_.position, particles_.diameter, box_);
    const bool named = r.optional_tag(kNamedFields);
    std::vector<Pair> pattern;
    checkpoint_fields(*this, pattern, FieldReader{r, named, particles_.size()});
    neighbors_.build(particles_.position, box_);
    // Hard particles overlap by at most numerics.max_overlap in any state a run saved (a step
    // beyond it fails). Coinciding particles loaded, then gave the contact solver normals of 0/0
    // and no valid factor (the checkpoint-overdamped-hard fuzz target): refused here.
    ContactGeometry<D> g;
    std::vector<Pair> near;
    scan_contacts<D>(neighbors_.pairs(), particles_.position, particles_.diameter, box_, pattern_window(),
                     params_.contact_gap, g, near);
    if (!(-g.min_gap <= params_.max_overlap)) {
      throw EngineError(EngineError::Kind::kInvalid,
                        "overdamped-hard: checkpoint holds " + pair_text(g.worst_i, g.worst_j) + " overlapping by " +
                            std::to_string(-g.min_gap) + " d_s, beyond numerics.max_overlap = " +
                            std::to_string(params_.max_overlap) + " (corrupt)");
    }
    solution_valid_ = false;
    cache_.restart(std::move(pattern), particles_.size());
  } catch (const EngineError&) {
    throw;
  } catch (const std::runtime_error& e) {  // a truncated or foreign checkpoint
    throw EngineError(EngineError::Kind::kInvalid, e.what());
  }
}

template class OverdampedHard<2>;
template class OverdampedHard<3>;

}  // namespace jamscale::sim
