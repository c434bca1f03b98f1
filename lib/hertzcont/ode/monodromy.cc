#include "hertzcont/ode/monodromy.h"

#include <Eigen/Cholesky>
#include <Eigen/Eigenvalues>
#include <algorithm>
#include <cmath>
#include <numbers>

#include "hertzcont/core/check.h"
#include "hertzcont/ode/detail/cvode_handle.h"

namespace hertzcont {
namespace {

// y = (q, v, Phi) with Phi the 2n x 2n sensitivity, column-major; Phi' = A(tau) Phi with
// A = [[0, I], [-M^-1 df/dq, -M^-1 df/dv]] along the orbit.
struct Variational {
  const Oscillator& model;
  const HarmonicLoad& load;
  ContactState state;
  Matrix mass_inverse;
  int n;
  Vector q, v, f, g;
  Matrix dq, dv, a;

  static int Rhs(sunrealtype t, N_Vector y_vec, N_Vector ydot, void* data) {
    auto* self = static_cast<Variational*>(data);
    const int n = self->n, n2 = 2 * n;
    const double* y = N_VGetArrayPointer(y_vec);
    double* out = N_VGetArrayPointer(ydot);
    try {
      for (int i = 0; i < n; ++i) {
        self->q[i] = y[i];
        self->v[i] = y[n + i];
      }
      self->model.Force(self->q, self->v, self->state, &self->f, &self->dq, &self->dv);
      self->g = self->load.mean + std::cos(self->load.omega * t) * self->load.amplitude;
      const Vector acc = self->mass_inverse * (self->g - self->f);
      self->a.setZero();
      self->a.topRightCorner(n, n).setIdentity();
      self->a.bottomLeftCorner(n, n) = -self->mass_inverse * self->dq;
      self->a.bottomRightCorner(n, n) = -self->mass_inverse * self->dv;
      for (int i = 0; i < n; ++i) {
        out[i] = self->v[i];
        out[n + i] = acc[i];
      }
      const Eigen::Map<const Matrix> phi(y + n2, n2, n2);
      Eigen::Map<Matrix> phi_dot(out + n2, n2, n2);
      phi_dot.noalias() = self->a * phi;
      return 0;
    } catch (...) {
      return -1;
    }
  }

  static int Roots(sunrealtype, N_Vector y_vec, sunrealtype* out, void* data) {
    auto* self = static_cast<Variational*>(data);
    const double* y = N_VGetArrayPointer(y_vec);
    for (int i = 0; i < self->n; ++i) self->q[i] = y[i];
    Vector gap;
    self->model.Gaps(self->q, &gap, nullptr);
    for (int i = 0; i < self->model.num_contacts(); ++i) out[i] = gap[i];
    return 0;
  }
};

}  // namespace

MonodromyResult Monodromy(const Oscillator& model, const HarmonicLoad& load, const Vector& q0,
                          const Vector& v0, const IntegratorOptions& options) {
  RequireValid(options, "IntegratorOptions");
  const int n = model.num_dofs();
  RequireArgument(q0.size() == n && v0.size() == n, "Monodromy: state size mismatch");
  RequireArgument(load.omega > 0.0, "Monodromy: omega = " + FormatValue(load.omega) + " must be > 0");
  const int n2 = 2 * n, size = n2 + n2 * n2;
  Variational system{model, load, model.StateAt(q0, v0),
                     Eigen::LLT<Matrix>(model.MassMatrix()).solve(Matrix::Identity(n, n)),
                     n, Vector(n), Vector(n), Vector(n), Vector(n), Matrix(n, n), Matrix(n, n),
                     Matrix(n2, n2)};
  detail::CvodeHandle cvode(size, options.method);
  double* y = cvode.data();
  for (int i = 0; i < n; ++i) {
    y[i] = q0[i];
    y[n + i] = v0[i];
  }
  Eigen::Map<Matrix>(y + n2, n2, n2).setIdentity();
  using detail::CvodeHandle;
  void* mem = cvode.memory();
  CvodeHandle::Check(CVodeInit(mem, &Variational::Rhs, 0.0, cvode.y()), "CVodeInit");
  CvodeHandle::Check(CVodeSStolerances(mem, options.relative_tolerance, options.absolute_tolerance),
                     "CVodeSStolerances");
  CvodeHandle::Check(CVodeSetUserData(mem, &system), "CVodeSetUserData");
  // No Jacobian function: CVODE's difference quotients suffice for this small system.
  CvodeHandle::Check(CVodeSetLinearSolver(mem, cvode.solver(), cvode.matrix()),
                     "CVodeSetLinearSolver");
  CvodeHandle::Check(CVodeSetMaxNumSteps(mem, options.max_steps), "CVodeSetMaxNumSteps");
  if (model.num_contacts() > 0) {
    CvodeHandle::Check(CVodeRootInit(mem, model.num_contacts(), &Variational::Roots),
                       "CVodeRootInit");
  }
  const double period = 2.0 * std::numbers::pi / load.omega;
  CvodeHandle::Check(CVodeSetStopTime(mem, period), "CVodeSetStopTime");
  MonodromyResult result;
  sunrealtype t = 0.0;
  const int flag = CVode(mem, period, cvode.y(), &t, CV_NORMAL);
  if (flag == CV_ROOT_RETURN) {
    result.message = "a contact switches at tau = " + FormatValue(t) +
                     ": the monodromy needs saltation matrices";
    return result;
  }
  if (flag < 0) {
    result.message = cvode.message().empty() ? "CVode failed" : cvode.message();
    return result;
  }
  result.ok = true;
  result.end_q = Eigen::Map<const Vector>(y, n);
  result.end_v = Eigen::Map<const Vector>(y + n, n);
  result.monodromy = Eigen::Map<const Matrix>(y + n2, n2, n2);
  const Eigen::EigenSolver<Matrix> eigen(result.monodromy, false);
  result.multipliers.assign(eigen.eigenvalues().data(), eigen.eigenvalues().data() + n2);
  std::sort(result.multipliers.begin(), result.multipliers.end(),
            [](const auto& a, const auto& b) { return std::abs(a) > std::abs(b); });
  return result;
}

}  // namespace hertzcont
