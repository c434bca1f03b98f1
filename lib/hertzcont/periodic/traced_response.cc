#include "hertzcont/periodic/traced_response.h"

#include "hertzcont/core/check.h"

namespace hertzcont {
namespace {

// A curve whose start was reached by raising the forcing (FrequencyResponse::
// started_by_forcing_ramp) says which orbit it starts from, and a shooting curve retried at a
// finer integrator tolerance (shooting_relative_tolerance) says so: it took longer, and its
// noise floor is lower.
void NoteHowTraced(const FrequencyResponse& r, const FrequencyResponseOptions& options,
                   std::string* note) {
  const auto add = [&](const std::string& text) {
    *note = note->empty() ? text : *note + "; " + text;
  };
  if (r.started_by_forcing_ramp && !r.points.empty()) {
    add(note->empty() ? "Newton from the linear response did not converge at omega = " +
                            FormatDigits(r.points.front().omega, 6) +
                            ": the curve starts from the orbit reached there by raising the "
                            "forcing from zero"
                      : "it starts from the orbit reached there by raising the forcing from zero");
  }
  if (r.shooting_relative_tolerance < options.shooting.integrator.relative_tolerance) {
    add("shooting retried at integrator rtol = " + FormatDigits(r.shooting_relative_tolerance, 3) +
        " after its corrector failed at the noise of rtol = " +
        FormatDigits(options.shooting.integrator.relative_tolerance, 3));
  }
}

}  // namespace

std::string TracedResponse::BriefReport() const {
  return std::string("by ") +
         (method == PeriodicMethod::kShooting ? "shooting" : "harmonic balance") + ": " +
         (note.empty() ? "" : note + "; ") + response.BriefReport();
}

std::string ResponseWindow::BriefReport() const {
  std::string report = "branch " + branch.BriefReport();
  if (other) report += "; the branch from the other end " + other->BriefReport();
  if (!other_failure.empty()) report += "; the branch from the other end failed: " + other_failure;
  return report;
}

TracedResponse TraceFrequencyResponse(double sigma, double zeta,
                                      const FrequencyResponseOptions& options, bool fall_back,
                                      ContinuationObserver* progress) {
  TracedResponse traced{HertzFrequencyResponse(sigma, zeta, options, progress), options.method,
                        options, ""};
  const FrequencyResponse& r = traced.response;
  // A start that even the forcing's ramp does not reach lies in contact loss, as a rule.
  const bool no_start = r.summary.termination == ContinuationTermination::kInitialPointFailed;
  if (r.ok() || options.method != PeriodicMethod::kHarmonicBalance || !fall_back ||
      (!no_start && (r.points.empty() || !r.points.back().contact_loss))) {
    NoteHowTraced(r, options, &traced.note);
    return traced;
  }
  const double start = options.from_above ? options.omega_max : options.omega_min;
  traced.note =
      no_start
          ? "harmonic balance found no orbit at omega = " + FormatDigits(start, 6) +
                ", from the linear response nor by raising the forcing: traced "
                "by shooting instead"
          : "harmonic balance stalled at omega = " + FormatDigits(r.points.back().omega, 6) +
                ", where the orbit loses contact (eta_min = " +
                FormatDigits(r.points.back().orbit.eta_min, 6) + "): traced by shooting instead";
  traced.method = PeriodicMethod::kShooting;
  traced.options.method = PeriodicMethod::kShooting;
  traced.options.refine_folds_by_shooting = false;
  traced.response = HertzFrequencyResponse(sigma, zeta, traced.options, progress);
  NoteHowTraced(traced.response, traced.options, &traced.note);
  return traced;
}

ResponseWindow TraceResponseWindow(double sigma, double zeta,
                                   const FrequencyResponseOptions& options, bool fall_back,
                                   ContinuationObserver* progress) {
  ResponseWindow window{TraceFrequencyResponse(sigma, zeta, options, fall_back, progress),
                        std::nullopt, ""};
  const TracedResponse& first = window.branch;
  if (!first.response.ok() || !ReturnsToItsStart(first.response, first.options)) return window;
  // By the first branch's method: a fallback taken there is taken here from the start.
  FrequencyResponseOptions reverse = first.options;
  reverse.from_above = !reverse.from_above;
  TracedResponse other = TraceFrequencyResponse(sigma, zeta, reverse, fall_back, progress);
  if (!other.response.ok() || other.response.points.empty()) {
    window.other_failure = other.response.summary.BriefReport();
  } else {
    window.other = std::move(other);
  }
  return window;
}

}  // namespace hertzcont
