#pragma once
/// Time integration of an Oscillator under a HarmonicLoad with SUNDIALS CVODE. Contact switches
/// are located by root finding; phases in which the force vanishes (free flight) are integrated
/// in closed form, and their end (re-contact) is found on the closed form to machine precision.
#include <functional>
#include <memory>
#include <string>
#include <vector>

#include "hertzcont/model/oscillator.h"
#include "hertzcont/ode/integrator_options.h"

namespace hertzcont {

/// State of the oscillator at dimensionless time tau.
struct OscillatorState {
  double tau{};
  Vector q;
  Vector v;
  ContactState contacts{};  ///< bit i set: contact i open
};

enum class SwitchKind { kContactLoss, kRecontact };

/// A contact switch found during integration.
struct SwitchEvent {
  double tau{};
  int contact{};
  SwitchKind kind{};
  Vector q;
  Vector v;
};

/// A scalar function of the state whose crossing of zero stops Advance(): direction +1 stops on
/// increasing crossings only, -1 on decreasing, 0 on both.
struct StopCondition {
  std::function<double(double tau, const Vector& q, const Vector& v)> function;
  int direction{0};
};

enum class AdvanceStatus { kReachedEnd, kStopped, kFailed };

class TimeIntegrator {
 public:
  /// The model and load must outlive the integrator. Throws std::invalid_argument on bad
  /// options or inconsistent load sizes.
  TimeIntegrator(const Oscillator& model, const HarmonicLoad& load,
                 const IntegratorOptions& options = {});
  ~TimeIntegrator();
  TimeIntegrator(const TimeIntegrator&) = delete;
  TimeIntegrator& operator=(const TimeIntegrator&) = delete;

  /// Sets the state; the contact state is the one (q, v) implies.
  void Reset(double tau, const Vector& q, const Vector& v);
  /// Integrates up to tau_end (> state().tau), appending contact switches to *events when
  /// non-null; stops early where *stop crosses zero. On kFailed, message() says why.
  AdvanceStatus Advance(double tau_end, std::vector<SwitchEvent>* events = nullptr,
                        const StopCondition* stop = nullptr);

  const OscillatorState& state() const;
  /// CVODE steps taken since construction.
  long num_steps() const;
  /// With IntegratorOptions::load_integrals: the integral of f[0]^power (power 1 or 2) over
  /// the solution since the last Reset(), to the integrator's accuracy; NaN without.
  double LoadIntegral(int power) const;
  const std::string& message() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace hertzcont
