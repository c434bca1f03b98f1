#pragma once
/// Writing frequency-response curves: CSV tables and gnuplot figures (PNG or SVG).
#include <optional>
#include <ostream>
#include <string>
#include <vector>

#include "hertzcont/model/physical_rig.h"
#include "hertzcont/periodic/frequency_response.h"

namespace hertzcont {

/// One row per point: omega, eta_min, eta_max, amp_h1, ft_rms, mean_load, stable,
/// contact_loss, harmonics, truncation_estimate, |multipliers|, and f_hz, ft_rms_n with a rig.
void WriteFrequencyResponseCsv(const FrequencyResponse& response, const RigScales* rig,
                               std::ostream& out);

/// What the figure's vertical axis shows.
enum class PlotQuantity { kLoadRms, kAmplitude };

struct PlotOptions {
  PlotQuantity quantity{PlotQuantity::kLoadRms};
  std::optional<RigScales> rig;  ///< adds the frequency in Hz to the axis label
  std::string title;
  /// Period-2 branches (HertzPeriodDoubledBranch) drawn with the curve; not owned.
  std::vector<const FrequencyResponse*> period_doubled;
};

/// Renders the curve with gnuplot into path (.png or .svg): stable parts solid, unstable
/// dashed, folds, grazing and period-doubling points marked. Throws std::invalid_argument for another extension
/// and std::runtime_error when gnuplot is missing or fails.
void PlotFrequencyResponse(const FrequencyResponse& response, const PlotOptions& options,
                           const std::string& path);

}  // namespace hertzcont
