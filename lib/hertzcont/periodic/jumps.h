#pragma once
/// The two jump frequencies of the Hertz contact's primary resonance (SPEC.md's `jumps`): its
/// folds, found by tracing the curve down from above the resonance to its second fold.
#include <string>

#include "hertzcont/periodic/traced_response.h"

namespace hertzcont {

struct JumpsOptions {
  /// The lowest frequency searched: where the resonance bounces past it without folding
  /// back, its jump down lies below it (the note says so).
  double omega_min{0.2};
  /// The curve's options. Their omega_min, omega_max, from_above, stop_after_two_folds and
  /// stability are HertzJumps' own; the path between the folds runs at 100 times
  /// harmonic_balance.truncation_tolerance (at most 1e-3; at it where the contact opens), each
  /// fold refined to it. (`jumps` also sets refine_folds_by_shooting, unless --no-refine: a
  /// fold whose orbit loses contact is then shooting's, exact, instead of harmonic balance's,
  /// off by 1e-8 to 1e-5, more deep in contact loss.)
  FrequencyResponseOptions response{};
  /// Trace again by shooting where harmonic balance stalls in contact loss
  /// (TraceFrequencyResponse).
  bool fall_back_to_shooting{true};

  bool IsValid(std::string* why) const;
};

struct Jumps {
  /// The path from above: its grazing points and summary, its folds the jumps by increasing
  /// omega (jump up found from below where the resonance bounces past omega_min, jump down
  /// then absent). When !ok(), the run that failed.
  FrequencyResponse response;
  PeriodicMethod method{PeriodicMethod::kHarmonicBalance};
  /// The path's options as traced: its window [omega_min, omega_max] from above, and the
  /// method (shooting after the fallback).
  FrequencyResponseOptions options;
  /// How the folds were found where that differs from the plain path (the fallback to
  /// shooting, a resonance that bounces past omega_min), in clauses joined by "; ".
  std::string note;

  bool ok() const { return response.ok(); }
  /// "jumps (harmonic balance): down at omega = 0.956378235770, up at omega = ...", the note,
  /// then the path's report.
  std::string BriefReport() const;
};

/// The curve from omega = clamp(sqrt(1 + 2 sigma), 1.05, 1.5), where the linear amplitude is
/// a third of the way to contact loss and the steady state is unique, down to its second fold:
/// the primary resonance's two folds are met first wherever it leans (from below,
/// superharmonic resonances near omega = 1/2 would add their own). Throws
/// std::invalid_argument on bad input; a failure is in response.summary.
Jumps HertzJumps(double sigma, double zeta, const JumpsOptions& options = {},
                 ContinuationObserver* progress = nullptr);

}  // namespace hertzcont
