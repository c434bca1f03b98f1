// bench_contact_loss: sigma_star for one zeta, the whole contact-loss boundary, and a map of
// sigma_star over 100 damping ratios on 1 and 2 threads, in one run. Quote medians; the map's
// speed-up is the ratio of its two real times.
#include <benchmark/benchmark.h>

#include <cmath>
#include <vector>

#include "hertzcont/analytic/exact_backbone.h"
#include "hertzcont/ode/free_vibration.h"
#include "hertzcont/periodic/contact_loss.h"

namespace hertzcont {
namespace {

constexpr double kZeta = 0.005;

// sigma_star by shooting at a tight integrator: the reference of the accuracy checks.
double ReferenceSigmaStar() {
  TwoParameterOptions options;
  options.method = PeriodicMethod::kShooting;
  options.shooting.integrator.relative_tolerance = 1e-13;
  options.shooting.integrator.absolute_tolerance = 1e-15;
  return HertzSigmaStar(kZeta, options).sigma_star;
}

void SigmaStar(benchmark::State& state, const TwoParameterOptions& options) {
  static const double reference = ReferenceSigmaStar();
  const ContactLossBoundary check = HertzSigmaStar(kZeta, options);
  const double error = std::abs(check.sigma_star / reference - 1.0);
  if (!check.ok()) state.SkipWithError("sigma_star did not converge");
  for (auto _ : state) {
    ContactLossBoundary b = HertzSigmaStar(kZeta, options);
    benchmark::DoNotOptimize(b.sigma_star);
  }
  state.counters["relative_error"] = error;
  state.counters["estimated_error"] = check.sigma_star_error / check.sigma_star;
}

// The default: the boundary's minimum at truncation 1e-9, then sigma_star re-solved at
// omega_star at three truncations and extrapolated in H.
void BM_SigmaStarByHarmonicBalance(benchmark::State& state) {
  SigmaStar(state, TwoParameterOptions{});
}
BENCHMARK(BM_SigmaStarByHarmonicBalance)->Unit(benchmark::kMillisecond);

// Without the extrapolation: the boundary's minimum at truncation 10^-k, for comparison.
void BM_SigmaStarAtTruncation(benchmark::State& state) {
  TwoParameterOptions options;
  options.extrapolate_sigma_star = false;
  options.harmonic_balance.truncation_tolerance = std::pow(10.0, -static_cast<double>(state.range(0)));
  SigmaStar(state, options);
}
BENCHMARK(BM_SigmaStarAtTruncation)->Arg(9)->Arg(10)->Arg(11)->Unit(benchmark::kMillisecond);

void BM_SigmaStarByShooting(benchmark::State& state) {
  TwoParameterOptions options;
  options.method = PeriodicMethod::kShooting;
  SigmaStar(state, options);
}
BENCHMARK(BM_SigmaStarByShooting)->Unit(benchmark::kMillisecond);

// The parts of sigma_star that do not depend on the periodic solver.
void BM_GrazingFreeOrbitEstimate(benchmark::State& state) {
  for (auto _ : state) benchmark::DoNotOptimize(MeasureGrazingFreeOrbit().sigma_star_per_zeta());
}
BENCHMARK(BM_GrazingFreeOrbitEstimate)->Unit(benchmark::kMillisecond);

void BM_ExactBackboneAtGrazing(benchmark::State& state) {
  for (auto _ : state) benchmark::DoNotOptimize(ExactBackbone(1.5).omega0);
}
BENCHMARK(BM_ExactBackboneAtGrazing)->Unit(benchmark::kMicrosecond);

void BM_WholeBoundary(benchmark::State& state) {
  TwoParameterOptions options;
  options.method = state.range(0) == 0 ? PeriodicMethod::kHarmonicBalance : PeriodicMethod::kShooting;
  const ContactLossBoundary check = HertzContactLossBoundary(kZeta, options);
  if (!check.ok()) state.SkipWithError("the boundary did not converge");
  for (auto _ : state) {
    ContactLossBoundary b = HertzContactLossBoundary(kZeta, options);
    benchmark::DoNotOptimize(b.boundary.data());
  }
  state.counters["points"] = static_cast<double>(check.boundary.size());
}
BENCHMARK(BM_WholeBoundary)->ArgName("shooting")->Arg(0)->Arg(1)->Unit(benchmark::kMillisecond);

void BM_SigmaStarMap100(benchmark::State& state) {
  std::vector<double> zetas;
  for (int i = 0; i < 100; ++i) zetas.push_back(0.002 + 0.0002 * i);
  const int threads = static_cast<int>(state.range(0));
  for (auto _ : state) {
    std::vector<ContactLossBoundary> map = HertzSigmaStarMap(zetas, {}, threads);
    benchmark::DoNotOptimize(map.data());
  }
}
BENCHMARK(BM_SigmaStarMap100)->ArgName("threads")->Arg(1)->Arg(2)->UseRealTime()->Unit(benchmark::kMillisecond);

}  // namespace
}  // namespace hertzcont

BENCHMARK_MAIN();
