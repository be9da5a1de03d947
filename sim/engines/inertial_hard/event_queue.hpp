#pragma once
/// \file event_queue.hpp
/// The event queues of the event-driven engine: one entry per particle k (its earliest event
/// time t_k), ordered by (t_k, k) — the time, ties broken by the particle index, a strict total
/// order — so every queue below pops the same particle and the trajectory does not depend on
/// which one is used. Times are finite or +inf (never NaN or −inf).
///
/// EventCalendar: a calendar (bucket) queue, O(1) amortized per operation (R. Brown, Commun.
/// ACM 31, 1220 (1988); G. Paul, J. Comput. Phys. 221, 615 (2007), the scheme of DynamO's
/// BoundedPQ): a ring of B buckets (B the smallest power of two ≥ the capacity, ≥ 16) of width
/// w, each an unsorted intrusive list; the current bucket kept sorted; an overflow list for the
/// events beyond the ring, redistributed when the ring is emptied. IndexedHeap: a binary heap
/// indexed by particle, the oracle the tests compare the calendar with (and the engine's option).
///
/// Exactness of the calendar. An event's day is ⌊(t − t0)/w⌋, computed as
/// floor((t − t0) · (1/w)) in floating point: a monotone function of t (a subtraction, a
/// multiplication by a positive constant and floor are each monotone under rounding), so a
/// later day means a later time, whatever the rounding. The current bucket holds the events of
/// day ≤ the current day c (an event predicted before the current one's day — only possible
/// outside the engine — joins it), the ring the days in (c, c_end), the overflow the days ≥ c_end
/// (and every finite event before the first redistribution or after clear()), a separate list
/// the +inf ones. The smallest (t, k) of the current bucket therefore precedes every other
/// event, and top() returns it: the same particle as the heap's top, for every sequence of
/// operations (tested against the heap on random sequences with ties, +inf and far-future times).
///
/// Width rule. At each redistribution (the ring and the current bucket empty: the overflow holds
/// every finite event, m of them) t0 = their earliest time and
///     w = kBucketEvents · (t_(q) − t_(0))/q,   q = max(1, m/4),
/// with t_(q) the q-th smallest time: kBucketEvents times the mean spacing of the earliest
/// quarter of the events, i.e. about kBucketEvents events per bucket at the front of the queue,
/// whatever the distribution's tail (far-future events do not enter it). A width that is not
/// positive and finite (all times equal, one event) keeps the previous one. c_end = B days after
/// t0: the ring spans B w, the events beyond wait in the overflow for the next redistribution.
/// Cost: O(1) per set/erase (an unlink and a push, or a short insertion into the current
/// bucket), the scan of the empty buckets and each redistribution's O(m), amortized over the
/// ~B kBucketEvents events popped between redistributions.

#include <algorithm>
#include <bit>
#include <cassert>
#include <cmath>
#include <cstdint>
#include <limits>
#include <vector>

namespace jamscale::sim {

/// The strict total order of events: earlier time first, then the smaller particle index.
inline bool event_before(double ta, std::uint32_t a, double tb, std::uint32_t b) {
  return ta < tb || (ta == tb && a < b);
}

/// A binary heap of (t_k, k), indexed by particle (set() moves an entry in place: no stale
/// entries). The calendar's oracle.
class IndexedHeap {
 public:
  explicit IndexedHeap(std::size_t capacity = 0) { reset(capacity); }
  /// Empty, for particles 0 … capacity − 1.
  void reset(std::size_t capacity) {
    heap_.clear();
    slot_.assign(capacity, kNone);
    time_.assign(capacity, 0.0);
  }
  void clear() {
    for (const Key& e : heap_) slot_[e.k] = kNone;
    heap_.clear();
  }
  std::size_t size() const { return heap_.size(); }
  bool empty() const { return heap_.empty(); }
  bool contains(std::uint32_t k) const { return slot_[k] != kNone; }
  double time(std::uint32_t k) const { return time_[k]; }
  /// Schedules k at t (inserted, or moved if it is queued).
  void set(std::uint32_t k, double t) {
    assert(!std::isnan(t) && t != -std::numeric_limits<double>::infinity());
    time_[k] = t;
    const std::uint32_t p = slot_[k];
    if (p == kNone) {
      heap_.push_back({t, k});
      sift_up(heap_.size() - 1);
      return;
    }
    const bool earlier = event_before(t, k, heap_[p].t, k);
    heap_[p].t = t;
    earlier ? sift_up(p) : sift_down(p);
  }
  void erase(std::uint32_t k) {
    const std::uint32_t p = slot_[k];
    if (p == kNone) return;
    slot_[k] = kNone;
    const Key last = heap_.back();
    heap_.pop_back();
    if (p == heap_.size()) return;
    const bool earlier = event_before(last.t, last.k, heap_[p].t, heap_[p].k);
    heap_[p] = last;
    earlier ? sift_up(p) : sift_down(p);
  }
  /// The particle of the earliest event (not empty()).
  std::uint32_t top() const { return heap_.front().k; }

 private:
  struct Key {
    double t;
    std::uint32_t k;
  };
  static constexpr std::uint32_t kNone = std::numeric_limits<std::uint32_t>::max();
  static bool before(const Key& a, const Key& b) { return event_before(a.t, a.k, b.t, b.k); }
  void sift_up(std::size_t p) {
    const Key e = heap_[p];
    while (p > 0) {
      const std::size_t up = (p - 1) / 2;
      if (!before(e, heap_[up])) break;
      heap_[p] = heap_[up];
      slot_[heap_[p].k] = static_cast<std::uint32_t>(p);
      p = up;
    }
    heap_[p] = e;
    slot_[e.k] = static_cast<std::uint32_t>(p);
  }
  void sift_down(std::size_t p) {
    const Key e = heap_[p];
    const std::size_t n = heap_.size();
    for (;;) {
      std::size_t child = 2 * p + 1;
      if (child >= n) break;
      if (child + 1 < n && before(heap_[child + 1], heap_[child])) ++child;
      if (!before(heap_[child], e)) break;
      heap_[p] = heap_[child];
      slot_[heap_[p].k] = static_cast<std::uint32_t>(p);
      p = child;
    }
    heap_[p] = e;
    slot_[e.k] = static_cast<std::uint32_t>(p);
  }
  std::vector<Key> heap_;
  std::vector<std::uint32_t> slot_;
  std::vector<double> time_;
};

/// The calendar queue of (t_k, k) (the file's comment: its invariant, width rule and costs).
class EventCalendar {
 public:
  /// Events per bucket at the front of the queue (the width rule's factor): on the elastic 3D
  /// benchmark (N = 4000, φ = 0.45) 1, 2, 4, 8 cost 3.26, 3.22, 3.20, 3.20e8 instructions over
  /// 30 collisions per particle (docs/engines/inertial-hard.md § Costs); 4 keeps the current
  /// bucket's sorted insertion short.
  static constexpr double kBucketEvents = 4.0;

  explicit EventCalendar(std::size_t capacity = 0) { reset(capacity); }
  /// Empty, for particles 0 … capacity − 1 (the width back to 1).
  void reset(std::size_t capacity) {
    buckets_ = std::max<std::size_t>(16, std::bit_ceil(std::max<std::size_t>(capacity, 1)));
    mask_ = static_cast<std::int64_t>(buckets_) - 1;
    head_.assign(buckets_ + 1, kEnd);
    next_.assign(capacity, kEnd);
    prev_.assign(capacity, kEnd);
    where_.assign(capacity, kNone);
    time_.assign(capacity, 0.0);
    current_.clear();
    infinite_.clear();
    size_ = ring_size_ = 0;
    ring_valid_ = false;
    current_limit_ = kCurrentLimit;
    origin_ = 0.0, width_ = inverse_width_ = 1.0;
    day_ = 0;
    next_x_ = end_x_ = 0.0;
    redistributions_ = 0;
  }
  /// Empty (the width kept; the next top() redistributes what was set since).
  void clear() {
    std::fill(head_.begin(), head_.end(), kEnd);
    std::fill(where_.begin(), where_.end(), kNone);
    current_.clear();
    infinite_.clear();
    size_ = ring_size_ = 0;
    ring_valid_ = false;
    current_limit_ = kCurrentLimit;
  }
  std::size_t size() const { return size_; }
  bool empty() const { return size_ == 0; }
  bool contains(std::uint32_t k) const { return where_[k] != kNone; }
  double time(std::uint32_t k) const { return time_[k]; }
  double width() const { return width_; }
  std::size_t buckets() const { return buckets_; }
  std::uint64_t redistributions() const { return redistributions_; }

  /// Schedules k at t (inserted, or moved if it is queued).
  void set(std::uint32_t k, double t) {
    assert(!std::isnan(t) && t != -std::numeric_limits<double>::infinity());
    if (where_[k] != kNone) detach(k);
    time_[k] = t;
    attach(k);
  }
  void erase(std::uint32_t k) {
    if (where_[k] != kNone) detach(k);
  }
  /// The particle of the earliest event (not empty()): the current bucket's first, after
  /// moving to the next non-empty bucket (or redistributing the overflow) if it is empty.
  std::uint32_t top() {
    assert(size_ > 0);
    while (current_.empty()) {
      if (ring_size_ > 0) {
        do {
          ++day_;
        } while (head_[day_ & mask_] == kEnd);
        next_x_ = static_cast<double>(day_ + 1);
        take_bucket(static_cast<std::int32_t>(day_ & mask_));
      } else if (head_[buckets_] != kEnd) {
        redistribute();
      } else {
        return infinite_.back();  // only +inf events left: the smallest index
      }
    }
    return current_.back().k;
  }

 private:
  struct Key {
    double t;
    std::uint32_t k;
  };
  static constexpr std::int32_t kEnd = -1;
  // where_: a bucket (0 … B − 1), the overflow (B), or one of these.
  static constexpr std::int32_t kNone = -1, kCurrent = -2, kInfinite = -3;
  static constexpr double kInf = std::numeric_limits<double>::infinity();
  // The current bucket's least limit: ~30 × kBucketEvents, far above what a fitting width leaves
  // in it, and its sorted insertion still cheap.
  static constexpr std::size_t kCurrentLimit = 64;

  // The current bucket is sorted latest first (its earliest at the back, popped in O(1)).
  static bool later(const Key& a, const Key& b) { return event_before(b.t, b.k, a.t, a.k); }

  void push(std::int32_t bucket, std::uint32_t k) {
    const std::int32_t h = head_[bucket];
    next_[k] = h;
    prev_[k] = kEnd;
    if (h != kEnd) prev_[h] = static_cast<std::int32_t>(k);
    head_[bucket] = static_cast<std::int32_t>(k);
    where_[k] = bucket;
  }
  void unlink(std::uint32_t k) {
    const std::int32_t n = next_[k], p = prev_[k];
    if (p == kEnd) {
      head_[where_[k]] = n;
    } else {
      next_[p] = n;
    }
    if (n != kEnd) prev_[n] = p;
  }
  void insert_current(std::uint32_t k) {
    const Key key{time_[k], k};
    current_.insert(std::upper_bound(current_.begin(), current_.end(), key, later), key);
    where_[k] = kCurrent;
    if (current_.size() > current_limit_) respread();
  }
  // Places k by its day ⌊x⌋, x = (t − t0)/w (the current bucket, a bucket of the ring, the
  // overflow), compared as x: ⌊x⌋ ≥ c_end ⇔ x ≥ c_end and ⌊x⌋ ≤ c ⇔ x < c + 1 for integers
  // c, c_end, and in between x ≥ 1, where the truncation to an integer is ⌊x⌋ (no floor call).
  void place(std::uint32_t k) {
    const double x = (time_[k] - origin_) * inverse_width_;
    if (!(x < end_x_)) {
      push(static_cast<std::int32_t>(buckets_), k);
    } else if (x < next_x_) {
      insert_current(k);
    } else {
      push(static_cast<std::int32_t>(static_cast<std::int64_t>(x) & mask_), k);
      ++ring_size_;
    }
  }
  void attach(std::uint32_t k) {
    ++size_;
    const double t = time_[k];
    if (t == kInf) {
      const auto at = std::upper_bound(infinite_.begin(), infinite_.end(), k,
                                       [](std::uint32_t a, std::uint32_t b) { return a > b; });
      infinite_.insert(at, k);
      where_[k] = kInfinite;
    } else if (!ring_valid_) {
      push(static_cast<std::int32_t>(buckets_), k);
    } else {
      place(k);
    }
  }
  void detach(std::uint32_t k) {
    --size_;
    const std::int32_t w = where_[k];
    if (w == kCurrent) {
      if (current_.back().k == k) {
        current_.pop_back();
      } else {
        const Key key{time_[k], k};
        current_.erase(std::lower_bound(current_.begin(), current_.end(), key, later));
      }
    } else if (w == kInfinite) {
      infinite_.erase(std::find(infinite_.begin(), infinite_.end(), k));
    } else {
      unlink(k);
      if (w < static_cast<std::int32_t>(buckets_)) --ring_size_;
    }
    where_[k] = kNone;
  }
  // The ring's bucket of the new current day becomes the current bucket, sorted.
  void take_bucket(std::int32_t bucket) {
    for (std::int32_t k = head_[bucket]; k != kEnd; k = next_[k]) {
      current_.push_back({time_[k], static_cast<std::uint32_t>(k)});
      where_[k] = kCurrent;
      --ring_size_;
    }
    head_[bucket] = kEnd;
    std::sort(current_.begin(), current_.end(), later);
    if (current_.size() > current_limit_) respread();
  }
  // A current bucket grown beyond its limit (a width far too wide for the events: all of them in
  // a few days): every finite event back to the overflow and redistributed with a new width.
  void respread() {
    for (const Key& e : current_) push(static_cast<std::int32_t>(buckets_), e.k);
    current_.clear();
    for (std::size_t b = 0; ring_size_ > 0 && b < buckets_; ++b) {
      for (std::int32_t k = head_[b]; k != kEnd;) {
        const std::int32_t n = next_[k];
        push(static_cast<std::int32_t>(buckets_), static_cast<std::uint32_t>(k));
        --ring_size_;
        k = n;
      }
      head_[b] = kEnd;
    }
    redistribute();
  }
  // The ring and the current bucket are empty: a new origin and width from the overflow (every
  // finite event), which is spread over the ring again.
  void redistribute() {
    ++redistributions_;
    scratch_.clear();
    for (std::int32_t k = head_[buckets_]; k != kEnd; k = next_[k]) scratch_.push_back(time_[k]);
    const std::size_t m = scratch_.size();
    const double t0 = *std::min_element(scratch_.begin(), scratch_.end());
    const std::size_t q = std::max<std::size_t>(1, m / 4);
    if (q < m) {
      std::nth_element(scratch_.begin(), scratch_.begin() + std::ptrdiff_t(q), scratch_.end());
      const double w = kBucketEvents * (scratch_[q] - t0) / double(q);
      if (w > 0.0 && std::isfinite(w) && std::isfinite(1.0 / w)) width_ = w;
    }
    inverse_width_ = 1.0 / width_;
    origin_ = t0;
    day_ = 0;
    next_x_ = 1.0;
    end_x_ = static_cast<double>(buckets_);
    ring_valid_ = true;
    std::int32_t k = head_[buckets_];
    head_[buckets_] = kEnd;
    current_limit_ = std::numeric_limits<std::size_t>::max();  // no respread while placing
    while (k != kEnd) {
      const std::int32_t n = next_[k];
      place(static_cast<std::uint32_t>(k));
      k = n;
    }
    // Twice what the new width leaves in the current bucket (ties of time stay there whatever
    // the width): a respread costs O(m) and at least doubles the bucket before the next one.
    current_limit_ = std::max(kCurrentLimit, 2 * current_.size());
  }

  std::size_t buckets_ = 16;
  std::int64_t mask_ = 15;
  std::vector<std::int32_t> head_;  ///< each bucket's first particle, the overflow's at B
  std::vector<std::int32_t> next_, prev_, where_;
  std::vector<double> time_;
  std::vector<Key> current_;             ///< the current bucket, latest first
  std::vector<std::uint32_t> infinite_;  ///< the +inf events, largest index first
  std::vector<double> scratch_;
  std::size_t size_ = 0, ring_size_ = 0;
  std::size_t current_limit_ = kCurrentLimit;  ///< a respread beyond this many in the current
  bool ring_valid_ = false;  ///< false: no redistribution since clear(), all in the overflow
  double origin_ = 0.0, width_ = 1.0, inverse_width_ = 1.0;
  std::int64_t day_ = 0;               ///< the current day c
  double next_x_ = 0.0, end_x_ = 0.0;  ///< c + 1 and c_end
  std::uint64_t redistributions_ = 0;
};

}  // namespace jamscale::sim
