#include "hertzcont/ode/monodromy.h"

#include <Eigen/Eigenvalues>
#include <algorithm>
#include <cmath>
#include <numbers>

#include "hertzcont/core/check.h"
#include "hertzcont/ode/variational.h"

namespace hertzcont {

MonodromyResult Monodromy(const Oscillator& model, const HarmonicLoad& load, const Vector& q0,
                          const Vector& v0, const IntegratorOptions& options) {
  RequireValid(options, "IntegratorOptions");
  const int n = model.num_dofs();
  RequireArgument(q0.size() == n && v0.size() == n, "Monodromy: state size mismatch");
  RequireArgument(load.omega > 0.0, "Monodromy: omega = " + FormatValue(load.omega) + " must be > 0");
  Vector x0(2 * n);
  x0 << q0, v0;
  const double period = 2.0 * std::numbers::pi / load.omega;
  const VariationalResult flow =
      IntegrateVariational(model, load, model.StateAt(q0, v0), x0, 0.0, period,
                           LoadSensitivity::kNone, Vector(), options, /*stop_at_switch=*/true);
  MonodromyResult result;
  if (!flow.ok) {
    result.message = flow.message;
    return result;
  }
  if (flow.stopped_at_switch) {
    result.message = "a contact switches at tau = " + FormatValue(flow.t_end) +
                     ": the monodromy needs saltation matrices";
    return result;
  }
  result.ok = true;
  result.end_q = flow.x.head(n);
  result.end_v = flow.x.tail(n);
  result.monodromy = flow.phi;
  const Eigen::EigenSolver<Matrix> eigen(result.monodromy, false);
  result.multipliers.assign(eigen.eigenvalues().data(), eigen.eigenvalues().data() + 2 * n);
  std::sort(result.multipliers.begin(), result.multipliers.end(),
            [](const auto& a, const auto& b) { return std::abs(a) > std::abs(b); });
  return result;
}

}  // namespace hertzcont
