// hertzcont contact-loss: the contact-loss boundary sigma_c(omega), its minimum sigma_star, and
// sigma_star over a range of damping ratios (SPEC.md).
#include <cmath>
#include <iostream>
#include <thread>

#include "commands.h"
#include "hertzcont/analytic/multiple_scales.h"
#include "hertzcont/io/contact_loss_io.h"
#include "hertzcont/periodic/contact_loss.h"

namespace hertzcont::app {
namespace {

class ContactLossCommand final : public Command {
 public:
  CLI::App* Register(CLI::App& app) override {
    CLI::App* sub = app.add_subcommand(
        "contact-loss", "the forcing at which the sphere starts to bounce: boundary sigma_c(omega), sigma_star");
    sub->add_option("--zeta", zeta_, "damping ratio (default: the rig's)");
    sub->add_option("--omega-min", omega_min_, "boundary traced from")->capture_default_str();
    sub->add_option("--omega-max", omega_max_, "boundary traced to")->capture_default_str();
    sub->add_option("--sigma-max", sigma_max_, "boundary traced below this forcing")->capture_default_str();
    sub->add_option("--method", method_, "hb (harmonic balance) or shooting (exact)")
        ->check(CLI::IsMember({"hb", "shooting"}))
        ->capture_default_str();
    sub->add_option("--zeta-min", zeta_min_, "sigma_star over damping ratios from...");
    sub->add_option("--zeta-max", zeta_max_, "...to (with --zeta-steps values)");
    sub->add_option("--zeta-steps", zeta_steps_, "damping ratios in the map")->capture_default_str();
    sub->add_option("--threads", threads_, "threads for the map (default: all cores)");
    sub->add_option("--plot", plot_, "draw the (omega, sigma) plane into FILE.png or FILE.svg");
    rig_.Register(sub);
    sub->add_flag("--json", json_, "one JSON document on stdout");
    return sub;
  }

  int Run() override {
    const PhysicalRig rig = rig_.ToRig();
    const RigScales scales = ReduceRig(rig);
    RequireOption(std::isfinite(omega_min_) && omega_min_ > 0.0, "--omega-min", omega_min_, "be > 0");
    RequireOption(std::isfinite(omega_max_) && omega_max_ > omega_min_, "--omega-max", omega_max_,
                  "be > --omega-min = " + Num(omega_min_, 17));
    RequireOption(std::isfinite(sigma_max_) && sigma_max_ > 0.0, "--sigma-max", sigma_max_, "be > 0");
    TwoParameterOptions options;
    options.method = method_ == "shooting" ? PeriodicMethod::kShooting : PeriodicMethod::kHarmonicBalance;
    options.omega_min = omega_min_;
    options.omega_max = omega_max_;
    options.sigma_max = sigma_max_;
    if (zeta_min_ || zeta_max_) return RunMap(options, scales);

    const double zeta = zeta_.value_or(scales.zeta);
    RequireOption(std::isfinite(zeta) && zeta > 0.0, "--zeta", zeta, "be > 0");
    if (plot_) RequirePlotPath(*plot_);
    const ContactLossBoundary b = HertzContactLossBoundary(zeta, options);
    if (!b.ok()) throw NotConverged(b.summary.BriefReport());
    if (plot_) {
      // The fold locus completes the picture: from below the cusp to where the jump-down
      // fold's orbit grazes (harmonic balance stops there; shooting goes on).
      const double cusp = ForcedMultipleScales::CuspSigma(zeta);
      const FoldLocus locus = HertzFoldLocus(zeta, 0.5 * cusp, std::max(b.sigma_star, cusp), options);
      PlaneFigureOptions figure;
      figure.rig = scales;
      PlotContactLossPlane(b, locus.ok() ? &locus : nullptr, figure, *plot_);
    }
    if (json_) {
      nlohmann::json boundary = nlohmann::json::array(), extrema = nlohmann::json::array();
      for (const LocusPoint& p : b.boundary) boundary.push_back(PointJson(p, scales));
      for (const LocusPoint& p : b.extrema) {
        nlohmann::json j = PointJson(p, scales);
        j["type"] = p.jump;
        extrema.push_back(j);
      }
      PrintJson({{"zeta", zeta},
                 {"method", method_},
                 {"sigma_star", b.sigma_star},
                 {"omega_star", b.omega_star},
                 {"frequency_star_hz", scales.FrequencyHz(b.omega_star)},
                 {"forcing_star_n", b.sigma_star * scales.static_load},
                 {"forcing_star_rms_n", b.sigma_star * scales.static_load / std::sqrt(2.0)},
                 {"small_damping_estimate", b.small_damping_estimate},
                 {"boundary", boundary},
                 {"extrema", extrema},
                 {"summary", b.summary.BriefReport()},
                 {"rig", RigJson(rig, scales)}});
      return kExitOk;
    }
    std::cout << "Contact-loss boundary (" << (method_ == "shooting" ? "shooting" : "harmonic balance")
              << "): zeta = " << Num(zeta) << ", omega in [" << Num(omega_min_) << ", "
              << Num(omega_max_) << "], f_N = " << Num(scales.f_n, 8) << " Hz, Fs = "
              << Num(scales.static_load, 6) << " N\n";
    std::vector<std::vector<std::string>> rows{{"omega", "f [Hz]", "sigma_c", "Fe [N]", "(Fe)rms/Fs", "eta_max"}};
    for (const LocusPoint& p : b.boundary) {
      rows.push_back({Num(p.omega, 10), Num(scales.FrequencyHz(p.omega), 8), Num(p.sigma, 10),
                      Num(p.sigma * scales.static_load, 6), Num(p.sigma / std::sqrt(2.0), 8),
                      Num(p.eta_max, 8)});
    }
    PrintTable(rows);
    std::cout << "sigma_star = " << Num(b.sigma_star, 12) << " ((Fe)rms/Fs = "
              << Num(b.sigma_star / std::sqrt(2.0), 10) << ", Fe = "
              << Num(b.sigma_star * scales.static_load, 8) << " N) at omega_star = "
              << Num(b.omega_star, 12) << " (" << Num(scales.FrequencyHz(b.omega_star), 10) << " Hz)\n";
    std::cout << "small-damping estimate: sigma_star ~ " << Num(b.small_damping_estimate, 10) << "\n";
    for (const LocusPoint& e : b.extrema) {
      if (e.sigma == b.sigma_star) continue;
      std::cout << "local " << e.jump << " of the boundary: sigma = " << Num(e.sigma, 10)
                << " at omega = " << Num(e.omega, 10) << "\n";
    }
    std::cout << b.summary.BriefReport() << "\n";
    return kExitOk;
  }

 private:
  static nlohmann::json PointJson(const LocusPoint& p, const RigScales& scales) {
    return {{"omega", p.omega},
            {"sigma", p.sigma},
            {"frequency_hz", scales.FrequencyHz(p.omega)},
            {"forcing_n", p.sigma * scales.static_load},
            {"eta_max", p.eta_max}};
  }

  // sigma_star(zeta) on a grid, one task per damping ratio.
  int RunMap(const TwoParameterOptions& options, const RigScales& scales) {
    if (!zeta_min_ || !zeta_max_) {
      throw std::invalid_argument("--zeta-min and --zeta-max go together (the sigma_star map)");
    }
    if (zeta_) throw std::invalid_argument("--zeta cannot be combined with --zeta-min/--zeta-max");
    if (plot_) throw std::invalid_argument("--plot draws one boundary: give --zeta, not a range");
    RequireOption(std::isfinite(*zeta_min_) && *zeta_min_ > 0.0, "--zeta-min", *zeta_min_, "be > 0");
    RequireOption(std::isfinite(*zeta_max_) && *zeta_max_ > *zeta_min_, "--zeta-max", *zeta_max_,
                  "be > --zeta-min = " + Num(*zeta_min_, 17));
    RequireOption(zeta_steps_ >= 2 && zeta_steps_ <= 100000, "--zeta-steps", zeta_steps_, "lie in [2, 100000]");
    const int threads = threads_.value_or(std::max(1u, std::thread::hardware_concurrency()));
    RequireOption(threads >= 1 && threads <= 1024, "--threads", threads, "lie in [1, 1024]");
    std::vector<double> zetas;
    for (int i = 0; i < zeta_steps_; ++i) {
      zetas.push_back(*zeta_min_ + (*zeta_max_ - *zeta_min_) * i / (zeta_steps_ - 1));
    }
    const std::vector<ContactLossBoundary> map = HertzSigmaStarMap(zetas, options, threads);
    for (const ContactLossBoundary& b : map) {
      if (!b.ok()) throw NotConverged("zeta = " + Num(b.zeta, 17) + ": " + b.summary.BriefReport());
    }
    if (json_) {
      nlohmann::json list = nlohmann::json::array();
      for (const ContactLossBoundary& b : map) {
        list.push_back({{"zeta", b.zeta},
                        {"sigma_star", b.sigma_star},
                        {"omega_star", b.omega_star},
                        {"frequency_star_hz", scales.FrequencyHz(b.omega_star)},
                        {"forcing_star_n", b.sigma_star * scales.static_load},
                        {"small_damping_estimate", b.small_damping_estimate}});
      }
      PrintJson({{"method", method_}, {"threads", threads}, {"map", list}});
      return kExitOk;
    }
    std::cout << "sigma_star over zeta (" << (method_ == "shooting" ? "shooting" : "harmonic balance")
              << ", " << threads << " threads)\n";
    std::vector<std::vector<std::string>> rows{{"zeta", "sigma_star", "omega_star", "Fe* [N]", "estimate"}};
    for (const ContactLossBoundary& b : map) {
      rows.push_back({Num(b.zeta, 8), Num(b.sigma_star, 12), Num(b.omega_star, 12),
                      Num(b.sigma_star * scales.static_load, 8), Num(b.small_damping_estimate, 10)});
    }
    PrintTable(rows);
    return kExitOk;
  }

  std::optional<double> zeta_, zeta_min_, zeta_max_;
  double omega_min_{0.7}, omega_max_{1.2};
  double sigma_max_{1.0};
  std::string method_{"hb"};
  int zeta_steps_{11};
  std::optional<int> threads_;
  std::optional<std::string> plot_;
  RigArguments rig_;
};

}  // namespace

std::unique_ptr<Command> MakeContactLossCommand() { return std::make_unique<ContactLossCommand>(); }

}  // namespace hertzcont::app
