// The error buffer's contract (docs/abi.md, rule 6) as hsdpm_error_write keeps it for every C
// plugin and, through write_error, every SDK plugin: the core reads plugins' messages out of a
// buffer of its own capacity, so a message longer than the buffer must be cut and terminated
// there, with its full length kept (the core reports that a message was cut).
#include <gtest/gtest.h>

#include <cstring>

#include "hsdpm/abi/hsdpm_abi.h"

TEST(ErrorBuffer, AMessageThatFitsIsCopiedWhole) {
  char buf[16];
  hsdpm_error err{buf, sizeof buf, 0};
  hsdpm_error_write(&err, "bad grid");
  EXPECT_STREQ(buf, "bad grid");
  EXPECT_EQ(err.length, 8u);
}

TEST(ErrorBuffer, ALongerMessageIsCutAtCapacityMinusOneAndKeepsItsLength) {
  char buf[5];
  std::memset(buf, 'x', sizeof buf);
  hsdpm_error err{buf, sizeof buf, 0};
  hsdpm_error_write(&err, "/restitution: must be in [0, 1]");
  EXPECT_STREQ(buf, "/res");
  EXPECT_EQ(err.length, std::strlen("/restitution: must be in [0, 1]"));
  hsdpm_error_write(&err, "abcde");  // exactly capacity: the last character gives way to the NUL
  EXPECT_STREQ(buf, "abcd");
  EXPECT_EQ(err.length, 5u);
}

TEST(ErrorBuffer, NoBufferOrNoErrorIsAccepted) {
  hsdpm_error_write(nullptr, "dropped");
  hsdpm_error none{nullptr, 0, 0};
  hsdpm_error_write(&none, "dropped");
  EXPECT_EQ(none.length, 7u);
  char buf[1] = {'x'};
  hsdpm_error one{buf, sizeof buf, 0};
  hsdpm_error_write(&one, "cut");
  EXPECT_EQ(buf[0], '\0');
  EXPECT_EQ(one.length, 3u);
}
