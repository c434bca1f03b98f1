#include "hertzcont/periodic/contact_loss.h"

#include <algorithm>
#include <atomic>
#include <cmath>
#include <cstdio>
#include <exception>
#include <memory>
#include <thread>

#include "hertzcont/analytic/contact_loss_estimate.h"
#include "hertzcont/analytic/exact_backbone.h"
#include "hertzcont/analytic/multiple_scales.h"
#include "hertzcont/continuation/continue.h"
#include "hertzcont/core/check.h"
#include "hertzcont/model/hertz_contact.h"
#include "hertzcont/periodic/two_parameter.h"

namespace hertzcont {

ContinuationOptions TwoParameterContinuation() {
  ContinuationOptions c;
  c.max_step = 0.02;
  return c;
}

ShootingOptions TwoParameterShooting() {
  ShootingOptions s;
  s.integrator.relative_tolerance = 1e-12;
  s.integrator.absolute_tolerance = 1e-14;
  // Every orbit here grazes, where the Taylor series hand over to CVODE beside the minimum
  // anyway (1.77 s against 1.95 s for the boundary of tests/periodic/contact_loss_test.cc).
  // The mixed flows put sigma_star 4.7e-13 (3.5e-11 relative) above CVODE's at rtol 1e-13,
  // where CVODE and extrapolated harmonic balance agree to 4e-14: CVODE stays the reference.
  s.integrator.taylor_series = false;
  return s;
}

bool TwoParameterOptions::IsValid(std::string* why) const {
  return CheckNested(harmonic_balance, "harmonic_balance", why) &&
         CheckNested(shooting, "shooting", why) &&
         CheckNested(continuation, "continuation", why) &&
         CheckField(std::isfinite(omega_min) && omega_min > 0.0, "omega_min", omega_min,
                    "be > 0", why) &&
         CheckField(std::isfinite(omega_max) && omega_max > omega_min, "omega_max", omega_max,
                    "be > omega_min", why) &&
         CheckField(std::isfinite(sigma_max) && sigma_max > 0.0, "sigma_max", sigma_max,
                    "be > 0", why) &&
         CheckField(descent_truncation_tolerance > 0.0 && descent_truncation_tolerance < 1e-2,
                    "descent_truncation_tolerance", descent_truncation_tolerance,
                    "lie in (0, 1e-2)", why);
}

namespace {

// One orbit discretisation of the Hertz contact by the chosen method, its load's amplitude
// `sigma`: a one-parameter problem in omega at that forcing. The two-parameter systems call
// EvaluateAt with the forcing scale; built with sigma = 1, that scale is sigma itself.
// Harmonic balance in (omega, zeta) at a fixed forcing, for the fold locus in the damping. The
// Hertz force is affine in zeta (2 zeta eta' in contact, nothing in flight), so the residual's
// zeta-derivative is R(zeta = 1) - R(zeta = 0), exactly. It sets the shared model's zeta.
class DampingFamily final : public TwoParameterPeriodic {
 public:
  /// scale: the forcing scale passed to the HB (1 when its load carries sigma).
  DampingFamily(HertzContact& model, HarmonicBalance& hb, double scale)
      : model_(model), hb_(hb), sigma_(scale) {}
  int num_unknowns() const override { return hb_.num_unknowns(); }
  bool EvaluateAt(const Vector& u, double omega, double zeta, Vector* residual,
                  Matrix* jacobian_u, Matrix* jacobian_p) const override {
    if (!(zeta >= 0.0) || !std::isfinite(zeta)) return false;
    Matrix p;
    model_.set_zeta(zeta);
    if (!hb_.EvaluateAt(u, omega, sigma_, residual, jacobian_u, jacobian_p ? &p : nullptr)) {
      return false;
    }
    if (jacobian_p != nullptr) {
      Vector with, without;
      model_.set_zeta(1.0);
      const bool ok = hb_.EvaluateAt(u, omega, sigma_, &with, nullptr, nullptr);
      model_.set_zeta(0.0);
      const bool ok0 = hb_.EvaluateAt(u, omega, sigma_, &without, nullptr, nullptr);
      model_.set_zeta(zeta);
      if (!ok || !ok0) return false;
      jacobian_p->resize(u.size(), 2);
      jacobian_p->col(0) = p.col(0);
      jacobian_p->col(1) = with - without;
    }
    return true;
  }
  bool LeastGapAt(const Vector& u, double omega, double /*zeta*/, double* gap, Vector* gradient_u,
                  Vector* gradient_p) const override {
    return hb_.LeastGapAt(u, omega, sigma_, gap, gradient_u, gradient_p);
  }
  bool AdaptOrbit(const Vector& u, AdaptPurpose purpose) override {
    return hb_.AdaptOrbit(u, purpose);
  }
  Vector RemapOrbit(const Vector& v) const override { return hb_.RemapOrbit(v); }
  int discretisation() const override { return hb_.discretisation(); }

 private:
  HertzContact& model_;
  HarmonicBalance& hb_;
  double sigma_;
};

class HertzOrbits {
 public:
  HertzOrbits(double zeta, const TwoParameterOptions& options, double sigma)
      : model_(zeta), unit_(sigma) {
    const HarmonicLoad load = HertzContact::Load(sigma, 0.0);
    if (options.method == PeriodicMethod::kShooting) {
      ShootingOptions s = options.shooting;
      s.stability_monitor = false;
      shooting_ = std::make_unique<Shooting>(model_, load, s);
    } else {
      HarmonicBalanceOptions h = options.harmonic_balance;
      h.hill_harmonics = 0;
      hb_ = std::make_unique<HarmonicBalance>(model_, load, h);
    }
  }
  ContinuationProblem& problem() {
    return hb_ ? static_cast<ContinuationProblem&>(*hb_) : *shooting_;
  }
  TwoParameterPeriodic& orbit() {
    return hb_ ? static_cast<TwoParameterPeriodic&>(*hb_) : *shooting_;
  }
  // The family in (omega, zeta) at this object's sigma (harmonic balance only): the load
  // carries sigma, so the forcing scale stays 1.
  TwoParameterPeriodic& orbit_in_zeta() {
    RequireArgument(hb_ != nullptr, "the fold locus in zeta needs harmonic balance");
    if (!damping_) damping_ = std::make_unique<DampingFamily>(model_, *hb_, 1.0);
    return *damping_;
  }
  void set_zeta(double zeta) { model_.set_zeta(zeta); }
  // A starting orbit: the linear response at (omega, sigma).
  Vector Guess(double omega, double sigma) const {
    const HarmonicBalance linear(model_, HertzContact::Load(sigma, omega));
    const Vector c = linear.LinearGuess(Vector::Zero(1), omega);
    if (hb_) {
      // The linear response has harmonics 0 and 1 only; `linear`'s series (its default H)
      // may be longer than hb_'s (--harmonics 6 had written past the end of u).
      Vector u = Vector::Zero(hb_->num_unknowns());
      const Eigen::Index common = std::min(u.size(), c.size());
      u.head(common) = c.head(common);
      return u;
    }
    return linear.StateAtPhaseZero(c, omega);
  }
  // Matches the discretisation to a vector (HB's H follows its size; its samples are the
  // point's discretisation, or 0: samples_per_harmonic's).
  void Fit(const Vector& u, int samples = 0) {
    if (hb_) hb_->SetHarmonics((static_cast<int>(u.size()) - 1) / 2, samples);
  }
  OrbitSummary Summarize(const Vector& u, double omega, double sigma) {
    if (hb_) {
      Fit(u);
      return hb_->Summarize(u, omega);
    }
    return SummaryOf(model_, shooting_->AnalyseAt(u, omega, sigma / unit_));
  }

 private:
  HertzContact model_;
  double unit_;  // the load's amplitude: the forcing scale is sigma / unit_
  std::unique_ptr<HarmonicBalance> hb_;
  std::unique_ptr<Shooting> shooting_;
  std::unique_ptr<DampingFamily> damping_;
};

void Accumulate(const ContinuationSummary& run, ContinuationSummary* total) {
  const bool first_failure = total->ok() && !run.ok();
  if (total->termination == ContinuationTermination::kNotCalled || first_failure) {
    total->termination = run.termination;
    total->message = run.message;
  }
  total->points += run.points;
  total->rejected_steps += run.rejected_steps;
  total->newton_iterations += run.newton_iterations;
  total->evaluations += run.evaluations;
  total->factorisations += run.factorisations;
  total->adaptations += run.adaptations;
  total->seconds += run.seconds;
}

void Fail(const std::string& message, ContinuationSummary* summary) {
  summary->termination = ContinuationTermination::kInitialPointFailed;
  summary->message = message;
}

// Stops a two-parameter run once omega (the last unknown) leaves [omega_min, omega_max], and
// optionally at its first point beyond contact loss (monitor 0 negative).
class OmegaWindow final : public ContinuationObserver {
 public:
  OmegaWindow(double lo, double hi, bool stop_at_contact_loss = false)
      : lo_(lo), hi_(hi), stop_at_contact_loss_(stop_at_contact_loss) {}
  bool OnPoint(const BranchPoint& p, int) override {
    const double omega = p.u[p.u.size() - 1];
    if (stop_at_contact_loss_ && p.monitors.size() > 0 && p.monitors[0] < 0.0) {
      reason_ = "its orbit lost contact";
      return false;
    }
    if (omega >= lo_ && omega <= hi_) return true;
    reason_ = "omega left [" + FormatValue(lo_) + ", " + FormatValue(hi_) + "]";
    return false;
  }
  std::string StopReason() const override { return reason_; }

 private:
  double lo_, hi_;
  bool stop_at_contact_loss_;
  std::string reason_;
};

// Stops a one-parameter run at its first point beyond contact loss (monitor 0 negative).
class StopAtContactLoss final : public ContinuationObserver {
 public:
  bool OnPoint(const BranchPoint& p, int) override {
    return !(p.monitors.size() > 0 && p.monitors[0] < 0.0);
  }
  std::string StopReason() const override { return "its orbit lost contact"; }
};

// What a two-parameter branch's lambda is: sigma (zeta fixed) or zeta (sigma fixed).
struct LocusParameter {
  bool is_zeta{};
  double fixed{};  // the other parameter
  const char* name() const { return is_zeta ? "zeta" : "sigma"; }
};

LocusPoint MakeLocusPoint(HertzOrbits& orbits, const BranchPoint& p, const std::string& jump,
                          const LocusParameter& parameter) {
  const Vector u = p.u.head(p.u.size() - 1);
  LocusPoint point;
  point.sigma = parameter.is_zeta ? parameter.fixed : p.lambda;
  point.zeta = parameter.is_zeta ? p.lambda : parameter.fixed;
  point.omega = p.u[p.u.size() - 1];
  point.jump = jump;
  if (parameter.is_zeta) orbits.set_zeta(point.zeta);
  const OrbitSummary s = orbits.Summarize(u, point.omega, point.sigma);
  point.eta_min = s.eta_min;
  point.eta_max = s.eta_max;
  point.state = u;
  return point;
}

// The points of a run, cut at its first fold event when `to_first_fold` (the event appended).
std::vector<BranchPoint> RunPoints(const Branch& run, bool to_first_fold, const Event** fold) {
  *fold = nullptr;
  for (const Event& e : run.events) {
    if (e.type == EventType::kFold) {
      *fold = &e;
      break;
    }
  }
  if (!to_first_fold || *fold == nullptr) return run.points;
  std::vector<BranchPoint> points(run.points.begin(),
                                  run.points.begin() + (*fold)->after_point + 1);
  points.push_back((*fold)->point);
  return points;
}

ContinuationOptions TwoParameterSettings(const TwoParameterOptions& options, double sigma_lo,
                                         double sigma_hi, int direction) {
  ContinuationOptions c = options.continuation;
  if (options.method == PeriodicMethod::kShooting) {
    // Newton's steps carry the integrator's noise (relative_tolerance) amplified by the
    // inverse Jacobian: near resonance I - M is nearly singular, the more so the lighter the
    // damping, and the fold system's test function is itself a bordered solve on the
    // monodromy. Measured on the grazing system at zeta = 0.003: residuals at the 1e-11
    // floor, steps wandering between 1.2e-10 and 5e-9, so a 1e-11 tolerance was never met
    // and the boundary's start failed at zeta = 0.002, 0.003 and 0.008.
    c.newton_tolerance =
        std::max(c.newton_tolerance, 100.0 * options.shooting.integrator.relative_tolerance);
  }
  c.lambda_min = sigma_lo;
  c.lambda_max = sigma_hi;
  c.direction = direction;
  return c;
}

}  // namespace

namespace {

// The fold locus in lambda = sigma (parameter.fixed = zeta) or lambda = zeta (fixed = sigma),
// for lambda in [lo, hi].
FoldLocus TraceFoldLocus(const LocusParameter& parameter, double lo, double hi,
                         const TwoParameterOptions& options) {
  FoldLocus locus;
  locus.parameter = parameter.name();
  // The zeta and sigma of an orbit family at lambda.
  const auto zeta_at = [&](double lambda) { return parameter.is_zeta ? lambda : parameter.fixed; };
  const auto sigma_at = [&](double lambda) { return parameter.is_zeta ? parameter.fixed : lambda; };
  locus.zeta = parameter.is_zeta ? 0.0 : parameter.fixed;
  locus.sigma = parameter.is_zeta ? parameter.fixed : 0.0;

  // A start with two folds: 1.5 times the multiple-scales cusp forcing if the window allows
  // (for a locus in zeta, the damping whose cusp forcing is sigma / 1.5), else the end of the
  // window with the most hysteresis (the largest forcing, the smallest damping).
  const double first = parameter.is_zeta ? ForcedMultipleScales::CuspZeta(parameter.fixed / 1.5)
                                         : 1.5 * ForcedMultipleScales::CuspSigma(parameter.fixed);
  std::vector<double> starts = {std::clamp(first, lo, hi)};
  if (const double end = parameter.is_zeta ? lo : hi; end != starts[0]) starts.push_back(end);
  Branch curve;
  double lambda0 = NAN;
  long folds_found = 0;  // on the last curve tried (the one with the most hysteresis)
  for (double l : starts) {
    HertzOrbits trial(zeta_at(l), options, sigma_at(l));
    ContinuationOptions c = options.continuation;
    c.lambda_min = options.omega_min;
    c.lambda_max = options.omega_max;
    c.direction = +1;
    c.stop_after_folds = 2;
    curve = Continue(trial.problem(), trial.Guess(options.omega_min, sigma_at(l)), options.omega_min, c);
    Accumulate(curve.summary, &locus.summary);
    const auto folds = std::count_if(curve.events.begin(), curve.events.end(),
                                     [](const Event& e) { return e.type == EventType::kFold; });
    folds_found = folds;
    if (folds == 2) {
      lambda0 = l;
      break;
    }
  }
  if (std::isnan(lambda0)) {
    if (locus.summary.ok()) {
      // Not a failure: the curves were traced and have fewer than two folds.
      // The start with the most hysteresis has none: the whole window lies on the cusp's
      // side without it (below its forcing, or above its damping).
      const auto estimate = [](double value) {
        char text[32];
        std::snprintf(text, sizeof text, "%.4g", value);
        return std::string(text);
      };
      // Past the cusp (the start with the most hysteresis tried last), fewer than two folds
      // means one lies outside the window: at sigma = 0.05, zeta = 0.0086 the orbits impact
      // and the jump-down fold lies below omega = 0.6.
      const double cusp = parameter.is_zeta ? ForcedMultipleScales::CuspZeta(parameter.fixed)
                                            : ForcedMultipleScales::CuspSigma(parameter.fixed);
      const double most = starts.back();
      const bool past_cusp = parameter.is_zeta ? most < cusp : most > cusp;
      const std::string cusp_text =
          std::string(parameter.is_zeta ? "the cusp's damping (multiple scales: zeta = "
                                        : "the cusp's forcing (multiple scales: sigma = ") +
          estimate(cusp) + ")";
      locus.note = "no two folds in omega in [" + FormatValue(options.omega_min) + ", " +
                   FormatValue(options.omega_max) + "] at " + parameter.name() + " = " +
                   FormatValue(starts[0]) +
                   (starts.size() > 1 ? " or " + FormatValue(starts[1]) : std::string()) +
                   (past_cusp ? ", past " + cusp_text + ": " +
                                    (folds_found == 1 ? "one in the window, the other outside it"
                                                      : "none in the window")
                              : std::string(": the window lies ") +
                                    (parameter.is_zeta ? "above " : "below ") + cusp_text);
    }
    return locus;
  }
  std::vector<const Event*> folds;
  for (const Event& e : curve.events) {
    if (e.type == EventType::kFold) folds.push_back(&e);
  }
  HertzOrbits labels(zeta_at(lambda0), options, sigma_at(lambda0));
  const auto amplitude = [&](const Event& e) {
    const OrbitSummary s = labels.Summarize(e.point.u, e.point.lambda, sigma_at(lambda0));
    return s.eta_max - s.eta_min;
  };
  // Softening: the fold with the larger amplitude is the jump down (SPEC.md).
  const bool first_is_down = amplitude(*folds[0]) > amplitude(*folds[1]);
  // The cusp is the locus' smallest forcing, or its largest damping.
  const int toward_cusp = parameter.is_zeta ? +1 : -1;

  std::vector<std::vector<LocusPoint>> pieces;
  std::vector<LocusPoint> cusps;
  for (int f = 0; f < 2; ++f) {
    const Event& fold = *folds[static_cast<size_t>(f)];
    const std::string jump = (f == 0) == first_is_down ? "down" : "up";
    std::vector<LocusPoint> away, toward;
    for (const int direction : {-toward_cusp, toward_cusp}) {
      // In sigma: unit amplitude, so that the systems' forcing scale is sigma itself.
      HertzOrbits orbits(zeta_at(lambda0), options, parameter.is_zeta ? parameter.fixed : 1.0);
      orbits.Fit(fold.point.u, fold.point.discretisation);
      TwoParameterPeriodic& family = parameter.is_zeta ? orbits.orbit_in_zeta() : orbits.orbit();
      const int n = static_cast<int>(fold.point.u.size());
      Vector z0(n + 1);
      z0 << fold.point.u, fold.point.lambda;
      FoldSystem system(family, fold.point.tangent.head(n), z0, lambda0);
      ContinuationOptions c = TwoParameterSettings(options, lo, hi, direction);
      if (direction == toward_cusp) c.stop_after_folds = 1;
      // The locus ends where the fold orbit starts to lose contact. Harmonic balance
      // converges only algebraically in H beyond; shooting could go on, but beyond grazing
      // the condition det(monodromy - I) = 0 is met at branch points as well as at folds, and
      // a CVODE stepped-sine scan at sigma = 0.018, zeta = 0.005 jumps at omega = 0.785 where
      // shooting's "fold locus" says 0.69: that part is not validated, so it is not traced.
      const bool hb = options.method == PeriodicMethod::kHarmonicBalance;
      OmegaWindow window(options.omega_min, options.omega_max, /*stop_at_contact_loss=*/true);
      Branch run = Continue(system, z0, lambda0, c, &window);
      // Nor does the corrector always get that far: a failure on the way into contact loss
      // (the last accepted orbit within 0.05 of grazing) ends the locus there, with a note.
      const bool near_grazing = !run.points.empty() && run.points.back().monitors.size() > 0 &&
                                run.points.back().monitors[0] < 0.05;
      // Shooting too: its period map has a corner there (only continuous), where its
      // corrector failed at sigma = 0.0133038 (zeta = 0.005) at the smallest step, 1e-10
      // from the grazing that harmonic balance locates at 0.01330380523.
      if (!run.summary.ok() && near_grazing) {
        locus.note = (hb ? "harmonic balance" : "shooting") + std::string(" does not follow the ") +
                     jump + " fold into contact loss beyond " + parameter.name() + " = " +
                     FormatValue(run.points.back().lambda) +
                     (hb ? " (harmonic balance converges slowly in H there)"
                         : " (the period map has a corner where the orbit starts to lose contact)");
        run.summary.termination = ContinuationTermination::kObserverStopped;
        run.summary.message = "the fold's orbit reaches contact loss";
      }
      Accumulate(run.summary, &locus.summary);
      for (const Event& e : run.events) {
        if (e.type != EventType::kGrazing) continue;
        if (e.located) {
          locus.grazing.push_back(MakeLocusPoint(orbits, e.point, jump, parameter));
          continue;
        }
        // The period map is only continuous (not differentiable) where an orbit starts to
        // lose contact, so the locus has a corner there and the corrector may not converge
        // on it: the bracket is reported instead.
        const auto& a = run.points[static_cast<size_t>(e.after_point)];
        const double other = static_cast<size_t>(e.after_point) + 1 < run.points.size()
                                 ? run.points[static_cast<size_t>(e.after_point) + 1].lambda
                                 : a.lambda;
        if (!locus.note.empty()) locus.note += "; ";
        locus.note += "the " + jump + " fold's orbit starts to lose contact between " +
                      parameter.name() + " = " + FormatValue(std::min(a.lambda, other)) +
                      " and " + FormatValue(std::max(a.lambda, other)) + " (not located)";
      }
      const Event* cusp = nullptr;
      std::vector<BranchPoint> points = RunPoints(run, direction == toward_cusp, &cusp);
      // The point that stopped the run lies beyond contact loss: not part of the locus.
      if (!points.empty() && points.back().monitors.size() > 0 && points.back().monitors[0] < 0.0) {
        points.pop_back();
      }
      std::vector<LocusPoint>& side = direction == toward_cusp ? toward : away;
      for (const BranchPoint& p : points) side.push_back(MakeLocusPoint(orbits, p, jump, parameter));
      if (direction == toward_cusp && cusp != nullptr) {
        cusps.push_back(MakeLocusPoint(orbits, cusp->point, "", parameter));
        side.pop_back();  // the cusp belongs to neither branch
      }
    }
    // Each branch is listed from its far end to the cusp (down) or from the cusp on (up).
    std::vector<LocusPoint> branch(away.rbegin(), away.rend());
    branch.insert(branch.end(), toward.begin() + (toward.empty() ? 0 : 1), toward.end());
    if (jump == "up") std::reverse(branch.begin(), branch.end());
    pieces.push_back(branch);
  }
  const std::vector<LocusPoint>& down = first_is_down ? pieces[0] : pieces[1];
  const std::vector<LocusPoint>& up = first_is_down ? pieces[1] : pieces[0];
  locus.points = down;
  if (!cusps.empty()) locus.points.push_back(cusps.front());
  locus.points.insert(locus.points.end(), up.begin(), up.end());
  if (!cusps.empty()) {
    locus.has_cusp = true;
    locus.cusp = cusps.front();
    if (cusps.size() == 2) locus.cusp_mismatch = std::abs(cusps[0].omega - cusps[1].omega);
  }
  return locus;
}

}  // namespace

namespace {

// A positive fixed parameter and a range lo < hi of positive values, by name.
void RequireLocusInput(const char* fixed_name, double fixed, const std::string& range_name,
                       double lo, double hi, const TwoParameterOptions& options) {
  std::string why;
  RequireArgument(CheckField(std::isfinite(fixed) && fixed > 0.0, fixed_name, fixed, "be > 0", &why), why);
  RequireArgument(CheckField(std::isfinite(lo) && lo > 0.0, range_name + "_min", lo, "be > 0", &why), why);
  RequireArgument(CheckField(std::isfinite(hi) && hi > lo, range_name + "_max", hi,
                             "be > " + range_name + "_min", &why), why);
  RequireValid(options, "TwoParameterOptions");
}

}  // namespace

FoldLocus HertzFoldLocus(double zeta, double sigma_min, double sigma_max,
                         const TwoParameterOptions& options) {
  RequireLocusInput("zeta", zeta, "sigma", sigma_min, sigma_max, options);
  return TraceFoldLocus({false, zeta}, sigma_min, sigma_max, options);
}

FoldLocus HertzFoldLocusInDamping(double sigma, double zeta_min, double zeta_max,
                                  const TwoParameterOptions& options) {
  RequireLocusInput("sigma", sigma, "zeta", zeta_min, zeta_max, options);
  RequireArgument(options.method == PeriodicMethod::kHarmonicBalance,
                  "the fold locus in zeta is computed by harmonic balance only");
  return TraceFoldLocus({true, sigma}, zeta_min, zeta_max, options);
}

namespace {

// A grazing orbit to start from: the frequency response at a forcing just above the
// small-damping estimate of sigma_star, traced from below resonance to its first grazing
// orbit (near the peak, close to the boundary's minimum). If that forcing is still below the
// boundary, it grows by half until sigma_max. False if no grazing orbit is found.
// The search runs in the window; `around_peak`, from below the resonance to past its peak
// whatever the window (the boundary is then traced from there into it): for windows near,
// above or below the resonance ([0.95, 0.96] had failed at its linear-response start, [1, 1.2]
// and [0.3, 0.6] found no grazing orbit or no minimum).
bool FirstGrazingOrbit(double zeta, const TwoParameterOptions& options, double estimate,
                       bool around_peak, HertzOrbits* orbits, Vector* u, double* omega,
                       double* sigma, ContactLossBoundary* result) {
  const double omega_peak = ExactBackbone(1.5).omega0;
  const double below = omega_peak - 0.1 - 10.0 * zeta;
  double omega_start = std::max(options.omega_min, below);
  double omega_end = options.omega_max;
  if (around_peak) {
    omega_start = std::max(below, 0.5 * omega_peak);
    omega_end = std::max(omega_end, omega_peak + 0.05);
  }
  if (!(omega_start < omega_end)) {
    Fail("the window omega in [" + FormatValue(options.omega_min) + ", " +
             FormatValue(options.omega_max) + "] lies below the search's start " +
             FormatValue(omega_start),
         &result->summary);
    return false;
  }
  // The search needs no more accuracy than a Newton start: a coarse truncation.
  TwoParameterOptions coarse = options;
  coarse.harmonic_balance.truncation_tolerance =
      std::max(options.harmonic_balance.truncation_tolerance, 1e-6);
  // The estimate runs high at large damping (1.033 sigma_star at zeta = 0.25): a sigma_max
  // between the two is tried itself.
  for (double s = std::min(1.02 * estimate, options.sigma_max); s <= options.sigma_max; s *= 1.5) {
    HertzOrbits start(zeta, coarse, s);
    ContinuationOptions c = options.continuation;
    // The path to the grazing orbit is not output: large steps, and its folds are not
    // located. With harmonic balance the grazing orbit is only roughly located on the coarse
    // truncation (the grazing system corrects it); shooting's is exact at no extra cost.
    c.max_step = std::max(c.max_step, ContinuationOptions{}.max_step);
    c.locate_folds = false;
    // Unguided steps, as before the monitor guard: the guard lands a point next to the
    // grazing zero, which changes the side the located orbit falls on. Shooting's grazing
    // system, whose period map has a kink there, then failed from the orbit 2e-11 on the
    // contact side (it converges from the one 2e-11 on the bouncing side).
    c.guard_monitors = false;
    if (options.method == PeriodicMethod::kHarmonicBalance) c.event_tolerance = 1e-4;
    c.lambda_min = omega_start;
    c.lambda_max = omega_end;
    c.direction = +1;
    StopAtContactLoss stop;
    const Branch run = Continue(start.problem(), start.Guess(omega_start, s), omega_start, c, &stop);
    Accumulate(run.summary, &result->summary);
    if (!run.summary.ok()) return false;
    for (const Event& e : run.events) {
      if (e.type != EventType::kGrazing) continue;
      *u = e.point.u;
      *omega = e.point.lambda;
      *sigma = s;
      orbits->Fit(*u, e.point.discretisation);
      return true;
    }
  }
  Fail("no grazing orbit for omega in [" + FormatValue(omega_start) + ", " +
           FormatValue(omega_end) + "] and sigma <= " + FormatValue(options.sigma_max) +
           " (the small-damping estimate of sigma_star: " + FormatValue(estimate) + ")",
       &result->summary);
  result->grazing_found = false;
  return false;
}

// sigma_star by harmonic balance beyond the boundary's truncation. At grazing the
// compression touches zero quadratically, so the 3/2-power force is C^2 with a jump in its
// third derivative: the orbit's harmonics decay like k^-6 and a grazing quantity's
// truncation error like H^-5 (measured: differences over H, 1.25 H, 1.25^2 H shrink by
// 1.25^4.85..4.89; tests/periodic/contact_loss_test.cc). Three solves at fixed omega_star,
// two Richardson steps; their difference is the error estimate.
// Sixteen samples per harmonic keep the aliasing of the kink (phase-dependent, ~N^-4, which
// no extrapolation removes) below 1e-13.
bool ExtrapolateSigmaStar(double zeta, const TwoParameterOptions& options, const Vector& state,
                          double omega_star, double sigma_star, double* sigma, double* error) {
  const HertzContact model(zeta);
  const int h0 = std::max(32, (static_cast<int>(state.size()) - 1) / 2);
  constexpr double kRatio = 1.25;
  constexpr double kRate = 5.0;
  double values[3];
  int harmonics[3];
  for (int i = 0; i < 3; ++i) {
    harmonics[i] = i == 0 ? h0 : static_cast<int>(std::lround(kRatio * harmonics[i - 1]));
  }
  HarmonicBalanceOptions h = options.harmonic_balance;
  h.harmonics = harmonics[0];
  h.min_harmonics = std::min(h.min_harmonics, harmonics[0]);
  h.max_harmonics = std::max(h.max_harmonics, harmonics[2]);
  h.adaptive = false;
  h.samples_per_harmonic = 16;
  h.hill_harmonics = 0;
  // One solver for all three (its FFT plans are made once per sample count).
  HarmonicBalance hb(model, HertzContact::Load(1.0, 0.0), h);
  GrazingSystem system(hb);
  Vector u = state;
  double s = sigma_star;
  for (int i = 0; i < 3; ++i) {
    hb.SetHarmonics(harmonics[i]);
    const int n = hb.num_unknowns();
    Vector z = Vector::Zero(n + 1);
    const int kept = std::min<int>(n, static_cast<int>(u.size()));
    z.head(kept) = u.head(kept);
    z[n] = omega_star;
    Vector normal = Vector::Zero(n + 2);
    normal[n] = 1.0;  // the hyperplane omega = omega_star; sigma is free
    if (!SolveOnHyperplane(system, normal, &z, &s, options.continuation)) return false;
    values[i] = s;
    u = z.head(n);
  }
  const auto richardson = [&](int a, int b) {
    const double r = std::pow(static_cast<double>(harmonics[b]) / harmonics[a], kRate);
    return values[b] + (values[b] - values[a]) / (r - 1.0);
  };
  const double first = richardson(0, 1), second = richardson(1, 2);
  *sigma = second;
  *error = std::abs(second - first);
  return std::isfinite(second);
}

ContactLossBoundary TraceBoundary(double zeta, const TwoParameterOptions& options, bool whole_curve,
                                  bool around_peak) {
  std::string why;
  RequireArgument(CheckField(std::isfinite(zeta) && zeta > 0.0, "zeta", zeta, "be > 0", &why), why);
  RequireValid(options, "TwoParameterOptions");
  ContactLossBoundary result;
  result.zeta = zeta;
  result.small_damping_estimate = SmallDampingSigmaStar(zeta);

  const bool extrapolate =
      options.method == PeriodicMethod::kHarmonicBalance && options.extrapolate_sigma_star;
  // When only sigma_star is wanted and it is extrapolated, the descent has only omega_star to
  // deliver, which the boundary's flat minimum makes insensitive to the truncation.
  TwoParameterOptions run_options = options;
  if (!whole_curve && extrapolate) {
    run_options.harmonic_balance.truncation_tolerance =
        std::max(options.harmonic_balance.truncation_tolerance, options.descent_truncation_tolerance);
  }
  double omega0 = 0.0, sigma0 = 0.0;
  Vector u0;
  HertzOrbits orbits(zeta, run_options, 1.0);
  if (!FirstGrazingOrbit(zeta, run_options, result.small_damping_estimate, around_peak, &orbits,
                         &u0, &omega0, &sigma0, &result)) {
    return result;
  }
  // A start outside the window (around_peak): traced in a window widened to reach it, and
  // the points outside the asked one dropped; sigma_star may then lie outside.
  const bool widened = omega0 < options.omega_min || omega0 > options.omega_max;
  const double lo = widened ? std::min(options.omega_min, omega0 - 0.05) : options.omega_min;
  const double hi = widened ? std::max(options.omega_max, omega0 + 0.05) : options.omega_max;
  const auto inside = [&](double omega) {
    return omega >= options.omega_min && omega <= options.omega_max;
  };
  // The search ran on a coarse truncation: refine the start to the requested one (the
  // continuation adapts only the points after it).
  for (int pass = 0; pass < 4 && orbits.orbit().AdaptOrbit(u0, AdaptPurpose::kEventPoint); ++pass) {
    u0 = orbits.orbit().RemapOrbit(u0);
  }
  const int n = static_cast<int>(u0.size());
  Vector z0(n + 1);
  z0 << u0, omega0;
  std::vector<std::vector<LocusPoint>> sides;
  // Decreasing sigma leads to the minimum; the other direction climbs away from resonance.
  for (const int direction : whole_curve ? std::vector<int>{-1, +1} : std::vector<int>{-1}) {
    orbits.Fit(u0);
    GrazingSystem system(orbits.orbit());
    ContinuationOptions c = TwoParameterSettings(options, 0.0, options.sigma_max, direction);
    if (!whole_curve) {
      // Only the minimum is output: large steps to it.
      c.stop_after_folds = 1;
      c.max_step = std::max(c.max_step, ContinuationOptions{}.max_step);
    }
    OmegaWindow window(lo, hi);
    const Branch run = Continue(system, z0, sigma0, c, &window);
    Accumulate(run.summary, &result.summary);
    const Event* first = nullptr;
    std::vector<BranchPoint> points = RunPoints(run, !whole_curve, &first);
    // omega is a point's last unknown (its orbit's size follows its discretisation).
    const auto omega_of = [](const BranchPoint& p) { return p.u[p.u.size() - 1]; };
    if (!points.empty()) {
      const double last_omega = omega_of(points.back());
      if (last_omega < lo || last_omega > hi) points.pop_back();
    }
    std::vector<LocusPoint> side;
    for (const BranchPoint& p : points) {
      if (inside(omega_of(p))) side.push_back(MakeLocusPoint(orbits, p, "", {false, zeta}));
    }
    sides.push_back(side);
    for (const Event& e : run.events) {
      if (e.type != EventType::kFold) continue;
      if (!whole_curve && &e != first) continue;
      LocusPoint extremum = MakeLocusPoint(orbits, e.point, "", {false, zeta});
      // A minimum when the neighbouring point lies higher.
      const double neighbour = run.points[static_cast<size_t>(e.after_point)].lambda;
      extremum.jump = neighbour > e.point.lambda ? "minimum" : "maximum";
      result.extrema.push_back(extremum);
    }
  }
  result.boundary.assign(sides[0].rbegin(), sides[0].rend());
  if (sides.size() == 2 && !sides[1].empty()) {
    // Both sides begin at the start, unless it lay outside the window (dropped from both).
    result.boundary.insert(result.boundary.end(), sides[1].begin() + (widened ? 0 : 1),
                           sides[1].end());
  }
  std::sort(result.extrema.begin(), result.extrema.end(),
            [](const LocusPoint& a, const LocusPoint& b) { return a.omega < b.omega; });
  const LocusPoint* minimum = nullptr;
  for (const LocusPoint& e : result.extrema) {
    if (e.jump == "minimum" && (minimum == nullptr || e.sigma < minimum->sigma)) minimum = &e;
  }
  if (minimum == nullptr) {
    if (result.ok()) {
      Fail("the boundary has no minimum in omega in [" + FormatValue(options.omega_min) + ", " +
               FormatValue(options.omega_max) + "]",
           &result.summary);
    }
    return result;
  }
  result.sigma_star = minimum->sigma;
  result.omega_star = minimum->omega;
  const LocusPoint star = *minimum;  // a copy: the extrema may shrink below
  if (widened) {
    // Outside the window only sigma_star's minimum stays (it may lie there).
    std::erase_if(result.extrema, [&](const LocusPoint& e) {
      return !inside(e.omega) && !(e.omega == star.omega && e.sigma == star.sigma);
    });
  }
  if (extrapolate && result.ok() &&
      !ExtrapolateSigmaStar(zeta, options, star.state, star.omega, star.sigma, &result.sigma_star,
                            &result.sigma_star_error)) {
    Fail("sigma_star's re-solve at omega_star = " + FormatValue(star.omega) + " did not converge",
         &result.summary);
  }
  return result;
}

// Shooting's Newton steps carry the integrator's noise times the inverse Jacobian, which
// grows like 1/zeta near resonance: at zeta = 0.001 and rtol 1e-12 the grazing system's start
// stalled above its tolerance. A start that fails so is retried once at a tenth of the
// integrator's tolerances (measured: rtol 1e-13 starts at zeta = 0.001), and the summary says so.
// A trace that fails from a start in the window is tried again from a search around the
// resonance's peak (FirstGrazingOrbit): windows away from the peak. The first failure's
// account is kept when both fail and the search did not get as far.
ContactLossBoundary TraceBoundaryAroundPeak(double zeta, const TwoParameterOptions& options,
                                            bool whole_curve) {
  ContactLossBoundary in_window = TraceBoundary(zeta, options, whole_curve, false);
  if (in_window.ok()) return in_window;
  ContactLossBoundary around = TraceBoundary(zeta, options, whole_curve, true);
  return around.ok() || !around.boundary.empty() || in_window.boundary.empty() ? around : in_window;
}

ContactLossBoundary TraceBoundaryRetrying(double zeta, const TwoParameterOptions& options,
                                          bool whole_curve) {
  ContactLossBoundary result = TraceBoundaryAroundPeak(zeta, options, whole_curve);
  const IntegratorOptions& integrator = options.shooting.integrator;
  if (options.method != PeriodicMethod::kShooting ||
      result.summary.termination != ContinuationTermination::kInitialPointFailed ||
      integrator.relative_tolerance < 1e-14) {
    return result;
  }
  TwoParameterOptions tighter = options;
  tighter.shooting.integrator.relative_tolerance = 0.1 * integrator.relative_tolerance;
  tighter.shooting.integrator.absolute_tolerance = 0.1 * integrator.absolute_tolerance;
  ContactLossBoundary retried = TraceBoundaryAroundPeak(zeta, tighter, whole_curve);
  if (!retried.ok()) return result;
  retried.summary.message = "retried at rtol " +
                            FormatValue(tighter.shooting.integrator.relative_tolerance) +
                            " after: " + result.summary.message;
  return retried;
}

}  // namespace

ContactLossBoundary HertzContactLossBoundary(double zeta, const TwoParameterOptions& options) {
  return TraceBoundaryRetrying(zeta, options, /*whole_curve=*/true);
}

ContactLossBoundary HertzSigmaStar(double zeta, const TwoParameterOptions& options) {
  return TraceBoundaryRetrying(zeta, options, /*whole_curve=*/false);
}

std::vector<ContactLossBoundary> HertzSigmaStarMap(const std::vector<double>& zetas,
                                                   const TwoParameterOptions& options,
                                                   int threads) {
  std::string why;
  RequireArgument(CheckField(threads >= 1, "threads", threads, "be >= 1", &why), why);
  RequireValid(options, "TwoParameterOptions");
  for (double zeta : zetas) {
    RequireArgument(CheckField(std::isfinite(zeta) && zeta > 0.0, "zeta", zeta, "be > 0", &why), why);
  }
  std::vector<ContactLossBoundary> results(zetas.size());
  std::atomic<size_t> next{0};
  // Each task owns its model and solvers, so the result of a task does not depend on which
  // thread runs it or when.
  const auto work = [&] {
    for (size_t i = next++; i < zetas.size(); i = next++) {
      try {
        results[i] = HertzSigmaStar(zetas[i], options);
      } catch (const std::exception& e) {
        results[i].zeta = zetas[i];
        Fail(e.what(), &results[i].summary);
      }
    }
  };
  std::vector<std::thread> pool;
  const int extra = std::min<int>(threads, static_cast<int>(zetas.size())) - 1;
  for (int t = 0; t < extra; ++t) pool.emplace_back(work);
  work();
  for (std::thread& t : pool) t.join();
  return results;
}

}  // namespace hertzcont
