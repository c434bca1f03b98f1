// hertzcont backbone: the undamped free vibration, exact, multiple scales or integrated.
#include <cmath>
#include <iostream>

#include "commands.h"
#include "hertzcont/periodic/backbone.h"
#include "hertzcont/analytic/exact_backbone.h"
#include "hertzcont/analytic/multiple_scales.h"
#include "hertzcont/ode/free_vibration.h"

namespace hertzcont::app {
namespace {

class BackboneCommand final : public Command {
 public:
  const char* name() const override { return "backbone"; }
  CLI::App* Register(CLI::App& app) override {
    CLI::App* sub = app.add_subcommand(
        name(), "undamped free vibration: frequency omega0 and maximum against amplitude");
    sub->add_option("--alpha", alpha_,
                    "free-vibration amplitude: start at eta = -alpha (0 < alpha <= 1.5); "
                    "without it, a table over alpha = 0.1 .. 1.5");
    sub->add_option("--method", method_,
                    "exact (quadrature), multiple-scales (eq. 14-15), cvode (stop conditions), "
                    "shooting (period as unknown), hb (harmonic balance, frequency as unknown)")
        ->check(CLI::IsMember({"exact", "multiple-scales", "cvode", "shooting", "hb"}))
        ->capture_default_str();
    rig_.Register(sub);
    sub->add_flag("--json", json_, "one JSON document on stdout");
    return sub;
  }

  int Run() override {
    if (alpha_) {
      RequireOption(*alpha_ > 0.0 && *alpha_ <= 1.5, "--alpha", *alpha_,
                    "lie in (0, 1.5] (contact is lost beyond 1.5)");
    }
    const PhysicalRig rig = rig_.ToRig();
    const RigScales s = ReduceRig(rig);
    std::vector<double> alphas;
    if (alpha_) {
      alphas.push_back(*alpha_);
    } else {
      for (int i = 1; i <= 15; ++i) alphas.push_back(0.1 * i);
    }
    nlohmann::json points = nlohmann::json::array();
    std::vector<std::vector<std::string>> rows{
        {"alpha", "omega0", "eta_max", "f0 [Hz]", "z_min [um]", "z_max [um]"}};
    for (double alpha : alphas) {
      const BackbonePoint p = Compute(alpha);
      points.push_back({{"alpha", alpha},
                        {"omega0", p.omega0},
                        {"eta_max", p.eta_max},
                        {"period", p.period},
                        {"f0_hz", s.FrequencyHz(p.omega0)},
                        {"z_min_m", s.Displacement(-alpha)},
                        {"z_max_m", s.Displacement(p.eta_max)}});
      rows.push_back({Num(alpha), Num(p.omega0, 15), Num(p.eta_max, 15),
                      Num(s.FrequencyHz(p.omega0), 8), Num(s.Displacement(-alpha) * 1e6, 6),
                      Num(s.Displacement(p.eta_max) * 1e6, 6)});
    }
    if (json_) {
      nlohmann::json out;
      if (alpha_) {
        out = points[0];
        out["method"] = method_;
      } else {
        out = {{"method", method_}, {"points", points}};
      }
      out["rig"] = RigJson(rig, s);
      PrintJson(out);
      return kExitOk;
    }
    std::cout << "Backbone (" << method_ << "), rig f_N = " << Num(s.f_n, 8)
              << " Hz, z0 = " << Num(s.z0 * 1e6, 6) << " um\n";
    PrintTable(rows);
    return kExitOk;
  }

 private:
  BackbonePoint Compute(double alpha) const {
    if (method_ == "multiple-scales") {
      const MultipleScalesFree ms = FreeMultipleScales(alpha);
      BackbonePoint p;
      p.alpha = alpha;
      p.omega0 = ms.omega0;
      p.eta_max = ms.eta_max;
      p.period = 2.0 * M_PI / ms.omega0;
      return p;
    }
    if (method_ == "cvode") return IntegratedBackbone(alpha);
    if (method_ == "shooting" || method_ == "hb") {
      const BackbonePoint p = method_ == "shooting" ? ShootingBackbone(alpha) : HarmonicBalanceBackbone(alpha);
      if (!p.converged)
        throw NotConverged("backbone by " + method_ + " at alpha = " + FormatValue(alpha));
      return p;
    }
    const BackbonePoint p = ExactBackbone(alpha);
    if (!p.converged) throw NotConverged("backbone quadrature at alpha = " + FormatValue(alpha));
    return p;
  }

  std::optional<double> alpha_;
  std::string method_{"exact"};
  RigArguments rig_;
};

}  // namespace

std::unique_ptr<Command> MakeBackboneCommand() { return std::make_unique<BackboneCommand>(); }

}  // namespace hertzcont::app
