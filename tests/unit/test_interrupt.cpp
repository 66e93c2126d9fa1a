// The signal guard (hsdpm/control/interrupt.hpp): the first SIGINT only sets the flag, and guards
// nest, so that a signal that came while `hsdpm run` loaded its case (its own guard) is still seen
// by the run driver's guard made after it.
#include <csignal>

#include <gtest/gtest.h>

#include "hsdpm/control/interrupt.hpp"

using hsdpm::control::InterruptGuard;

TEST(InterruptGuard, ASignalOnlySetsTheFlag) {
  const InterruptGuard guard;
  EXPECT_FALSE(InterruptGuard::requested());
  std::raise(SIGTERM);
  EXPECT_TRUE(InterruptGuard::requested());
  EXPECT_EQ(InterruptGuard::signal_number(), SIGTERM);
}

TEST(InterruptGuard, AnInnerGuardKeepsASignalThatCameBeforeIt) {
  const InterruptGuard outer;
  std::raise(SIGINT);
  {
    const InterruptGuard inner;  // the run driver's, made after the signal
    EXPECT_TRUE(InterruptGuard::requested()) << "the inner guard cleared the flag";
    EXPECT_EQ(InterruptGuard::signal_number(), SIGINT);
  }
  EXPECT_TRUE(InterruptGuard::requested());
}

TEST(InterruptGuard, ANewOutermostGuardStartsWithoutASignal) {
  {
    const InterruptGuard first;
    std::raise(SIGINT);
  }
  const InterruptGuard second;
  EXPECT_FALSE(InterruptGuard::requested());
  std::raise(SIGINT);  // caught again: the outermost guard installed the handler afresh
  EXPECT_TRUE(InterruptGuard::requested());
}
