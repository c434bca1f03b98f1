#include "hertzcont/periodic/frequency_response.h"

#include <Eigen/Eigenvalues>
#include <algorithm>
#include <cmath>
#include <functional>
#include <numbers>
#include <optional>

#include "hertzcont/continuation/continue.h"
#include "hertzcont/core/check.h"
#include "hertzcont/model/hertz_contact.h"
#include "hertzcont/periodic/multiple_shooting.h"

namespace hertzcont {
namespace {

// The stability monitor is the largest real part of the Floquet exponents; exponents within
// this of zero are the trivial/neutral ones a fold passes through.
constexpr double kStabilityMargin = 1e-9;
// The Hertz curves' largest change of omega per step, in units of zeta.
constexpr double kOmegaStepPerZeta = 5.0;

}  // namespace

bool FrequencyResponseOptions::IsValid(std::string* why) const {
  return CheckNested(harmonic_balance, "harmonic_balance", why) &&
         CheckNested(shooting, "shooting", why) && CheckNested(continuation, "continuation", why) &&
         CheckField(std::isfinite(omega_min) && omega_min > 0.0, "omega_min", omega_min, "be > 0",
                    why) &&
         CheckField(std::isfinite(omega_max) && omega_max > omega_min, "omega_max", omega_max,
                    "be > omega_min", why) &&
         CheckField(shooting_segments >= 1 && shooting_segments <= 64, "shooting_segments",
                    shooting_segments, "lie in [1, 64]", why) &&
         CheckField(harmonic_balance_tangent_angle > 0.0 && harmonic_balance_tangent_angle < 1.5,
                    "harmonic_balance_tangent_angle", harmonic_balance_tangent_angle,
                    "lie in (0, 1.5) rad", why);
}

std::string FrequencyResponse::BriefReport() const {
  std::string report = "frequency response: " + std::to_string(points.size()) + " points, " +
                       std::to_string(folds.size()) + " folds, " +
                       std::to_string(grazing.size()) + " grazing points; " +
                       summary.BriefReport();
  return report;
}

namespace {

// Turns the driver's events into the response's, with one summary and the multipliers per
// point from the solver.
void AssembleEvents(
    const Branch& branch, const std::function<OrbitSummary(const BranchPoint&)>& summarize,
    const std::function<std::vector<std::complex<double>>(const BranchPoint&)>& multipliers,
    FrequencyResponse* response) {
  for (const Event& e : branch.events) {
    ResponseEvent event;
    event.omega = e.point.lambda;
    event.orbit = summarize(e.point);
    event.located = e.located;
    event.bracket = e.bracket;
    event.after_point = e.after_point;
    event.state = e.point.u;
    switch (e.type) {
      case EventType::kFold: event.type = "fold"; break;
      case EventType::kGrazing: event.type = "grazing"; break;
      case EventType::kStabilityChange: event.type = "stability-change"; break;
      case EventType::kPeriodDoubling: event.type = "period-doubling"; break;
      case EventType::kBranchPoint: event.type = "branch-point"; break;
      case EventType::kOther: event.type = "other"; break;
    }
    const size_t a = static_cast<size_t>(e.after_point);
    if (e.type == EventType::kGrazing && e.after_point >= 0 && a + 1 < response->points.size()) {
      // Between a point in contact and one that has lost it, on a segment monotone in omega
      // (a fold within it would leave both ends on one side).
      const ResponsePoint& p = response->points[a];
      const ResponsePoint& q = response->points[a + 1];
      const bool monotone = (p.omega - event.omega) * (q.omega - event.omega) < 0.0;
      if (p.contact_loss != q.contact_loss && monotone) {
        event.contact_loss = (p.contact_loss ? p : q).omega < event.omega ? "below" : "above";
      }
    }
    if (e.type == EventType::kStabilityChange || e.type == EventType::kPeriodDoubling ||
        e.type == EventType::kFold || e.type == EventType::kBranchPoint) {
      event.multipliers = multipliers(e.point);
      // The critical multiplier names a stability change: real and negative, a period
      // doubling (Hill's method has no monitor of its own for it); a complex pair, a
      // Neimark-Sacker bifurcation (a torus is born or dies).
      if (e.type == EventType::kStabilityChange && !event.multipliers.empty()) {
        const std::complex<double> mu = event.multipliers.front();
        if (mu.real() < 0.0 && std::abs(mu.imag()) < 1e-6) event.type = "period-doubling";
        if (std::abs(mu.imag()) >= 1e-6) event.type = "neimark-sacker";
      }
    }
    response->events.push_back(event);
  }
  // A fold, a period doubling or a branch point is itself a stability change (a multiplier
  // crosses the unit circle there): report it once.
  // (With shooting a period doubling is found by both its own monitor and the stability one.)
  std::vector<ResponseEvent> kept;
  for (const ResponseEvent& e : response->events) {
    const bool duplicate = std::any_of(kept.begin(), kept.end(), [&](const ResponseEvent& f) {
      return f.type == e.type && std::abs(f.omega - e.omega) < 1e-6;
    });
    const bool at_fold_or_doubling =
        e.type == "stability-change" &&
        std::any_of(response->events.begin(), response->events.end(), [&](const ResponseEvent& f) {
          return (f.type == "fold" || f.type == "period-doubling" || f.type == "branch-point") &&
                 std::abs(f.omega - e.omega) < 1e-6;
        });
    if (!duplicate && !at_fold_or_doubling) kept.push_back(e);
  }
  response->events = kept;
  for (const ResponseEvent& e : response->events) {
    if (e.type == "fold") response->folds.push_back(e);
    if (e.type == "grazing") response->grazing.push_back(e);
  }
  std::sort(response->folds.begin(), response->folds.end(),
            [](const auto& a, const auto& b) { return a.omega < b.omega; });
  // Jump labels: a scan reaching the fold at the lower omega from above jumps to the other
  // stable branch; "down" when that fold carries the larger amplitude (softening), else "up".
  if (response->folds.size() == 2) {
    const double low = response->folds[0].orbit.eta_max - response->folds[0].orbit.eta_min;
    const double high = response->folds[1].orbit.eta_max - response->folds[1].orbit.eta_min;
    response->folds[0].jump = low > high ? "down" : "up";
    response->folds[1].jump = low > high ? "up" : "down";
  } else {
    // One fold (the other outside the window) or more: each by its neighbours. A scan that
    // arrives at a fold on its stable side jumps across the unstable side to the other stable
    // branch: up when the stable side is the smaller in amplitude. Unknown without stability
    // (or where both neighbours have the same).
    for (auto& fold : response->folds) {
      fold.jump = "unknown";
      const size_t a = static_cast<size_t>(fold.after_point);
      if (fold.after_point < 0 || a + 1 >= response->points.size()) continue;
      const ResponsePoint& p = response->points[a];
      const ResponsePoint& q = response->points[a + 1];
      if (p.stable == q.stable) continue;
      const ResponsePoint& stable = p.stable ? p : q;
      const ResponsePoint& unstable = p.stable ? q : p;
      const auto amplitude = [](const ResponsePoint& x) {
        return x.orbit.eta_max - x.orbit.eta_min;
      };
      fold.jump = amplitude(stable) < amplitude(unstable) ? "up" : "down";
    }
  }
  for (ResponseEvent& e : response->events) {
    for (const ResponseEvent& f : response->folds) {
      if (e.type == "fold" && e.omega == f.omega) e.jump = f.jump;
    }
  }
}

ResponsePoint BasePoint(const BranchPoint& p, const OrbitSummary& orbit) {
  ResponsePoint point;
  point.omega = p.lambda;
  point.orbit = orbit;
  point.contact_loss = orbit.min_gap <= 0.0;
  point.harmonics = p.u;
  return point;
}

// Multipliers of a shooting orbit, its exponents log(mu) / T, and its stability.
void AddShootingStability(const Shooting& problem, const Vector& u, double omega,
                          ResponsePoint* point) {
  point->multipliers = problem.FloquetMultipliers(u, omega);
  const double period = 2.0 * std::numbers::pi / omega;
  for (const auto& m : point->multipliers) point->exponents.push_back(std::log(m) / period);
  point->stable = !point->multipliers.empty() &&
                  std::abs(point->multipliers.front()) < 1.0 + kStabilityMargin;
}

// A shooting branch's points (summaries, and multipliers when asked) and events.
void AddShootingBranch(const Oscillator& model, const Shooting& problem, const Branch& branch,
                       bool stability, FrequencyResponse* response) {
  const auto summarize = [&](const BranchPoint& p) {
    return SummaryOf(model, problem.Analyse(p.u, p.lambda));
  };
  for (const BranchPoint& p : branch.points) {
    ResponsePoint point = BasePoint(p, summarize(p));
    if (stability) AddShootingStability(problem, p.u, p.lambda, &point);
    response->points.push_back(std::move(point));
  }
  AssembleEvents(branch, summarize,
                 [&](const BranchPoint& p) { return problem.FloquetMultipliers(p.u, p.lambda); },
                 response);
}

// Shooting's residual carries the integrator's noise, amplified along long flights and near
// folds (measured up to 3e-9 at rtol 1e-11 on sigma = 0.018, zeta = 0.005, where orbits fly
// for 54 % of the period): Newton cannot go below it, and at 1e-11 the corrector had crept
// to a halt at omega = 0.728 and failed to locate the jump-down fold.
ContinuationOptions ShootingContinuation(ContinuationOptions c, const ShootingOptions& shooting) {
  c.newton_tolerance = std::max(c.newton_tolerance, 100.0 * shooting.integrator.relative_tolerance);
  return c;
}

// A harmonic balance fold whose orbit loses contact, located again by shooting: a branch from
// `before` (the curve's point before the fold, on the side where the branch lies) towards the
// fold, stopped at its first fold. Either branch through the fold leads there, so the
// harmonic balance orbit need only be near one of them. The window allows far more than
// harmonic balance's error there (SPEC.md: about 1e-4). False, and the fold left as it was,
// where shooting locates none in it.
bool RefineFoldByShooting(const Oscillator& model, const HarmonicLoad& load,
                          const FrequencyResponseOptions& options, bool stability,
                          HarmonicBalance& hb, const ResponsePoint& before, ResponseEvent* fold) {
  constexpr double kWindow = 0.01;
  ShootingOptions shooting_options = options.shooting;
  shooting_options.stability_monitor = false;  // the fold's multipliers come at the end
  Shooting problem(model, load, shooting_options);
  ContinuationOptions c = ShootingContinuation(options.continuation, shooting_options);
  const double reach = std::abs(fold->omega - before.omega) + kWindow;
  c.lambda_min = std::max(std::min(before.omega, fold->omega) - reach, 0.5 * before.omega);
  c.lambda_max = std::max(before.omega, fold->omega) + reach;
  c.direction = fold->omega >= before.omega ? +1 : -1;
  c.stop_after_folds = 1;
  c.max_points = std::min(c.max_points, 200);
  // The point's own discretisation: plans already made, none for a sample count unused.
  hb.SetHarmonics((static_cast<int>(before.harmonics.size()) / model.num_dofs() - 1) / 2,
                  before.orbit.samples);
  const Branch branch =
      Continue(problem, hb.StateAtPhaseZero(before.harmonics, before.omega), before.omega, c);
  const auto found = std::find_if(branch.events.begin(), branch.events.end(),
                                  [](const Event& e) { return e.type == EventType::kFold; });
  if (found == branch.events.end() || !found->located) return false;
  const BranchPoint& p = found->point;
  fold->unrefined_omega = fold->omega;
  fold->omega = p.lambda;
  fold->orbit = SummaryOf(model, problem.Analyse(p.u, p.lambda));
  fold->located = true;
  fold->bracket = found->bracket;
  fold->state = p.u;
  fold->refined_by = "shooting";
  fold->multipliers.clear();
  if (stability) fold->multipliers = problem.FloquetMultipliers(p.u, p.lambda);
  return true;
}

// Each harmonic balance fold whose orbit loses contact, located again by shooting
// (FrequencyResponseOptions::refine_folds_by_shooting), in both the events and the folds.
void RefineContactLossFolds(const Oscillator& model, const HarmonicLoad& load,
                            const FrequencyResponseOptions& options, bool stability,
                            HarmonicBalance& hb, FrequencyResponse* response) {
  for (ResponseEvent& e : response->events) {
    const size_t a = static_cast<size_t>(e.after_point);
    if (e.type != "fold" || e.orbit.min_gap > 0.0 || e.after_point < 0 ||
        a >= response->points.size()) {
      continue;
    }
    // The start: the nearest point back along the branch that lies kStartDistance or more
    // from the fold in omega. Harmonic balance's fold, and its points near it, can lie on
    // the side where the exact branch does not exist (the paper's rig: its point before
    // the jump-down fold lies 1.4e-4 below shooting's fold), where shooting has no orbit.
    // Never back past another fold: the branch from there would meet that one first.
    constexpr double kStartDistance = 2e-3;
    const auto fold_after = [&](size_t i) {
      return std::any_of(response->folds.begin(), response->folds.end(),
                         [&](const auto& f) { return f.after_point == static_cast<int>(i); });
    };
    size_t start = a;
    while (start > 0 && a - start < 8 && !fold_after(start - 1) &&
           std::abs(response->points[start].omega - e.omega) < kStartDistance) {
      --start;
    }
    ResponseEvent refined = e;
    if (!RefineFoldByShooting(model, load, options, stability, hb, response->points[start],
                              &refined)) {
      continue;
    }
    // Harmonic balance's nearest fold must be this one, or shooting found another.
    const bool nearest =
        std::all_of(response->folds.begin(), response->folds.end(), [&](const auto& f) {
          return std::abs(refined.omega - f.omega) >= std::abs(refined.omega - e.omega);
        });
    if (!nearest) continue;
    for (ResponseEvent& f : response->folds) {
      if (f.omega == e.omega) f = refined;  // with its jump label, assigned above
    }
    e = refined;
  }
  std::sort(response->folds.begin(), response->folds.end(),
            [](const auto& a, const auto& b) { return a.omega < b.omega; });
}

}  // namespace

OrbitSummary SummaryOf(const Oscillator& model, const PeriodicResponse& r) {
  OrbitSummary s;
  s.eta_min = r.q0_min;
  s.eta_max = r.q0_max;
  s.amp_h1 = r.q0_harmonics.num_harmonics() > 0 ? r.q0_harmonics.Amplitude(1) : 0.0;
  s.ft_rms = r.force_harmonics.rms_fluctuation;
  s.mean_load = r.force_harmonics.mean;
  Vector gap;
  model.Gaps(Vector::Constant(1, r.q0_min), &gap, nullptr);
  s.min_gap = gap.size() > 0 ? gap[0] : INFINITY;  // no contact: never lost (as HB's)
  s.truncation_estimate = 0.0;  // shooting has no truncation
  s.harmonics = 0;
  return s;
}

bool ReturnsToItsStart(const FrequencyResponse& r, const FrequencyResponseOptions& options) {
  if (r.summary.termination != ContinuationTermination::kReachedBoundary || r.points.size() < 2) {
    return false;
  }
  const double start = options.from_above ? options.omega_max : options.omega_min;
  const double other = options.from_above ? options.omega_min : options.omega_max;
  const double end = r.points.back().omega;
  return std::abs(end - start) < std::abs(end - other);
}

FrequencyResponse HertzFrequencyResponse(double sigma, double zeta,
                                         const FrequencyResponseOptions& options,
                                         ContinuationObserver* observer) {
  std::string why;
  RequireArgument(CheckField(std::isfinite(sigma) && sigma > 0.0, "sigma", sigma, "be > 0", &why),
                  why);
  const HertzContact model(zeta);
  // Steps that change omega by less than a few resonance widths (2 zeta at half power) cannot
  // pass over the resonance. Without this cap, jumps' run down from omega = 1.5 went over it
  // in one step at zeta = 0.002 (sigma 0.002-0.005) and at zeta = 0.005, sigma = 0.0072 and
  // 0.008, reporting no folds: both ends were on the same nearly linear branch, with
  // tangents alike and a small corrector distance. (Harmonic balance only: shooting's
  // impacting curves locate their folds on noisy test functions, and the shorter steps left
  // one unlocated.)
  FrequencyResponseOptions capped = options;
  if (zeta > 0.0 && options.method == PeriodicMethod::kHarmonicBalance) {
    capped.continuation.max_lambda_step =
        std::min(options.continuation.max_lambda_step, kOmegaStepPerZeta * zeta);
  }
  FrequencyResponse response =
      FrequencyResponseOf(model, HertzContact::Load(sigma, 0.0), Vector::Zero(1), capped, observer);
  response.sigma = sigma;
  response.zeta = zeta;
  return response;
}

namespace {

// The orbit that the forcing reaches when it is raised from zero at a fixed frequency: `ramp`
// (whose lambda is the forcing's scale) continued from the static equilibrium u0 (exact at
// scale 0) to scale 1, through any folds in the forcing. The first crossing of scale 1 lies on
// the outer parts of an S-shaped amplitude-forcing curve, never on its middle (the path
// reaches the middle only after the fold above it, and leaves it at the fold below). For a
// start where the linear response is far from every orbit (inside a softened resonance, or
// in contact loss), from which Newton at fixed omega does not converge. Null when it fails.
std::optional<BranchPoint> ForcingRampEnd(ContinuationProblem& ramp, const Vector& u0,
                                          ContinuationOptions c) {
  c.lambda_min = -1.0;  // below the start: a path that turns back ends there, failed
  c.lambda_max = 1.0;
  c.direction = +1;
  // Tenths of the forcing at most: a longer step could pass from one outer part of the
  // S-curve to the other, whose tangents are alike.
  c.max_lambda_step = std::min(c.max_lambda_step, 0.1);
  c.locate_events = false;
  c.stop_after_folds = 0;
  Branch branch = Continue(ramp, u0, 0.0, c);
  if (branch.summary.termination != ContinuationTermination::kReachedBoundary ||
      branch.points.empty() || branch.points.back().lambda != 1.0) {
    return std::nullopt;
  }
  return std::move(branch.points.back());
}

// The ramp by harmonic balance: its orbit's harmonics, with *hb set to their discretisation.
bool HarmonicBalanceRampStart(const Oscillator& model, const HarmonicLoad& at_omega,
                              const Vector& q_static, const FrequencyResponseOptions& options,
                              HarmonicBalance* hb, Vector* u) {
  HarmonicBalanceOptions hb_options = options.harmonic_balance;
  hb_options.hill_harmonics = 0;
  HarmonicBalance ramp(model, at_omega, hb_options, HarmonicBalance::Parameter::kForcingScale);
  const auto end = ForcingRampEnd(ramp, ramp.LinearGuess(q_static, 0.0), options.continuation);
  if (!end) return false;
  hb->SetHarmonics((static_cast<int>(end->u.size()) / model.num_dofs() - 1) / 2,
                   end->discretisation);
  *u = end->u;
  return true;
}

}  // namespace

FrequencyResponse FrequencyResponseOf(const Oscillator& model, const HarmonicLoad& load,
                                      const Vector& q_static,
                                      const FrequencyResponseOptions& options,
                                      ContinuationObserver* observer) {
  RequireValid(options, "FrequencyResponseOptions");
  RequireArgument(q_static.size() == model.num_dofs() && load.mean.size() == model.num_dofs() &&
                      load.amplitude.size() == model.num_dofs(),
                  "FrequencyResponseOf: q_static or the load does not match the model");
  ContinuationOptions continuation = options.continuation;
  if (options.method == PeriodicMethod::kHarmonicBalance) {
    continuation.max_tangent_angle = options.harmonic_balance_tangent_angle;
  }
  continuation.lambda_min = options.omega_min;
  continuation.lambda_max = options.omega_max;
  continuation.direction = options.from_above ? -1 : +1;
  const double omega_start = options.from_above ? options.omega_max : options.omega_min;
  if (options.stop_after_two_folds) continuation.stop_after_folds = 2;
  // The load at the start's frequency, for a ramp of the forcing where the linear response is
  // no start (ForcingRampEnd).
  HarmonicLoad at_start = load;
  at_start.omega = omega_start;
  constexpr const char* kNoRamp = "; nor did raising the forcing from zero there reach an orbit";
  FrequencyResponse response;

  if (options.method == PeriodicMethod::kShooting) {
    // Start from the linear response's state at phase zero.
    const HarmonicBalance linear(model, load);
    const Vector guess = linear.LinearGuess(q_static, omega_start);
    const int n = model.num_dofs();
    Vector u0 = linear.StateAtPhaseZero(guess, omega_start);
    ShootingOptions shooting_options = options.shooting;
    shooting_options.stability_monitor = options.stability;
    const auto trace = [&](const ShootingOptions& o) {
      Shooting problem(model, load, o);
      const ContinuationOptions c = ShootingContinuation(continuation, o);
      FrequencyResponse traced;
      traced.shooting_relative_tolerance = o.integrator.relative_tolerance;
      Branch branch;
      if (options.shooting_segments > 1) {
        MultipleShooting multiple(model, load, options.shooting_segments, o);
        branch = Continue(multiple, multiple.Spread(u0, omega_start), omega_start, c, observer);
        // Reported as single shooting's: by the state at the section, the first segment's.
        for (BranchPoint& p : branch.points) p.u = Vector(p.u.head(2 * n));
        for (Event& e : branch.events) e.point.u = Vector(e.point.u.head(2 * n));
      } else {
        branch = Continue(problem, u0, omega_start, c, observer);
      }
      traced.summary = branch.summary;
      AddShootingBranch(model, problem, branch, options.stability, &traced);
      return traced;
    };
    FrequencyResponse traced = trace(shooting_options);
    bool ramped = false;
    if (traced.summary.termination == ContinuationTermination::kInitialPointFailed) {
      // Harmonic balance's ramp first (much the faster); where it fails (deep in contact
      // loss, where it converges slowly in H), shooting's own.
      HarmonicBalance start(model, load, options.harmonic_balance);
      Vector u;
      if (HarmonicBalanceRampStart(model, at_start, q_static, options, &start, &u)) {
        u0 = start.StateAtPhaseZero(u, omega_start);
        ramped = true;
      } else {
        ShootingOptions ramp_options = shooting_options;
        ramp_options.stability_monitor = false;
        Shooting ramp(model, at_start, ramp_options, Shooting::Parameter::kForcingScale);
        Vector rest = Vector::Zero(2 * n);
        rest.head(n) = q_static;
        const auto end =
            ForcingRampEnd(ramp, rest, ShootingContinuation(continuation, ramp_options));
        if (end) {
          u0 = end->u;
          ramped = true;
        }
      }
      if (ramped) {
        traced = trace(shooting_options);
      } else {
        traced.summary.message += kNoRamp;
      }
    }
    // The integrator's noise, amplified by the inverse Jacobian, can exceed Newton's
    // tolerance where the orbits fly far at light damping (about 500 rtol in the residual and
    // 100-fold amplification at sigma = 0.008, zeta = 0.002, omega = 0.503: the corrector
    // failed at the smallest step there). Such a failure is retried once at a tenth of the
    // integrator's tolerance, under which the noise shrinks about in proportion.
    constexpr double kFinestRetriedTolerance = 1e-12;
    const ContinuationTermination t = traced.summary.termination;
    if ((t == ContinuationTermination::kStepTooSmall || t == ContinuationTermination::kStalled) &&
        shooting_options.integrator.relative_tolerance >= kFinestRetriedTolerance) {
      ShootingOptions finer = shooting_options;
      finer.integrator.relative_tolerance *= 0.1;
      finer.integrator.absolute_tolerance *= 0.1;
      FrequencyResponse retried = trace(finer);
      if (retried.ok() || retried.points.size() > traced.points.size()) traced = std::move(retried);
    }
    traced.started_by_forcing_ramp = ramped;
    return traced;
  }

  HarmonicBalanceOptions hb_options = options.harmonic_balance;
  if (!options.stability) hb_options.hill_harmonics = 0;
  HarmonicBalance problem(model, load, hb_options);
  Branch branch = Continue(problem, problem.LinearGuess(q_static, omega_start), omega_start,
                           continuation, observer);
  if (branch.summary.termination == ContinuationTermination::kInitialPointFailed) {
    Vector u;
    if (HarmonicBalanceRampStart(model, at_start, q_static, options, &problem, &u)) {
      branch = Continue(problem, u, omega_start, continuation, observer);
      response.started_by_forcing_ramp = true;
    } else {
      branch.summary.message += kNoRamp;
    }
  }
  response.summary = branch.summary;
  const int stability_monitor = problem.num_monitors() - 2;  // the last is period doubling's
  const bool has_stability = hb_options.hill_harmonics > 0;
  const auto summarize = [&](const BranchPoint& p) {
    problem.SetHarmonics((static_cast<int>(p.u.size()) - 1) / 2, p.discretisation);
    return problem.Summarize(p.u, p.lambda);
  };
  for (const BranchPoint& p : branch.points) {
    ResponsePoint point = BasePoint(p, summarize(p));
    if (has_stability) {
      point.exponents = problem.FloquetExponents(p.u, p.lambda);
      const double period = 2.0 * std::numbers::pi / p.lambda;
      for (const auto& mu : point.exponents) point.multipliers.push_back(std::exp(mu * period));
      point.stable = p.monitors[stability_monitor] < kStabilityMargin;
    }
    response.points.push_back(std::move(point));
  }
  const auto multipliers = [&](const BranchPoint& p) {
    std::vector<std::complex<double>> m;
    if (!has_stability) return m;
    problem.SetHarmonics((static_cast<int>(p.u.size()) - 1) / 2, p.discretisation);
    const double period = 2.0 * std::numbers::pi / p.lambda;
    for (const auto& mu : problem.FloquetExponents(p.u, p.lambda)) m.push_back(std::exp(mu * period));
    return m;
  };
  AssembleEvents(branch, summarize, multipliers, &response);
  if (options.refine_folds_by_shooting && hb_options.subharmonic == 1) {
    RefineContactLossFolds(model, load, options, has_stability, problem, &response);
  }
  return response;
}

FrequencyResponse HertzPeriodDoubledBranch(double sigma, double zeta, const ResponseEvent& doubling,
                                           const FrequencyResponseOptions& options) {
  std::string why;
  RequireArgument(CheckField(std::isfinite(sigma) && sigma > 0.0, "sigma", sigma, "be > 0", &why), why);
  RequireValid(options, "FrequencyResponseOptions");
  RequireArgument(doubling.type == "period-doubling" && doubling.state.size() == 2,
                  "HertzPeriodDoubledBranch: the event is not a period doubling of a shooting curve");
  const HertzContact model(zeta);
  FrequencyResponse response;
  response.sigma = sigma;
  response.zeta = zeta;
  const double omega_pd = doubling.omega;
  const Vector x_pd = doubling.state;

  // The eigenvector of the multiplier closest to -1 on the period-1 orbit.
  ShootingOptions one = options.shooting;
  one.periods = 1;
  const Shooting period_one(model, HertzContact::Load(sigma, 0.0), one);
  const ShootingFlow flow = period_one.Flow(x_pd, omega_pd);
  RequireArgument(flow.ok, "HertzPeriodDoubledBranch: no monodromy at the event (" + flow.message + ")");
  const Eigen::EigenSolver<Matrix> eigen(flow.monodromy);
  int critical = 0;
  for (int i = 1; i < eigen.eigenvalues().size(); ++i) {
    if (std::abs(eigen.eigenvalues()[i] + 1.0) < std::abs(eigen.eigenvalues()[critical] + 1.0)) critical = i;
  }
  const Vector v = eigen.eigenvectors().col(critical).real().normalized();

  ShootingOptions two = options.shooting;
  two.periods = 2;
  two.stability_monitor = options.stability;
  Shooting problem(model, HertzContact::Load(sigma, 0.0), two);
  // Off the branch point along v, on the hyperplane normal to v: the period-1 branch crosses
  // that hyperplane far away (it moves across v only as omega changes), the period-2 branch
  // right there.
  Vector normal = Vector::Zero(3);
  normal.head(2) = v;
  ContinuationOptions continuation = options.continuation;
  continuation.lambda_min = options.omega_min;
  continuation.lambda_max = options.omega_max;
  // A few offsets on either side: the branch's curvature sets how far the hyperplane may be.
  // An offset is kept when the branch can be continued from it both ways.
  Branch down, up;
  bool switched = false;
  for (const double offset : {1e-2, -1e-2, 3e-3, -3e-3, 3e-2, -3e-2}) {
    Vector u = x_pd + offset * std::max(1.0, x_pd.norm()) * v;
    double omega = omega_pd;
    if (!SolveOnHyperplane(problem, normal, &u, &omega, continuation) ||
        (period_one.FlowTo(u, omega, 1.0, 0.0).end - u).norm() < 1e-6) {
      continue;
    }
    continuation.direction = -1;
    down = Continue(problem, u, omega, continuation);
    continuation.direction = +1;
    up = Continue(problem, u, omega, continuation);
    switched = down.points.size() >= 2 && up.points.size() >= 2;
    if (switched) break;
  }
  if (!switched) {
    response.summary.termination = ContinuationTermination::kInitialPointFailed;
    response.summary.message = "no period-2 orbit found next to the period doubling at omega = " +
                               FormatValue(omega_pd);
    return response;
  }
  // One list: the downward run reversed, then the upward one from its second point. An event
  // between points i and i + 1 of the downward run lies between N-2-i and N-1-i of the list.
  Branch both;
  const int count = static_cast<int>(down.points.size());
  both.points.assign(down.points.rbegin(), down.points.rend());
  for (Event e : down.events) {
    e.after_point = count - 2 - e.after_point;
    both.events.push_back(e);
  }
  both.points.insert(both.points.end(), up.points.begin() + 1, up.points.end());
  for (Event e : up.events) {
    e.after_point += count - 1;
    both.events.push_back(e);
  }
  response.summary = down.summary.ok() ? up.summary : down.summary;
  AddShootingBranch(model, problem, both, options.stability, &response);
  return response;
}

std::vector<ResponsePoint> HertzSteadyStatesAt(double sigma, double zeta, double omega,
                                               const FrequencyResponseOptions& options,
                                               int* failures) {
  std::string why;
  RequireArgument(CheckField(std::isfinite(omega) && omega > options.omega_min &&
                                 omega < options.omega_max,
                             "omega", omega, "lie inside (omega_min, omega_max)", &why),
                  why);
  FrequencyResponseOptions trace = options;
  trace.method = PeriodicMethod::kShooting;
  trace.stability = false;
  const HertzContact model(zeta);
  const Shooting problem(model, HertzContact::Load(sigma, 0.0), options.shooting);
  std::vector<ResponsePoint> orbits;
  int failed = 0;
  // The curve from omega_min, and, unless it ran through to omega_max, the one from omega_max:
  // far past the cusp the branch from below can fold back out of the window before omega
  // (sigma = 0.3, zeta = 0.0086: up to its fold at 0.836 and back to 0.6), leaving the
  // orbits above to the branch from above. An orbit both reach is kept once.
  for (const bool from_above : {false, true}) {
    trace.from_above = from_above;
    const FrequencyResponse curve = HertzFrequencyResponse(sigma, zeta, trace);
    for (size_t i = 0; i + 1 < curve.points.size(); ++i) {
      const ResponsePoint& a = curve.points[i];
      const ResponsePoint& b = curve.points[i + 1];
      if ((a.omega - omega) * (b.omega - omega) > 0.0 || a.omega == b.omega) continue;
      if (b.omega == omega && i + 2 < curve.points.size())
        continue;  // counted with the next segment
      const double x = (omega - a.omega) / (b.omega - a.omega);
      Vector u = (1.0 - x) * a.harmonics + x * b.harmonics;
      if (!SolveAtFixedLambda(problem, omega, &u, options.continuation)) {
        ++failed;
        continue;
      }
      // The same orbit to far more than the solve's noise (about 1e-9 here).
      const bool known = std::any_of(orbits.begin(), orbits.end(), [&](const ResponsePoint& p) {
        return (p.harmonics - u).lpNorm<Eigen::Infinity>() <=
               1e-6 * (1.0 + u.lpNorm<Eigen::Infinity>());
      });
      if (known) continue;
      ResponsePoint point;
      point.omega = omega;
      point.orbit = SummaryOf(model, problem.Analyse(u, omega));
      point.contact_loss = point.orbit.min_gap <= 0.0;
      point.harmonics = u;
      AddShootingStability(problem, u, omega, &point);
      orbits.push_back(std::move(point));
    }
    if (!curve.points.empty() && curve.points.back().omega == options.omega_max) break;
  }
  std::sort(orbits.begin(), orbits.end(), [](const auto& p, const auto& q) {
    return p.orbit.eta_max - p.orbit.eta_min < q.orbit.eta_max - q.orbit.eta_min;
  });
  if (failures != nullptr) *failures = failed;
  return orbits;
}

}  // namespace hertzcont
