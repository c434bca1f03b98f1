// The library's jumps query: the two jump frequencies of the benchmark curve (sigma = 0.013,
// zeta = 0.005), then the curve itself over a window, as `hertzcont jumps` and `frf` find them.
#include <cstdio>

#include "hertzcont/periodic/jumps.h"
#include "hertzcont/periodic/traced_response.h"

int main() {
  using namespace hertzcont;
  const double sigma = 0.013, zeta = 0.005;

  const Jumps jumps = HertzJumps(sigma, zeta);  // from above the resonance to its second fold
  if (!jumps.ok()) {
    std::fprintf(stderr, "not converged: %s\n", jumps.BriefReport().c_str());
    return 3;
  }
  for (const ResponseEvent& fold : jumps.response.folds) {
    std::printf("jump %-4s at omega = %.12f (eta_min = %.9f)\n", fold.jump.c_str(), fold.omega,
                fold.orbit.eta_min);
  }

  FrequencyResponseOptions options;  // [0.85, 1.1] by harmonic balance, with stability
  const ResponseWindow window = TraceResponseWindow(sigma, zeta, options);
  if (!window.branch.response.ok()) return 3;
  int unstable = 0;
  for (const ResponsePoint& p : window.branch.response.points) unstable += p.stable ? 0 : 1;
  std::printf("curve: %zu points (%d unstable), %s\n", window.branch.response.points.size(),
              unstable, window.branch.response.summary.BriefReport().c_str());
  return 0;
}
