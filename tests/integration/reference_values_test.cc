// Checks against values from independent tools, stored with their provenance in
// data/reference/public_checks.json.
#include <gtest/gtest.h>

#include <cmath>
#include <fstream>
#include <nlohmann/json.hpp>

#include "hertzcont/analytic/exact_backbone.h"
#include "hertzcont/model/physical_rig.h"

namespace hertzcont {
namespace {

nlohmann::json LoadReference() {
  std::ifstream in(std::string(HERTZCONT_REFERENCE_DIR) + "/public_checks.json");
  return nlohmann::json::parse(in);
}

TEST(ReferenceValues, ExactBackboneMatchesIndependentQuadrature) {
  const nlohmann::json reference = LoadReference();  // must outlive the loop over its member
  for (const auto& point : reference["backbone"]) {
    const BackbonePoint p = ExactBackbone(point["alpha"].get<double>());
    // The reference carries 15 significant digits and is itself accurate to 1e-14.
    EXPECT_NEAR(p.omega0, point["omega0"].get<double>(), 2e-15);
    EXPECT_NEAR(p.eta_max, point["eta_max"].get<double>(), 2e-15);
  }
}

TEST(ReferenceValues, PhysicalRigWithPaperConstant) {
  const auto ref = LoadReference()["physical_rig_paper_constant"];
  PhysicalRig rig;
  rig.mass = ref["mass"];
  rig.sphere = Material{"steel", ref["youngs"], ref["poisson"]};
  rig.plane = rig.sphere;
  rig.gravity = ref["gravity"];
  rig.sphere_radius = 0.5 * ref["diameter"].get<double>();
  rig.constant = HertzConstant::kPaper;
  const RigScales s = ReduceRig(rig);
  // The reference is printed to 7 and 8 significant digits: half a unit in the last place.
  EXPECT_NEAR(s.z0, ref["z0"].get<double>(), 0.5e-12);
  EXPECT_NEAR(s.f_n, ref["f_n"].get<double>(), 0.5e-5);
  rig.constant = HertzConstant::kHertz;
  EXPECT_NEAR(ReduceRig(rig).f_n, ref["f_n"].get<double>() * std::cbrt(0.5), 1e-5);
}

}  // namespace
}  // namespace hertzcont
