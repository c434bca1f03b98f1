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
/// contact_loss, harmonics, truncation_estimate, |multipliers|, f_hz and ft_rms_n with a rig,
/// and branch: 1 for every row of a single curve.
void WriteFrequencyResponseCsv(const FrequencyResponse& response, const RigScales* rig,
                               std::ostream& out);
/// The same for several branches of one response (e.g. the two a curve that turns back to its
/// start leaves): their rows in turn, branch numbered from 1 in the order given. Not owned.
void WriteFrequencyResponseCsv(const std::vector<const FrequencyResponse*>& branches,
                               const RigScales* rig, std::ostream& out);

/// What the figure's vertical axis shows.
enum class PlotQuantity { kLoadRms, kAmplitude };

struct PlotOptions {
  PlotQuantity quantity{PlotQuantity::kLoadRms};
  std::optional<RigScales> rig;  ///< adds the frequency in Hz to the axis label
  std::string title;
  /// Period-2 branches (HertzPeriodDoubledBranch) drawn with the curve; not owned.
  std::vector<const FrequencyResponse*> period_doubled;
  /// Further branches of the same period-1 response (the one from the other end of a window
  /// the curve turned back in), drawn as the curve is, with their folds and grazing points;
  /// not owned.
  std::vector<const FrequencyResponse*> other_branches;
};

/// Renders the curve with gnuplot into path (.png or .svg): stable parts solid, unstable
/// dashed, folds, grazing and period-doubling points marked. Throws std::invalid_argument for another extension
/// and std::runtime_error when gnuplot is missing or fails.
void PlotFrequencyResponse(const FrequencyResponse& response, const PlotOptions& options,
                           const std::string& path);

}  // namespace hertzcont
