#include "hertzcont/periodic/jumps.h"

#include <algorithm>
#include <cmath>
#include <memory>
#include <vector>

#include "hertzcont/core/check.h"
#include "hertzcont/fourier/real_fft.h"

namespace hertzcont {
namespace {

// Passes points on to `next` and stops the run once omega has fallen `run` below the highest
// omega reached (a branch that turned down for good, not a small loop).
class RunDownStop final : public ContinuationObserver {
 public:
  RunDownStop(ContinuationObserver* next, double run) : next_(next), run_(run) {}
  bool OnPoint(const BranchPoint& p, int index) override {
    if (next_ != nullptr && !next_->OnPoint(p, index)) return false;
    top_ = std::max(top_, p.lambda);
    ran_down_ = p.lambda < top_ - run_;
    return !ran_down_;
  }
  bool ran_down() const { return ran_down_; }
  std::string StopReason() const override {
    return ran_down_ ? "omega ran " + FormatDigits(run_, 3) + " below the highest reached" : "";
  }

 private:
  ContinuationObserver* next_;
  double run_;
  double top_{-INFINITY};
  bool ran_down_{false};
};

}  // namespace

std::string Jumps::BriefReport() const {
  std::string report = std::string("jumps (") +
                       (method == PeriodicMethod::kShooting ? "shooting" : "harmonic balance") +
                       "):";
  if (response.folds.empty()) report += " none";
  for (size_t i = 0; i < response.folds.size(); ++i) {
    const ResponseEvent& f = response.folds[i];
    report += std::string(i == 0 ? " " : ", ") + (f.jump.empty() ? "fold" : f.jump) +
              " at omega = " + FormatDigits(f.omega, 12);
  }
  if (!note.empty()) report += "; " + note;
  return report + "; " + response.BriefReport();
}

bool JumpsOptions::IsValid(std::string* why) const {
  return CheckField(std::isfinite(omega_min) && omega_min > 0.0 && omega_min < 1.0, "omega_min",
                    omega_min, "lie in (0, 1)", why) &&
         CheckNested(response, "response", why);
}

Jumps HertzJumps(double sigma, double zeta, const JumpsOptions& options,
                 ContinuationObserver* progress) {
  RequireValid(options, "HertzJumps");
  // Where the linear amplitude sigma / (omega^2 - 1) is 1/2, a third of the way to contact
  // loss, within [1.05, 1.5] (below the 1:2 region near omega = 2); the contact softens, so
  // nothing folds above omega = 1. At sigma = 0.013 that is 1.05: 20 points instead of 36
  // from 1.5 (the steps' cap is 5 zeta). (On the paper's rig, whose path loses contact, the
  // cost varies by 2-3x with the start however it is chosen: 0.34 s from 1.05, 0.38 s from
  // 1.2, 0.9 s from 1.5.)
  const double omega_top = std::clamp(std::sqrt(1.0 + 2.0 * sigma), 1.05, 1.5);
  FrequencyResponseOptions path = options.response;
  path.omega_min = options.omega_min;
  path.omega_max = omega_top;
  path.stability = false;
  path.stop_after_two_folds = true;
  path.from_above = true;
  path.harmonic_balance.fft_plans = std::make_shared<FftPlans>();  // a second run reuses them
  // Only the events are reported: the path to them runs at 100 x the tolerance, with fewer
  // harmonics, and each event is refined to the tolerance where it is found (at sigma = 0.013
  // the same folds to the last digit, 6.6 % fewer instructions in the process; on the paper's
  // rig, whose path loses contact, 15 %).
  const double tolerance = path.harmonic_balance.truncation_tolerance;
  path.harmonic_balance.path_truncation_tolerance =
      std::max(tolerance, std::min(1e-3, 100.0 * tolerance));
  TracedResponse traced =
      TraceFrequencyResponse(sigma, zeta, path, options.fall_back_to_shooting, progress);
  Jumps jumps{std::move(traced.response), traced.method, traced.options, traced.note};
  if (!jumps.ok()) return jumps;
  FrequencyResponse& r = jumps.response;
  // Far above the contact-loss threshold the bouncing resonance may lean past omega_min
  // without folding back (the period-1 bounce persists at low frequency, its flight growing
  // like T^2). Its jump down then lies below the window; the jump up is the fold of the
  // small-amplitude branch, found from below: the fold after which that branch runs down in
  // omega for good (it then stops once it has run kRunDown below the highest omega reached).
  // Superharmonic resonances put loops of folds of their own on that branch, at omega0 / k
  // for k >= 2, below omega = 1/2 since the contact only softens (at sigma = 0.2, zeta =
  // 0.005: 0.49395 and 0.49415, before the resonance's 0.87954; at zeta = 0.001 the loop
  // leans further down than any fixed run). So the branch is traced from above them, from
  // omega = 0.55, and from omega_min only when it does not fold back from there.
  std::string note;
  if (r.folds.size() < 2 && !r.points.empty() && r.points.back().contact_loss &&
      r.summary.termination == ContinuationTermination::kReachedBoundary) {
    constexpr double kRunDown = 0.02, kAboveSuperharmonics = 0.55;
    note =
        "the resonant branch still bounces at omega = " + FormatDigits(r.points.back().omega, 6) +
        " (eta_min = " + FormatDigits(r.points.back().orbit.eta_min, 6) + ") on leaving [" +
        FormatDigits(path.omega_min, 3) + ", " + FormatDigits(path.omega_max, 3) +
        "]: its jump down lies below omega_min";
    r.folds.clear();
    std::vector<double> starts{std::max(path.omega_min, kAboveSuperharmonics)};
    if (starts.front() != path.omega_min) starts.push_back(path.omega_min);
    for (const double start : starts) {
      FrequencyResponseOptions below = jumps.options;  // by the method that traced the path
      below.omega_min = start;
      below.from_above = false;
      below.stop_after_two_folds = false;
      RunDownStop stop(progress, kRunDown);
      FrequencyResponse low = HertzFrequencyResponse(sigma, zeta, below, &stop);
      if (!low.ok()) {
        jumps.response = std::move(low);  // the failure; the note keeps the fallback's
        return jumps;
      }
      const auto top = std::max_element(
          low.folds.begin(), low.folds.end(),
          [](const ResponseEvent& a, const ResponseEvent& b) { return a.omega < b.omega; });
      if (stop.ran_down() && top != low.folds.end()) {
        r.folds.push_back(*top);
        r.folds.back().jump = "up";
        if (start < kAboveSuperharmonics) {
          note += "; the small-amplitude branch folds back only below omega = " +
                  FormatDigits(kAboveSuperharmonics, 2) + ", where superharmonic resonances lie";
        }
        break;
      }
      if (start == path.omega_min) {
        note += "; the small-amplitude branch does not fold back within the window";
      }
    }
  }
  if (!note.empty()) jumps.note = jumps.note.empty() ? note : jumps.note + "; " + note;
  return jumps;
}

}  // namespace hertzcont
