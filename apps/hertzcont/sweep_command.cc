// hertzcont sweep: an experiment-like stepped-sine scan by CVODE (SPEC.md).
#include <cmath>
#include <iostream>

#include "commands.h"
#include "hertzcont/model/hertz_contact.h"
#include "hertzcont/sweep/stepped_sine_sweep.h"

namespace hertzcont::app {
namespace {

class SweepCommand final : public Command {
 public:
  const char* name() const override { return "sweep"; }
  CLI::App* Register(CLI::App& app) override {
    CLI::App* sub = app.add_subcommand(
        name(), "stepped-sine scan by time integration (CVODE), harmonics by FFTW, jumps flagged");
    sub->add_option("--sigma", sigma_, "forcing amplitude Fe/Fs (default: the paper's 0.018 rms)");
    sub->add_option("--zeta", zeta_, "damping ratio (default: the rig's)");
    sub->add_option("--omega-min", omega_min_, "lowest frequency")->capture_default_str();
    sub->add_option("--omega-max", omega_max_, "highest frequency")->capture_default_str();
    sub->add_option("--steps", steps_, "frequencies in the scan")->capture_default_str();
    sub->add_option("--direction", direction_, "up (increasing) or down")
        ->check(CLI::IsMember({"up", "down"}))
        ->capture_default_str();
    sub->add_option("--tolerance", tolerance_, "steady-state tolerance")->capture_default_str();
    sub->add_option("--harmonics", harmonics_, "harmonics reported")->capture_default_str();
    rig_.Register(sub);
    sub->add_flag("--json", json_, "one JSON document on stdout");
    return sub;
  }

  int Run() override {
    const PhysicalRig rig = rig_.ToRig();
    const RigScales scales = ReduceRig(rig);
    const double sigma = sigma_.value_or(PaperSigma());
    const double zeta = zeta_.value_or(scales.zeta);
    RequireOption(std::isfinite(sigma) && sigma > 0.0, "--sigma", sigma, "be > 0");
    RequireOption(std::isfinite(zeta) && zeta > 0.0, "--zeta", zeta, "be > 0 (without damping there is no steady state)");
    RequireOption(std::isfinite(omega_min_) && omega_min_ > 0.0, "--omega-min", omega_min_, "be > 0");
    RequireOption(std::isfinite(omega_max_) && omega_max_ > omega_min_, "--omega-max", omega_max_,
                  "be > --omega-min = " + FormatValue(omega_min_));
    RequireOption(steps_ >= 2 && steps_ <= 100000, "--steps", steps_, "lie in [2, 100000]");
    RequireOption(tolerance_ > 0.0 && tolerance_ < 1e-2, "--tolerance", tolerance_, "lie in (0, 1e-2)");
    RequireOption(harmonics_ >= 1 && harmonics_ <= 31, "--harmonics", harmonics_, "lie in [1, 31]");
    SteppedSineOptions options;
    const bool up = direction_ == "up";
    options.omega_start = up ? omega_min_ : omega_max_;
    options.omega_end = up ? omega_max_ : omega_min_;
    options.steps = steps_;
    options.steady_state.tolerance = tolerance_;
    options.steady_state.samples_per_period = 64;
    options.steady_state.num_harmonics = harmonics_;
    const HertzContact model(zeta);
    const bool show = StderrIsTerminal() && !json_;
    const SweepResult r = SteppedSineSweep(
        model, HertzContact::Load(sigma, 0.0), Vector::Zero(1), Vector::Zero(1), options,
        [&](int i, double omega) {
          if (show) std::cerr << "\rscan: " << i + 1 << "/" << steps_ << ", omega = " << Num(omega, 6) << "   " << std::flush;
        });
    if (show) std::cerr << "\r" << std::string(50, ' ') << "\r";
    if (!r.summary.converged) throw NotConverged(r.summary.message);
    if (json_) {
      nlohmann::json points = nlohmann::json::array(), jumps = nlohmann::json::array();
      for (const SweepPoint& p : r.points) {
        nlohmann::json h = nlohmann::json::array();
        for (int k = 1; k <= p.eta_harmonics.num_harmonics(); ++k) h.push_back(p.eta_harmonics.Amplitude(k));
        points.push_back({{"omega", p.omega}, {"eta_min", p.eta_min}, {"eta_max", p.eta_max},
                          {"ft_rms", p.ft_rms}, {"amp_h1", p.amp_h1}, {"harmonics", h},
                          {"periods", p.periods}, {"frequency_hz", scales.FrequencyHz(p.omega)}});
      }
      for (const SweepJump& j : r.jumps) {
        jumps.push_back({{"omega", j.omega}, {"previous_omega", j.previous_omega}, {"from", j.from}, {"to", j.to}});
      }
      PrintJson({{"sigma", sigma}, {"zeta", zeta}, {"direction", direction_}, {"points", points},
                 {"jumps", jumps}, {"seconds", r.summary.seconds}, {"periods", r.summary.periods},
                 {"rig", RigJson(rig, scales)}});
      return kExitOk;
    }
    std::cout << "Stepped-sine scan (" << direction_ << "), sigma = " << Num(sigma) << ", zeta = " << Num(zeta) << "\n";
    std::vector<std::vector<std::string>> rows{{"omega", "f [Hz]", "eta_min", "eta_max", "ft_rms", "periods"}};
    for (const SweepPoint& p : r.points) {
      rows.push_back({Num(p.omega, 8), Num(scales.FrequencyHz(p.omega), 8), Num(p.eta_min, 8),
                      Num(p.eta_max, 8), Num(p.ft_rms, 8), std::to_string(p.periods)});
    }
    PrintTable(rows);
    for (const SweepJump& j : r.jumps) {
      std::cout << "jump " << (j.to > j.from ? "up" : "down") << " between omega = " << Num(j.previous_omega, 8)
                << " and " << Num(j.omega, 8) << ": ft_rms " << Num(j.from, 6) << " -> " << Num(j.to, 6) << "\n";
    }
    std::cout << r.summary.periods << " forcing periods integrated in " << Num(r.summary.seconds, 3) << " s\n";
    return kExitOk;
  }

 private:
  std::optional<double> sigma_, zeta_;
  double omega_min_{0.9}, omega_max_{1.05};
  int steps_{151};
  std::string direction_{"up"};
  double tolerance_{1e-7};
  int harmonics_{8};
  RigArguments rig_;
};

}  // namespace

std::unique_ptr<Command> MakeSweepCommand() { return std::make_unique<SweepCommand>(); }

}  // namespace hertzcont::app
