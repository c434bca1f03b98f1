#include "hertzcont/periodic/traced_response.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cstdio>
#include <string>

namespace hertzcont {
namespace {

TEST(TraceFrequencyResponse, FallsBackToShootingWhereHarmonicBalanceStallsInContactLoss) {
  // sigma = 0.2, zeta = 0.02 from 0.6 with frf's largest step (0.1) and the switched damping
  // force sampled (clamped_contact_damping = false): harmonic balance stalls on the bouncing
  // branch; shooting, exact across contact loss, traces it past there. (With the clamped
  // damping, the default, harmonic balance traces it: the next test.)
  FrequencyResponseOptions options;
  options.omega_min = 0.6;
  options.omega_max = 2.5;
  options.stability = false;
  options.refine_folds_by_shooting = true;
  options.continuation.max_step = 0.1;
  options.harmonic_balance.clamped_contact_damping = false;
  const TracedResponse stalled = TraceFrequencyResponse(0.2, 0.02, options, /*fall_back=*/false);
  EXPECT_FALSE(stalled.response.ok());
  EXPECT_EQ(stalled.method, PeriodicMethod::kHarmonicBalance);
  ASSERT_FALSE(stalled.response.points.empty());
  EXPECT_TRUE(stalled.response.points.back().contact_loss);
  const TracedResponse traced = TraceFrequencyResponse(0.2, 0.02, options);
  ASSERT_TRUE(traced.response.ok()) << traced.response.BriefReport();
  EXPECT_EQ(traced.method, PeriodicMethod::kShooting);
  EXPECT_EQ(traced.options.method, PeriodicMethod::kShooting);
  EXPECT_FALSE(traced.options.refine_folds_by_shooting);
  EXPECT_EQ(traced.note.rfind("harmonic balance stalled at omega = ", 0), 0u) << traced.note;
  EXPECT_NE(traced.note.find("traced by shooting instead"), std::string::npos) << traced.note;
  EXPECT_EQ(traced.BriefReport().rfind("by shooting: harmonic balance stalled at omega = ", 0), 0u)
      << traced.BriefReport();
  // Where harmonic balance stalled, shooting passed.
  double highest = 0.0;
  for (const ResponsePoint& p : traced.response.points) highest = std::max(highest, p.omega);
  EXPECT_GT(highest, stalled.response.points.back().omega);
  // Asked for shooting, there is nothing to fall back from.
  options.method = PeriodicMethod::kShooting;
  const TracedResponse asked = TraceFrequencyResponse(0.2, 0.02, options);
  EXPECT_EQ(asked.method, PeriodicMethod::kShooting);
  EXPECT_TRUE(asked.note.empty()) << asked.note;
  EXPECT_EQ(asked.response.points.size(), traced.response.points.size());
}

TEST(TraceFrequencyResponse, ClampedDampingTracesTheBouncingBranchAsShootingDoes) {
  // The same window with the clamped damping (the default): harmonic balance traces the
  // bouncing branch to 2.5 itself (eta_min down to -6.5 at 0.6), with shooting's fold (in
  // contact) and grazing point (measured 5e-15 and 3.6e-12 apart; the truncation estimate
  // stays below 1e-7 in contact loss): both to 1e-9, the event tolerance.
  FrequencyResponseOptions options;
  options.omega_min = 0.6;
  options.omega_max = 2.5;
  options.stability = false;
  options.continuation.max_step = 0.1;
  const TracedResponse hb = TraceFrequencyResponse(0.2, 0.02, options);
  ASSERT_TRUE(hb.response.ok()) << hb.response.BriefReport();
  EXPECT_EQ(hb.method, PeriodicMethod::kHarmonicBalance);
  EXPECT_TRUE(hb.note.empty()) << hb.note;
  options.method = PeriodicMethod::kShooting;
  const TracedResponse shooting = TraceFrequencyResponse(0.2, 0.02, options);
  ASSERT_TRUE(shooting.response.ok()) << shooting.response.BriefReport();
  double deepest = 0.0;
  for (const ResponsePoint& p : hb.response.points) deepest = std::min(deepest, p.orbit.eta_min);
  EXPECT_LT(deepest, -5.0);
  ASSERT_EQ(hb.response.folds.size(), 1u);
  ASSERT_EQ(shooting.response.folds.size(), 1u);
  EXPECT_NEAR(hb.response.folds[0].omega, shooting.response.folds[0].omega, 1e-9);
  ASSERT_EQ(hb.response.grazing.size(), 1u);
  ASSERT_EQ(shooting.response.grazing.size(), 1u);
  EXPECT_NEAR(hb.response.grazing[0].omega, shooting.response.grazing[0].omega, 1e-9);
  std::printf("fold %.3e, grazing %.3e apart; deepest eta_min %.2f\n",
              hb.response.folds[0].omega - shooting.response.folds[0].omega,
              hb.response.grazing[0].omega - shooting.response.grazing[0].omega, deepest);
}

TEST(TraceResponseWindow, TracesTheBranchFromTheOtherEndWhereTheFirstTurnsBack) {
  // sigma = 0.3 on [0.6, 2.5]: up from 0.6 to a fold at 0.836 and back to 0.6; the rest of
  // the window lies on the branch from 2.5, which runs down through all of it.
  FrequencyResponseOptions options;
  options.omega_min = 0.6;
  options.omega_max = 2.5;
  options.stability = false;
  const ResponseWindow window = TraceResponseWindow(0.3, 0.0086, options);
  ASSERT_TRUE(window.branch.response.ok()) << window.branch.response.BriefReport();
  EXPECT_TRUE(window.turned_back());
  ASSERT_TRUE(window.other.has_value()) << window.other_failure;
  EXPECT_TRUE(window.other_failure.empty());
  EXPECT_NE(window.BriefReport().find("; the branch from the other end by harmonic balance: "),
            std::string::npos)
      << window.BriefReport();
  const FrequencyResponse& first = window.branch.response;
  EXPECT_EQ(first.points.front().omega, 0.6);
  EXPECT_EQ(first.points.back().omega, 0.6);
  ASSERT_EQ(first.folds.size(), 1u);
  EXPECT_NEAR(first.folds[0].omega, 0.836, 1e-3);
  const FrequencyResponse& other = window.other->response;
  EXPECT_TRUE(window.other->options.from_above);
  EXPECT_EQ(other.points.front().omega, 2.5);
  EXPECT_EQ(other.points.back().omega, 0.6);
  // The same branch as traced on its own from above.
  FrequencyResponseOptions above = options;
  above.from_above = true;
  const FrequencyResponse alone = HertzFrequencyResponse(0.3, 0.0086, above);
  ASSERT_EQ(alone.points.size(), other.points.size());
  EXPECT_EQ(alone.points.back().orbit.eta_min, other.points.back().orbit.eta_min);
  // A curve that runs through its window has no other branch.
  const ResponseWindow benchmark = TraceResponseWindow(0.013, 0.005, FrequencyResponseOptions{});
  ASSERT_TRUE(benchmark.branch.response.ok());
  EXPECT_FALSE(benchmark.turned_back());
  EXPECT_FALSE(benchmark.other.has_value());
}

}  // namespace
}  // namespace hertzcont
