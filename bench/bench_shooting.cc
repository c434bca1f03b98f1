// bench_shooting: the benchmark curve (sigma = 0.013, zeta = 0.005, omega in [0.85, 1.1]) by
// shooting against harmonic balance in the same run (no stability in either), a whole
// impacting curve by shooting, and a bouncing branch by both. Quote medians.
#include <benchmark/benchmark.h>

#include <cmath>

#include "hertzcont/periodic/frequency_response.h"

namespace hertzcont {
namespace {

FrequencyResponseOptions Options(PeriodicMethod method) {
  FrequencyResponseOptions o;
  o.method = method;
  o.stability = false;
  return o;
}

void Run(benchmark::State& state, PeriodicMethod method) {
  const FrequencyResponseOptions options = Options(method);
  const FrequencyResponse check = HertzFrequencyResponse(0.013, 0.005, options);
  // AUTO-07p's folds (data/reference/public_checks.json), to the accuracy each method has.
  if (check.folds.size() != 2 || std::abs(check.folds[0].omega - 0.956378235770) > 1e-9 ||
      std::abs(check.folds[1].omega - 0.983393310361) > 1e-9) {
    state.SkipWithError("folds are not at the reference values");
  }
  for (auto _ : state) {
    FrequencyResponse r = HertzFrequencyResponse(0.013, 0.005, options);
    benchmark::DoNotOptimize(r.folds.data());
  }
  state.counters["points"] = static_cast<double>(check.points.size());
}

void BM_CurveByHarmonicBalance(benchmark::State& state) { Run(state, PeriodicMethod::kHarmonicBalance); }
void BM_CurveByShooting(benchmark::State& state) { Run(state, PeriodicMethod::kShooting); }
BENCHMARK(BM_CurveByHarmonicBalance)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_CurveByShooting)->Unit(benchmark::kMillisecond);

// The method of record beyond contact loss: a whole strongly impacting curve (sigma = 0.018,
// zeta = 0.005, omega in [0.6, 1.1]; orbits fly for up to 54 % of the period), with stability,
// checked against its jump-down fold (tests/periodic/shooting_test.cc: 0.7080583, both folds
// located).
void BM_ImpactingCurveByShooting(benchmark::State& state) {
  FrequencyResponseOptions options;
  options.method = PeriodicMethod::kShooting;
  options.omega_min = 0.6;
  options.omega_max = 1.1;
  const FrequencyResponse check = HertzFrequencyResponse(0.018, 0.005, options);
  if (check.folds.size() != 2 || std::abs(check.folds[0].omega - 0.7080583) > 1e-6) {
    state.SkipWithError("the jump-down fold is not where the tests put it");
  }
  for (auto _ : state) {
    FrequencyResponse r = HertzFrequencyResponse(0.018, 0.005, options);
    benchmark::DoNotOptimize(r.folds.data());
  }
  state.counters["points"] = static_cast<double>(check.points.size());
}
BENCHMARK(BM_ImpactingCurveByShooting)->Unit(benchmark::kMillisecond);

// Through contact loss: the branch from omega = 0.6 at sigma = 0.2, zeta = 0.02 bounces
// (eta_min down to -6.5) on its way up to 2.5. Harmonic balance follows it since its damping
// is the clamped eta's derivative (it had stalled, and frf fell back to shooting): each
// method's curve, checked against the other's fold and grazing point (tests:
// TraceFrequencyResponse.ClampedDampingTracesTheBouncingBranchAsShootingDoes).
FrequencyResponseOptions BouncingOptions(PeriodicMethod method) {
  FrequencyResponseOptions o = Options(method);
  o.omega_min = 0.6;
  o.omega_max = 2.5;
  o.continuation.max_step = 0.1;  // frf's
  return o;
}

void RunBouncing(benchmark::State& state, PeriodicMethod method) {
  const FrequencyResponseOptions options = BouncingOptions(method);
  const FrequencyResponse check = HertzFrequencyResponse(0.2, 0.02, options);
  const PeriodicMethod other_method = method == PeriodicMethod::kShooting
                                          ? PeriodicMethod::kHarmonicBalance
                                          : PeriodicMethod::kShooting;
  const FrequencyResponse other = HertzFrequencyResponse(0.2, 0.02, BouncingOptions(other_method));
  if (!check.ok() || !other.ok() || check.folds.size() != 1 || other.folds.size() != 1 ||
      check.grazing.size() != 1 || other.grazing.size() != 1 ||
      std::abs(check.folds[0].omega - other.folds[0].omega) > 1e-9 ||
      std::abs(check.grazing[0].omega - other.grazing[0].omega) > 1e-9) {
    state.SkipWithError("the two methods' curves disagree");
  }
  for (auto _ : state) {
    FrequencyResponse r = HertzFrequencyResponse(0.2, 0.02, options);
    benchmark::DoNotOptimize(r.folds.data());
  }
  state.counters["points"] = static_cast<double>(check.points.size());
}

void BM_BouncingBranchByHarmonicBalance(benchmark::State& state) {
  RunBouncing(state, PeriodicMethod::kHarmonicBalance);
}
void BM_BouncingBranchByShooting(benchmark::State& state) {
  RunBouncing(state, PeriodicMethod::kShooting);
}
BENCHMARK(BM_BouncingBranchByHarmonicBalance)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_BouncingBranchByShooting)->Unit(benchmark::kMillisecond);

}  // namespace
}  // namespace hertzcont

BENCHMARK_MAIN();
