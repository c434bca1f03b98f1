#include "hertzcont/io/frequency_response_io.h"

#include <cstdio>
#include <sstream>
#include <stdexcept>

#include "hertzcont/core/check.h"
#include "hertzcont/io/detail/gnuplot.h"

namespace hertzcont {
namespace {

using detail::Full;

double Quantity(const OrbitSummary& o, PlotQuantity q) {
  return q == PlotQuantity::kLoadRms ? o.ft_rms : 0.5 * (o.eta_max - o.eta_min);
}

}  // namespace

void WriteFrequencyResponseCsv(const FrequencyResponse& r, const RigScales* rig,
                               std::ostream& out) {
  WriteFrequencyResponseCsv(std::vector<const FrequencyResponse*>{&r}, rig, out);
}

void WriteFrequencyResponseCsv(const std::vector<const FrequencyResponse*>& branches,
                               const RigScales* rig, std::ostream& out) {
  out << "omega,eta_min,eta_max,amp_h1,ft_rms,mean_load,stable,contact_loss,harmonics,"
         "truncation_estimate,multiplier_1_abs,multiplier_2_abs";
  if (rig != nullptr) out << ",f_hz,ft_rms_n";
  out << ",branch\n";
  for (size_t b = 0; b < branches.size(); ++b) {
    for (const ResponsePoint& p : branches[b]->points) {
      const auto multiplier = [&](size_t i) {
        return i < p.multipliers.size() ? Full(std::abs(p.multipliers[i])) : std::string();
      };
      out << Full(p.omega) << ',' << Full(p.orbit.eta_min) << ',' << Full(p.orbit.eta_max) << ','
          << Full(p.orbit.amp_h1) << ',' << Full(p.orbit.ft_rms) << ',' << Full(p.orbit.mean_load)
          << ',' << (p.multipliers.empty() ? "" : (p.stable ? "1" : "0")) << ','
          << (p.contact_loss ? 1 : 0) << ',' << p.orbit.harmonics << ','
          << Full(p.orbit.truncation_estimate) << ',' << multiplier(0) << ',' << multiplier(1);
      if (rig != nullptr)
        out << ',' << Full(rig->FrequencyHz(p.omega)) << ',' << Full(rig->Load(p.orbit.ft_rms));
      out << ',' << b + 1 << "\n";
    }
  }
}

void PlotFrequencyResponse(const FrequencyResponse& r, const PlotOptions& options,
                           const std::string& path) {
  std::ostringstream script;
  script << detail::GnuplotOutput(path);
  script << "set grid\nset key top right\n";  // softening: the resonance leans left

  std::string xlabel = "excitation frequency {/Symbol w}/{/Symbol w}_N";
  if (options.rig) {
    char hz[32];
    std::snprintf(hz, sizeof hz, "%.1f", options.rig->f_n);
    xlabel += std::string(" (f_N = ") + hz + " Hz)";
  }
  script << "set xlabel \"" << xlabel << "\"\n";
  script << "set ylabel \""
         << (options.quantity == PlotQuantity::kLoadRms ? "rms contact load (F_T)_{rms}/F_s"
                                                          : "displacement amplitude (eta_{max} - eta_{min})/2")
         << "\"\n";
  char parameters[96];
  std::snprintf(parameters, sizeof parameters, "{/Symbol s} = %.4g, {/Symbol z} = %.4g", r.sigma,
                r.zeta);
  const std::string title = options.title.empty() ? parameters : options.title;
  script << "set title \"" << title << "\"\n";
  // Stable and unstable runs become separate blocks (blank-line separated) of two data sets.
  std::ostringstream stable, unstable, folds, grazing, doubling, torus, stable2, unstable2;
  bool any_stability = false;
  const auto split = [&](const FrequencyResponse& branch, std::ostringstream& solid,
                         std::ostringstream& dashed) {
    for (size_t i = 0; i < branch.points.size(); ++i) {
      const ResponsePoint& p = branch.points[i];
      any_stability = any_stability || !p.multipliers.empty();
      const bool is_stable = p.multipliers.empty() || p.stable;
      const std::string row = Full(p.omega) + " " + Full(Quantity(p.orbit, options.quantity)) + "\n";
      (is_stable ? solid : dashed) << row;
      if (i + 1 < branch.points.size()) {
        const ResponsePoint& next = branch.points[i + 1];
        const bool next_stable = next.multipliers.empty() || next.stable;
        if (next_stable != is_stable) {
          // Join the two runs at their common end so the curve has no gap.
          const std::string join =
              Full(next.omega) + " " + Full(Quantity(next.orbit, options.quantity)) + "\n";
          (is_stable ? solid : dashed) << join << "\n";
          (next_stable ? solid : dashed) << row;
        }
      }
    }
    solid << "\n";
    dashed << "\n";
  };
  std::vector<const FrequencyResponse*> period1{&r};
  period1.insert(period1.end(), options.other_branches.begin(), options.other_branches.end());
  bool any_folds = false, any_grazing = false;
  for (const FrequencyResponse* branch : period1) {
    split(*branch, stable, unstable);
    for (const ResponseEvent& f : branch->folds) {
      folds << Full(f.omega) << " " << Full(Quantity(f.orbit, options.quantity)) << " \"jump "
            << f.jump << (f.located ? "" : " (not located)") << "\"\n";
      any_folds = true;
    }
    for (const ResponseEvent& g : branch->grazing) {
      grazing << Full(g.omega) << " " << Full(Quantity(g.orbit, options.quantity)) << "\n";
      any_grazing = true;
    }
  }
  for (const FrequencyResponse* branch : options.period_doubled) split(*branch, stable2, unstable2);
  script << "$stable << EOD\n" << stable.str() << "EOD\n";
  script << "$unstable << EOD\n" << unstable.str() << "\nEOD\n";
  script << "$folds << EOD\n" << folds.str() << "\nEOD\n";
  for (const FrequencyResponse* branch : period1) {
    for (const ResponseEvent& e : branch->events) {
      if (e.type == "period-doubling") {
        doubling << Full(e.omega) << " " << Full(Quantity(e.orbit, options.quantity)) << "\n";
      }
      if (e.type == "neimark-sacker") {
        torus << Full(e.omega) << " " << Full(Quantity(e.orbit, options.quantity)) << "\n";
      }
    }
  }
  script << "$grazing << EOD\n" << grazing.str() << "\nEOD\n";
  script << "$doubling << EOD\n" << doubling.str() << "\nEOD\n";
  script << "$torus << EOD\n" << torus.str() << "\nEOD\n";
  script << "$stable2 << EOD\n" << stable2.str() << "\nEOD\n";
  script << "$unstable2 << EOD\n" << unstable2.str() << "\nEOD\n";
  // A data set with no points (split ends each with a blank line) is left out of the plot:
  // gnuplot would warn of it on the user's terminal.
  const auto has_points = [](const std::ostringstream& set) {
    return set.str().find_first_not_of('\n') != std::string::npos;
  };
  script << "plot $stable with lines lw 2 lc rgb '#1f4e99' title '"
         << (any_stability ? "stable" : "branch") << "'";
  if (has_points(unstable)) {
    script << ", $unstable with lines lw 2 dt 2 lc rgb '#c0392b' title 'unstable'";
  }
  if (any_folds) {
    script << ", $folds using 1:2 with points pt 7 ps 1.5 lc rgb 'black' title 'folds (jumps)'"
           << ", $folds using 1:2:3 with labels offset 1.5,0.8 left notitle";
  }
  if (any_grazing) {
    script << ", $grazing using 1:2 with points pt 6 ps 2 lw 2 lc rgb '#e67e22' title "
              "'grazing (contact loss)'";
  }
  if (has_points(stable2)) {
    script << ", $stable2 with lines lw 2 lc rgb '#8e44ad' title 'period-2 orbits, stable'";
  }
  if (has_points(unstable2)) {
    script << ", $unstable2 with lines lw 2 dt 2 lc rgb '#8e44ad' title 'period-2 orbits, unstable'";
  }
  if (!doubling.str().empty()) {
    script << ", $doubling using 1:2 with points pt 5 ps 1.5 lc rgb '#8e44ad' title "
              "'period doubling'";
  }
  if (!torus.str().empty()) {
    script << ", $torus using 1:2 with points pt 9 ps 1.8 lc rgb '#16a085' title "
              "'Neimark-Sacker (torus)'";
  }
  script << "\n";
  detail::RunGnuplot(script.str());
}

}  // namespace hertzcont
