#pragma once
/// Frequency-response curves as a user asks for them: by the method asked for, or by
/// shooting where harmonic balance stalls in contact loss, and over the whole window, with
/// the branch from its other end where the first turns back (far past the cusp).
#include <optional>
#include <string>

#include "hertzcont/periodic/frequency_response.h"

namespace hertzcont {

/// One branch as traced, with the method that traced it and a note on how (empty: plainly).
struct TracedResponse {
  FrequencyResponse response;
  PeriodicMethod method{PeriodicMethod::kHarmonicBalance};
  /// The options it was traced with: the caller's, or shooting's after the fallback (no fold
  /// refinement then), for further runs on the same branch (its period doublings, jumps).
  FrequencyResponseOptions options;
  /// The fallback to shooting, a start reached by raising the forcing, or a shooting curve
  /// retried at a finer integrator tolerance, each in one clause ("; " between them).
  std::string note;

  /// "by harmonic balance: <note>; <the response's report>".
  std::string BriefReport() const;
};

/// HertzFrequencyResponse with `options`; where harmonic balance stalls on an orbit that
/// loses contact (it converges only algebraically in H there), or finds no start
/// at all, and fall_back is true, the curve is traced again by shooting (exact there, without
/// harmonic balance's fold refinement) and the note says so. Throws std::invalid_argument on
/// bad input; a failure is in response.summary.
TracedResponse TraceFrequencyResponse(double sigma, double zeta,
                                      const FrequencyResponseOptions& options,
                                      bool fall_back = true,
                                      ContinuationObserver* progress = nullptr);

/// A window's response: the branch from its start (options.from_above: omega_max), and, when
/// that branch returns to its start (ReturnsToItsStart), the branch from the other end,
/// traced with the same options reversed and the same fallback.
struct ResponseWindow {
  TracedResponse branch;
  std::optional<TracedResponse> other;  ///< when traced and not empty
  /// Why the other branch, needed, was not had (its summary); empty when it was or was not
  /// needed.
  std::string other_failure;

  /// Whether the first branch returned to its start (and so the other was needed).
  bool turned_back() const { return other.has_value() || !other_failure.empty(); }
  /// The first branch's report, then the other's (or why it is missing).
  std::string BriefReport() const;
};

/// Both branches as above. When the first branch fails, the other is not traced.
ResponseWindow TraceResponseWindow(double sigma, double zeta,
                                   const FrequencyResponseOptions& options, bool fall_back = true,
                                   ContinuationObserver* progress = nullptr);

}  // namespace hertzcont
