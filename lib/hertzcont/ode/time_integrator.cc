#include "hertzcont/ode/time_integrator.h"

#include <Eigen/Cholesky>
#include <cmath>
#include <numbers>
#include <stdexcept>

#include "hertzcont/core/check.h"
#include "hertzcont/ode/detail/cvode_handle.h"

namespace hertzcont {
namespace {

// Gaps within this of zero count as zero compression (the switch state CVODE's root finder
// and the closed-form bisection leave behind).
constexpr double kGapRoundoff = 1e-9;

}  // namespace

bool IntegratorOptions::IsValid(std::string* why) const {
  return CheckField(relative_tolerance >= 1e-15 && relative_tolerance <= 1e-2,
                    "relative_tolerance", relative_tolerance, "lie in [1e-15, 1e-2]", why) &&
         CheckField(absolute_tolerance > 0.0 && absolute_tolerance <= 1e-2, "absolute_tolerance",
                    absolute_tolerance, "lie in (0, 1e-2]", why) &&
         CheckField(max_steps >= 100, "max_steps", static_cast<double>(max_steps), "be >= 100",
                    why);
}

// Everything SUNDIALS lives here: CVODE memory, vectors, the dense solver, and the callbacks.
struct TimeIntegrator::Impl {
  const Oscillator& model;
  HarmonicLoad load;
  IntegratorOptions options;
  int n;
  int num_contacts;
  Matrix mass_inverse;

  std::unique_ptr<detail::CvodeHandle> handle;
  N_Vector y{nullptr};
  void* cvode{nullptr};
  bool cvode_initialised{false};
  bool cvode_ready{false};  // CVODE holds the current state and contact state
  long steps_done{0};       // steps of CVODE runs before its last re-initialisation

  OscillatorState state;
  const StopCondition* stop{nullptr};
  std::string& message() { return handle->message(); }

  // Work space of the callbacks (no allocation while integrating).
  Vector q, v, f, g, acceleration, gap;
  Matrix df_dq, df_dv, gap_gradient;
  std::vector<int> root_direction;
  std::vector<int> roots_found;
  // The load integrals (options.load_integrals): CVODES' quadratures of f[0] and f[0]^2 since
  // its last (re)start, as last read, and what the runs before it had accumulated.
  N_Vector quadrature{nullptr};
  bool quadrature_initialised{false};
  double segment_integrals[2]{0.0, 0.0};
  double accumulated_integrals[2]{0.0, 0.0};

  Impl(const Oscillator& m, const HarmonicLoad& l, const IntegratorOptions& o)
      : model(m), load(l), options(o), n(m.num_dofs()), num_contacts(m.num_contacts()) {}

  void LoadState(const double* data) {
    for (int i = 0; i < n; ++i) {
      q[i] = data[i];
      v[i] = data[n + i];
    }
  }

  void ExternalLoad(double tau) { g.noalias() = load.mean + std::cos(load.omega * tau) * load.amplitude; }

  static int Rhs(sunrealtype t, N_Vector y_vec, N_Vector ydot, void* user_data) {
    auto* self = static_cast<Impl*>(user_data);
    try {
      self->LoadState(N_VGetArrayPointer(y_vec));
      self->model.Force(self->q, self->v, self->state.contacts, &self->f, nullptr, nullptr);
      self->ExternalLoad(t);
      self->acceleration.noalias() = self->mass_inverse * (self->g - self->f);
      double* out = N_VGetArrayPointer(ydot);
      for (int i = 0; i < self->n; ++i) {
        out[i] = self->v[i];
        out[self->n + i] = self->acceleration[i];
        if (!std::isfinite(out[self->n + i])) return 1;  // recoverable: CVODE retries smaller
      }
      return 0;
    } catch (...) {
      return -1;
    }
  }

  static int LoadRhs(sunrealtype /*t*/, N_Vector y_vec, N_Vector out_vec, void* user_data) {
    auto* self = static_cast<Impl*>(user_data);
    try {
      self->LoadState(N_VGetArrayPointer(y_vec));
      self->model.Force(self->q, self->v, self->state.contacts, &self->f, nullptr, nullptr);
      double* out = N_VGetArrayPointer(out_vec);
      out[0] = self->f[0];
      out[1] = self->f[0] * self->f[0];
      return std::isfinite(out[1]) ? 0 : 1;
    } catch (...) {
      return -1;
    }
  }

  static int Jacobian(sunrealtype /*t*/, N_Vector y_vec, N_Vector /*fy*/, SUNMatrix jac,
                      void* user_data, N_Vector, N_Vector, N_Vector) {
    auto* self = static_cast<Impl*>(user_data);
    try {
      self->LoadState(N_VGetArrayPointer(y_vec));
      self->model.Force(self->q, self->v, self->state.contacts, nullptr, &self->df_dq,
                        &self->df_dv);
      const int n = self->n;
      SUNMatZero(jac);
      for (int i = 0; i < n; ++i) SM_ELEMENT_D(jac, i, n + i) = 1.0;
      for (int i = 0; i < n; ++i) {
        for (int j = 0; j < n; ++j) {
          double kq = 0.0;
          double kv = 0.0;
          for (int l = 0; l < n; ++l) {
            kq += self->mass_inverse(i, l) * self->df_dq(l, j);
            kv += self->mass_inverse(i, l) * self->df_dv(l, j);
          }
          SM_ELEMENT_D(jac, n + i, j) = -kq;
          SM_ELEMENT_D(jac, n + i, n + j) = -kv;
        }
      }
      return 0;
    } catch (...) {
      return -1;
    }
  }

  static int Roots(sunrealtype t, N_Vector y_vec, sunrealtype* out, void* user_data) {
    auto* self = static_cast<Impl*>(user_data);
    try {
      self->LoadState(N_VGetArrayPointer(y_vec));
      if (self->num_contacts > 0) {
        self->model.Gaps(self->q, &self->gap, nullptr);
        for (int i = 0; i < self->num_contacts; ++i) out[i] = self->gap[i];
      }
      out[self->num_contacts] =
          self->stop != nullptr ? self->stop->function(t, self->q, self->v) : 1.0;
      return 0;
    } catch (...) {
      return -1;
    }
  }

  static void Check(int flag, const char* what) { detail::CvodeHandle::Check(flag, what); }

  void Create() {
    handle = std::make_unique<detail::CvodeHandle>(2 * n, options.method);
    y = handle->y();
    cvode = handle->memory();
    q.resize(n);
    v.resize(n);
    f.resize(n);
    g.resize(n);
    acceleration.resize(n);
    root_direction.assign(static_cast<size_t>(num_contacts + 1), 0);
    roots_found.assign(static_cast<size_t>(num_contacts + 1), 0);
    if (options.load_integrals) quadrature = handle->quadrature();
  }

  // (Re)starts CVODE at the current state: needed after every switch, since the vector field
  // changes there.
  void Restart() {
    double* data = N_VGetArrayPointer(y);
    for (int i = 0; i < n; ++i) {
      data[i] = state.q[i];
      data[n + i] = state.v[i];
    }
    if (!cvode_initialised) {
      Check(CVodeInit(cvode, &Impl::Rhs, state.tau, y), "CVodeInit");
      Check(CVodeSStolerances(cvode, options.relative_tolerance, options.absolute_tolerance),
            "CVodeSStolerances");
      Check(CVodeSetUserData(cvode, this), "CVodeSetUserData");
      Check(CVodeSetLinearSolver(cvode, handle->solver(), handle->matrix()), "CVodeSetLinearSolver");
      Check(CVodeSetJacFn(cvode, &Impl::Jacobian), "CVodeSetJacFn");
      Check(CVodeRootInit(cvode, num_contacts + 1, &Impl::Roots), "CVodeRootInit");
      Check(CVodeSetNoInactiveRootWarn(cvode), "CVodeSetNoInactiveRootWarn");
      // A step longer than a sixteenth of a forcing period could step over a short contact.
      const double period = load.omega > 0.0 ? 2.0 * std::numbers::pi / load.omega : 1e3;
      Check(CVodeSetMaxStep(cvode, period / 16.0), "CVodeSetMaxStep");
      cvode_initialised = true;
    } else {
      long steps = 0;
      CVodeGetNumSteps(cvode, &steps);
      steps_done += steps;
      Check(CVodeReInit(cvode, state.tau, y), "CVodeReInit");
    }
    Check(CVodeSetMaxNumSteps(cvode, options.max_steps), "CVodeSetMaxNumSteps");
    if (options.load_integrals) {
      // The quadratures restart from zero with CVODE; the segment before is accumulated. They
      // stay out of the error test: the state's steps, as without them.
      for (int k = 0; k < 2; ++k) {
        accumulated_integrals[k] += segment_integrals[k];
        segment_integrals[k] = 0.0;
      }
      N_VConst(0.0, quadrature);
      if (!quadrature_initialised) {
        Check(CVodeQuadInit(cvode, &Impl::LoadRhs, quadrature), "CVodeQuadInit");
        Check(CVodeSetQuadErrCon(cvode, SUNFALSE), "CVodeSetQuadErrCon");
        quadrature_initialised = true;
      } else {
        Check(CVodeQuadReInit(cvode, quadrature), "CVodeQuadReInit");
      }
    }
    SetRootDirections();
    cvode_ready = true;
  }

  void SetRootDirections() {
    for (int i = 0; i < num_contacts; ++i) {
      const bool open = (state.contacts >> i) & 1u;
      root_direction[static_cast<size_t>(i)] = open ? 1 : -1;
    }
    root_direction[static_cast<size_t>(num_contacts)] = stop != nullptr ? stop->direction : 0;
    Check(CVodeSetRootDirection(cvode, root_direction.data()), "CVodeSetRootDirection");
  }

  void ReadState(double tau) {
    state.tau = tau;
    const double* data = N_VGetArrayPointer(y);
    for (int i = 0; i < n; ++i) {
      state.q[i] = data[i];
      state.v[i] = data[n + i];
    }
  }

  void Switch(int contact, std::vector<SwitchEvent>* events) {
    const ContactState bit = ContactState{1} << contact;
    const bool was_open = (state.contacts & bit) != 0;
    state.contacts ^= bit;
    if (events != nullptr) {
      events->push_back(SwitchEvent{state.tau, contact,
                                    was_open ? SwitchKind::kRecontact : SwitchKind::kContactLoss,
                                    state.q, state.v});
    }
    cvode_ready = false;
  }

  AdvanceStatus AdvanceCvode(double tau_end, std::vector<SwitchEvent>* events, bool* stopped) {
    if (!cvode_ready) Restart();
    sunrealtype t = state.tau;
    const int flag = CVode(cvode, tau_end, y, &t, CV_NORMAL);
    if (flag < 0) {
      if (message().empty()) message() = "CVode returned " + std::to_string(flag);
      return AdvanceStatus::kFailed;
    }
    ReadState(t);
    if (options.load_integrals) {
      sunrealtype t_quadrature = t;
      if (CVodeGetQuad(cvode, &t_quadrature, quadrature) < 0) {
        message() = "CVodeGetQuad failed";
        return AdvanceStatus::kFailed;
      }
      const double* integrals = N_VGetArrayPointer(quadrature);
      segment_integrals[0] = integrals[0];
      segment_integrals[1] = integrals[1];
    }
    if (flag == CV_ROOT_RETURN) {
      CVodeGetRootInfo(cvode, roots_found.data());
      for (int i = 0; i < num_contacts; ++i) {
        if (roots_found[static_cast<size_t>(i)] != 0) Switch(i, events);
      }
      *stopped = roots_found[static_cast<size_t>(num_contacts)] != 0;
    }
    return AdvanceStatus::kReachedEnd;
  }

  // Free flight M q'' = mean + amplitude cos(omega tau), in closed form from (t0, q0, v0).
  void Flight(double t0, const Vector& q0, const Vector& v0, double t, Vector* qt,
              Vector* vt) const {
    const double s = t - t0;
    const double w = load.omega;
    double position_factor;  // coefficient of the amplitude in q
    double velocity_factor;  // and in v
    if (w > 0.0) {
      // cos(w t0) - cos(w t) written without cancellation for short flights.
      const double cos_difference = 2.0 * std::sin(0.5 * w * (t0 + t)) * std::sin(0.5 * w * s);
      position_factor = cos_difference / (w * w) - s * std::sin(w * t0) / w;
      velocity_factor = 2.0 * std::cos(0.5 * w * (t0 + t)) * std::sin(0.5 * w * s) / w;
    } else {
      position_factor = 0.5 * s * s;
      velocity_factor = s;
    }
    *qt = q0 + s * v0 + mass_inverse * (0.5 * s * s * load.mean + position_factor * load.amplitude);
    *vt = v0 + mass_inverse * (s * load.mean + velocity_factor * load.amplitude);
  }

  AdvanceStatus AdvanceFlight(double tau_end, std::vector<SwitchEvent>* events, bool* stopped) {
    const double t0 = state.tau;
    const Vector q0 = state.q;
    const Vector v0 = state.v;
    Vector qt(n), vt(n), gaps(num_contacts);
    Matrix gradient;
    model.Gaps(q0, &gaps, &gradient);
    ExternalLoad(t0);
    const Vector a0 = mass_inverse * g;

    // Scan step: a 64th of the forcing period, smaller for a short flight, whose length the
    // local parabola estimates (gap rate and acceleration at take-off).
    const double period = load.omega > 0.0 ? 2.0 * std::numbers::pi / load.omega : 2.0 * std::numbers::pi;
    const double max_step = period / 64.0;
    double step = max_step;
    for (int i = 0; i < num_contacts; ++i) {
      if (!((state.contacts >> i) & 1u)) continue;
      const double rate = gradient.row(i).dot(v0);
      const double curvature = gradient.row(i).dot(a0);
      // A flight may be resumed anywhere (Advance is called sample by sample); only at zero
      // compression does the take-off state decide whether the gap opens at all.
      const bool at_contact = gaps[i] >= -kGapRoundoff;
      if (at_contact && rate >= 0.0 && curvature >= 0.0) {
        // Grazing take-off: the gap does not open, contact resumes at once.
        Switch(i, events);
        return AdvanceStatus::kReachedEnd;
      }
      if (at_contact && rate < 0.0 && curvature > 0.0) {
        step = std::min(step, -0.5 * rate / curvature);
      }
    }
    step = std::max(step, 1e-12 * std::max(1.0, std::abs(t0)));

    // Signed crossing detectors: open contacts end on gap > 0; the stop condition per direction.
    const auto values = [&](double t, Vector* out_gaps, double* out_stop) {
      Flight(t0, q0, v0, t, &qt, &vt);
      model.Gaps(qt, out_gaps, nullptr);
      *out_stop = stop != nullptr ? stop->function(t, qt, vt) : 1.0;
    };
    const auto crossed = [&](const Vector& gap_a, double stop_a, const Vector& gap_b,
                             double stop_b, int* which) {
      for (int i = 0; i < num_contacts; ++i) {
        if (((state.contacts >> i) & 1u) && gap_a[i] <= 0.0 && gap_b[i] > 0.0) {
          *which = i;
          return true;
        }
      }
      if (stop != nullptr && stop_a != 0.0 && (stop_a < 0.0) != (stop_b < 0.0)) {
        const int direction = stop_b > stop_a ? 1 : -1;
        if (stop->direction == 0 || stop->direction == direction) {
          *which = num_contacts;
          return true;
        }
      }
      return false;
    };

    Vector gap_a = gaps, gap_b(num_contacts);
    for (int i = 0; i < num_contacts; ++i) {
      if ((state.contacts >> i) & 1u) gap_a[i] = std::min(gap_a[i], 0.0);  // open by definition
    }
    double stop_a = stop != nullptr ? stop->function(t0, q0, v0) : 1.0;
    double stop_b = 1.0;
    double ta = t0;
    while (true) {
      const double tb = std::min(ta + step, tau_end);
      values(tb, &gap_b, &stop_b);
      int which = -1;
      if (crossed(gap_a, stop_a, gap_b, stop_b, &which)) {
        // Bisection to the last representable bracket: the closed form is exact, so the
        // crossing time is found to rounding (the re-contact is reported at the right end,
        // where the contact is closed again).
        double lo = ta, hi = tb;
        Vector gap_m(num_contacts);
        double stop_m = 1.0;
        for (int iteration = 0; iteration < 200; ++iteration) {
          const double mid = 0.5 * (lo + hi);
          if (mid <= lo || mid >= hi) break;
          values(mid, &gap_m, &stop_m);
          int first = -1;
          if (crossed(gap_a, stop_a, gap_m, stop_m, &first)) {
            hi = mid;
            which = first;
          } else {
            lo = mid;
            gap_a = gap_m;
            stop_a = stop_m;
          }
        }
        Flight(t0, q0, v0, hi, &state.q, &state.v);
        state.tau = hi;
        if (which < num_contacts) {
          Switch(which, events);
        } else {
          *stopped = true;
        }
        cvode_ready = false;
        return AdvanceStatus::kReachedEnd;
      }
      if (tb >= tau_end) {
        Flight(t0, q0, v0, tau_end, &state.q, &state.v);
        state.tau = tau_end;
        cvode_ready = false;
        return AdvanceStatus::kReachedEnd;
      }
      ta = tb;
      gap_a = gap_b;
      stop_a = stop_b;
      step = std::min(2.0 * step, max_step);
    }
  }
};

TimeIntegrator::TimeIntegrator(const Oscillator& model, const HarmonicLoad& load,
                               const IntegratorOptions& options)
    : impl_(std::make_unique<Impl>(model, load, options)) {
  RequireValid(options, "IntegratorOptions");
  const int n = model.num_dofs();
  RequireArgument(n >= 1, "TimeIntegrator: the model has no degrees of freedom");
  RequireArgument(load.mean.size() == n && load.amplitude.size() == n,
                  "TimeIntegrator: the load has " + std::to_string(load.mean.size()) +
                      " components, the model " + std::to_string(n) + " degrees of freedom");
  RequireArgument(std::isfinite(load.omega) && load.omega >= 0.0,
                  "TimeIntegrator: omega = " + FormatValue(load.omega) + " must be >= 0");
  RequireArgument(model.num_contacts() < 32, "TimeIntegrator: at most 31 contacts");
  const Matrix mass = model.MassMatrix();
  Eigen::LLT<Matrix> llt(mass);
  RequireArgument(llt.info() == Eigen::Success, "TimeIntegrator: the mass matrix is not SPD");
  impl_->mass_inverse = llt.solve(Matrix::Identity(n, n));
  impl_->Create();
  Reset(0.0, Vector::Zero(n), Vector::Zero(n));
}

TimeIntegrator::~TimeIntegrator() = default;

void TimeIntegrator::Reset(double tau, const Vector& q, const Vector& v) {
  const int n = impl_->n;
  RequireArgument(q.size() == n && v.size() == n, "TimeIntegrator::Reset: state size mismatch");
  impl_->state = OscillatorState{tau, q, v, impl_->model.StateAt(q, v)};
  impl_->cvode_ready = false;
  for (int k = 0; k < 2; ++k) impl_->segment_integrals[k] = impl_->accumulated_integrals[k] = 0.0;
  impl_->message().clear();
}

AdvanceStatus TimeIntegrator::Advance(double tau_end, std::vector<SwitchEvent>* events,
                                      const StopCondition* stop) {
  Impl& d = *impl_;
  // CVODE keeps the root function's values from its last step: a different stop condition
  // needs a restart, or a crossing against the stale values would go unseen.
  if (stop != nullptr || d.stop != nullptr) d.cvode_ready = false;
  d.stop = stop;
  while (d.state.tau < tau_end) {
    bool stopped = false;
    const AdvanceStatus status =
        d.model.IsForceFree(d.state.contacts) && d.num_contacts > 0
            ? d.AdvanceFlight(tau_end, events, &stopped)
            : d.AdvanceCvode(tau_end, events, &stopped);
    if (status == AdvanceStatus::kFailed) return status;
    if (stopped) return AdvanceStatus::kStopped;
  }
  return AdvanceStatus::kReachedEnd;
}

const OscillatorState& TimeIntegrator::state() const { return impl_->state; }

long TimeIntegrator::num_steps() const {
  long steps = 0;
  if (impl_->cvode_initialised) CVodeGetNumSteps(impl_->cvode, &steps);
  return impl_->steps_done + steps;
}

const std::string& TimeIntegrator::message() const { return impl_->handle->message(); }

double TimeIntegrator::LoadIntegral(int power) const {
  RequireArgument(power == 1 || power == 2, "LoadIntegral: power must be 1 or 2");
  if (!impl_->options.load_integrals) return NAN;
  // In flight (Oscillator::IsForceFree) the load is zero: nothing to add.
  return impl_->accumulated_integrals[power - 1] + impl_->segment_integrals[power - 1];
}

}  // namespace hertzcont
