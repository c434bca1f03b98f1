#include "hertzcont/fourier/real_fft.h"

#include <gtest/gtest.h>

#include <cmath>
#include <numbers>
#include <thread>
#include <vector>

namespace hertzcont {
namespace {

// Against the DFT's definition, summed directly (independent of FFTW): agreement to rounding
// (n eps times the signal's size).
TEST(RealFft, ForwardAndBackwardMatchTheDefinition) {
  const int n = 24;
  RealFft fft(n);
  std::vector<double> x(n);
  for (int j = 0; j < n; ++j) x[j] = std::sin(0.3 * j) + 0.25 * j * j / n;
  for (int j = 0; j < n; ++j) fft.real()[j] = x[j];
  fft.Forward();
  for (int m = 0; m <= n / 2; ++m) {
    std::complex<double> sum = 0.0;
    for (int j = 0; j < n; ++j) sum += x[j] * std::polar(1.0, -2.0 * std::numbers::pi * j * m / n);
    EXPECT_LT(std::abs(fft.spectrum()[m] - sum), 1e-13) << m;
  }
  fft.Backward();  // unnormalised: n x
  for (int j = 0; j < n; ++j) EXPECT_NEAR(fft.real()[j], n * x[j], 1e-12) << j;
}

// Plans from a cache execute on each transform's own buffers: the same numbers as own plans,
// bit for bit, and each size planned once however many transforms ask for it.
TEST(FftPlans, SharedPlansGiveTheSameTransformsOnSeparateBuffers) {
  FftPlans plans;
  RealFft own(32), a(32, &plans), b(32, &plans), c(64, &plans);
  EXPECT_EQ(plans.sizes(), 2);
  for (int j = 0; j < 32; ++j) {
    own.real()[j] = a.real()[j] = std::cos(0.7 * j) * j;
    b.real()[j] = 1.0;
  }
  own.Forward();
  a.Forward();
  b.Forward();
  for (int m = 0; m <= 16; ++m) {
    EXPECT_EQ(a.spectrum()[m], own.spectrum()[m]) << m;
    EXPECT_EQ(b.spectrum()[m], m == 0 ? std::complex<double>(32.0) : 0.0) << m;
  }
}

// Many threads planning and executing at once (the cache and FFTW's planner are serialised,
// execution is not): each gets its own signal back.
TEST(FftPlans, IsSafeToShareAcrossThreads) {
  FftPlans plans;
  std::vector<double> errors(4, INFINITY);
  std::vector<std::thread> threads;
  for (int i = 0; i < 4; ++i) {
    threads.emplace_back([&, i] {
      double worst = 0.0;
      for (int repeat = 0; repeat < 200; ++repeat) {
        const int n = 16 << (repeat % 3);
        RealFft fft(n, &plans);
        for (int j = 0; j < n; ++j) fft.real()[j] = i + j;
        fft.Forward();
        fft.Backward();
        for (int j = 0; j < n; ++j) worst = std::max(worst, std::abs(fft.real()[j] / n - (i + j)));
      }
      errors[i] = worst;
    });
  }
  for (auto& t : threads) t.join();
  for (double e : errors) EXPECT_LT(e, 1e-12);
  EXPECT_EQ(plans.sizes(), 3);
}

}  // namespace
}  // namespace hertzcont
