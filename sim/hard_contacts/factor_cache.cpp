#include "hard_contacts/factor_cache.hpp"

#include <algorithm>
#include <cassert>
#include <utility>

namespace jamscale::sim {

template <int D>
bool FactorCache<D>::reuse_between_events() const {
  return policy_ == FactorPolicy::kReuse ||
         (policy_ == FactorPolicy::kAuto && solver_->flops_per_entry() > kReuseFlopsPerEntry);
}

template <int D>
void FactorCache<D>::set_pattern(const std::vector<Pair>& pairs, std::size_t n) {
  pattern_ = pairs;
  solver_->set_pattern(pattern_, n);
  drop();
}

template <int D>
bool FactorCache<D>::cover(const std::vector<Pair>& touching, const std::vector<Pair>& near, std::size_t n) {
  assert(std::is_sorted(touching.begin(), touching.end()) && std::is_sorted(pattern_.begin(), pattern_.end()));
  for (std::size_t t = 0, q = 0; t < touching.size(); ++t) {  // both sorted: a merge
    const Pair& p = touching[t];
    while (q < pattern_.size() && pattern_[q] < p) ++q;
    if (q == pattern_.size() || !(pattern_[q] == p)) {
      set_pattern(near, n);
      return true;
    }
  }
  return false;
}

template <int D>
void FactorCache<D>::restart(std::vector<Pair> pattern, std::size_t n) {
  pattern_ = std::move(pattern);
  drop();
  if (!pattern_.empty()) solver_->set_pattern(pattern_, n);
}

template <int D>
bool FactorCache<D>::begin_force_solve() {
  const bool restored = state_ == FactorState::kRestored;
  if (state_ == FactorState::kFresh || restored) state_ = FactorState::kStale;
  return restored;
}

template <int D>
void FactorCache<D>::begin_restoration() {
  if (state_ == FactorState::kFresh || state_ == FactorState::kRestored) state_ = FactorState::kStale;
}

template <int D>
void FactorCache<D>::end_restoration_inexact() {
  if (state_ == FactorState::kRestored) state_ = FactorState::kStale;
}

template <int D>
bool FactorCache<D>::factor_exact(const std::vector<SolverContact<D>>& contacts, const std::vector<Pair>& pairs,
                                  std::size_t n, double drag, FactorState as) {
  assert(as == FactorState::kFresh || as == FactorState::kRestored);
  assert(contacts.size() == pairs.size());
  if (!solver_->factor(contacts, n, drag)) {
    drop();
    return false;
  }
  state_ = as;
  factored_ = pairs;
  return true;
}

template <int D>
void FactorCache<D>::factor_regularized(const std::vector<SolverContact<D>>& contacts, std::size_t n, double drag,
                                        double beta) {
  assert(beta > 0.0);
  solver_->factor(contacts, n, drag, beta);
  drop();
  state_ = FactorState::kRegularized;
}

template <int D>
bool FactorCache<D>::move_to(const std::vector<SolverContact<D>>& contacts, const std::vector<Pair>& pairs) {
  assert(exact());
  if (pairs == factored_) return true;
  if (!solver_->update(contacts)) {
    drop();
    return false;
  }
  factored_ = pairs;
  return true;
}

template <int D>
void FactorCache<D>::keep_sherman_morrison(Eigen::VectorXd z, Eigen::VectorXd c) {
  sm_z_ = std::move(z);
  sm_c_ = std::move(c);
  sm_state_ = solver_state();
}

template <int D>
bool FactorCache<D>::sherman_morrison_for(const std::vector<Pair>& pairs, Eigen::VectorXd& z,
                                          Eigen::VectorXd& c) const {
  if (!(exact() && sm_state_ == solver_state() && pairs == factored_ && sm_z_.size() == Eigen::Index(pairs.size()))) {
    return false;
  }
  z = sm_z_;
  c = sm_c_;
  return true;
}

template class FactorCache<2>;
template class FactorCache<3>;

}  // namespace jamscale::sim
