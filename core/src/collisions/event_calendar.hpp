// event_calendar.hpp - the collision engine's calendar of the events of one step (event_loop.hpp,
// docs/engine.md step 4). Private to the engine; a header so that the unit tests can check it
// against a plain search.
#pragma once

#include <cstddef>
#include <cstdint>
#include <limits>
#include <vector>

#include "huge_pages.hpp"

namespace hsdpm::detail {

// The calendar of this step's events, ordered by time: a calendar queue (Brown 1988) over the
// step whose current bucket is a heap. Every event of a step lies in [0, dt] and none is earlier
// than the one being processed, so the step is cut into about as many equal buckets as there are
// events at its start: an event due in a later bucket goes into that bucket's unordered list
// (O(1): a few writes), and only the events of the current bucket, and those predicted into it
// since, are ordered, in a heap that stays small. The 4-ary heap over all of the step's events
// that it replaces spent a sixth of the engine's time on the 40,000-particle bubble bed walking
// about 8 levels per update (perf, 2026-12-14). Invariant: the heap holds every event whose
// bucket is at or before the current one, the lists every later one; so the heap's top is the
// earliest event, and when the heap runs dry the next non-empty bucket is poured into it. Times
// that cluster (a bed at rest, where chains of contacts collide again within a small part of the
// step) only make the heap bigger, never the order wrong.
//
// The heap is 4-ary and indexed (each particle's place in it is known, as in Rapaport 1980), so
// changing, adding or removing an event costs O(log size). Its nodes carry the times, so a sift
// touches one array; the four children of a node fill one 64-byte line and the smallest is chosen
// without branches (ties go to the first child, as in a sequential scan). Everything else a
// particle's event needs (list links, bucket or place, the time while in a list) is one 24-byte
// record, so that filing an event touches one line.
class EventCalendar {
 public:
  static constexpr double kNever = std::numeric_limits<double>::infinity();
  EventCalendar() = default;
  // heap_ points into storage_: a copy would order the original's heap.
  EventCalendar(const EventCalendar&) = delete;
  EventCalendar& operator=(const EventCalendar&) = delete;
  // Room for n particles (each is in the calendar at most once).
  void reset(uint32_t n) {
    entry_.assign(n, Entry{kNever, kNone, kNone, kAbsent});
    // Node h lives kShift + h nodes after a 64-byte boundary in storage_: the children 4h + 1 ..
    // 4h + 4 then start at a multiple of 4 nodes (64 bytes) from it.
    storage_.assign(n + kShift + 4 + kArity, Node{kNever, 0});
    const uintptr_t at = reinterpret_cast<uintptr_t>(storage_.data());
    const size_t skip = ((64 - at % 64) % 64) / sizeof(Node);
    heap_ = storage_.data() + skip + kShift;
    size_ = 0;
    head_.assign(1, kNone);
    current_ = 0;
  }
  // Files every particle with a finite time; all times lie in [0, horizon].
  template <class Times>
  void build(const Times& time, double horizon) {
    const uint32_t n = static_cast<uint32_t>(time.size());
    if (entry_.size() != n) reset(n);
    for (uint32_t h = 0; h < size_; ++h) heap_[h] = Node{kNever, 0};
    size_ = 0;
    uint32_t count = 0;
    for (uint32_t i = 0; i < n; ++i) count += time[i] < kNever;
    uint32_t buckets = 1;
    while (buckets < count && buckets < (1u << 30)) buckets <<= 1;
    head_.assign(buckets, kNone);
    per_time_ = horizon > 0.0 ? buckets / horizon : 0.0;
    current_ = 0;
    for (uint32_t i = 0; i < n; ++i) {
      if (!(time[i] < kNever)) {
        entry_[i].where = kAbsent;
        continue;
      }
      const uint32_t b = bucket(time[i]);
      if (b == 0) push(i, time[i]);
      else link(i, b, time[i]);
    }
    refill();
  }
  bool empty() const { return size_ == 0; }
  uint32_t top() const { return heap_[0].i; }
  // The particle whose event is the earliest after the top's as the calendar stands (one of the
  // root's four children, which share a cache line), or kNone if the heap holds only the top:
  // most often the next event, whose records the engine can ask for early.
  uint32_t runner_up() const {
    if (size_ < 2) return kNone;
    const Node* c = heap_ + 1;
    const uint32_t m01 = c[1].t < c[0].t ? 1 : 0, m23 = c[3].t < c[2].t ? 3 : 2;
    return c[m23].t < c[m01].t ? c[m23].i : c[m01].i;
  }
  static constexpr uint32_t kNone = std::numeric_limits<uint32_t>::max();  // no particle, end of a list
  double top_time() const { return heap_[0].t; }
  // Whether particle i has an event in the calendar.
  bool filed(uint32_t i) const { return entry_[i].where != kAbsent; }
  // Particle i's event time is now t (+inf: none). Any t is filed correctly; in the engine none is
  // earlier than the top's.
  void set(uint32_t i, double t) {
    const uint32_t was = entry_[i].where;
    if (t < kNever) {
      const uint32_t b = bucket(t);
      if (b <= current_) {
        if (was & kInHeap) {
          const uint32_t h = was & ~kInHeap;
          const double old = heap_[h].t;
          heap_[h].t = t;
          if (t < old) up(h);
          else down(h);
        } else {
          if (was != kAbsent) unlink(i, was);
          push(i, t);
        }
        return;  // the heap is not empty
      }
      if (was == b) {
        entry_[i].time = t;
        return;
      }
      if (was & kInHeap) remove(was & ~kInHeap);
      else if (was != kAbsent) unlink(i, was);
      link(i, b, t);
    } else {
      if (was & kInHeap) remove(was & ~kInHeap);
      else if (was != kAbsent) unlink(i, was);
      entry_[i].where = kAbsent;
    }
    if (size_ == 0) refill();
  }

 private:
  static constexpr uint32_t kInHeap = 1u << 31;  // where = kInHeap | place in the heap
  static constexpr uint32_t kAbsent = kInHeap - 1;
  static constexpr uint32_t kArity = 4;
  static constexpr size_t kShift = 3;
  struct Node {
    double t;
    uint32_t i;
  };
  static_assert(sizeof(Node) == 16, "four nodes per cache line");
  struct Entry {
    double time;          // while in a list
    uint32_t next, prev;  // in the list
    uint32_t where;       // kAbsent, kInHeap | place, or the bucket whose list holds it
  };

  uint32_t bucket(double t) const {
    const double q = t * per_time_;
    const uint32_t last = static_cast<uint32_t>(head_.size()) - 1;
    return q < static_cast<double>(last) ? (q > 0.0 ? static_cast<uint32_t>(q) : 0u) : last;
  }
  void link(uint32_t i, uint32_t b, double t) {
    Entry& e = entry_[i];
    e.where = b;
    e.time = t;
    e.prev = kNone;
    e.next = head_[b];
    if (e.next != kNone) entry_[e.next].prev = i;
    head_[b] = i;
  }
  void unlink(uint32_t i, uint32_t b) {
    const Entry& e = entry_[i];
    if (e.prev != kNone) entry_[e.prev].next = e.next;
    else head_[b] = e.next;
    if (e.next != kNone) entry_[e.next].prev = e.prev;
  }
  // Pours the next non-empty buckets into the empty heap.
  void refill() {
    const uint32_t last = static_cast<uint32_t>(head_.size()) - 1;
    while (size_ == 0 && current_ < last) {
      ++current_;
      for (uint32_t i = head_[current_]; i != kNone;) {
        const uint32_t next = entry_[i].next;
        push(i, entry_[i].time);
        i = next;
      }
      head_[current_] = kNone;
    }
    // The next bucket's first record, wanted at the next refill: a miss on a large bed (the
    // records are in particle order, the buckets' members anywhere), now overlapped with the
    // collisions in between. (The list's own link was 8% of the dense-disk benchmark's time.)
#if defined(__GNUC__)
    if (current_ < last && head_[current_ + 1] != kNone) __builtin_prefetch(&entry_[head_[current_ + 1]], 1);
#endif
  }

  void place(uint32_t h) { entry_[heap_[h].i].where = kInHeap | h; }
  void push(uint32_t i, double t) {
    const uint32_t h = size_++;
    heap_[h] = {t, i};
    up(h);
  }
  void remove(uint32_t h) {
    entry_[heap_[h].i].where = kAbsent;
    const Node last = heap_[--size_];
    heap_[size_] = Node{kNever, 0};  // beyond the end every slot reads +inf: a child never chosen
    if (h == size_) return;
    const double old = heap_[h].t;
    heap_[h] = last;
    place(h);
    if (last.t < old) up(h);
    else down(h);
  }
  void up(uint32_t h) {
    const Node node = heap_[h];
    while (h > 0) {
      const uint32_t parent = (h - 1) / kArity;
      if (!(node.t < heap_[parent].t)) break;
      heap_[h] = heap_[parent];
      place(h);
      h = parent;
    }
    heap_[h] = node;
    place(h);
  }
  // Moves the node at h down to its place. Bottom-up (Wegener 1993): the node's place is on the
  // path of smallest children, after the children smaller than it (a prefix of the path, since
  // times grow along it). The path is followed to a leaf without comparing against the node,
  // then the node climbs back over the children that are not smaller than it: the same place as
  // the usual sift-down, without the branch at every level that a node which goes deep makes hard
  // to predict.
  void down(uint32_t h) {
    const uint32_t n = size_;
    const Node node = heap_[h];
    const uint32_t top = h;
    for (;;) {
      const uint32_t first = kArity * h + 1;
      if (first >= n) break;
      // Slots past the end hold +inf (reset, remove), so a group is always read whole; the
      // storage has room for the last group.
      const Node* c = heap_ + first;
      const uint32_t m01 = first + (c[1].t < c[0].t);
      const uint32_t m23 = first + 2 + (c[3].t < c[2].t);
      const double t01 = c[1].t < c[0].t ? c[1].t : c[0].t;
      const double t23 = c[3].t < c[2].t ? c[3].t : c[2].t;
      const uint32_t m = t23 < t01 ? m23 : m01;
      heap_[h] = heap_[m];
      place(h);
      h = m;
    }
    while (h > top) {
      const uint32_t parent = (h - 1) / kArity;
      if (heap_[parent].t < node.t) break;
      heap_[h] = heap_[parent];
      place(h);
      h = parent;
    }
    heap_[h] = node;
    place(h);
  }

  PagedVector<Entry> entry_;  // by particle
  PagedVector<Node> storage_;
  Node* heap_ = nullptr;
  uint32_t size_ = 0;
  std::vector<uint32_t> head_;  // first particle of each bucket's list
  double per_time_ = 0.0;       // buckets per unit of step time
  uint32_t current_ = 0;
};

}  // namespace hsdpm::detail
