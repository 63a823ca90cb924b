// The child-process runner that keeps a crashing or hanging case from taking the report down.
#include <gtest/gtest.h>

#include <csignal>

#include "child_outcome.h"
#include "stability.h"

namespace sph::report {
namespace {

TEST(ChildProcess, CapturesOutputAndExitCode) {
  const auto r = run_child({"/bin/sh", "-c", "echo hello; exit 3"}, 10);
  EXPECT_EQ(r.output, "hello\n");
  EXPECT_EQ(r.exit_code, 3);
  EXPECT_FALSE(r.ok());
  EXPECT_TRUE(run_child({"/bin/sh", "-c", "true"}, 10).ok());
}

TEST(ChildProcess, ReportsACrashBySignal) {
  const auto r = run_child({"/bin/sh", "-c", "kill -SEGV $$"}, 10);
  EXPECT_EQ(r.signal, SIGSEGV);
  EXPECT_NE(r.describe().find("signal 11"), std::string::npos) << r.describe();
}

TEST(ChildProcess, KillsAHangAfterTheTimeout) {
  const auto r = run_child({"/bin/sh", "-c", "exec sleep 30"}, 0.5);
  EXPECT_TRUE(r.timed_out);
  EXPECT_FALSE(r.ok());
}

TEST(StabilityResult, KeyValueRoundTrip) {
  StabilityResult r;
  r.name = "gravity_x50";
  r.particles = 1234;
  r.failure = "wall budget";
  r.density_bound = 0.5;
  r.health.non_finite = true;
  r.health.max_outside = 2;
  r.health.max_density_error = 0.25;
  r.health.guard_events = 7;
  r.health.substeps = 99;
  r.health.sim_time = 0.1;
  const StabilityResult back = from_key_values(to_key_values(r));
  EXPECT_EQ(back.name, r.name);
  EXPECT_EQ(back.particles, 1234);
  EXPECT_EQ(back.failure, "wall budget");
  EXPECT_TRUE(back.health.non_finite);
  EXPECT_EQ(back.health.max_outside, 2);
  EXPECT_DOUBLE_EQ(back.health.max_density_error, 0.25);
  EXPECT_EQ(back.health.guard_events, 7u);
  EXPECT_EQ(back.health.substeps, 99);
  EXPECT_FALSE(back.stable());
}

}  // namespace
}  // namespace sph::report
