// The collision engine's calendar of a step's events (core/src/collisions/event_calendar.hpp): after
// every change its top is the earliest event, checked against a linear search over all particles,
// for spread times, clustered times (a bed at rest: many events at the same instant or within one
// bucket), events moved to earlier or later buckets or removed, and a calendar reused from step to
// step with a different number of events. Exact: the top's time must equal the minimum, and the
// runner-up's (the engine's guess at the next event, for prefetching) the minimum of the rest.
#include <cstdint>
#include <limits>
#include <vector>

#include <gtest/gtest.h>

#include "collisions/event_calendar.hpp"
#include "hsdpm/sdk/random.hpp"

namespace {

using hsdpm::detail::EventCalendar;
using hsdpm::sdk::CounterRng;

constexpr double kNever = std::numeric_limits<double>::infinity();

// The earliest finite time in `time`, +inf if none.
double earliest(const std::vector<double>& time) {
  double best = kNever;
  for (double t : time) best = t < best ? t : best;
  return best;
}

void expect_top_is_earliest(const EventCalendar& calendar, const std::vector<double>& time, int op) {
  const double best = earliest(time);
  ASSERT_EQ(calendar.empty(), !(best < kNever)) << "after operation " << op;
  if (calendar.empty()) return;
  ASSERT_EQ(calendar.top_time(), best) << "after operation " << op;
  ASSERT_EQ(time[calendar.top()], best) << "the top particle's own time, after operation " << op;
  // The runner-up, when the calendar names one, holds the earliest time of everyone else (the
  // second of two equal earliest times is a runner-up too).
  const uint32_t next = calendar.runner_up();
  if (next == EventCalendar::kNone) return;
  ASSERT_NE(next, calendar.top()) << "after operation " << op;
  double second = kNever;
  for (size_t i = 0; i < time.size(); ++i)
    if (i != calendar.top()) second = time[i] < second ? time[i] : second;
  ASSERT_EQ(time[next], second) << "the runner-up, after operation " << op;
}

// Processes events as the engine does: the top's particle gets a later time (or none), and a few
// others are moved; `draw` gives a new time from the current one. Returns the number of tops taken.
template <class Draw>
int run_step(EventCalendar& calendar, std::vector<double>& time, double dt, CounterRng& rng, Draw&& draw,
             int operations) {
  calendar.build(time, dt);
  expect_top_is_earliest(calendar, time, -1);
  int taken = 0;
  for (int op = 0; op < operations && !calendar.empty(); ++op) {
    const double now = calendar.top_time();
    const uint32_t top = calendar.top();
    ++taken;
    time[top] = draw(now);
    calendar.set(top, time[top]);
    expect_top_is_earliest(calendar, time, op);
    for (int k = 0; k < 3; ++k) {
      const uint32_t i = static_cast<uint32_t>(rng.uniform() * time.size());
      time[i] = draw(now);
      calendar.set(i, time[i]);
      expect_top_is_earliest(calendar, time, op);
    }
  }
  return taken;
}

// One step of a calendar made for it.
template <class Draw>
int run_fresh_step(std::vector<double>& time, double dt, CounterRng& rng, Draw&& draw, int operations) {
  EventCalendar calendar;
  calendar.reset(static_cast<uint32_t>(time.size()));
  return run_step(calendar, time, dt, rng, draw, operations);
}

TEST(EventCalendar, TopIsTheEarliestEventForTimesSpreadOverTheStep) {
  const double dt = 1e-4;
  CounterRng rng(5, 0, 0);
  std::vector<double> time(2000);
  for (double& t : time) t = rng.uniform() < 0.3 ? kNever : dt * rng.uniform();
  // Later times, none (a particle with nothing left in the step) and exactly dt.
  const auto later = [&](double now) {
    const double u = rng.uniform();
    return u < 0.1 ? kNever : u < 0.15 ? dt : now + (dt - now) * rng.uniform();
  };
  EXPECT_EQ(run_fresh_step(time, dt, rng, later, 20000), 20000);
}

TEST(EventCalendar, TopIsTheEarliestEventForClusteredAndEqualTimes) {
  const double dt = 1e-4;
  CounterRng rng(6, 0, 0);
  std::vector<double> time(3000);
  // Half the events at t = 0 (overlapping pairs), most of the rest within a millionth of the step
  // (resting contacts), a few spread out.
  for (double& t : time) {
    const double u = rng.uniform();
    t = u < 0.5 ? 0.0 : u < 0.95 ? 1e-6 * dt * rng.uniform() : dt * rng.uniform();
  }
  // New events mostly at the same instant or just after it (a chain of contacts).
  const auto soon = [&](double now) {
    const double u = rng.uniform();
    return u < 0.3 ? now : u < 0.9 ? now + 1e-9 * dt * rng.uniform() : now + (dt - now) * rng.uniform();
  };
  EXPECT_EQ(run_fresh_step(time, dt, rng, soon, 20000), 20000);
}

TEST(EventCalendar, AnEventMayMoveToAnEarlierBucketThanTheTops) {
  // The engine never files an event before the top's, but the calendar must stay right if it did:
  // such an event goes into the heap.
  const double dt = 1.0;
  CounterRng rng(7, 0, 0);
  std::vector<double> time(500);
  for (double& t : time) t = dt * rng.uniform();
  const auto anywhere = [&](double) { return rng.uniform() < 0.05 ? kNever : dt * rng.uniform(); };
  EXPECT_EQ(run_fresh_step(time, dt, rng, anywhere, 5000), 5000);
}

TEST(EventCalendar, ReusedFromStepToStepWithFewerOrMoreEvents) {
  const double dt = 2.5e-5;
  CounterRng rng(8, 0, 0);
  std::vector<double> time(1500);
  EventCalendar calendar;
  calendar.reset(static_cast<uint32_t>(time.size()));
  const auto later = [&](double now) { return rng.uniform() < 0.2 ? kNever : now + (dt - now) * rng.uniform(); };
  // Steps with every particle, a few, none and then all again: the number of buckets changes and
  // nothing of an earlier step may remain.
  for (const double share : {1.0, 0.01, 0.0, 0.5, 1.0}) {
    for (double& t : time) t = rng.uniform() < share ? dt * rng.uniform() : kNever;
    run_step(calendar, time, dt, rng, later, 3000);
    // Drain the step: every remaining event comes out in time order.
    double last = 0.0;
    while (!calendar.empty()) {
      const double now = calendar.top_time();
      ASSERT_GE(now, last);
      last = now;
      time[calendar.top()] = kNever;
      calendar.set(calendar.top(), kNever);
      expect_top_is_earliest(calendar, time, -2);
    }
  }
}

TEST(EventCalendar, AnEmptyStepHasNoTop) {
  EventCalendar calendar;
  calendar.reset(4);
  const std::vector<double> none(4, kNever);
  calendar.build(none, 1e-4);
  EXPECT_TRUE(calendar.empty());
  calendar.set(2, 5e-5);
  ASSERT_FALSE(calendar.empty());
  EXPECT_EQ(calendar.top(), 2u);
  EXPECT_EQ(calendar.top_time(), 5e-5);
  calendar.set(2, kNever);
  EXPECT_TRUE(calendar.empty());
}

}  // namespace

// The engine's arrays (and the calendar's) come from HugePageAllocator: from 2 MiB on they start on
// a 2 MiB boundary (so that whole huge pages back them), smaller ones come from the ordinary
// allocator; growing across the threshold and shrinking back keep the contents. Under the
// sanitizers a mismatch between the two ways of allocating and freeing is an error.
TEST(HugePageAllocator, LargeArraysStartOnAHugePageAndContentsSurviveGrowth) {
  using hsdpm::detail::HugePageAllocator;
  using hsdpm::detail::PagedVector;
  constexpr size_t kHuge = HugePageAllocator<double>::kHugePage;
  PagedVector<uint32_t> v(1000);
  for (uint32_t i = 0; i < v.size(); ++i) v[i] = 3 * i + 1;
  EXPECT_FALSE(HugePageAllocator<uint32_t>::large(v.capacity()));
  v.resize(kHuge / sizeof(uint32_t) + 7);  // past the threshold: reallocated on a huge page
  EXPECT_EQ(reinterpret_cast<uintptr_t>(v.data()) % kHuge, 0u);
  for (uint32_t i = 0; i < 1000; ++i) ASSERT_EQ(v[i], 3 * i + 1) << i;
  v.back() = 42;
  v.resize(10);
  v.shrink_to_fit();  // back to the ordinary allocator
  for (uint32_t i = 0; i < 10; ++i) ASSERT_EQ(v[i], 3 * i + 1) << i;
  struct alignas(32) Record {
    double x[4];
  };
  PagedVector<Record> records(kHuge / sizeof(Record));
  EXPECT_EQ(reinterpret_cast<uintptr_t>(records.data()) % kHuge, 0u);
  PagedVector<Record> few(3);
  EXPECT_EQ(reinterpret_cast<uintptr_t>(few.data()) % alignof(Record), 0u);
}
