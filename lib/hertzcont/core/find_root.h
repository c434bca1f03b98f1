#pragma once
/// A bracketed root finder for the continuation's event test functions (FindRoot): the
/// secant where it stays inside the bracket, Illinois false position where not, an optional
/// extrapolated last step, and the refusal of a jump as a root.
#include <algorithm>
#include <cmath>

namespace hertzcont {

/// g(s) = 0 on [a, b] with g(a) g(b) < 0: the secant through the last two estimates while it
/// stays inside the bracket, else Illinois false position on the bracket. (Illinois alone
/// took one correction more at the benchmark curve's upper fold: with one end of the bracket
/// stale it overshot, where the secant through the two latest estimates lands on the root.)
/// When `may_extrapolate(s, s_last, s_older)` accepts the secant's next estimate s, taken from
/// the two latest estimates, the root is returned there without evaluating g (*extrapolated):
/// the caller then extrapolates what it needs from the latest estimate.
/// A first estimate inside the bracket (else NaN) replaces the first secant step.
/// A bracket that shrinks onto a jump of g is no root: the search fails there (g's values at
/// both ends of the last bracket far above what its mean slope over the segment allows).
/// g(s, &value) evaluates g (false: the search fails). *root and *bracket are set on return;
/// the result says whether a root was located (to `tolerance` in s, or |g| <= value_tolerance).
template <typename G, typename X>
bool FindRoot(G&& g, double a, double ga, double b, double gb, double tolerance, double* root,
              double* bracket, double value_tolerance, X&& may_extrapolate, bool* extrapolated,
              double first_estimate = NAN) {
  *extrapolated = false;
  // Harmonic balance's branch at the paper's rig's jump-down fold (contact loss, H = 123, with
  // the switched damping force sampled: clamped_contact_damping = false) is
  // cut twice by the same hyperplanes: its correctors land on either sheet, and the tangent's
  // lambda component jumped between +1.2e-4 and -1.0e-4 across a final bracket of 4.5e-10,
  // 2.5e6 times the segment's mean slope (0.095) times the bracket at the nearer end. At a
  // root the estimates close in from one side at least, and that end's value was at most 5e-4
  // times the same on the rig's and the benchmark curves and in the tests.
  constexpr double kSteepest = 1e4;
  const double slope = std::abs(gb - ga) / (b - a);
  double fa = ga, fb = gb;  // g at the bracket's ends (ga, gb are Illinois' scaled values)
  const auto jumps = [&] {
    return std::min(std::abs(fa), std::abs(fb)) > kSteepest * slope * (b - a);
  };
  int side = 0;
  double previous = INFINITY;
  double s_older = a, g_older = ga, s_last = b, g_last = gb;  // the last two estimates
  for (int iteration = 0; iteration < 80; ++iteration) {
    double s = g_last != g_older ? s_last - g_last * (s_last - s_older) / (g_last - g_older) : NAN;
    if (iteration == 0 && first_estimate > a && first_estimate < b) s = first_estimate;
    // From the third estimate on both latest ones are estimates, not the bracket's ends.
    if (iteration >= 2 && s > a && s < b && may_extrapolate(s, s_last, s_older)) {
      *root = s;
      *bracket = b - a;
      *extrapolated = true;
      return true;
    }
    if (!(s > a && s < b)) s = (a * gb - b * ga) / (gb - ga);
    if (!(s > a && s < b)) s = 0.5 * (a + b);
    double gs;
    if (!g(s, &gs)) return false;
    s_older = s_last;
    g_older = g_last;
    s_last = s;
    g_last = gs;
    // g's own noise (the corrector's tolerance) can stall the estimates while the far end of
    // the bracket stays put: estimates that no longer move (far below the tolerance, since a
    // slowly converging sequence also takes small steps) are as good as it gets.
    if (std::abs(gs) <= value_tolerance) {
      *root = s;
      *bracket = b - a;
      return true;
    }
    if (b - a < tolerance || std::abs(s - previous) < 1e-3 * tolerance) {
      *root = s;
      *bracket = b - a;
      return !jumps();
    }
    previous = s;
    if ((gs < 0.0) == (ga < 0.0)) {
      a = s;
      ga = fa = gs;
      if (side == -1) gb *= 0.5;
      side = -1;
    } else {
      b = s;
      gb = fb = gs;
      if (side == +1) ga *= 0.5;
      side = +1;
    }
    // A continuous g's nearer end is never that steep, at any stage: the rest of the search
    // would only close in on the jump (the rig's took some 18 more correctors at 247 unknowns).
    if (jumps()) {
      *root = s;
      *bracket = b - a;
      return false;
    }
    // The bracket must shrink even when one end stays put: fall back to bisection then.
    if (iteration % 8 == 7) {
      const double mid = 0.5 * (a + b);
      double gm;
      if (!g(mid, &gm)) return false;
      if ((gm < 0.0) == (ga < 0.0)) {
        a = mid;
        ga = fa = gm;
      } else {
        b = mid;
        gb = fb = gm;
      }
    }
  }
  *root = (a * gb - b * ga) / (gb - ga);
  *bracket = b - a;
  return b - a < tolerance && !jumps();
}

}  // namespace hertzcont
