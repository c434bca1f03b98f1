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
  const char* name() const override { return "contact-loss"; }
  CLI::App* Register(CLI::App& app) override {
    CLI::App* sub = app.add_subcommand(
        name(), "the forcing at which the sphere starts to bounce: boundary sigma_c(omega), sigma_star");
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
    sub->add_option("--radius-min", radius_min_, "sigma_star over sphere radii from... (m; the rig's damping law)");
    sub->add_option("--radius-max", radius_max_, "...to (with --radius-steps values)");
    sub->add_option("--radius-steps", radius_steps_, "radii in the map")->capture_default_str();
    sub->add_option("--threads", threads_, "threads for the maps (default: all cores)");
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
                  "be > --omega-min = " + FormatValue(omega_min_));
    RequireOption(std::isfinite(sigma_max_) && sigma_max_ > 0.0, "--sigma-max", sigma_max_, "be > 0");
    TwoParameterOptions options;
    options.method = method_ == "shooting" ? PeriodicMethod::kShooting : PeriodicMethod::kHarmonicBalance;
    options.omega_min = omega_min_;
    options.omega_max = omega_max_;
    options.sigma_max = sigma_max_;
    if (radius_min_ || radius_max_) return RunRadiusMap(options);
    if (zeta_min_ || zeta_max_) return RunMap(options, scales);
    if (threads_) {
      throw std::invalid_argument(
          "--threads applies to the maps (--zeta-min/--zeta-max, --radius-min/--radius-max) only");
    }

    const double zeta = zeta_.value_or(scales.zeta);
    RequireOption(std::isfinite(zeta) && zeta > 0.0, "--zeta", zeta, "be > 0");
    if (plot_) RequirePlotPath(*plot_);
    const ContactLossBoundary b = HertzContactLossBoundary(zeta, options);
    // An empty request rather than a failure: the boundary lies wholly above sigma_max.
    if (!b.grazing_found) {
      throw std::invalid_argument(
          "--sigma-max = " + FormatValue(sigma_max_) +
          " lies below the boundary: no orbit loses contact up to it (sigma_star ~ " +
          Num(b.small_damping_estimate, 6) + ", its small-damping estimate)");
    }
    if (!b.ok()) throw NotConverged(b.summary.BriefReport());
    const bool star_inside = b.omega_star >= omega_min_ && b.omega_star <= omega_max_;
    if (plot_ && b.boundary.empty()) {
      std::cerr << "hertzcont: note: no plot drawn: the window has no boundary below --sigma-max\n";
    } else if (plot_) {
      // The fold locus completes the picture about the peak: from below the cusp to where the
      // jump-down fold's orbit grazes (harmonic balance stops there; shooting goes on). A
      // window away from the peak shows its boundary alone.
      FoldLocus locus;
      if (star_inside) {
        const double cusp = ForcedMultipleScales::CuspSigma(zeta);
        locus = HertzFoldLocus(zeta, 0.5 * cusp, std::max(b.sigma_star, cusp), options);
      }
      PlaneFigureOptions figure;
      figure.rig = scales;
      PlotContactLossPlane(b, star_inside && locus.ok() ? &locus : nullptr, figure, *plot_);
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
                 {"sigma_star_error", b.sigma_star_error},
                 {"omega_star", b.omega_star},
                 {"omega_star_in_window", star_inside},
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
    if (b.boundary.empty()) {
      std::cout << "note: no contact loss in the window for sigma <= --sigma-max = "
                << Num(sigma_max_) << ": the boundary lies above it there\n";
    } else {
      PrintTable(rows);
    }
    std::cout << "sigma_star = " << Num(b.sigma_star, 12) << " ((Fe)rms/Fs = "
              << Num(b.sigma_star / std::sqrt(2.0), 10) << ", Fe = "
              << Num(b.sigma_star * scales.static_load, 8) << " N) at omega_star = "
              << Num(b.omega_star, 12) << " (" << Num(scales.FrequencyHz(b.omega_star), 10) << " Hz)\n";
    if (!star_inside) {
      std::cout << "note: omega_star lies outside the window: the boundary's least value, "
                   "found where it was traced from near the resonance's peak to the window\n";
    }
    if (b.sigma_star_error > 0.0) {
      std::cout << "sigma_star extrapolated in the number of harmonics; estimated error "
                << Num(b.sigma_star_error, 2) << "\n";
    }
    std::cout << "small-damping estimate: sigma_star ~ " << Num(b.small_damping_estimate, 10) << "\n";
    for (const LocusPoint& e : b.extrema) {
      if (e.omega == b.omega_star) continue;  // sigma_star itself (possibly extrapolated)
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
                  "be > --zeta-min = " + FormatValue(*zeta_min_));
    RequireOption(zeta_steps_ >= 2 && zeta_steps_ <= 100000, "--zeta-steps", zeta_steps_, "lie in [2, 100000]");
    const int threads = Threads(zeta_steps_);
    std::vector<double> zetas;
    for (int i = 0; i < zeta_steps_; ++i) {
      zetas.push_back(*zeta_min_ + (*zeta_max_ - *zeta_min_) * i / (zeta_steps_ - 1));
    }
    const std::vector<ContactLossBoundary> map = HertzSigmaStarMap(zetas, options, threads);
    for (const ContactLossBoundary& b : map) {
      if (!b.ok())
        throw NotConverged("zeta = " + FormatValue(b.zeta) + ": " + b.summary.BriefReport());
    }
    if (json_) {
      nlohmann::json list = nlohmann::json::array();
      for (const ContactLossBoundary& b : map) {
        list.push_back({{"zeta", b.zeta},
                        {"sigma_star", b.sigma_star},
                        {"sigma_star_error", b.sigma_star_error},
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

  // The threads a map of `tasks` values runs on (and reports): no more than it has tasks.
  int Threads(int tasks) const {
    const int threads = threads_.value_or(std::max(1u, std::thread::hardware_concurrency()));
    RequireOption(threads >= 1 && threads <= 1024, "--threads", threads, "lie in [1, 1024]");
    return std::min(threads, tasks);
  }

  // sigma_star over sphere radii: each radius is its own rig (f_N, zeta and z0 change with R;
  // Fs = M g does not), so the threshold comes out in N and Hz per radius.
  int RunRadiusMap(const TwoParameterOptions& options) {
    if (!radius_min_ || !radius_max_) {
      throw std::invalid_argument("--radius-min and --radius-max go together (the sigma_star map)");
    }
    if (zeta_ || zeta_min_ || zeta_max_) {
      throw std::invalid_argument("--zeta/--zeta-min/--zeta-max cannot be combined with a radius range: zeta follows the rig");
    }
    if (plot_) throw std::invalid_argument("--plot draws one boundary: give one rig, not a range");
    RequireOption(std::isfinite(*radius_min_) && *radius_min_ > 0.0, "--radius-min", *radius_min_, "be > 0");
    RequireOption(std::isfinite(*radius_max_) && *radius_max_ > *radius_min_, "--radius-max",
                  *radius_max_, "be > --radius-min = " + FormatValue(*radius_min_));
    RequireOption(radius_steps_ >= 2 && radius_steps_ <= 100000, "--radius-steps", radius_steps_, "lie in [2, 100000]");
    std::vector<double> radii, zetas;
    std::vector<RigScales> rigs;
    for (int i = 0; i < radius_steps_; ++i) {
      RigArguments arguments = rig_;
      arguments.radius = *radius_min_ + (*radius_max_ - *radius_min_) * i / (radius_steps_ - 1);
      radii.push_back(arguments.radius);
      rigs.push_back(ReduceRig(arguments.ToRig()));
      zetas.push_back(rigs.back().zeta);
    }
    const int threads = Threads(radius_steps_);
    const std::vector<ContactLossBoundary> map = HertzSigmaStarMap(zetas, options, threads);
    for (const ContactLossBoundary& b : map) {
      if (!b.ok())
        throw NotConverged("zeta = " + FormatValue(b.zeta) + ": " + b.summary.BriefReport());
    }
    if (json_) {
      nlohmann::json list = nlohmann::json::array();
      for (size_t i = 0; i < map.size(); ++i) {
        const RigScales& r = rigs[i];
        list.push_back({{"radius", radii[i]},
                        {"zeta", map[i].zeta},
                        {"f_n", r.f_n},
                        {"sigma_star", map[i].sigma_star},
                        {"sigma_star_error", map[i].sigma_star_error},
                        {"omega_star", map[i].omega_star},
                        {"frequency_star_hz", r.FrequencyHz(map[i].omega_star)},
                        {"forcing_star_n", map[i].sigma_star * r.static_load},
                        {"forcing_star_rms_n", map[i].sigma_star * r.static_load / std::sqrt(2.0)}});
      }
      PrintJson({{"method", method_}, {"threads", threads}, {"map", list}});
      return kExitOk;
    }
    std::cout << "sigma_star over the sphere radius (" << (method_ == "shooting" ? "shooting" : "harmonic balance")
              << ", " << threads << " threads)\n";
    std::vector<std::vector<std::string>> rows{{"R [mm]", "zeta", "f_N [Hz]", "sigma_star", "f* [Hz]", "Fe* [N]", "(Fe*)rms [N]"}};
    for (size_t i = 0; i < map.size(); ++i) {
      const RigScales& r = rigs[i];
      rows.push_back({Num(radii[i] * 1e3, 6), Num(map[i].zeta, 8), Num(r.f_n, 8), Num(map[i].sigma_star, 10),
                      Num(r.FrequencyHz(map[i].omega_star), 8), Num(map[i].sigma_star * r.static_load, 6),
                      Num(map[i].sigma_star * r.static_load / std::sqrt(2.0), 6)});
    }
    PrintTable(rows);
    return kExitOk;
  }

  std::optional<double> zeta_, zeta_min_, zeta_max_, radius_min_, radius_max_;
  int radius_steps_{11};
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
