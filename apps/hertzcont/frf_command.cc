// hertzcont frf and hertzcont jumps: the frequency-response curve by harmonic balance and
// continuation, and its two jump frequencies.
#include <algorithm>
#include <cmath>
#include <complex>
#include <fstream>
#include <iostream>
#include <optional>

#include "commands.h"
#include "hertzcont/analytic/contact_loss_estimate.h"
#include "hertzcont/io/frequency_response_io.h"
#include "hertzcont/periodic/contact_loss.h"
#include "hertzcont/periodic/frequency_response.h"
#include "hertzcont/periodic/jumps.h"
#include "hertzcont/periodic/traced_response.h"

namespace hertzcont::app {
namespace {

nlohmann::json OrbitJson(const OrbitSummary& o) {
  return {{"eta_min", o.eta_min},     {"eta_max", o.eta_max},
          {"amp_h1", o.amp_h1},       {"ft_rms", o.ft_rms},
          {"mean_load", o.mean_load}, {"contact_loss", o.min_gap <= 0.0},
          {"harmonics", o.harmonics}, {"samples", o.samples},
          {"truncation_estimate", o.truncation_estimate}};
}

// Floquet multipliers as [re, im] pairs.
nlohmann::json MultipliersJson(const std::vector<std::complex<double>>& multipliers) {
  nlohmann::json m = nlohmann::json::array();
  for (const auto& mu : multipliers) m.push_back({mu.real(), mu.imag()});
  return m;
}

nlohmann::json EventJson(const ResponseEvent& e, const RigScales& rig) {
  nlohmann::json j = OrbitJson(e.orbit);
  j["type"] = e.type;
  j["omega"] = e.omega;
  j["frequency_hz"] = rig.FrequencyHz(e.omega);
  j["ft_rms_n"] = rig.Load(e.orbit.ft_rms);
  j["located"] = e.located;
  j["bracket"] = e.bracket;
  if (!e.jump.empty()) j["jump"] = e.jump;
  if (!e.refined_by.empty()) {
    j["refined_by"] = e.refined_by;
    j["unrefined_omega"] = e.unrefined_omega;
  }
  if (!e.contact_loss.empty()) j["contact_loss"] = e.contact_loss;
  if (!e.multipliers.empty()) j["multipliers"] = MultipliersJson(e.multipliers);
  return j;
}

// A failed run, with the way out when harmonic balance failed on an orbit that loses contact
// (where its convergence in H is only algebraic and its Newton steps may stall).
NotConverged RunFailed(const FrequencyResponse& r, bool shooting, const std::string& note = "") {
  std::string message = (note.empty() ? "" : note + "; ") + r.summary.BriefReport();
  if (!shooting && !r.points.empty() && r.points.back().contact_loss) {
    message += " (the branch had lost contact there, where harmonic balance converges only "
               "algebraically: use --method shooting)";
  }
  return NotConverged(message);
}

// Harmonic balance converges only algebraically in H where the contact opens: say so whenever
// a result loses contact, with the largest truncation estimate among those orbits.
// Over the orbits reported: the points and folds of a curve (frf), or its folds alone (jumps,
// whose path to them is not printed and runs at a looser tolerance; a grazing orbit only
// touches).
std::string ContactLossWarning(const FrequencyResponse& r, bool shooting,
                               bool events_only = false) {
  if (shooting) return "";  // exact across contact loss: nothing to warn about
  double worst = 0.0;
  int count = 0;
  const auto consider = [&](const OrbitSummary& o) {
    if (o.min_gap > 0.0) return;
    ++count;
    worst = std::max(worst, o.truncation_estimate);
  };
  if (!events_only) {
    for (const auto& p : r.points) consider(p.orbit);
  }
  for (const auto& f : r.folds) {
    if (f.refined_by.empty()) consider(f.orbit);  // a refined fold is shooting's, exact
  }
  if (count == 0) return "";
  // The estimate reads the first omitted harmonic, which understates the algebraic tail of
  // an impacting orbit: against shooting the rig's such points are off by up to 1.3e-6 at
  // H = 128 (docs/validation.md), where their estimates read 2e-9 to 5e-9.
  return "contact loss on " + std::to_string(count) + (count == 1 ? " orbit" : " orbits") +
         ": harmonic balance of the impacting contact converges slowly in H (largest "
         "truncation estimate " +
         Num(worst, 2) +
         ", which understates the error there: about "
         "1e-6 at H = 128); treat those results as approximate, or use --method shooting";
}

// Shared by frf and jumps: the physical problem, the numerical options, the output.
class ResponseCommandBase : public Command {
 protected:
  void RegisterCommon(CLI::App* sub) {
    sub->add_option("--sigma", sigma_, "forcing amplitude Fe/Fs (default: the paper's 0.018 rms)");
    sub->add_option("--zeta", zeta_, "damping ratio (default: the rig's)");
    method_option_ = sub->add_option("--method", method_,
                                     "periodic solver: hb (harmonic balance) or shooting (exact "
                                     "across contact loss; by default also where harmonic "
                                     "balance stalls there)")
                         ->check(CLI::IsMember({"hb", "shooting"}))
                         ->capture_default_str();
    sub->add_option("--harmonics", harmonics_, "harmonics at the start (adapted along the branch)")
        ->capture_default_str();
    sub->add_flag("--fixed-harmonics", fixed_harmonics_, "keep H fixed (no adaptation)");
    sub->add_flag("--no-refine", no_refine_,
                  "keep harmonic balance's folds where the orbit loses contact (default: located "
                  "again by shooting, exact there)");
    sub->add_option("--max-harmonics", max_harmonics_, "upper bound of the adapted H")
        ->capture_default_str();
    sub->add_flag("--sampled-damping", sampled_damping_,
                  "sample the contact's switched damping force itself where the contact opens "
                  "(plain alternating frequency-time, as other harmonic balance codes; default: "
                  "the derivative of the clamped eta, continuous in the orbit)");
    sub->add_option("--tolerance", tolerance_, "truncation tolerance of the adapted H")
        ->capture_default_str();
    sub->add_option("--max-points", max_points_, "continuation points at most")->capture_default_str();
    sub->add_option("--segments", segments_,
                    "with --method shooting: segments per period (multiple shooting)")
        ->capture_default_str();
    rig_.Register(sub);
    sub->add_flag("--json", json_, "one JSON document on stdout");
  }

  FrequencyResponseOptions Options(double omega_min, double omega_max) const {
    RequireOption(harmonics_ >= 1 && harmonics_ <= 1024, "--harmonics", harmonics_, "lie in [1, 1024]");
    RequireOption(max_harmonics_ >= harmonics_ && max_harmonics_ <= 4096, "--max-harmonics",
                  max_harmonics_,
                  "lie in [--harmonics = " + std::to_string(harmonics_) + ", 4096]");
    RequireOption(tolerance_ > 0.0 && tolerance_ < 1e-2, "--tolerance", tolerance_, "lie in (0, 1e-2)");
    RequireOption(max_points_ >= 2, "--max-points", max_points_, "be >= 2");
    RequireOption(segments_ >= 1 && segments_ <= 64, "--segments", segments_, "lie in [1, 64]");
    if (segments_ > 1 && method_ != "shooting") {
      throw std::invalid_argument("--segments = " + std::to_string(segments_) +
                                  " needs --method shooting");
    }
    FrequencyResponseOptions o;
    o.method = method_ == "shooting" ? PeriodicMethod::kShooting : PeriodicMethod::kHarmonicBalance;
    o.omega_min = omega_min;
    o.omega_max = omega_max;
    o.harmonic_balance.harmonics = harmonics_;
    o.harmonic_balance.min_harmonics = std::min(o.harmonic_balance.min_harmonics, harmonics_);
    o.harmonic_balance.max_harmonics = max_harmonics_;
    o.harmonic_balance.adaptive = !fixed_harmonics_;
    o.harmonic_balance.clamped_contact_damping = !sampled_damping_;
    if (fixed_harmonics_) o.harmonic_balance.min_harmonics = harmonics_;
    o.harmonic_balance.truncation_tolerance = tolerance_;
    o.continuation.max_points = max_points_;
    o.shooting_segments = segments_;
    o.refine_folds_by_shooting = !no_refine_ && method_ == "hb";
    return o;
  }

  void Resolve(double* sigma, double* zeta, PhysicalRig* rig, RigScales* scales) const {
    *rig = rig_.ToRig();
    *scales = ReduceRig(*rig);
    *sigma = sigma_.value_or(PaperSigma());
    *zeta = zeta_.value_or(scales->zeta);
    RequireOption(std::isfinite(*sigma) && *sigma > 0.0, "--sigma", *sigma, "be > 0");
    RequireOption(std::isfinite(*zeta) && *zeta > 0.0, "--zeta", *zeta, "be > 0");
  }

  // What a reader of the results must be told, each in one line: harmonic balance across
  // contact loss; orbits in contact whose truncation estimate is above --tolerance (H fixed,
  // or capped by --max-harmonics: twice the tolerance, since the adaptation aims at it and a
  // point may sit just above); a curve cut short by --max-points. Over the points and folds
  // (frf) or the folds alone (jumps).
  std::vector<std::string> Warnings(const FrequencyResponse& r, bool events_only) const {
    return Warnings(r, events_only, method_);
  }
  // The same for a branch traced by `method` ("hb" or "shooting").
  std::vector<std::string> Warnings(const FrequencyResponse& r, bool events_only,
                                    const std::string& method) const {
    std::vector<std::string> warnings;
    const bool shooting = method == "shooting";
    if (std::string w = ContactLossWarning(r, shooting, events_only); !w.empty()) {
      warnings.push_back(std::move(w));
    }
    if (!shooting) {
      int count = 0;
      double worst = 0.0;
      const auto consider = [&](const OrbitSummary& o) {
        if (!(o.min_gap > 0.0) || !(o.truncation_estimate > 2.0 * tolerance_)) return;
        ++count;
        worst = std::max(worst, o.truncation_estimate);
      };
      if (!events_only) {
        for (const auto& p : r.points) consider(p.orbit);
      }
      for (const auto& f : r.folds) {
        if (f.refined_by.empty()) consider(f.orbit);
      }
      if (count > 0) {
        warnings.push_back("truncation estimate above --tolerance = " + Num(tolerance_, 3) +
                           " on " + std::to_string(count) + (count == 1 ? " orbit" : " orbits") +
                           " (largest " + Num(worst, 2) + "): " +
                           (fixed_harmonics_
                                ? "H is fixed at --harmonics = " + std::to_string(harmonics_)
                                : "H reached --max-harmonics = " + std::to_string(max_harmonics_)) +
                           "; raise it for results to the tolerance");
      }
    }
    if (r.summary.termination == ContinuationTermination::kMaxPoints && !r.points.empty()) {
      warnings.push_back("the curve stopped at --max-points = " + std::to_string(r.summary.points) +
                         " (omega = " + Num(r.points.back().omega, 6) +
                         "), short of its range; raise it");
    }
    return warnings;
  }

  static void PrintWarnings(const std::vector<std::string>& warnings) {
    for (const std::string& w : warnings) std::cout << "warning: " << w << "\n";
  }

  // Unless --method was given, harmonic balance's stalls in contact loss fall back to
  // shooting (TraceFrequencyResponse).
  bool FallBack() const { return method_option_->count() == 0; }
  static std::string MethodName(PeriodicMethod method) {
    return method == PeriodicMethod::kShooting ? "shooting" : "hb";
  }

  // Progress on a terminal: the frequency reached and the points so far.
  class Progress final : public ContinuationObserver {
   public:
    explicit Progress(bool show) : show_(show) {}
    ~Progress() override {
      if (show_) std::cerr << "\r" << std::string(50, ' ') << "\r";
    }
    bool OnPoint(const BranchPoint& p, int index) override {
      if (show_ && index % 5 == 0) {
        std::cerr << "\rcontinuing: omega = " << Num(p.lambda, 6) << ", " << index + 1
                  << " points   " << std::flush;
      }
      return true;
    }

   private:
    bool show_;
  };

  std::optional<double> sigma_, zeta_;
  std::string method_{"hb"};
  CLI::Option* method_option_{nullptr};
  int harmonics_{12};
  bool fixed_harmonics_{false};
  bool sampled_damping_{false};
  bool no_refine_{false};
  int max_harmonics_{128};
  double tolerance_{1e-9};
  int max_points_{5000};
  int segments_{1};
  RigArguments rig_;
};

class FrfCommand final : public ResponseCommandBase {
 public:
  const char* name() const override { return "frf"; }
  CLI::App* Register(CLI::App& app) override {
    CLI::App* sub = app.add_subcommand(
        name(), "frequency-response curve by continuation: branches, folds, grazing, stability");
    RegisterCommon(sub);
    sub->add_option("--omega-min", omega_min_, "start of the frequency range")->capture_default_str();
    sub->add_option("--omega-max", omega_max_, "end of the frequency range")->capture_default_str();
    sub->add_flag("--no-stability", no_stability_, "skip Hill's method (faster)");
    sub->add_flag("--from-above", from_above_,
                  "trace from --omega-max down (the branch there, where the one from --omega-min "
                  "turns back before reaching it)");
    sub->add_flag("--period-doubled", period_doubled_,
                  "with --method shooting: also trace the period-2 orbits born at each period doubling");
    sub->add_option("--max-step", max_step_, "largest arclength step (smaller: a smoother curve)")
        ->capture_default_str();
    sub->add_option("--csv", csv_, "write the points to FILE ('-' for stdout)");
    sub->add_option("--plot", plot_, "draw the curve into FILE.png or FILE.svg (gnuplot)");
    sub->add_option("--plot-quantity", plot_quantity_, "load (ft_rms) or amplitude")
        ->check(CLI::IsMember({"load", "amplitude"}))
        ->capture_default_str();
    return sub;
  }

  int Run() override {
    double sigma, zeta;
    PhysicalRig rig;
    RigScales scales;
    Resolve(&sigma, &zeta, &rig, &scales);
    RequireOption(std::isfinite(omega_min_) && omega_min_ > 0.0, "--omega-min", omega_min_, "be > 0");
    RequireOption(std::isfinite(omega_max_) && omega_max_ > omega_min_, "--omega-max", omega_max_,
                  "be > --omega-min = " + FormatValue(omega_min_));
    if (plot_) RequirePlotPath(*plot_);
    if (period_doubled_ && (method_ != "shooting" || no_stability_)) {
      throw std::invalid_argument(
          "--period-doubled needs --method shooting and the stability analysis (no --no-stability)");
    }
    FrequencyResponseOptions options = Options(omega_min_, omega_max_);
    options.stability = !no_stability_;
    options.from_above = from_above_;
    RequireOption(max_step_ > 0.0 && max_step_ <= 1.0, "--max-step", max_step_, "lie in (0, 1]");
    options.continuation.max_step = max_step_;
    options.continuation.initial_step = std::min(options.continuation.initial_step, max_step_);
    Progress progress(StderrIsTerminal() && !json_);
    // Far past the cusp the branch can turn back to its start (sigma = 0.3: up from 0.6 to a
    // fold at 0.836 and back to 0.6): the rest of the window lies on the branch from its
    // other end, traced too (TraceResponseWindow).
    ResponseWindow window = TraceResponseWindow(sigma, zeta, options, FallBack(), &progress);
    const FrequencyResponse& r = window.branch.response;
    method_ = MethodName(window.branch.method);
    note_ = window.branch.note;
    if (!r.ok()) throw RunFailed(r, method_ == "shooting", note_);
    options = window.branch.options;  // shooting's after the fallback
    std::optional<FrequencyResponse> other;
    std::string other_method = method_, other_note;
    if (window.other) {
      other = std::move(window.other->response);
      other_method = MethodName(window.other->method);
      other_note = window.other->note;
    } else if (window.turned_back()) {
      unfollowed_turn_ = &r;
      other_branch_failure_ = window.other_failure;
    }
    std::vector<const FrequencyResponse*> traced{&r};
    if (other) traced.push_back(&*other);
    // The period doublings of both branches (with the branch's number, from 1), each with its
    // period-2 branch.
    std::vector<std::pair<const ResponseEvent*, int>> doublings;
    std::vector<FrequencyResponse> doubled;
    if (period_doubled_) {
      for (size_t b = 0; b < traced.size(); ++b) {
        for (const ResponseEvent& e : traced[b]->events) {
          if (e.type == "period-doubling") doublings.emplace_back(&e, static_cast<int>(b) + 1);
        }
      }
      for (const auto& doubling : doublings) {
        const ResponseEvent& e = *doubling.first;
        doubled.push_back(HertzPeriodDoubledBranch(sigma, zeta, e, options));
        if (!doubled.back().ok()) {
          throw NotConverged("the period-2 branch at omega = " + FormatValue(e.omega) + ": " +
                             doubled.back().summary.BriefReport());
        }
      }
    }

    if (csv_) {
      if (*csv_ == "-") {
        WriteFrequencyResponseCsv(traced, &scales, std::cout);
      } else {
        std::ofstream out(*csv_);
        if (!out) throw std::invalid_argument("--csv = '" + *csv_ + "' cannot be written");
        WriteFrequencyResponseCsv(traced, &scales, out);
      }
    }
    if (plot_) {
      PlotOptions plot;
      plot.quantity = plot_quantity_ == "load" ? PlotQuantity::kLoadRms : PlotQuantity::kAmplitude;
      plot.rig = scales;
      for (const FrequencyResponse& b : doubled) plot.period_doubled.push_back(&b);
      if (other) plot.other_branches.push_back(&*other);
      PlotFrequencyResponse(r, plot, *plot_);
    }
    if (json_) {
      nlohmann::json document = Json(r, scales, rig);
      if (other) {
        nlohmann::json branch = BranchJson(*other, scales, other_method);
        branch["traced_from"] = options.from_above ? "omega_min" : "omega_max";
        branch["method"] = other_method;
        branch["note"] = other_note;
        document["other_branch"] = branch;
      }
      if (period_doubled_) {
        nlohmann::json branches = nlohmann::json::array();
        for (size_t i = 0; i < doublings.size(); ++i) {
          const ResponseEvent& e = *doublings[i].first;
          const FrequencyResponse& b = doubled[i];
          nlohmann::json points = nlohmann::json::array();
          for (const ResponsePoint& p : b.points) points.push_back(PointJson(p, b, scales));
          branches.push_back({{"born_at", e.omega},
                              {"on_branch", doublings[i].second},
                              {"period", 2},
                              {"points", points},
                              {"summary", b.summary.BriefReport()}});
        }
        document["period_doubled_branches"] = branches;
      }
      PrintJson(document);
      return kExitOk;
    }
    if (csv_ && *csv_ == "-") return kExitOk;
    PrintText(r, scales);
    if (other) {
      std::cout << "\nThe branch from --omega-" << (options.from_above ? "min" : "max") << " = "
                << Num(options.from_above ? omega_min_ : omega_max_)
                << (options.from_above ? " up" : " down")
                << " (the one above turned back to --omega-" << (options.from_above ? "max" : "min")
                << " before reaching it), by "
                << (other_method == "shooting" ? "shooting" : "harmonic balance") << ":\n";
      if (!other_note.empty()) std::cout << "note: " << other_note << "\n";
      PrintBranch(*other, scales, other_method);
    }
    for (const FrequencyResponse& b : doubled) {
      std::cout << "\nPeriod-2 orbits (shooting over two forcing periods; multipliers of the two-period map):\n";
      std::vector<std::vector<std::string>> rows{{"omega", "f [Hz]", "eta_min", "eta_max", "ft_rms", "stable"}};
      for (const ResponsePoint& p : b.points) {
        rows.push_back({Num(p.omega, 10), Num(scales.FrequencyHz(p.omega), 8), Num(p.orbit.eta_min, 8),
                        Num(p.orbit.eta_max, 8), Num(p.orbit.ft_rms, 8), p.stable ? "yes" : "no"});
      }
      PrintTable(rows);
      std::cout << b.summary.BriefReport() << "\n";
    }
    return kExitOk;
  }

 private:
  nlohmann::json Json(const FrequencyResponse& r, const RigScales& scales, const PhysicalRig& rig) const {
    nlohmann::json document = {{"sigma", r.sigma},
                               {"zeta", r.zeta},
                               {"method", method_},
                               {"note", note_},
                               {"started_by_forcing_ramp", r.started_by_forcing_ramp},
                               {"omega_min", omega_min_},
                               {"omega_max", omega_max_}};
    document.update(BranchJson(r, scales, method_));
    document["rig"] = RigJson(rig, scales);
    return document;
  }

  // Warnings (over the points and folds); for a branch that turned back to its start and whose
  // other branch could not be traced, that; and, for a branch that left the window within a
  // step of its last point but whose corrector did not converge on the bound itself, that it
  // ends short of it (with --sampled-damping harmonic balance finds no orbit in narrow windows
  // deep in contact loss: sigma = 0.4, zeta = 0.02 from 1.2 ends at 0.7022 of [0.7, 1.2]).
  std::vector<std::string> BranchWarnings(const FrequencyResponse& r,
                                          const std::string& method) const {
    std::vector<std::string> warnings = Warnings(r, /*events_only=*/false, method);
    // Far past the cusp the branch from --omega-min can fold back to it (sigma = 0.3, zeta =
    // 0.0086: up to a fold at 0.836 and back to 0.6): the window above its turn lies on another
    // branch, which frf traces from the other end; said here when that failed.
    if (&r == unfollowed_turn_) {
      double highest = r.points.front().omega;
      for (const auto& p : r.points) highest = std::max(highest, p.omega);
      for (const auto& f : r.folds) highest = std::max(highest, f.omega);
      double lowest = r.points.front().omega;
      for (const auto& p : r.points) lowest = std::min(lowest, p.omega);
      for (const auto& f : r.folds) lowest = std::min(lowest, f.omega);
      const bool up = !from_above_;  // the first branch, the only one that can be unfollowed
      warnings.push_back(std::string("the branch turned back to --omega-") + (up ? "min" : "max") +
                         " = " + Num(r.points.front().omega, 6) +
                         " from omega = " + Num(up ? highest : lowest, 6) + ": the response " +
                         (up ? "above" : "below") +
                         " it lies on another branch, whose tracing from --omega-" +
                         (up ? "max" : "min") + " failed: " + other_branch_failure_);
    }
    if (r.summary.termination != ContinuationTermination::kReachedBoundary || r.points.empty()) {
      return warnings;
    }
    const ResponsePoint& last = r.points.back();
    if (last.omega == omega_min_ || last.omega == omega_max_) return warnings;
    const bool below = std::abs(last.omega - omega_min_) <= std::abs(last.omega - omega_max_);
    warnings.push_back("the curve ends at omega = " + Num(last.omega, 6) +
                       ", within a step of --omega-" + (below ? "min" : "max") + " = " +
                       Num(below ? omega_min_ : omega_max_) +
                       " but short of it: the corrector did not converge on the bound" +
                       (method == "hb" && last.contact_loss
                            ? " (harmonic balance in contact loss; --method shooting is exact "
                              "there)"
                            : ""));
    return warnings;
  }

  // A branch's points, events, summary and warnings.
  nlohmann::json BranchJson(const FrequencyResponse& r, const RigScales& scales,
                            const std::string& method) const {
    nlohmann::json points = nlohmann::json::array();
    for (const ResponsePoint& p : r.points) points.push_back(PointJson(p, r, scales));
    nlohmann::json folds = nlohmann::json::array(), grazing = nlohmann::json::array(),
                   events = nlohmann::json::array();
    for (const auto& e : r.folds) folds.push_back(EventJson(e, scales));
    for (const auto& e : r.grazing) grazing.push_back(EventJson(e, scales));
    for (const auto& e : r.events) events.push_back(EventJson(e, scales));
    return {{"points", points},
            {"folds", folds},
            {"grazing", grazing},
            {"events", events},
            {"summary",
             {{"points", r.summary.points},
              {"newton_iterations", r.summary.newton_iterations},
              {"evaluations", r.summary.evaluations},
              {"factorisations", r.summary.factorisations},
              {"rejected_steps", r.summary.rejected_steps},
              {"adaptations", r.summary.adaptations},
              {"seconds", r.summary.seconds},
              {"report", r.summary.BriefReport()}}},
            {"warnings", BranchWarnings(r, method)}};
  }

  void PrintText(const FrequencyResponse& r, const RigScales& scales) const {
    std::cout << "Frequency response (" << (method_ == "shooting" ? "shooting" : "harmonic balance")
              << "): sigma = " << Num(r.sigma)
              << ", zeta = " << Num(r.zeta) << ", omega in [" << Num(omega_min_) << ", "
              << Num(omega_max_) << "], f_N = " << Num(scales.f_n, 8) << " Hz\n";
    if (!note_.empty()) std::cout << "note: " << note_ << "\n";
    PrintBranch(r, scales, method_);
  }

  // A branch's table, events, summary and warnings.
  void PrintBranch(const FrequencyResponse& r, const RigScales& scales,
                   const std::string& method) const {
    std::vector<std::vector<std::string>> rows{{"omega", "f [Hz]", "eta_min", "eta_max", "amp_h1",
                                                "ft_rms", "ft_rms [N]", "stable", "H"}};
    for (const ResponsePoint& p : r.points) {
      rows.push_back({Num(p.omega, 10), Num(scales.FrequencyHz(p.omega), 8), Num(p.orbit.eta_min, 8),
                      Num(p.orbit.eta_max, 8), Num(p.orbit.amp_h1, 8), Num(p.orbit.ft_rms, 8),
                      Num(scales.Load(p.orbit.ft_rms), 6),
                      p.multipliers.empty() ? "-" : (p.stable ? "yes" : "no"),
                      p.orbit.harmonics > 0 ? std::to_string(p.orbit.harmonics) : "-"});
    }
    PrintTable(rows);
    PrintEvents(r, scales);
    std::cout << r.summary.BriefReport() << "\n";
    PrintWarnings(BranchWarnings(r, method));
  }

  static nlohmann::json PointJson(const ResponsePoint& p, const FrequencyResponse& r,
                                  const RigScales& scales) {
    nlohmann::json j = OrbitJson(p.orbit);
    j["omega"] = p.omega;
    j["sigma"] = r.sigma;
    j["zeta"] = r.zeta;
    j["frequency_hz"] = scales.FrequencyHz(p.omega);
    j["ft_rms_n"] = scales.Load(p.orbit.ft_rms);
    j["contact_loss"] = p.contact_loss;
    if (!p.multipliers.empty()) {
      j["stable"] = p.stable;
      j["multipliers"] = MultipliersJson(p.multipliers);
    }
    return j;
  }

  double omega_min_{0.85}, omega_max_{1.1};
  bool from_above_{false};  // --from-above (the curve's direction)
  // A branch that turned back to its start and whose branch from the window's other end could
  // not be traced (BranchWarnings says so), and why.
  const FrequencyResponse* unfollowed_turn_{nullptr};
  std::string other_branch_failure_;
  bool no_stability_{false};
  bool period_doubled_{false};
  double max_step_{0.1};
  std::string note_;  // the fallback to shooting, if taken
  std::optional<std::string> csv_, plot_;
  std::string plot_quantity_{"load"};

 public:
  static void PrintEvents(const FrequencyResponse& r, const RigScales& scales) {
    if (r.folds.empty()) {
      std::cout << (r.summary.termination == ContinuationTermination::kMaxPoints
                        ? "no folds on the part traced\n"
                        : "no folds: the branch has one orbit at each frequency\n");
    }
    for (const ResponseEvent& f : r.folds) {
      // An unlocated fold is the corrected point nearest it: no twelve digits for that.
      const int digits = f.located ? 12 : 8;
      std::cout << "fold (jump " << f.jump << "): omega = " << Num(f.omega, digits) << " ("
                << Num(scales.FrequencyHz(f.omega), digits - 2)
                << " Hz), eta_min = " << Num(f.orbit.eta_min, 9)
                << ", eta_max = " << Num(f.orbit.eta_max, 9)
                << ", ft_rms = " << Num(f.orbit.ft_rms, 9) << " ("
                << Num(scales.Load(f.orbit.ft_rms), 6) << " N)"
                << (f.located ? "" : " (not located to tolerance)");
      if (!f.refined_by.empty()) {
        std::cout << " (located by " << f.refined_by
                  << "; harmonic balance: " << Num(f.unrefined_omega, 8) << ")";
      }
      std::cout << "\n";
    }
    for (const ResponseEvent& e : r.events) {
      if (e.type != "period-doubling" && e.type != "branch-point" && e.type != "neimark-sacker") {
        continue;
      }
      std::cout << (e.type == "period-doubling"  ? "period doubling (a multiplier through -1)"
                    : e.type == "neimark-sacker" ? "Neimark-Sacker (a complex pair through |mu| = 1)"
                                                 : "branch point (another branch crosses)")
                << ": omega = " << Num(e.omega, 12) << " (" << Num(scales.FrequencyHz(e.omega), 10)
                << " Hz)" << (e.located ? "" : " (not located to tolerance)") << "\n";
    }
    for (const ResponseEvent& g : r.grazing) {
      if (!g.located) {
        std::cout << "grazing between omega = " << Num(g.omega, 8)
                  << " and the next point (not located to tolerance)\n";
        continue;
      }
      const std::string side =
          g.contact_loss.empty() ? "" : " (contact lost " + g.contact_loss + " it on its branch)";
      std::cout << "grazing: omega = " << Num(g.omega, 12) << " ("
                << Num(scales.FrequencyHz(g.omega), 10) << " Hz)" << side << "\n";
    }
  }
};

class JumpsCommand final : public ResponseCommandBase {
 public:
  const char* name() const override { return "jumps"; }
  CLI::App* Register(CLI::App& app) override {
    CLI::App* sub = app.add_subcommand(name(), "the two jump frequencies (folds) of the resonance");
    RegisterCommon(sub);
    sub->add_option("--sigma-min", sigma_min_, "fold locus over a forcing range (two-parameter)");
    sub->add_option("--sigma-max", sigma_max_, "fold locus over a forcing range (two-parameter)");
    sub->add_option("--zeta-min", zeta_min_, "fold locus over a damping range at --sigma (harmonic balance)");
    sub->add_option("--zeta-max", zeta_max_, "fold locus over a damping range at --sigma (harmonic balance)");
    return sub;
  }

  int Run() override {
    if (sigma_min_ || sigma_max_ || zeta_min_ || zeta_max_) return RunLocus();
    double sigma, zeta;
    PhysicalRig rig;
    RigScales scales;
    Resolve(&sigma, &zeta, &rig, &scales);
    // From above the resonance down to its second fold (HertzJumps).
    JumpsOptions options;
    options.response = Options(options.omega_min, 1.5);  // the flags; its window is HertzJumps'
    options.fall_back_to_shooting = FallBack();
    Progress progress(StderrIsTerminal() && !json_);
    Jumps jumps = HertzJumps(sigma, zeta, options, &progress);
    method_ = MethodName(jumps.method);
    if (!jumps.ok()) throw RunFailed(jumps.response, method_ == "shooting", jumps.note);
    const FrequencyResponse& r = jumps.response;
    const std::string& note = jumps.note;
    const FrequencyResponseOptions& path = jumps.options;
    if (json_) {
      nlohmann::json folds = nlohmann::json::array();
      for (const auto& f : r.folds) folds.push_back(EventJson(f, scales));
      nlohmann::json grazing = nlohmann::json::array();
      for (const auto& g : r.grazing) grazing.push_back(EventJson(g, scales));
      PrintJson({{"sigma", sigma},
                 {"zeta", zeta},
                 {"method", method_},
                 {"omega_min", path.omega_min},
                 {"omega_max", path.omega_max},
                 {"folds", folds},
                 {"grazing", grazing},
                 {"summary", r.summary.BriefReport()},
                 {"note", note},
                 {"warnings", Warnings(r, /*events_only=*/true)}});
      return kExitOk;
    }
    std::cout << "Jumps (" << (method_ == "shooting" ? "shooting" : "harmonic balance")
              << "): sigma = " << Num(sigma) << ", zeta = " << Num(zeta) << "\n";
    FrfCommand::PrintEvents(r, scales);
    if (!note.empty()) std::cout << "note: " << note << "\n";
    PrintWarnings(Warnings(r, /*events_only=*/true));
    return kExitOk;
  }

 private:
  // jumps --sigma-min A --sigma-max B: the fold locus by two-parameter continuation.
  int RunLocus() {
    const bool in_zeta = zeta_min_ || zeta_max_;
    if (in_zeta && (sigma_min_ || sigma_max_)) {
      throw std::invalid_argument("--zeta-min/--zeta-max and --sigma-min/--sigma-max: give one range");
    }
    const std::optional<double>& lo = in_zeta ? zeta_min_ : sigma_min_;
    const std::optional<double>& hi = in_zeta ? zeta_max_ : sigma_max_;
    const std::string name = in_zeta ? "zeta" : "sigma";
    if (!lo || !hi) {
      throw std::invalid_argument("--" + name + "-min and --" + name + "-max go together (the fold locus)");
    }
    if (!in_zeta && sigma_) throw std::invalid_argument("--sigma cannot be combined with --sigma-min/--sigma-max");
    if (in_zeta && zeta_) throw std::invalid_argument("--zeta cannot be combined with --zeta-min/--zeta-max");
    if (in_zeta && method_ == "shooting") {
      throw std::invalid_argument("--method = shooting: the fold locus in zeta is computed by harmonic balance only");
    }
    double sigma, zeta;
    PhysicalRig rig;
    RigScales scales;
    Resolve(&sigma, &zeta, &rig, &scales);
    RequireOption(std::isfinite(*lo) && *lo > 0.0, "--" + name + "-min", *lo, "be > 0");
    RequireOption(std::isfinite(*hi) && *hi > *lo, "--" + name + "-max", *hi,
                  "be > --" + name + "-min = " + FormatValue(*lo));
    const FrequencyResponseOptions base = Options(0.6, 1.5);
    TwoParameterOptions options;
    options.method = base.method;
    options.harmonic_balance = base.harmonic_balance;
    options.continuation.max_points = base.continuation.max_points;
    options.omega_min = 0.6;
    options.omega_max = 1.5;
    const FoldLocus locus = in_zeta ? HertzFoldLocusInDamping(sigma, *lo, *hi, options)
                                    : HertzFoldLocus(zeta, *lo, *hi, options);
    if (!locus.ok()) {
      // Harmonic balance's usual failure here: a start or a locus whose orbits lose contact
      // (beyond sigma ~ sigma_star(zeta), where it converges only algebraically).
      const bool contact_loss =
          in_zeta ? sigma > SmallDampingSigmaStar(*lo) : *hi > SmallDampingSigmaStar(zeta);
      std::string advice;
      if (method_ != "shooting" && contact_loss) {
        advice = in_zeta ? " (at zeta below sigma / 2.66 the orbits lose contact, where harmonic "
                           "balance converges only algebraically: raise --zeta-min)"
                         : " (above sigma ~ 2.66 zeta the orbits lose contact, where harmonic "
                           "balance converges only algebraically: use --method shooting)";
      }
      throw NotConverged(locus.summary.BriefReport() + advice);
    }
    const auto point_json = [&](const LocusPoint& p) {
      nlohmann::json j = {{"sigma", p.sigma},
                          {"zeta", p.zeta},
                          {"omega", p.omega},
                          {"frequency_hz", scales.FrequencyHz(p.omega)},
                          {"forcing_n", p.sigma * scales.static_load},
                          {"eta_min", p.eta_min},
                          {"eta_max", p.eta_max}};
      if (!p.jump.empty()) j["jump"] = p.jump;
      return j;
    };
    if (json_) {
      nlohmann::json points = nlohmann::json::array(), grazing = nlohmann::json::array();
      for (const LocusPoint& p : locus.points) points.push_back(point_json(p));
      for (const LocusPoint& p : locus.grazing) grazing.push_back(point_json(p));
      PrintJson({{"parameter", name},
                 {in_zeta ? "sigma" : "zeta", in_zeta ? sigma : zeta},
                 {"method", method_},
                 {name + "_min", *lo},
                 {name + "_max", *hi},
                 {"locus", points},
                 {"cusp", locus.has_cusp ? point_json(locus.cusp) : nlohmann::json(nullptr)},
                 {"grazing", grazing},
                 {"note", locus.note},
                 {"summary", locus.summary.BriefReport()}});
      return kExitOk;
    }
    std::cout << "Fold locus (" << (method_ == "shooting" ? "shooting" : "harmonic balance")
              << "): " << (in_zeta ? "sigma = " + Num(sigma) : "zeta = " + Num(zeta)) << ", "
              << name << " in [" << Num(*lo) << ", " << Num(*hi) << "], f_N = " << Num(scales.f_n, 8)
              << " Hz\n";
    std::vector<std::vector<std::string>> rows{{"sigma", "zeta", "Fe [N]", "omega", "f [Hz]", "jump", "eta_min", "eta_max"}};
    for (const LocusPoint& p : locus.points) {
      rows.push_back({Num(p.sigma, 10), Num(p.zeta, 10), Num(p.sigma * scales.static_load, 6), Num(p.omega, 10),
                      Num(scales.FrequencyHz(p.omega), 8), p.jump.empty() ? "cusp" : p.jump,
                      Num(p.eta_min, 8), Num(p.eta_max, 8)});
    }
    if (!locus.points.empty()) PrintTable(rows);
    if (locus.has_cusp) {
      std::cout << "cusp (hysteresis is born): sigma = " << Num(locus.cusp.sigma, 10) << " ("
                << Num(locus.cusp.sigma * scales.static_load, 6) << " N), zeta = "
                << Num(locus.cusp.zeta, 10) << ", omega = "
                << Num(locus.cusp.omega, 10) << " (" << Num(scales.FrequencyHz(locus.cusp.omega), 8)
                << " Hz)\n";
    }
    for (const LocusPoint& g : locus.grazing) {
      std::cout << "the " << g.jump << " fold's orbit starts to lose contact at sigma = " << Num(g.sigma, 10)
                << ", zeta = " << Num(g.zeta, 10) << ", omega = " << Num(g.omega, 10) << "\n";
    }
    if (!locus.note.empty()) std::cout << "note: " << locus.note << "\n";
    std::cout << locus.summary.BriefReport() << "\n";
    return kExitOk;
  }

  std::optional<double> sigma_min_, sigma_max_, zeta_min_, zeta_max_;
};

class FloquetCommand final : public ResponseCommandBase {
 public:
  const char* name() const override { return "floquet"; }
  CLI::App* Register(CLI::App& app) override {
    CLI::App* sub = app.add_subcommand(
        name(), "every periodic orbit at one frequency, with its Floquet multipliers (shooting)");
    RegisterCommon(sub);
    sub_ = sub;
    sub->add_option("--omega", omega_, "excitation frequency over omega_N")->required();
    sub->add_option("--omega-min", omega_min_,
                    "start of the traced range (default: min(0.6, 0.8 omega))");
    sub->add_option("--omega-max", omega_max_,
                    "end of the traced range (default: max(1.5, 1.25 omega))");
    return sub;
  }

  int Run() override {
    double sigma, zeta;
    PhysicalRig rig;
    RigScales scales;
    Resolve(&sigma, &zeta, &rig, &scales);
    RequireOption(std::isfinite(omega_) && omega_ > 0.0, "--omega", omega_, "be > 0");
    if (method_option_->count() > 0 && method_ != "shooting") {
      throw std::invalid_argument("--method = " + method_ +
                                  ": floquet finds its orbits and multipliers by shooting only");
    }
    // Harmonic balance's options, shared with frf and jumps, would be ignored here.
    for (const char* hb_only : {"--harmonics", "--fixed-harmonics", "--max-harmonics",
                                "--tolerance", "--no-refine", "--sampled-damping"}) {
      if (sub_->count(hb_only) > 0) {
        throw std::invalid_argument(std::string(hb_only) +
                                    ": floquet solves by shooting, without harmonic balance");
      }
    }
    // The traced range holds omega with a margin on both sides, whatever omega is: the
    // defaults, [0.6, 1.5] around the primary resonance, widen for an omega outside them.
    const double omega_min = omega_min_.value_or(std::min(0.6, 0.8 * omega_));
    const double omega_max = omega_max_.value_or(std::max(1.5, 1.25 * omega_));
    RequireOption(omega_min > 0.0 && omega_min < omega_, "--omega-min", omega_min,
                  "lie in (0, --omega = " + Num(omega_) + ")");
    RequireOption(omega_max > omega_, "--omega-max", omega_max, "be > --omega = " + Num(omega_));
    const FrequencyResponseOptions options = Options(omega_min, omega_max);
    int failures = 0;
    const std::vector<ResponsePoint> orbits = HertzSteadyStatesAt(sigma, zeta, omega_, options, &failures);
    if (failures > 0) {
      throw NotConverged(std::to_string(failures) +
                         " of the orbits at omega = " + FormatValue(omega_) + " did not converge");
    }
    if (orbits.empty()) {
      throw NotConverged(
          "no orbit at omega = " + FormatValue(omega_) +
          ": neither curve, traced from --omega-min or from --omega-max, reached it");
    }
    if (json_) {
      nlohmann::json list = nlohmann::json::array();
      for (const ResponsePoint& p : orbits) {
        nlohmann::json j = OrbitJson(p.orbit);
        j["stable"] = p.stable;
        j["state"] = {p.harmonics[0], p.harmonics[1]};
        j["multipliers"] = MultipliersJson(p.multipliers);
        list.push_back(j);
      }
      PrintJson({{"sigma", sigma}, {"zeta", zeta}, {"omega", omega_}, {"method", "shooting"},
                 {"orbits", list}, {"frequency_hz", scales.FrequencyHz(omega_)}});
      return kExitOk;
    }
    std::cout << "Periodic orbits at omega = " << Num(omega_) << " (" << Num(scales.FrequencyHz(omega_), 8)
              << " Hz), sigma = " << Num(sigma) << ", zeta = " << Num(zeta) << " (shooting)\n";
    std::vector<std::vector<std::string>> rows{{"eta_min", "eta_max", "ft_rms", "multiplier 1", "multiplier 2", "|mu|max", "stable", "contact loss"}};
    for (const ResponsePoint& p : orbits) {
      const auto text = [](std::complex<double> mu) {
        return Num(mu.real(), 8) + (mu.imag() >= 0 ? "+" : "-") + Num(std::abs(mu.imag()), 8) + "i";
      };
      rows.push_back({Num(p.orbit.eta_min, 9), Num(p.orbit.eta_max, 9), Num(p.orbit.ft_rms, 9),
                      text(p.multipliers[0]), text(p.multipliers[1]), Num(std::abs(p.multipliers[0]), 9),
                      p.stable ? "yes" : "no", p.contact_loss ? "yes" : "no"});
    }
    PrintTable(rows);
    return kExitOk;
  }

 private:
  double omega_{0.97};
  std::optional<double> omega_min_, omega_max_;
  CLI::App* sub_ = nullptr;  // this subcommand's parser: which options were given
};

}  // namespace

std::unique_ptr<Command> MakeFloquetCommand() { return std::make_unique<FloquetCommand>(); }

std::unique_ptr<Command> MakeFrfCommand() { return std::make_unique<FrfCommand>(); }
std::unique_ptr<Command> MakeJumpsCommand() { return std::make_unique<JumpsCommand>(); }

}  // namespace hertzcont::app
