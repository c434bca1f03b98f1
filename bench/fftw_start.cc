// What a `hertzcont jumps --sigma 0.013 --zeta 0.005` process asks of FFTW, and nothing else:
// the library's embedded wisdom imported (by the first plan), the plans of the three sample
// counts the run uses (N = 64, 32, 128) made, and each transform run once. BM_FftwStartProcess
// spawns it: the floor that FFTW's own start-up puts under BM_JumpsProcess.
#include "hertzcont/fourier/real_fft.h"

int main() {
  double sum = 0.0;
  for (const int n : {64, 32, 128}) {
    hertzcont::RealFft fft(n);
    for (int i = 0; i < n; ++i) fft.real()[static_cast<size_t>(i)] = 1.0 + (i % 3);
    fft.Forward();
    fft.Backward();
    sum += fft.real()[0];
  }
  return sum > 0.0 ? 0 : 1;  // the transforms' results are used: nothing optimised away
}
