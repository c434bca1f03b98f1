#include "hertzcont/periodic/shooting.h"

#include <Eigen/Cholesky>
#include <Eigen/Eigenvalues>
#include <Eigen/LU>
#include <algorithm>
#include <cmath>
#include <numbers>

#include "hertzcont/core/check.h"
#include "hertzcont/ode/variational.h"

namespace hertzcont {
bool ShootingOptions::IsValid(std::string* why) const {
  return CheckNested(integrator, "integrator", why) &&
         CheckField(periods >= 1 && periods <= 16, "periods", periods, "lie in [1, 16]", why) &&
         CheckField(std::isfinite(section_time) && section_time >= 0.0, "section_time",
                    section_time, "be finite and >= 0", why);
}

Shooting::Shooting(const Oscillator& model, const HarmonicLoad& load,
                   const ShootingOptions& options, Parameter parameter)
    : model_(model),
      load_(load),
      options_(options),
      parameter_(parameter),
      n_(model.num_dofs()),
      // The least gap comes from AnalysePeriod's located minimum of q[0]: one contact, one
      // degree of freedom, whose gap is monotone in q[0].
      grazing_monitor_(model.num_dofs() == 1 && model.num_contacts() == 1) {
  RequireValid(options, "ShootingOptions");
  RequireArgument(load.mean.size() == n_ && load.amplitude.size() == n_,
                  "Shooting: the load does not match the model's degrees of freedom");
  RequireArgument(parameter != Parameter::kForcingScale || load.omega > 0.0,
                  "Shooting: omega = " + FormatValue(load.omega) + " must be > 0");
  mass_inverse_ = Eigen::LLT<Matrix>(model.MassMatrix()).solve(Matrix::Identity(n_, n_));
}

double Shooting::OmegaAt(double lambda) const {
  return parameter_ == Parameter::kOmega ? lambda : load_.omega;
}

HarmonicLoad Shooting::LoadAt(double lambda) const {
  return LoadAt(OmegaAt(lambda), ScaleAt(lambda));
}

double Shooting::ScaleAt(double lambda) const {
  return parameter_ == Parameter::kForcingScale ? lambda : 1.0;
}

HarmonicLoad Shooting::LoadAt(double omega, double scale) const {
  HarmonicLoad load = load_;
  load.omega = omega;
  load.amplitude = scale * load_.amplitude;
  return load;
}

ShootingFlow Shooting::Flow(const Vector& u, double lambda) const {
  // An accepted point's stability monitor and its reported multipliers integrate the same
  // period: the last flow is kept by exact (u, lambda).
  if (last_flow_lambda_ == lambda && last_flow_u_.size() == u.size() && last_flow_u_ == u) {
    return last_flow_;
  }
  ShootingFlow flow = FlowTo(u, OmegaAt(lambda), ScaleAt(lambda), 0.0);
  if (flow.ok) {
    flow.parameter_sensitivity =
        flow.load_sensitivity.col(parameter_ == Parameter::kOmega ? 0 : 1);
  }
  last_flow_u_ = u;
  last_flow_lambda_ = lambda;
  last_flow_ = flow;
  return flow;
}

ShootingFlow Shooting::FlowTo(const Vector& u, double omega, double scale, double t_end) const {
  const double period = options_.periods * 2.0 * std::numbers::pi / omega;
  const double t_start = options_.section_time;
  // Over a whole period the end time itself depends on omega: dT/domega = -T / omega.
  if (!(t_end > 0.0)) return FlowBetween(u, omega, scale, t_start, t_start + period, 0.0, -period / omega);
  return FlowBetween(u, omega, scale, t_start, t_end, 0.0, 0.0);
}

ShootingFlow Shooting::FlowBetween(const Vector& u, double omega, double scale, double t_start,
                                   double t_end, double d_start_d_omega,
                                   double d_end_d_omega) const {
  ShootingFlow flow;
  const int n = n_, n2 = 2 * n;
  if (!(omega > 0.0) || !std::isfinite(scale) || u.size() != n2) {
    flow.message = "bad state, omega or scale";
    return flow;
  }
  if (!(t_end > t_start)) {
    flow.message = "t_end = " + FormatValue(t_end) + " is not after t_start = " + FormatValue(t_start);
    return flow;
  }
  const HarmonicLoad load = LoadAt(omega, scale);
  const Vector& unit_amplitude = load_.amplitude;

  // x' = F(x, t; s) at a state, for the saltation matrices and dT/domega.
  const auto field = [&](const Vector& x, double t, ContactState s) {
    Vector f;
    model_.Force(x.head(n), x.tail(n), s, &f, nullptr, nullptr);
    Vector out(n2);
    out << x.tail(n), mass_inverse_ * (load.At(t) - f);
    return out;
  };
  const ContactState start_state = model_.StateAt(u.head(n), u.tail(n));
  // Boundary times that move with omega: x(t_end(omega); x0 at t_start(omega)).
  const auto finish = [&](ContactState end_state) {
    if (d_end_d_omega != 0.0) {
      flow.load_sensitivity.col(0) += field(flow.end, t_end, end_state) * d_end_d_omega;
    }
    if (d_start_d_omega != 0.0) {
      flow.load_sensitivity.col(0) -= flow.monodromy * field(u, t_start, start_state) * d_start_d_omega;
    }
    flow.ok = true;
    return flow;
  };

  // Most orbits never switch: then one variational integration gives the end state and all
  // sensitivities. It stops at the first switch, if any, and the segmented path takes over.
  if (!(model_.num_contacts() > 0 && model_.IsForceFree(start_state))) {
    const VariationalResult whole =
        IntegrateVariational(model_, load, start_state, u, t_start, t_end,
                             LoadSensitivity::kOmegaAndScale, unit_amplitude,
                             options_.integrator, /*stop_at_switch=*/true);
    if (whole.ok && !whole.stopped_at_switch) {
      flow.end = whole.x;
      flow.monodromy = whole.phi;
      flow.load_sensitivity = whole.psi;
      return finish(start_state);
    }
  }

  // The trajectory and its switches, by the tested switching integrator.
  TimeIntegrator integrator(model_, load, options_.integrator);
  integrator.Reset(t_start, u.head(n), u.tail(n));
  if (integrator.Advance(t_end, &flow.switches) == AdvanceStatus::kFailed) {
    flow.message = integrator.message();
    return flow;
  }
  flow.end.resize(n2);
  flow.end << integrator.state().q, integrator.state().v;

  Matrix phi = Matrix::Identity(n2, n2);
  Matrix psi = Matrix::Zero(n2, 2);
  double t = t_start;
  Vector x = u;
  ContactState state = start_state;

  const auto propagate = [&](double t1) {
    if (t1 <= t) return true;
    const double s = t1 - t;
    if (model_.num_contacts() > 0 && model_.IsForceFree(state)) {
      // Free flight in closed form (docs/theory.md §5): Phi = [[I, s I], [0, I]], and the
      // load's derivatives integrated twice.
      Matrix seg = Matrix::Identity(n2, n2);
      seg.topRightCorner(n, n) = s * Matrix::Identity(n, n);
      const double w = omega, t0 = t;
      const double c0 = std::cos(w * t0), c1 = std::cos(w * t1), s0 = std::sin(w * t0),
                   s1 = std::sin(w * t1);
      Matrix dpsi(n2, 2);
      const double dp_omega = -2.0 * (c0 - c1) / (w * w * w) + (-t0 * s0 + t1 * s1) / (w * w) -
                              s * t0 * c0 / w + s * s0 / (w * w);
      const double dv_omega = -(s1 - s0) / (w * w) + (t1 * c1 - t0 * c0) / w;
      const double dp_scale = (c0 - c1) / (w * w) - s * s0 / w;
      const double dv_scale = (s1 - s0) / w;
      dpsi.col(0) << mass_inverse_ * (dp_omega * load.amplitude),
          mass_inverse_ * (dv_omega * load.amplitude);
      dpsi.col(1) << mass_inverse_ * (dp_scale * unit_amplitude),
          mass_inverse_ * (dv_scale * unit_amplitude);
      phi = seg * phi;
      psi = seg * psi + dpsi;
      return true;
    }
    const VariationalResult contact = IntegrateVariational(
        model_, load, state, x, t, t1, LoadSensitivity::kOmegaAndScale, unit_amplitude,
        options_.integrator, /*stop_at_switch=*/false);
    if (!contact.ok) {
      flow.message = contact.message;
      return false;
    }
    phi = contact.phi * phi;
    psi = contact.phi * psi + contact.psi;
    return true;
  };

  for (const SwitchEvent& e : flow.switches) {
    if (!propagate(e.tau)) return flow;
    t = e.tau;
    x.resize(n2);
    x << e.q, e.v;
    // Saltation: S = I + (f+ - f-) grad(h)^T / (grad(h) . f-), h the switching gap.
    Vector gap;
    Matrix gradient;
    model_.Gaps(e.q, &gap, &gradient);
    const ContactState after = state ^ (ContactState{1} << e.contact);
    const Vector before_field = field(x, t, state);
    const Vector after_field = field(x, t, after);
    Vector grad_h = Vector::Zero(n2);
    grad_h.head(n) = gradient.row(e.contact).transpose();
    const double rate = grad_h.dot(before_field);
    if (std::abs(rate) < 1e-12) {
      flow.message = "a grazing switch at tau = " + FormatValue(t) +
                     ": the period map is not differentiable there";
      return flow;
    }
    const Matrix saltation =
        Matrix::Identity(n2, n2) + (after_field - before_field) * grad_h.transpose() / rate;
    phi = saltation * phi;
    psi = saltation * psi;
    state = after;
  }
  if (!propagate(t_end)) return flow;
  flow.monodromy = phi;
  flow.load_sensitivity = psi;
  return finish(integrator.state().contacts);
}

bool Shooting::Evaluate(const Vector& u, double lambda, Vector* residual, Matrix* jacobian_u,
                        Vector* jacobian_lambda) const {
  const ShootingFlow flow = Flow(u, lambda);
  if (!flow.ok) return false;
  if (residual != nullptr) *residual = flow.end - u;
  if (jacobian_u != nullptr) *jacobian_u = flow.monodromy - Matrix::Identity(2 * n_, 2 * n_);
  if (jacobian_lambda != nullptr) *jacobian_lambda = flow.parameter_sensitivity;
  return true;
}

bool Shooting::EvaluateAt(const Vector& u, double omega, double scale, Vector* residual,
                          Matrix* jacobian_u, Matrix* jacobian_p) const {
  const ShootingFlow flow = FlowTo(u, omega, scale, 0.0);
  if (!flow.ok) return false;
  if (residual != nullptr) *residual = flow.end - u;
  if (jacobian_u != nullptr) *jacobian_u = flow.monodromy - Matrix::Identity(2 * n_, 2 * n_);
  if (jacobian_p != nullptr) *jacobian_p = flow.load_sensitivity;
  return true;
}

bool Shooting::LeastGapAt(const Vector& u, double omega, double scale, double* gap,
                          Vector* gradient_u, Vector* gradient_p) const {
  if (!grazing_monitor_ || u.size() != 2 * n_ || !(omega > 0.0)) return false;
  const PeriodicResponse r = AnalyseAt(u, omega, scale);
  if (!r.summary.converged()) return false;
  Vector gaps;
  Matrix grad;
  model_.Gaps(Vector::Constant(1, r.q0_min), &gaps, &grad);
  *gap = gaps[0];
  if (gradient_u == nullptr) return true;  // the gap alone: no integration to the minimum
  // Envelope theorem: q0' = 0 at the minimum, so d gap = grad(gap) dq0(tau_min) at fixed tau.
  // A minimum at the period's start is reached at the section, where dq0/dx0 is the identity
  // row.
  Matrix state_gradient = Matrix::Identity(2 * n_, 2 * n_);
  Matrix p_gradient = Matrix::Zero(2 * n_, 2);
  if (r.tau_min > options_.section_time) {
    const ShootingFlow flow = FlowTo(u, omega, scale, r.tau_min);
    if (!flow.ok) return false;
    state_gradient = flow.monodromy;
    p_gradient = flow.load_sensitivity;
  }
  *gradient_u = grad(0, 0) * state_gradient.row(0).transpose();
  *gradient_p = grad(0, 0) * p_gradient.row(0).transpose();
  return true;
}

std::vector<std::complex<double>> Shooting::FloquetMultipliers(const Vector& u,
                                                               double lambda) const {
  const ShootingFlow flow = Flow(u, lambda);
  if (!flow.ok) return {};
  const Eigen::EigenSolver<Matrix> eigen(flow.monodromy, false);
  std::vector<std::complex<double>> m(eigen.eigenvalues().data(),
                                      eigen.eigenvalues().data() + 2 * n_);
  std::sort(m.begin(), m.end(), [](const auto& a, const auto& b) { return std::abs(a) > std::abs(b); });
  return m;
}

int Shooting::num_monitors() const {
  return (grazing_monitor_ ? 1 : 0) + (options_.stability_monitor ? 2 : 0);
}

MonitorKind Shooting::monitor_kind(int i) const {
  if (grazing_monitor_ && i == 0) return MonitorKind::kGrazing;
  return i == num_monitors() - 1 ? MonitorKind::kPeriodDoubling : MonitorKind::kStability;
}

PeriodicResponse Shooting::Analyse(const Vector& u, double lambda) const {
  std::vector<double> key(u.data(), u.data() + u.size());
  key.push_back(lambda);
  if (const auto found = analyses_.find(key); found != analyses_.end()) return found->second;
  PeriodicResponse r = AnalyseAt(u, OmegaAt(lambda), ScaleAt(lambda));
  constexpr size_t kMaxAnalyses = 2048;
  if (analyses_.size() >= kMaxAnalyses) analyses_.clear();
  analyses_.emplace(std::move(key), r);
  return r;
}

PeriodicResponse Shooting::AnalyseAt(const Vector& u, double omega, double scale) const {
  SteadyStateOptions options;
  options.integrator = options_.integrator;
  options.period_multiple = options_.periods;
  OscillatorState start;
  start.tau = options_.section_time;
  start.q = u.head(n_);
  start.v = u.tail(n_);
  start.contacts = model_.StateAt(start.q, start.v);
  return AnalysePeriod(model_, LoadAt(omega, scale), start, options);
}

void Shooting::Monitors(const Vector& u, double lambda, Vector* values) const {
  values->resize(num_monitors());
  int next = 0;
  if (grazing_monitor_) {
    const PeriodicResponse r = Analyse(u, lambda);
    Vector gap;
    model_.Gaps(Vector::Constant(1, r.q0_min), &gap, nullptr);
    (*values)[next++] = r.summary.converged() ? gap[0] : NAN;
  }
  if (options_.stability_monitor) {
    const ShootingFlow flow = Flow(u, lambda);
    if (!flow.ok) {
      (*values)[next++] = NAN;
      (*values)[next++] = NAN;
      return;
    }
    const Eigen::EigenSolver<Matrix> eigen(flow.monodromy, false);
    (*values)[next++] = eigen.eigenvalues().cwiseAbs().maxCoeff() - 1.0;
    // det(M + I) = prod (mu_i + 1): it changes sign exactly where a real multiplier passes
    // through -1 (a complex pair contributes |mu + 1|^2 > 0), which |mu|max - 1 cannot tell
    // from a fold's +1.
    const int n2 = 2 * n_;
    (*values)[next++] = (flow.monodromy + Matrix::Identity(n2, n2)).determinant();
  }
}

}  // namespace hertzcont
