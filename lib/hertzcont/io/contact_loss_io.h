#pragma once
/// The (omega, sigma) plane as a figure: the contact-loss boundary, the fold locus with its
/// cusp, and the regions they bound (one stable orbit, hysteresis, contact loss).
#include <optional>
#include <string>

#include "hertzcont/model/physical_rig.h"
#include "hertzcont/periodic/contact_loss.h"

namespace hertzcont {

struct PlaneFigureOptions {
  /// Adds axes in physical units: frequency in Hz (top), forcing amplitude Fe in N (right).
  std::optional<RigScales> rig;
  std::string title;
};

/// Renders with gnuplot into path (.png or .svg); locus may be null (boundary only). Throws
/// std::invalid_argument for another extension, std::runtime_error when gnuplot fails.
void PlotContactLossPlane(const ContactLossBoundary& boundary, const FoldLocus* locus,
                          const PlaneFigureOptions& options, const std::string& path);

}  // namespace hertzcont
