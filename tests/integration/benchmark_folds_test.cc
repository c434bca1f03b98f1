// The benchmark curve sigma = 0.013, zeta = 0.005 against AUTO-07p and an independent
// shooting code (data/reference/public_checks.json, with provenance).
#include <gtest/gtest.h>

#include <fstream>
#include <nlohmann/json.hpp>

#include "hertzcont/periodic/frequency_response.h"

namespace hertzcont {
namespace {

TEST(BenchmarkFolds, HarmonicBalanceMatchesAuto07p) {
  std::ifstream in(std::string(HERTZCONT_REFERENCE_DIR) + "/public_checks.json");
  const nlohmann::json reference = nlohmann::json::parse(in)["benchmark_folds"];
  FrequencyResponseOptions options;
  options.stability = false;
  const FrequencyResponse r =
      HertzFrequencyResponse(reference["sigma"], reference["zeta"], options);
  ASSERT_EQ(r.folds.size(), 2u) << r.BriefReport();
  for (const auto& fold : reference["folds"]) {
    const ResponseEvent& mine = fold["jump"] == "down" ? r.folds[0] : r.folds[1];
    EXPECT_EQ(mine.jump, fold["jump"].get<std::string>());
    // The reference agrees with itself to 1e-11 and is printed to 12 decimals.
    EXPECT_NEAR(mine.omega, fold["omega"].get<double>(), 1e-11);
    // The state at a fold is printed to 8 decimals, and it is less certain than the fold's
    // omega: an error ds in locating the fold along the branch moves omega by O(ds^2) but
    // the state by O(ds). Our values are converged to 1e-11 in H and in the location (same
    // digits at H = 16, 32, 64 and event tolerances 1e-9, 1e-12); they differ from the
    // reference by 6.2e-9 (upper fold eta_min) at most, within 1e-8.
    EXPECT_NEAR(mine.orbit.eta_min, fold["eta_min"].get<double>(), 1e-8);
    EXPECT_NEAR(mine.orbit.eta_max, fold["eta_max"].get<double>(), 1e-8);
  }
}

}  // namespace
}  // namespace hertzcont
