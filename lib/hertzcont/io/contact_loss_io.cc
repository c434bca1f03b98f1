#include "hertzcont/io/contact_loss_io.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <sstream>

#include "hertzcont/io/detail/gnuplot.h"

namespace hertzcont {

using detail::Full;

void PlotContactLossPlane(const ContactLossBoundary& b, const FoldLocus* locus,
                          const PlaneFigureOptions& options, const std::string& path) {
  std::ostringstream script;
  script << detail::GnuplotOutput(path);
  script << "set grid\nset key top right box opaque\n";
  script << "set xlabel \"excitation frequency {/Symbol w}/{/Symbol w}_N\"\n";
  script << "set ylabel \"forcing amplitude {/Symbol s} = F_e/F_s\"\n";

  char title[128];
  std::snprintf(title, sizeof title, "{/Symbol z} = %.4g: {/Symbol s}_* = %.6g at {/Symbol w}_* = %.6g",
                b.zeta, b.sigma_star, b.omega_star);
  script << "set title \"" << (options.title.empty() ? title : options.title) << "\"\n";

  std::ostringstream boundary, down, up, star, cusp;
  for (const LocusPoint& p : b.boundary) boundary << Full(p.omega) << " " << Full(p.sigma) << "\n";
  star << Full(b.omega_star) << " " << Full(b.sigma_star) << "\n";
  double top = 3.0 * b.sigma_star;
  if (locus != nullptr) {
    for (const LocusPoint& p : locus->points) {
      if (p.jump == "down") down << Full(p.omega) << " " << Full(p.sigma) << "\n";
      if (p.jump == "up") up << Full(p.omega) << " " << Full(p.sigma) << "\n";
    }
    if (locus->has_cusp) cusp << Full(locus->cusp.omega) << " " << Full(locus->cusp.sigma) << "\n";
  }
  // A boundary traced in a window away from omega_star (ContactLossBoundary) is drawn over
  // its own extent, up to its highest point: the picture around sigma_star would not show it.
  double b_lo = INFINITY, b_hi = -INFINITY, s_lo = INFINITY, s_hi = 0.0;
  for (const LocusPoint& p : b.boundary) {
    b_lo = std::min(b_lo, p.omega);
    b_hi = std::max(b_hi, p.omega);
    s_lo = std::min(s_lo, p.sigma);
    s_hi = std::max(s_hi, p.sigma);
  }
  const bool away = !b.boundary.empty() && (b.omega_star < b_lo || b.omega_star > b_hi);
  if (away) {
    top = 1.15 * s_hi;
    locus = nullptr;  // the fold locus lies about the peak, outside this window
  }
  // The window: where the boundary is below the top, and the whole fold locus, padded.
  double x_lo = away ? b_lo : b.omega_star, x_hi = away ? b_hi : b.omega_star;
  const auto widen = [&](double omega, double sigma) {
    if (sigma > top) return;
    x_lo = std::min(x_lo, omega);
    x_hi = std::max(x_hi, omega);
  };
  for (const LocusPoint& p : b.boundary) widen(p.omega, p.sigma);
  if (locus != nullptr) {
    for (const LocusPoint& p : locus->points) widen(p.omega, p.sigma);
  }
  const double pad = 0.15 * (x_hi - x_lo) + 1e-3;
  x_lo -= pad;
  x_hi += pad;
  script << "set xrange [" << Full(x_lo) << ":" << Full(x_hi) << "]\n";
  script << "set yrange [0:" << Full(top) << "]\n";
  if (options.rig) {
    // Physical axes on the same ranges (scaled copies of the dimensionless ones).
    const double f_n = options.rig->f_n, load = options.rig->static_load;
    script << "set x2range [" << Full(x_lo * f_n) << ":" << Full(x_hi * f_n) << "]\n";
    script << "set y2range [0:" << Full(top * load) << "]\n";
    script << "set x2tics\nset y2tics\nset xtics nomirror\nset ytics nomirror\n";
    script << "set x2label \"frequency [Hz]\"\nset y2label \"forcing amplitude F_e [N]\"\n";
  }
  // Region labels: below the cusp one orbit; between the folds hysteresis; above the boundary
  // contact loss.
  const double w = away ? 0.5 * (b_lo + b_hi) : b.omega_star;
  script << "set label 1 'contact loss' at " << Full(w) << "," << Full((away ? 0.92 : 0.8) * top)
         << " center font ',13' tc rgb '#b03a2e'\n";
  if (locus != nullptr && locus->has_cusp) {
    const double s_mid = 0.5 * (locus->cusp.sigma + b.sigma_star);
    // The wedge between the branches at s_mid, from each branch's point nearest to it.
    double down_omega = NAN, up_omega = NAN, down_gap = 1e300, up_gap = 1e300;
    for (const LocusPoint& p : locus->points) {
      const double gap = std::abs(p.sigma - s_mid);
      if (p.jump == "down" && gap < down_gap) { down_gap = gap; down_omega = p.omega; }
      if (p.jump == "up" && gap < up_gap) { up_gap = gap; up_omega = p.omega; }
    }
    if (std::isfinite(down_omega) && std::isfinite(up_omega)) {
      // The wedge is narrow: the label sits below it with an arrow into it.
      const double wx = 0.5 * (down_omega + up_omega), width = std::abs(up_omega - down_omega);
      const double lx = wx - 2.0 * width - 0.004;
      const double ly = s_mid - 0.45 * (b.sigma_star - locus->cusp.sigma);
      script << "set label 2 'hysteresis' at " << Full(lx) << "," << Full(ly)
             << " right font ',11' tc rgb '#1f4e99'\n";
      script << "set arrow 1 from " << Full(lx) << "," << Full(ly) << " to " << Full(wx) << ","
             << Full(s_mid) << " lc rgb '#1f4e99'\n";
    }
    script << "set label 3 'one stable orbit' at " << Full(locus->cusp.omega) << ","
           << Full(0.4 * locus->cusp.sigma) << " center font ',13' tc rgb '#1e8449'\n";
  } else {
    script << "set label 3 'no contact loss' at " << Full(w) << ","
           << Full(0.4 * (away ? s_lo : b.sigma_star)) << " center font ',13' tc rgb '#1e8449'\n";
  }
  script << "$boundary << EOD\n" << boundary.str() << "EOD\n";
  script << "$star << EOD\n" << star.str() << "EOD\n";
  script << "$down << EOD\n" << down.str() << "\nEOD\n";
  script << "$up << EOD\n" << up.str() << "\nEOD\n";
  script << "$cusp << EOD\n" << cusp.str() << "\nEOD\n";
  script << "plot $boundary with lines lw 2.5 lc rgb '#b03a2e' title 'contact-loss boundary "
            "{/Symbol s}_c({/Symbol w})'";
  if (!away) script << ", $star with points pt 7 ps 1.6 lc rgb '#b03a2e' title '{/Symbol s}_*'";
  if (!down.str().empty()) {
    script << ", $down with lines lw 2 lc rgb '#1f4e99' title 'jump-down fold'";
  }
  if (!up.str().empty()) {
    script << ", $up with lines lw 2 lc rgb '#17a589' title 'jump-up fold'";
  }
  if (!cusp.str().empty()) {
    script << ", $cusp with points pt 9 ps 2 lc rgb 'black' title 'cusp'";
  }
  script << "\n";
  detail::RunGnuplot(script.str());
}

}  // namespace hertzcont
