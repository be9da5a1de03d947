#include "hard_contacts/gap_restoration.hpp"

#include <algorithm>
#include <cassert>
#include <cmath>
#include <sstream>

#include "hard_contacts/conjugate_gradients.hpp"

namespace jamscale::sim {

namespace {

// β of the regularized restoration factor, relative to the diagonal 2/ξ of S Sᵀ/ξ: small enough
// that a pass still removes all but 1e-9 of a consistent gap error.
constexpr double kRestorationRegularization = 2e-9;
// An exact factor with a reciprocal condition below this counts as singular here and the
// regularized one is taken: a Newton step through a nearly singular S W Sᵀ amplifies the gap error
// along the near state of self-stress by up to 1/√rcond, while the regularized solve leaves that
// component in place. Above 1e-11 the amplification is at most ~3e5 on gap errors ≤ 1e-9 d_s, and
// a pass that still makes the error grow switches to the regularized factor.
constexpr double kRestorationRcond = 1e-11;
// From this pass on every pass is regularized.
constexpr int kFirstRegularizedPass = 3;

}  // namespace

template <int D>
void GapRestoration<D>::restore(const std::vector<Pair>& pairs, const HeldGaps& held,
                                const std::vector<double>& diameter, VecArray<D>& position,
                                LeesEdwardsBox<D>& box, const RestorationSettings& settings) {
  const std::size_t np = pairs.size();
  if (np == 0) return;
  assert(std::is_sorted(pairs.begin(), pairs.end()));
  set_ = &settings;
  pairs_ = &pairs;
  diameter_ = &diameter;
  n_ = position.size();
  cache_.begin_restoration();
  regularized_ = false;
  diverged_ = false;
  contacts_.resize(np);
  work_.resize(n_);  // apply_contact_operator clears it
  h_ = Eigen::VectorXd::Zero(Eigen::Index(np));
  length_ = Eigen::VectorXd::Zero(Eigen::Index(np));
  // Under pressure control: zc = P cz for the factor held (cz: the branch lengths it was solved
  // for), denom = w + cz·zc; `sm_` while they are of the factor the solver holds. The force
  // solve's pair serves the first pass when the factor is still its own.
  w_ = double(n_) * settings.drag;
  denom_ = 1.0;
  sm_ = settings.box_scale && cache_.sherman_morrison_for(pairs, zc_, cz_);
  if (sm_) denom_ = w_ + cz_.dot(zc_);
  set_targets(held);
  double previous_hmax = 0.0;
  for (int pass = 0; pass < kMaxRestorationPasses; ++pass) {
    const double hmax = measure(position, box);
    if (pass == 0) counters_.largest_gap_restored = std::max(counters_.largest_gap_restored, hmax);
    if (hmax <= kRestorationTolerance) return;  // a factor of its own stays kRestored
    // A pass that made the error grow (a nearly singular set the rcond test let through): the
    // rest of the restoration is regularized.
    if (pass > 0 && hmax > previous_hmax && !regularized_) diverged_ = true;
    previous_hmax = hmax;
    if (pass == kMaxRestorationPasses - 1) {
      const Eigen::VectorXd gap = h_ + Eigen::Map<const Eigen::VectorXd>(target_.data(), Eigen::Index(np));
      if (gap.minCoeff() >= -settings.max_overlap && gap.maxCoeff() <= settings.contact_gap) {
        // Pairs whose gaps cannot all close together (a state of self-stress among them): what is
        // left is within the overlap budget and inside the contact window. Counted.
        ++counters_.inexact_restorations;
        cache_.end_restoration_inexact();
        return;
      }
      std::ostringstream m;
      m << settings.engine << ": restoring " << np << " contacts left a gap error of " << hmax << " d_s (errors from "
        << h_.minCoeff() << " to " << h_.maxCoeff() << ") after " << kMaxRestorationPasses << " passes at strain "
        << box.strain();
      throw RestoreFailure(m.str());
    }
    newton_step(pass, hmax);
    ++counters_.projections;
    if (!lambda_.allFinite()) {
      throw RestoreFailure(settings.engine + ": the restoration of " + std::to_string(np) +
                           " contacts gave non-finite displacements at strain " + std::to_string(box.strain()));
    }
    displace(position, box);
  }
}

template <int D>
void GapRestoration<D>::set_targets(const HeldGaps& held) {
  // The target gap of each pair: the gap it was held at (a loaded contact keeps its gap, ḣ = 0,
  // wherever in the contact window it joined; one an inexact restoration left overlapping by up
  // to half the budget stays so, since pulling it shut through a state of self-stress is what
  // cannot be done), zero for the rest (new overlaps).
  const auto& pairs = *pairs_;
  assert(std::is_sorted(held.begin(), held.end(), [](const auto& a, const auto& b) { return a.first < b.first; }));
  target_.assign(pairs.size(), 0.0);
  for (std::size_t k = 0, q = 0; k < pairs.size() && q < held.size(); ++k) {  // both sorted: a merge
    while (q < held.size() && held[q].first < pairs[k]) ++q;
    if (q < held.size() && held[q].first == pairs[k]) {
      target_[k] = std::clamp(held[q].second, -0.5 * set_->max_overlap, set_->contact_gap);
    }
  }
}

template <int D>
double GapRestoration<D>::measure(const VecArray<D>& position, const LeesEdwardsBox<D>& box) {
  // The gap errors h − h_target, the contacts' normals and branch lengths; the largest |error|.
  const auto& pairs = *pairs_;
  const auto& d = *diameter_;
  double hmax = 0.0;
  for (std::size_t k = 0; k < pairs.size(); ++k) {
    const Pair& p = pairs[k];
    const Vec<D> r = box.minimum_image(position[p.j] - position[p.i]);
    const double len = r.norm();
    assert(len > 0.0);
    h_[Eigen::Index(k)] = len - 0.5 * (d[p.i] + d[p.j]) - target_[k];
    hmax = std::max(hmax, std::abs(h_[Eigen::Index(k)]));
    contacts_[k] = {p.i, p.j, r / len};
    length_[Eigen::Index(k)] = len;
  }
  return hmax;
}

template <int D>
void GapRestoration<D>::apply(const Eigen::VectorXd& x, Eigen::VectorXd& out) {
  apply_contact_operator<D>(contacts_, set_->drag, cache_.solver().weights(), work_, x, out);
  if (set_->box_scale) out += length_ * (length_.dot(x) / w_);
}

template <int D>
void GapRestoration<D>::precondition(const Eigen::VectorXd& r, Eigen::VectorXd& out) {
  // P' = (A_f + cz czᵀ/w)⁻¹ with A_f the factored operator: the preconditioner, symmetric
  // positive definite, of the exact A + c cᵀ/w.
  cache_.solver().solve(r, out);
  if (set_->box_scale) out -= zc_ * (cz_.dot(out) / denom_);
}

template <int D>
void GapRestoration<D>::solve_with_factor() {
  // λ = P'(−h) with the current factor; under pressure control zc is solved in the same pass
  // unless it is held for this factor.
  if (set_->box_scale && !sm_) {
    cache_.solver().solve2(length_, minus_h_, zc_, lambda_);
    cz_ = length_;
    denom_ = w_ + cz_.dot(zc_);
    sm_ = true;
    lambda_ -= zc_ * (cz_.dot(lambda_) / denom_);
  } else {
    precondition(minus_h_, lambda_);
  }
}

template <int D>
void GapRestoration<D>::newton_step(int pass, double hmax) {
  const auto& pairs = *pairs_;
  // The step's factor (its pairs that joined, overshooting landings, enter by row additions).
  if (cache_.exact() && !regularized_ && pairs != cache_.factored()) {
    sm_ = false;
    cache_.move_to(contacts_, pairs);
  }
  minus_h_ = -h_;
  bool regularize = pass >= kFirstRegularizedPass || regularized_ || diverged_;
  bool solved = false;
  for (int refactor = 0; refactor < 2 && !regularize && !solved; ++refactor) {
    if (refactor == 1 || !cache_.exact() || pairs != cache_.factored()) {
      ++counters_.restoration_factorizations;
      sm_ = false;
      if (!cache_.factor_exact(contacts_, pairs, n_, set_->drag, FactorState::kRestored) ||
          cache_.solver().rcond() < kRestorationRcond) {
        regularize = true;
        break;
      }
    }
    const bool fresh = cache_.state() == FactorState::kRestored;
    solve_with_factor();
    // An inexact Newton step: solved to the size of the gap error the step itself leaves (the
    // curvature term h²/d_s), and to a tenth of the tolerance on the last pass.
    const double residual = std::max(0.1 * kRestorationTolerance, hmax * hmax / set_->d_small);
    auto apply_op = [this](const Eigen::VectorXd& x, Eigen::VectorXd& o) { apply(x, o); };
    auto precond = [this](const Eigen::VectorXd& r, Eigen::VectorXd& o) { precondition(r, o); };
    solved = conjugate_gradients(apply_op, precond, minus_h_, lambda_, fresh ? kMaxRefinements : kStaleIterations,
                                 counters_.refinements, residual, false) == CgOutcome::kConverged ||
             fresh;  // a fresh exact factor: as good as the conditioning allows
  }
  if (regularize) {
    // A singular set (an overlapping pair joined onto the active ones can close a state of
    // self-stress, which a restoration must survive): the least-squares displacement. A
    // regularized factor never serves the forces.
    ++counters_.restoration_factorizations;
    sm_ = false;
    cache_.factor_regularized(contacts_, n_, set_->drag, kRestorationRegularization / set_->drag);
    regularized_ = true;
    solve_with_factor();
  }
}

template <int D>
void GapRestoration<D>::displace(VecArray<D>& position, LeesEdwardsBox<D>& box) const {
  const auto& pairs = *pairs_;
  if (set_->box_scale) {
    const double ds = length_.dot(lambda_) / w_;
    const double factor = std::exp(ds);
    box.scale(factor);
    for (auto& r : position) r *= factor;
  }
  const auto& w = cache_.solver().weights();
  for (std::size_t k = 0; k < pairs.size(); ++k) {
    const Vec<D> dr = (lambda_[Eigen::Index(k)] / set_->drag) * contacts_[k].normal;
    if (w.empty()) {
      position[pairs[k].j] += dr;
      position[pairs[k].i] -= dr;
    } else {
      position[pairs[k].j] += w[pairs[k].j] * dr;
      position[pairs[k].i] -= w[pairs[k].i] * dr;
    }
  }
  for (std::size_t k = 0; k < pairs.size(); ++k) {
    box.wrap(position[pairs[k].i]);
    box.wrap(position[pairs[k].j]);
  }
}

template class GapRestoration<2>;
template class GapRestoration<3>;

}  // namespace jamscale::sim
