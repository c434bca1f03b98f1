#include "hertzcont/ode/variational.h"

#include <Eigen/Cholesky>
#include <cmath>

#include "hertzcont/ode/detail/cvode_handle.h"
#include "hertzcont/ode/taylor_flow.h"

namespace hertzcont {
namespace {

// y = (x, Phi, psi): x' = F(x, t), Phi' = A Phi, psi' = A psi + dF/d(omega, scale), A = dF/dx.
struct System {
  const Oscillator& model;
  const HarmonicLoad& load;
  ContactState state;
  LoadSensitivity sensitivity;
  const Vector& unit_amplitude;
  Matrix mass_inverse;
  int n;
  Vector q, v, f, g, acceleration, dg;
  Matrix dq, dv, a;
  Vector gap;

  static int Rhs(sunrealtype t, N_Vector y_vec, N_Vector ydot, void* data) {
    auto* self = static_cast<System*>(data);
    const int n = self->n, n2 = 2 * n;
    const double* y = N_VGetArrayPointer(y_vec);
    double* out = N_VGetArrayPointer(ydot);
    try {
      for (int i = 0; i < n; ++i) {
        self->q[i] = y[i];
        self->v[i] = y[n + i];
      }
      self->model.Force(self->q, self->v, self->state, &self->f, &self->dq, &self->dv);
      const double w = self->load.omega;
      self->g = self->load.mean + std::cos(w * t) * self->load.amplitude;
      self->acceleration.noalias() = self->mass_inverse * (self->g - self->f);
      self->a.setZero();
      self->a.topRightCorner(n, n).setIdentity();
      self->a.bottomLeftCorner(n, n).noalias() = -self->mass_inverse * self->dq;
      self->a.bottomRightCorner(n, n).noalias() = -self->mass_inverse * self->dv;
      for (int i = 0; i < n; ++i) {
        out[i] = self->v[i];
        out[n + i] = self->acceleration[i];
      }
      const Eigen::Map<const Matrix> phi(y + n2, n2, n2);
      Eigen::Map<Matrix>(out + n2, n2, n2).noalias() = self->a * phi;
      if (self->sensitivity == LoadSensitivity::kOmegaAndScale) {
        const Eigen::Map<const Matrix> psi(y + n2 + n2 * n2, n2, 2);
        Eigen::Map<Matrix> psi_dot(out + n2 + n2 * n2, n2, 2);
        psi_dot.noalias() = self->a * psi;
        self->dg = -t * std::sin(w * t) * self->load.amplitude;
        psi_dot.col(0).tail(n).noalias() += self->mass_inverse * self->dg;
        self->dg = std::cos(w * t) * self->unit_amplitude;
        psi_dot.col(1).tail(n).noalias() += self->mass_inverse * self->dg;
      }
      return 0;
    } catch (...) {
      return -1;
    }
  }

  static int Roots(sunrealtype, N_Vector y_vec, sunrealtype* out, void* data) {
    auto* self = static_cast<System*>(data);
    const double* y = N_VGetArrayPointer(y_vec);
    for (int i = 0; i < self->n; ++i) self->q[i] = y[i];
    self->model.Gaps(self->q, &self->gap, nullptr);
    for (int i = 0; i < self->model.num_contacts(); ++i) out[i] = self->gap[i];
    return 0;
  }
};

}  // namespace

namespace {

VariationalResult ByCvode(const Oscillator& model, const HarmonicLoad& load, ContactState s,
                          const Vector& x0, double t0, double t1, LoadSensitivity sensitivity,
                          const Vector& unit_amplitude, const IntegratorOptions& options,
                          bool stop_at_switch) {
  const int n = model.num_dofs(), n2 = 2 * n;
  System system{model, load, s, sensitivity, unit_amplitude,
                Eigen::LLT<Matrix>(model.MassMatrix()).solve(Matrix::Identity(n, n)), n,
                Vector(n), Vector(n), Vector(n), Vector(n), Vector(n), Vector(n),
                Matrix(n, n), Matrix(n, n), Matrix(n2, n2), Vector()};
  VariationalResult result;
  result.t_end = t1;
  const int columns = sensitivity == LoadSensitivity::kOmegaAndScale ? 2 : 0;
  const int size = n2 + n2 * n2 + n2 * columns;
  detail::CvodeHandle cvode(size, options.method);
  double* y = cvode.data();
  Eigen::Map<Vector>(y, n2) = x0;
  Eigen::Map<Matrix>(y + n2, n2, n2).setIdentity();
  Eigen::Map<Matrix>(y + n2 + n2 * n2, n2, columns).setZero();
  if (t1 > t0) {
    using detail::CvodeHandle;
    void* mem = cvode.memory();
    CvodeHandle::Check(CVodeInit(mem, &System::Rhs, t0, cvode.y()), "CVodeInit");
    CvodeHandle::Check(CVodeSStolerances(mem, options.relative_tolerance, options.absolute_tolerance),
                       "CVodeSStolerances");
    CvodeHandle::Check(CVodeSetUserData(mem, &system), "CVodeSetUserData");
    // No Jacobian function: CVODE's difference quotients suffice for these small systems.
    CvodeHandle::Check(CVodeSetLinearSolver(mem, cvode.solver(), cvode.matrix()),
                       "CVodeSetLinearSolver");
    CvodeHandle::Check(CVodeSetMaxNumSteps(mem, options.max_steps), "CVodeSetMaxNumSteps");
    CvodeHandle::Check(CVodeSetStopTime(mem, t1), "CVodeSetStopTime");
    if (stop_at_switch && model.num_contacts() > 0) {
      CvodeHandle::Check(CVodeRootInit(mem, model.num_contacts(), &System::Roots), "CVodeRootInit");
    }
    sunrealtype reached = t0;
    const int flag = CVode(mem, t1, cvode.y(), &reached, CV_NORMAL);
    if (flag < 0) {
      result.message = cvode.message().empty() ? "CVode failed" : cvode.message();
      return result;
    }
    if (flag == CV_ROOT_RETURN) {
      result.stopped_at_switch = true;
      result.t_end = reached;
    }
  }
  result.ok = true;
  result.x = Eigen::Map<const Vector>(y, n2);
  result.phi = Eigen::Map<const Matrix>(y + n2, n2, n2);
  result.psi = columns > 0 ? Matrix(Eigen::Map<const Matrix>(y + n2 + n2 * n2, n2, columns))
                           : Matrix::Zero(n2, 2);
  return result;
}

}  // namespace

VariationalResult IntegrateVariational(const Oscillator& model, const HarmonicLoad& load,
                                       ContactState s, const Vector& x0, double t0, double t1,
                                       LoadSensitivity sensitivity, const Vector& unit_amplitude,
                                       const IntegratorOptions& options, bool stop_at_switch) {
  PowerLawForce law;
  if (!(options.taylor_series && model.num_dofs() == 1 && t1 > t0 && model.PowerLaw(s, &law))) {
    return ByCvode(model, load, s, x0, t0, t1, sensitivity, unit_amplitude, options,
                   stop_at_switch);
  }
  // A series that stays clear of the power's branch point cannot cross a switch either.
  const VariationalResult series = TaylorVariational(
      law, model.MassMatrix()(0, 0), load, x0, t0, t1, sensitivity, unit_amplitude, options);
  if (series.ok) return series;
  if (!(series.t_end > t0)) {
    return ByCvode(model, load, s, x0, t0, t1, sensitivity, unit_amplitude, options,
                   stop_at_switch);
  }
  // Where the series declined (near contact loss, or a minimum that nearly grazes), CVODE
  // goes on from there: the flows compose, x(t1; x(t)) and psi = Phi(t1, t) psi(t) +
  // psi(t1; t), the rest's start time being fixed.
  VariationalResult rest = ByCvode(model, load, s, series.x, series.t_end, t1, sensitivity,
                                   unit_amplitude, options, stop_at_switch);
  if (!rest.ok) return rest;
  rest.psi = rest.phi * series.psi + rest.psi;
  rest.phi = rest.phi * series.phi;
  return rest;
}

}  // namespace hertzcont
