// The child-process runner that keeps a crashing or hanging case from taking the report down.
#include <gtest/gtest.h>

#include <csignal>

#include "child_outcome.h"
#include "stability.h"
#include "sweep.h"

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

TEST(Thresholds, FailedRunsAndWrongStagesAreCaught) {
  Report report;
  CaseResult bad;
  bad.case_name = "dam_break";
  bad.particles = 2000;
  bad.error = 5.0;  // the front far from the data
  report.cases.push_back(bad);
  StageTiming t;
  t.scene = "x";
  t.sigma = 0;
  t.ran[static_cast<int>(Stage::colour_field)] = true;  // ran although sigma = 0
  t.mu = 0.5;
  report.stages.push_back(t);
  const auto failures = check_thresholds(report, true);
  ASSERT_EQ(failures.size(), 2u);
  EXPECT_NE(failures[0].find("front RMS"), std::string::npos) << failures[0];
  EXPECT_NE(failures[1].find("colour-field"), std::string::npos) << failures[1];
}

TEST(Thresholds, ABoilingDropIsCaughtEvenWhenItsFrequencyLooksRight) {
  // Müller's colour-field force at 2000 particles: the fit can land near omega_th by chance, but
  // the kinetic energy is ~1000x the mode's and the inner pressure 3.6x 2 sigma/R.
  Report report;
  CaseResult drop;
  drop.case_name = "droplet";
  drop.particles = 2007;
  drop.error = 0.06;
  drop.measures = {{"run_ke_over_mode_ke", 1143.0},
                   {"run_ke_max_over_mode_ke", 2100.0},
                   {"laplace_pressure_ratio", 3.6}};
  report.cases.push_back(drop);
  auto failures = check_thresholds(report, true);
  ASSERT_EQ(failures.size(), 3u);
  EXPECT_NE(failures[0].find("boils"), std::string::npos) << failures[0];
  EXPECT_NE(failures[1].find("heats up"), std::string::npos) << failures[1];
  EXPECT_NE(failures[2].find("2 sigma/R"), std::string::npos) << failures[2];
  // The continuum surface force's run passes; a drop that heats up late fails on its largest
  // kinetic energy though its mean is fine; too weak a force fails on the pressure.
  report.cases[0].measures = {{"run_ke_over_mode_ke", 1.45},
                              {"run_ke_max_over_mode_ke", 2.6},
                              {"laplace_pressure_ratio", 1.10}};
  EXPECT_TRUE(check_thresholds(report, true).empty());
  report.cases[0].measures[1].second = 40;
  failures = check_thresholds(report, true);
  ASSERT_EQ(failures.size(), 1u);
  EXPECT_NE(failures[0].find("heats up"), std::string::npos) << failures[0];
  report.cases[0].measures[1].second = 2.6;
  report.cases[0].measures[2].second = 0.5;
  failures = check_thresholds(report, true);
  ASSERT_EQ(failures.size(), 1u);
  EXPECT_NE(failures[0].find("2 sigma/R"), std::string::npos) << failures[0];
  report.cases[0].measures[2].second = 1.10;
  report.cases[0].error = 0.5;  // frequency far off
  failures = check_thresholds(report, true);
  ASSERT_EQ(failures.size(), 1u);
  EXPECT_NE(failures[0].find("frequency error"), std::string::npos) << failures[0];
}

}  // namespace
}  // namespace sph::report
