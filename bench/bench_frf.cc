// bench_frf: the benchmark curve sigma = 0.013, zeta = 0.005 on omega in [0.85, 1.1] by
// harmonic balance and continuation, against a brute-force stepped-sine CVODE sweep that
// locates the same two jumps to a frequency step of 1e-3, all in one run. Quote medians
// (--benchmark_repetitions=5 --benchmark_report_aggregates_only=true); on a machine whose
// speed drifts, add --benchmark_enable_random_interleaving=true so that the curve and the
// sweep see the same phases (docs/performance.md).
#include <benchmark/benchmark.h>
#include <fcntl.h>
#include <fftw3.h>
#include <spawn.h>
#include <sys/wait.h>

#include <Eigen/LU>
#include <cmath>
#include <cstdlib>
#include <iostream>

#include "hertzcont/fourier/real_fft.h"
#include "hertzcont/model/hertz_contact.h"
#include "hertzcont/periodic/frequency_response.h"
#include "hertzcont/periodic/jumps.h"
#include "hertzcont/sweep/stepped_sine_sweep.h"

extern char** environ;

namespace hertzcont {
namespace {

constexpr double kSigma = 0.013, kZeta = 0.005;
// AUTO-07p's folds (data/reference/public_checks.json).
constexpr double kFoldDown = 0.956378235770, kFoldUp = 0.983393310361;

FrequencyResponseOptions CurveOptions(double tolerance, bool stability) {
  FrequencyResponseOptions o;
  o.omega_min = 0.85;
  o.omega_max = 1.1;
  o.stability = stability;
  o.harmonic_balance.truncation_tolerance = tolerance;
  return o;
}

// A benchmark that computed the wrong thing would be worthless: check before timing.
void RequireAccurateFolds(const FrequencyResponse& r, double tolerance, benchmark::State& state) {
  if (r.folds.size() != 2 || std::abs(r.folds[0].omega - kFoldDown) > tolerance ||
      std::abs(r.folds[1].omega - kFoldUp) > tolerance) {
    state.SkipWithError("folds are not at the reference values");
  }
}

void BM_FrfCurve(benchmark::State& state) {
  const double tolerance = std::pow(10.0, -static_cast<double>(state.range(0)));
  const FrequencyResponseOptions options = CurveOptions(tolerance, false);
  const FrequencyResponse check = HertzFrequencyResponse(kSigma, kZeta, options);
  RequireAccurateFolds(check, 1e-9, state);  // the accuracy the benchmark is defined at
  for (auto _ : state) {
    FrequencyResponse r = HertzFrequencyResponse(kSigma, kZeta, options);
    benchmark::DoNotOptimize(r.folds.data());
  }
  state.counters["points"] = static_cast<double>(check.points.size());
  state.counters["evaluations"] = check.summary.evaluations;
  state.counters["factorisations"] = check.summary.factorisations;
  state.counters["fold_err"] =
      std::max(std::abs(check.folds[0].omega - kFoldDown), std::abs(check.folds[1].omega - kFoldUp));
}
BENCHMARK(BM_FrfCurve)->Arg(6)->Arg(8)->Arg(9)->Arg(10)->Arg(11)->Unit(benchmark::kMillisecond);

// The same curve with FFTW's plans from a cache made outside the timed loop: what each curve
// of a study that traces many costs (the first one plans each sample count once).
void BM_FrfCurveWithPlanCache(benchmark::State& state) {
  FrequencyResponseOptions options = CurveOptions(1e-9, false);
  options.harmonic_balance.fft_plans = std::make_shared<FftPlans>();
  const FrequencyResponse check = HertzFrequencyResponse(kSigma, kZeta, options);
  RequireAccurateFolds(check, 1e-9, state);
  for (auto _ : state) {
    FrequencyResponse r = HertzFrequencyResponse(kSigma, kZeta, options);
    benchmark::DoNotOptimize(r.folds.data());
  }
  state.counters["sizes_planned"] = options.harmonic_balance.fft_plans->sizes();
}
BENCHMARK(BM_FrfCurveWithPlanCache)->Unit(benchmark::kMillisecond);

// The same curve with Newton's factorisation at every corrector iteration (no quasi-Newton
// steps): the corrector's own baseline, in the same run.
void BM_FrfCurveNewtonCorrector(benchmark::State& state) {
  FrequencyResponseOptions options = CurveOptions(1e-9, false);
  options.continuation.chord_contraction = 0.0;
  const FrequencyResponse check = HertzFrequencyResponse(kSigma, kZeta, options);
  RequireAccurateFolds(check, 1e-9, state);
  for (auto _ : state) {
    FrequencyResponse r = HertzFrequencyResponse(kSigma, kZeta, options);
    benchmark::DoNotOptimize(r.folds.data());
  }
  state.counters["evaluations"] = check.summary.evaluations;
  state.counters["factorisations"] = check.summary.factorisations;
}
BENCHMARK(BM_FrfCurveNewtonCorrector)->Unit(benchmark::kMillisecond);

void BM_FrfCurveWithStability(benchmark::State& state) {
  const FrequencyResponseOptions options = CurveOptions(1e-11, true);
  for (auto _ : state) {
    FrequencyResponse r = HertzFrequencyResponse(kSigma, kZeta, options);
    benchmark::DoNotOptimize(r.points.data());
  }
}
BENCHMARK(BM_FrfCurveWithStability)->Unit(benchmark::kMillisecond);

// Hill's method at every point by the companion matrix's whole spectrum: the baseline of the
// shift-invert path above, in the same run.
void BM_FrfCurveWithDenseStability(benchmark::State& state) {
  FrequencyResponseOptions options = CurveOptions(1e-11, true);
  options.harmonic_balance.hill_method = HillMethod::kDense;
  for (auto _ : state) {
    FrequencyResponse r = HertzFrequencyResponse(kSigma, kZeta, options);
    benchmark::DoNotOptimize(r.points.data());
  }
}
BENCHMARK(BM_FrfCurveWithDenseStability)->Unit(benchmark::kMillisecond);

// The paper's rig (sigma = 0.018 sqrt 2, zeta = 0.00863; SPEC.md's embedded default) by
// harmonic balance alone, through its contact loss (H = 128 there): its factorisations with
// every harmonic coupled (coupled_harmonics 0, the baseline), with the default 8 and with 12
// (the default until the thirteenth session).
void BM_RigCurveByHarmonicBalance(benchmark::State& state) {
  FrequencyResponseOptions options = CurveOptions(1e-9, false);
  options.harmonic_balance.coupled_harmonics = static_cast<int>(state.range(0));
  const double sigma = 0.018 * std::sqrt(2.0), zeta = 0.008633336003;
  const FrequencyResponse check = HertzFrequencyResponse(sigma, zeta, options);
  if (!check.ok() || check.folds.size() != 2) state.SkipWithError("the rig's curve failed");
  for (auto _ : state) {
    FrequencyResponse r = HertzFrequencyResponse(sigma, zeta, options);
    benchmark::DoNotOptimize(r.folds.data());
  }
  state.counters["evaluations"] = check.summary.evaluations;
  state.counters["factorisations"] = check.summary.factorisations;
}
BENCHMARK(BM_RigCurveByHarmonicBalance)
    ->ArgName("coupled_harmonics")
    ->Arg(0)
    ->Arg(8)
    ->Arg(12)
    ->Unit(benchmark::kMillisecond);

// The `jumps` search in process (HertzJumps, as the CLI runs it: refined folds, path at 100 x
// the tolerance): BM_JumpsProcess less this is the process's start-up and output.
void BM_JumpsInProcess(benchmark::State& state) {
  JumpsOptions options;
  options.response.refine_folds_by_shooting = true;  // as `jumps` sets it
  const Jumps check = HertzJumps(kSigma, kZeta, options);
  if (!check.ok()) state.SkipWithError("the jumps search failed");
  RequireAccurateFolds(check.response, 1e-9, state);
  for (auto _ : state) {
    Jumps jumps = HertzJumps(kSigma, kZeta, options);
    benchmark::DoNotOptimize(jumps.response.folds.data());
  }
  state.counters["evaluations"] = check.response.summary.evaluations;
}
BENCHMARK(BM_JumpsInProcess)->Unit(benchmark::kMillisecond);

// Runs a program to its end with its standard output to /dev/null; false when it failed.
bool RunProgram(const char* path, char** argv) {
  posix_spawn_file_actions_t actions;
  posix_spawn_file_actions_init(&actions);
  posix_spawn_file_actions_addopen(&actions, 1, "/dev/null", O_WRONLY, 0);
  pid_t pid;
  const bool started = posix_spawn(&pid, path, &actions, nullptr, argv, environ) == 0;
  posix_spawn_file_actions_destroy(&actions);
  if (!started) return false;
  int status = 0;
  waitpid(pid, &status, 0);
  return WIFEXITED(status) && WEXITSTATUS(status) == 0;
}

// The whole `hertzcont jumps` process: start-up, FFTW planning, option parsing included.
void BM_JumpsProcess(benchmark::State& state) {
  char arg0[] = HERTZCONT_CLI;
  char arg1[] = "jumps";
  char arg2[] = "--sigma";
  char arg3[] = "0.013";
  char arg4[] = "--zeta";
  char arg5[] = "0.005";
  char* argv[] = {arg0, arg1, arg2, arg3, arg4, arg5, nullptr};
  for (auto _ : state) {
    if (!RunProgram(HERTZCONT_CLI, argv)) state.SkipWithError("jumps failed");
  }
}
BENCHMARK(BM_JumpsProcess)->Unit(benchmark::kMillisecond);

// The floor under any process: starting and waiting for one that does nothing.
void BM_EmptyProcess(benchmark::State& state) {
  char arg0[] = "/bin/true";
  char* argv[] = {arg0, nullptr};
  for (auto _ : state) {
    if (!RunProgram(arg0, argv)) state.SkipWithError("/bin/true failed");
  }
}
BENCHMARK(BM_EmptyProcess)->Unit(benchmark::kMillisecond);

// The floor that FFTW puts under BM_JumpsProcess: a process that only starts FFTW as a `jumps`
// run does (bench/fftw_start.cc: the embedded wisdom imported, its three sample counts
// planned and run once), linked as the CLI is.
void BM_FftwStartProcess(benchmark::State& state) {
  char arg0[] = HERTZCONT_FFTW_START;
  char* argv[] = {arg0, nullptr};
  for (auto _ : state) {
    if (!RunProgram(arg0, argv)) state.SkipWithError("the FFTW start-up process failed");
  }
}
BENCHMARK(BM_FftwStartProcess)->Unit(benchmark::kMillisecond);

// Planning the three sizes a `jumps` process plans (N = 64, 32, 128), as a fresh process
// would: from no wisdom, and from the library's embedded wisdom (its small part, which holds
// those sizes, imported again each time). FFTW's planner itself, made once per process
// (~1 ms), is in neither.
void PlanJumpsSizes() {
  for (const int n : {64, 32, 128}) benchmark::DoNotOptimize(hertzcont::RealFft(n).size());
}
// Both leave the embedded wisdom in place again (both parts, whichever the library had
// imported), as every other benchmark has it.
void RestoreWisdom(benchmark::State& state) {
  fftw_forget_wisdom();
  for (const bool large : {false, true}) {
    if (fftw_import_wisdom_from_string(hertzcont::EmbeddedFftWisdom(large)) != 1) {
      state.SkipWithError("the embedded wisdom was refused");
    }
  }
}
void BM_PlanningWithoutWisdom(benchmark::State& state) {
  for (auto _ : state) {
    fftw_forget_wisdom();
    PlanJumpsSizes();
  }
  RestoreWisdom(state);
}
BENCHMARK(BM_PlanningWithoutWisdom)->Unit(benchmark::kMicrosecond);
void BM_PlanningFromEmbeddedWisdom(benchmark::State& state) {
  for (auto _ : state) {
    fftw_forget_wisdom();
    if (fftw_import_wisdom_from_string(hertzcont::EmbeddedFftWisdom()) != 1) {
      state.SkipWithError("the embedded wisdom was refused");
    }
    PlanJumpsSizes();
  }
  RestoreWisdom(state);
}
BENCHMARK(BM_PlanningFromEmbeddedWisdom)->Unit(benchmark::kMicrosecond);

// Baseline: what a user without continuation does. Increasing and decreasing scans with a
// step of 1e-3 across both jumps (0.95 .. 0.99), each frequency integrated to steady state.
void BM_CvodeSweepBaseline(benchmark::State& state) {
  const HertzContact model(kZeta);
  for (auto _ : state) {
    int jumps = 0;
    for (int direction : {+1, -1}) {
      SteppedSineOptions o;
      o.omega_start = direction > 0 ? 0.95 : 0.99;
      o.omega_end = direction > 0 ? 0.99 : 0.95;
      o.steps = 41;
      o.steady_state.tolerance = 1e-7;
      o.steady_state.samples_per_period = 64;
      const SweepResult r = SteppedSineSweep(model, HertzContact::Load(kSigma, 0.0),
                                             Vector::Zero(1), Vector::Zero(1), o);
      jumps += static_cast<int>(r.jumps.size());
    }
    if (jumps != 2) state.SkipWithError("the sweep did not see both jumps");
  }
}
BENCHMARK(BM_CvodeSweepBaseline)->Unit(benchmark::kMillisecond)->Iterations(1);

// Breakdown of one Newton step at the H the curve uses near each fold (9 and 33).
void BM_HbResidual(benchmark::State& state) {
  const HertzContact model(kZeta);
  HarmonicBalanceOptions options;
  options.harmonics = static_cast<int>(state.range(0));
  const HarmonicBalance hb(model, HertzContact::Load(kSigma, 0.0), options);
  const Vector u = hb.LinearGuess(Vector::Zero(1), 0.97);
  Vector r;
  for (auto _ : state) {
    hb.Evaluate(u, 0.97, &r, nullptr, nullptr);
    benchmark::DoNotOptimize(r.data());
  }
}
BENCHMARK(BM_HbResidual)->Arg(9)->Arg(33)->Unit(benchmark::kMicrosecond);

void BM_HbResidualAndJacobian(benchmark::State& state) {
  const HertzContact model(kZeta);
  HarmonicBalanceOptions options;
  options.harmonics = static_cast<int>(state.range(0));
  const HarmonicBalance hb(model, HertzContact::Load(kSigma, 0.0), options);
  const Vector u = hb.LinearGuess(Vector::Zero(1), 0.97);
  Vector r, jl;
  Matrix j;
  for (auto _ : state) {
    hb.Evaluate(u, 0.97, &r, &j, &jl);
    benchmark::DoNotOptimize(j.data());
  }
}
BENCHMARK(BM_HbResidualAndJacobian)->Arg(9)->Arg(33)->Unit(benchmark::kMicrosecond);

void BM_BorderedLu(benchmark::State& state) {
  const int n = 2 * static_cast<int>(state.range(0)) + 2;
  const Matrix a = Matrix::Random(n, n) + n * Matrix::Identity(n, n);
  Eigen::PartialPivLU<Matrix> lu(n);
  for (auto _ : state) {
    lu.compute(a);
    benchmark::DoNotOptimize(lu.matrixLU().data());
  }
}
BENCHMARK(BM_BorderedLu)->Arg(9)->Arg(33)->Unit(benchmark::kMicrosecond);

}  // namespace
}  // namespace hertzcont

BENCHMARK_MAIN();
