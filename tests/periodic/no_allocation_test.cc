// "No allocation inside the Newton loop": harmonic balance's residual and Jacobian, after the
// first evaluation has sized its buffers, must not touch the heap. Counted by interposing
// malloc in this executable (Eigen and operator new both end there); not under
// AddressSanitizer, whose own malloc this would displace.
#include <gtest/gtest.h>

#include <cstddef>

#include "hertzcont/model/duffing_oscillator.h"
#include "hertzcont/model/hertz_contact.h"
#include "hertzcont/periodic/harmonic_balance.h"

#if defined(__SANITIZE_ADDRESS__)
#define HERTZCONT_COUNT_MALLOC 0
#else
#define HERTZCONT_COUNT_MALLOC 1
#endif

namespace {
long allocations = 0;  // test-only: what the interposed allocator saw
}  // namespace

#if HERTZCONT_COUNT_MALLOC
extern "C" {
void* __libc_malloc(std::size_t size);
void* __libc_calloc(std::size_t count, std::size_t size);
void* __libc_realloc(void* pointer, std::size_t size);
void* malloc(std::size_t size) {
  ++allocations;
  return __libc_malloc(size);
}
void* calloc(std::size_t count, std::size_t size) {
  ++allocations;
  return __libc_calloc(count, size);
}
void* realloc(void* pointer, std::size_t size) {
  ++allocations;
  return __libc_realloc(pointer, size);
}
}
#endif

namespace hertzcont {
namespace {

// Allocations during `repeats` calls of f, after one call that may size buffers.
template <typename F>
long AllocationsIn(F&& f, int repeats = 10) {
  f();
  const long before = allocations;
  for (int i = 0; i < repeats; ++i) f();
  return allocations - before;
}

void ExpectNoAllocation(const Oscillator& model, const HarmonicLoad& load, int harmonics) {
  HarmonicBalanceOptions options;
  options.harmonics = harmonics;
  options.hill_harmonics = 0;
  const HarmonicBalance hb(model, load, options);
  const Vector u = hb.LinearGuess(Vector::Zero(model.num_dofs()), 0.97);
  Vector residual, jacobian_lambda;
  Matrix jacobian;
  EXPECT_EQ(AllocationsIn([&] { hb.Evaluate(u, 0.97, &residual, &jacobian, &jacobian_lambda); }), 0)
      << "residual and Jacobian";
  EXPECT_EQ(AllocationsIn([&] { hb.Evaluate(u, 0.97, &residual, nullptr, nullptr); }), 0)
      << "residual alone";
}

TEST(NoAllocation, CounterSeesAnAllocation) {
  if (!HERTZCONT_COUNT_MALLOC) GTEST_SKIP() << "malloc is AddressSanitizer's here";
  // The check below would pass vacuously if the interposer were not in use.
  EXPECT_GT(AllocationsIn([] { Vector v(100); v.setZero(); EXPECT_EQ(v.sum(), 0.0); }), 0);
}

TEST(NoAllocation, HertzHarmonicBalanceEvaluates) {
  if (!HERTZCONT_COUNT_MALLOC) GTEST_SKIP() << "malloc is AddressSanitizer's here";
  ExpectNoAllocation(HertzContact(0.005), HertzContact::Load(0.013, 0.0), 19);
}

TEST(NoAllocation, GenericModelHarmonicBalanceEvaluates) {
  if (!HERTZCONT_COUNT_MALLOC) GTEST_SKIP() << "malloc is AddressSanitizer's here";
  // Duffing has no NaturalForceSamples of its own: the default, with the problem's scratch.
  const DuffingOscillator duffing(0.01, 0.1);
  ExpectNoAllocation(duffing, HarmonicLoad{Vector::Zero(1), Vector::Constant(1, 0.05), 0.97}, 9);
}

}  // namespace
}  // namespace hertzcont
