// hertzcont simulate: a time series by CVODE, free or forced, with contact-loss events marked.
#include <cmath>
#include <fstream>
#include <iostream>
#include <numbers>
#include <vector>

#include "commands.h"
#include "hertzcont/fourier/harmonic_analyzer.h"
#include "hertzcont/model/hertz_contact.h"
#include "hertzcont/ode/steady_state.h"
#include "hertzcont/ode/time_integrator.h"

namespace hertzcont::app {
namespace {

const char* EventName(SwitchKind kind) {
  return kind == SwitchKind::kContactLoss ? "contact-loss" : "recontact";
}

nlohmann::json HarmonicsJson(const Harmonics& h) {
  nlohmann::json list = nlohmann::json::array();
  for (int k = 1; k <= h.num_harmonics(); ++k) {
    list.push_back({{"k", k}, {"amplitude", h.Amplitude(k)}, {"phase", h.Phase(k)}});
  }
  return {{"mean", h.mean}, {"rms_fluctuation", h.rms_fluctuation}, {"harmonics", list}};
}

// One row of the CSV: the state at a sample or at a contact switch.
struct Row {
  double tau, eta, eta_dot, load;
  bool contact;
  const char* event;
};

class SimulateCommand final : public Command {
 public:
  const char* name() const override { return "simulate"; }
  CLI::App* Register(CLI::App& app) override {
    CLI::App* sub = app.add_subcommand(
        name(), "time integration (CVODE): a transient or a steady state, CSV time series");
    sub->add_option("--sigma", sigma_, "forcing amplitude Fe/Fs (default: the paper's 0.018 rms)");
    sub->add_option("--zeta", zeta_, "damping ratio (default: the rig's)");
    omega_option_ = sub->add_option("--omega", omega_, "excitation frequency over omega_N")
                        ->capture_default_str();
    sub->add_flag("--free", free_, "free vibration from eta = -alpha (sigma = 0)");
    sub->add_option("--alpha", alpha_,
                    "start at eta = -alpha, eta' = 0 (default: free 1.0, forced the static "
                    "equilibrium eta = 0)");
    periods_option_ = sub->add_option("--periods", periods_, "periods to integrate (transient)")
                          ->capture_default_str();
    sub->add_flag("--steady-state", steady_,
                  "integrate to the periodic steady state and output its period");
    sub->add_option("--samples-per-period", samples_, "output samples per period (default 64, "
                                                      "steady state 256)");
    sub->add_option("--harmonics", harmonics_, "harmonics reported")->capture_default_str();
    steady_options_.push_back(sub->add_option("--tolerance", tolerance_, "steady-state tolerance")
                                  ->capture_default_str());
    steady_options_.push_back(sub->add_option("--max-periods", max_periods_,
                                              "steady state: give up after this many periods")
                                  ->capture_default_str());
    sub->add_option("--rtol", rtol_, "CVODE relative tolerance")->capture_default_str();
    sub->add_option("--csv", csv_, "write the time series to FILE ('-' for stdout)");
    rig_.Register(sub);
    sub->add_flag("--json", json_, "one JSON document on stdout");
    return sub;
  }

  int Run() override {
    const PhysicalRig rig = rig_.ToRig();
    const RigScales scales = ReduceRig(rig);
    // Options the run would ignore are refused, not dropped silently.
    if (free_ && sigma_)
      throw std::invalid_argument("--sigma cannot be combined with --free (no forcing)");
    if (free_ && omega_option_->count() > 0) {
      throw std::invalid_argument("--omega cannot be combined with --free (no forcing)");
    }
    for (const CLI::Option* o : steady_options_) {
      if (!steady_ && o->count() > 0) {
        throw std::invalid_argument(o->get_name() + " applies to --steady-state only");
      }
    }
    if (steady_ && periods_option_->count() > 0) {
      throw std::invalid_argument(
          "--periods sets a transient's length: --steady-state integrates until the orbit "
          "settles (at most --max-periods)");
    }
    const double sigma = free_ ? 0.0 : sigma_.value_or(PaperSigma());
    const double zeta = zeta_.value_or(scales.zeta);
    RequireOption(std::isfinite(sigma) && sigma >= 0.0, "--sigma", sigma, "be >= 0");
    RequireOption(std::isfinite(zeta) && zeta >= 0.0, "--zeta", zeta, "be >= 0");
    RequireOption(std::isfinite(omega_) && omega_ > 0.0, "--omega", omega_, "be > 0");
    RequireOption(periods_ >= 1 && periods_ <= 1000000, "--periods", periods_,
                  "lie in [1, 1e6]");
    const double alpha = alpha_.value_or(free_ ? 1.0 : 0.0);
    RequireOption(alpha_ ? (alpha > 0.0 && alpha <= 1.5) : true, "--alpha", alpha,
                  "lie in (0, 1.5]");
    const int samples = samples_.value_or(steady_ ? 256 : 64);
    RequireOption(samples >= 8 && samples <= 1 << 20, "--samples-per-period", samples,
                  "lie in [8, 2^20]");
    // The last period's harmonics need more than two samples each; the message gives the bound
    // this run has (--harmonics has a default the user may not have set).
    RequireOption(harmonics_ >= 1 && 2 * harmonics_ < samples, "--harmonics", harmonics_,
                  "lie in [1, --samples-per-period / 2 = " + std::to_string(samples / 2) +
                      "): lower --harmonics or raise --samples-per-period");
    RequireOption(rtol_ >= 1e-14 && rtol_ <= 1e-3, "--rtol", rtol_, "lie in [1e-14, 1e-3]");
    if (steady_ && (free_ || sigma == 0.0)) {
      throw std::invalid_argument("--steady-state needs forcing: sigma = 0 decays to rest");
    }
    if (steady_) {
      RequireOption(tolerance_ > 0.0 && tolerance_ < 1e-2, "--tolerance", tolerance_,
                    "lie in (0, 1e-2)");
      RequireOption(max_periods_ >= 2, "--max-periods", max_periods_, "be >= 2");
    }

    const HertzContact model(zeta);
    const HarmonicLoad load = HertzContact::Load(sigma, omega_);
    IntegratorOptions integrator;
    integrator.relative_tolerance = rtol_;
    integrator.absolute_tolerance = 1e-2 * rtol_;
    const Vector q0 = Vector::Constant(1, alpha_ || free_ ? -alpha : 0.0);
    const Vector v0 = Vector::Zero(1);
    // Free motion has no forcing period: its samples follow the linearised period 2 pi.
    const double period = 2.0 * std::numbers::pi / (free_ ? 1.0 : omega_);

    std::vector<Row> rows;
    std::vector<SwitchEvent> events;
    Harmonics eta_h, load_h;
    double eta_min = INFINITY, eta_max = -INFINITY;
    nlohmann::json summary;
    if (steady_) {
      SteadyStateOptions options;
      options.integrator = integrator;
      options.tolerance = tolerance_;
      options.max_periods = max_periods_;
      options.samples_per_period = samples;
      options.num_harmonics = harmonics_;
      const bool show = StderrIsTerminal() && !json_;
      const PeriodicResponse r = FindSteadyState(
          model, load, q0, v0, options, [&](int k, double error) {
            if (show && k % 50 == 0) {
              std::cerr << "\rperiod " << k << ", distance to orbit ~ " << Num(error, 3)
                        << "      " << std::flush;
            }
          });
      if (show) std::cerr << "\r" << std::string(60, ' ') << "\r";
      if (!r.summary.converged()) throw NotConverged(r.summary.BriefReport());
      for (size_t j = 0; j < r.tau.size(); ++j) {
        rows.push_back({r.tau[j], r.q0[j], r.v0[j], r.force0[j],
                        r.q0[j] > kContactLossEta, ""});
      }
      events = r.switches;
      eta_h = r.q0_harmonics;
      load_h = r.force_harmonics;
      eta_min = r.q0_min;
      eta_max = r.q0_max;
      summary = {{"periods", r.summary.periods},
                 {"estimated_error", r.summary.estimated_error},
                 {"contraction", r.summary.contraction},
                 {"cvode_steps", r.summary.steps},
                 {"seconds", r.summary.seconds}};
    } else {
      TimeIntegrator ti(model, load, integrator);
      ti.Reset(0.0, q0, v0);
      const long total = static_cast<long>(periods_) * samples;
      const auto record = [&](const OscillatorState& s, const char* event) {
        rows.push_back({s.tau, s.q[0], s.v[0], model.ContactLoad(s.q[0], s.v[0]),
                        (s.contacts & 1u) == 0, event});
        eta_min = std::min(eta_min, s.q[0]);
        eta_max = std::max(eta_max, s.q[0]);
      };
      record(ti.state(), "");
      for (long j = 1; j <= total; ++j) {
        const size_t before = events.size();
        if (ti.Advance(static_cast<double>(j) * period / samples, &events) ==
            AdvanceStatus::kFailed) {
          throw NotConverged("CVODE failed at tau = " + FormatValue(ti.state().tau) + ": " +
                             ti.message());
        }
        for (size_t e = before; e < events.size(); ++e) {
          const SwitchEvent& ev = events[e];
          rows.push_back({ev.tau, ev.q[0], ev.v[0], model.ContactLoad(ev.q[0], ev.v[0]),
                          ev.kind == SwitchKind::kRecontact, EventName(ev.kind)});
        }
        record(ti.state(), "");
      }
      // Harmonics of the last period (a transient unless the run was long enough).
      std::vector<double> eta_last, load_last;
      for (const Row& row : rows) {
        if (row.event[0] == '\0' && row.tau >= (periods_ - 1) * period - 1e-9 * period &&
            eta_last.size() < static_cast<size_t>(samples)) {
          eta_last.push_back(row.eta);
          load_last.push_back(row.load);
        }
      }
      const HarmonicAnalyzer analyzer(samples);
      eta_h = analyzer.Analyze(eta_last, harmonics_);
      load_h = analyzer.Analyze(load_last, harmonics_);
      summary = {{"periods", periods_}, {"cvode_steps", ti.num_steps()}};
    }
    if (csv_) WriteCsv(*csv_, rows);

    int losses = 0;
    for (const SwitchEvent& e : events) losses += e.kind == SwitchKind::kContactLoss;
    if (json_) {
      nlohmann::json event_list = nlohmann::json::array();
      for (const SwitchEvent& e : events) {
        event_list.push_back({{"type", EventName(e.kind)}, {"tau", e.tau}, {"eta_dot", e.v[0]}});
      }
      PrintJson({{"mode", steady_ ? "steady-state" : (free_ ? "free" : "transient")},
                 {"omega", omega_},
                 {"sigma", sigma},
                 {"zeta", zeta},
                 {"eta_min", eta_min},
                 {"eta_max", eta_max},
                 {"ft_rms", load_h.rms_fluctuation},
                 {"mean_load", load_h.mean},
                 {"contact_loss", eta_min <= kContactLossEta},
                 {"eta", HarmonicsJson(eta_h)},
                 {"load", HarmonicsJson(load_h)},
                 {"events", event_list},
                 {"summary", summary},
                 {"physical", {{"frequency_hz", scales.FrequencyHz(omega_)},
                               {"ft_rms_n", scales.Load(load_h.rms_fluctuation)},
                               {"z_min_m", scales.Displacement(eta_min)},
                               {"z_max_m", scales.Displacement(eta_max)}}},
                 {"rig", RigJson(rig, scales)}});
      return kExitOk;
    }
    if (csv_ && *csv_ == "-") return kExitOk;  // the CSV is the output
    if (free_) {                               // unforced: no excitation frequency to report
      std::cout << "Free vibration: alpha = " << Num(alpha_.value_or(1.0))
                << ", zeta = " << Num(zeta) << "\n";
    } else {
      std::cout << (steady_ ? "Steady state" : "Transient") << ": omega = " << Num(omega_) << " ("
                << Num(scales.FrequencyHz(omega_), 8) << " Hz), sigma = " << Num(sigma)
                << ", zeta = " << Num(zeta) << "\n";
    }
    PrintTable({{"quantity", "value", "physical"},
                {"eta_min", Num(eta_min), Num(scales.Displacement(eta_min) * 1e6, 6) + " um"},
                {"eta_max", Num(eta_max), Num(scales.Displacement(eta_max) * 1e6, 6) + " um"},
                {"ft_rms", Num(load_h.rms_fluctuation), Num(scales.Load(load_h.rms_fluctuation), 6) + " N"},
                {"mean load", Num(load_h.mean, 12), "(1 on a periodic orbit)"},
                {"eta h1 amplitude", Num(eta_h.Amplitude(1)), ""},
                {"load h1, h2 amplitude", Num(load_h.Amplitude(1)) + ", " + Num(load_h.Amplitude(2)), ""},
                {"contact losses", std::to_string(losses), ""}});
    if (csv_) std::cout << "time series: " << *csv_ << " (" << rows.size() << " rows)\n";
    return kExitOk;
  }

 private:
  static void WriteCsv(const std::string& file, const std::vector<Row>& rows) {
    std::ofstream out_file;
    if (file != "-") {
      out_file.open(file);
      if (!out_file) throw std::invalid_argument("--csv = '" + file + "' cannot be written");
    }
    std::ostream& out = file == "-" ? std::cout : out_file;
    out << "tau,eta,eta_dot,load,contact,event\n";
    char line[256];
    for (const Row& r : rows) {
      std::snprintf(line, sizeof line, "%.17g,%.17g,%.17g,%.17g,%d,%s\n", r.tau, r.eta,
                    r.eta_dot, r.load, r.contact ? 1 : 0, r.event);
      out << line;
    }
  }

  std::optional<double> sigma_, zeta_, alpha_;
  double omega_{0.97};
  bool free_{false}, steady_{false};
  int periods_{50};
  std::optional<int> samples_;
  int harmonics_{8};
  CLI::Option* omega_option_{nullptr};
  CLI::Option* periods_option_{nullptr};
  std::vector<CLI::Option*> steady_options_;  // --tolerance, --max-periods
  double tolerance_{1e-9};
  int max_periods_{20000};
  double rtol_{1e-11};
  std::optional<std::string> csv_;
  RigArguments rig_;
};

}  // namespace

std::unique_ptr<Command> MakeSimulateCommand() { return std::make_unique<SimulateCommand>(); }

}  // namespace hertzcont::app
