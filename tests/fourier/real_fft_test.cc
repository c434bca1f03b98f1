#include "hertzcont/fourier/real_fft.h"

#include <fftw3.h>
#include <gtest/gtest.h>

#include <cmath>
#include <numbers>
#include <string>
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

// The wisdom built into the library is taken by the FFTW it runs with here (the build's),
// covers every size it is made for (FFTW_WISDOM_ONLY plans nothing without it), and replays
// the planner's own choices: transforms planned from it equal, to the bit, those planned
// afresh after FFTW has forgotten all wisdom.
TEST(FftWisdom, IsAcceptedAndPlansTheTransformsThePlannerWouldChoose) {
  const auto transform = [](int n) {
    RealFft fft(n);
    for (int j = 0; j < n; ++j) fft.real()[j] = std::sin(0.37 * j * j) + 1.0 / (1.0 + j);
    fft.Forward();
    std::vector<std::complex<double>> out(fft.spectrum().begin(), fft.spectrum().end());
    fft.Backward();
    for (int j = 0; j < n; ++j) out.emplace_back(fft.real()[j]);
    return out;
  };
  std::vector<double> real(16384);
  std::vector<fftw_complex> spectrum(16384 / 2 + 1);
  // With the library's flags (real_fft.cc), whether the wisdom in FFTW alone can plan size n.
  const auto wisdom_plans = [&](int n) {
    const unsigned flags = FFTW_ESTIMATE | FFTW_WISDOM_ONLY | (n <= 64 ? FFTW_UNALIGNED : 0u);
    fftw_plan forward = fftw_plan_dft_r2c_1d(n, real.data(), spectrum.data(), flags);
    fftw_plan backward = fftw_plan_dft_c2r_1d(n, spectrum.data(), real.data(), flags);
    const bool both = forward != nullptr && backward != nullptr;
    if (forward) fftw_destroy_plan(forward);
    if (backward) fftw_destroy_plan(backward);
    return both;
  };
  RealFft first(16);  // the library imports its wisdom before its first plan
  EXPECT_TRUE(FftWisdomAccepted());
  // ...and the large sizes' part before the first of those: the wisdom then plans 16384,
  // which nothing here has planned.
  RealFft large(1024);
  EXPECT_TRUE(FftWisdomAccepted());
  EXPECT_TRUE(wisdom_plans(16384));
  // The small part alone covers the small sizes, and not the next one (which would mean the
  // parts were cut elsewhere than kSmallFftWisdomSize says).
  fftw_forget_wisdom();
  ASSERT_EQ(fftw_import_wisdom_from_string(EmbeddedFftWisdom(false)), 1);
  for (int n = 16; n <= kSmallFftWisdomSize; n *= 2) EXPECT_TRUE(wisdom_plans(n)) << n;
  EXPECT_FALSE(wisdom_plans(2 * kSmallFftWisdomSize));
  fftw_forget_wisdom();
  ASSERT_EQ(fftw_import_wisdom_from_string(EmbeddedFftWisdom(false)), 1);
  ASSERT_EQ(fftw_import_wisdom_from_string(EmbeddedFftWisdom(true)), 1);
  std::vector<std::vector<std::complex<double>>> from_wisdom;
  for (int n = 16; n <= 16384; n *= 2) {
    EXPECT_TRUE(wisdom_plans(n)) << n;
    from_wisdom.push_back(transform(n));
  }
  fftw_forget_wisdom();
  int i = 0;
  for (int n = 16; n <= 16384; n *= 2, ++i) {
    const auto fresh = transform(n);
    ASSERT_EQ(fresh.size(), from_wisdom[i].size());
    for (size_t k = 0; k < fresh.size(); ++k) ASSERT_EQ(fresh[k], from_wisdom[i][k]) << n << " " << k;
  }
}

// Wisdom made for another set of solvers (here: its header's hash altered) is refused whole,
// and planning goes on as without it: the fallback when the run-time FFTW or CPU differs from
// the build's.
TEST(FftWisdom, ForeignWisdomIsRefusedAndPlanningStillWorks) {
  std::string wisdom = EmbeddedFftWisdom(false);
  const size_t hash = wisdom.find("#x");
  ASSERT_NE(hash, std::string::npos);
  wisdom[hash + 2] = wisdom[hash + 2] == '1' ? '2' : '1';
  fftw_forget_wisdom();
  EXPECT_EQ(fftw_import_wisdom_from_string(wisdom.c_str()), 0);
  const int n = 64;
  RealFft fft(n);
  for (int j = 0; j < n; ++j) fft.real()[j] = j % 5;
  fft.Forward();
  fft.Backward();
  for (int j = 0; j < n; ++j) EXPECT_NEAR(fft.real()[j] / n, j % 5, 1e-13);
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
