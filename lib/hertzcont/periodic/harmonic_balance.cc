#include "hertzcont/periodic/harmonic_balance.h"

#include <Eigen/Eigenvalues>
#include <Eigen/LU>
#include <algorithm>
#include <cmath>
#include <numbers>

#include "hertzcont/core/check.h"

namespace hertzcont {
namespace {

int SamplesFor(int harmonics, int per_harmonic) {
  int n = 16;
  while (n < per_harmonic * harmonics) n *= 2;
  return n;
}

// Index of the coefficient: c0 -> 0, a_k -> 2k - 1, b_k -> 2k.
inline int A(int k) { return 2 * k - 1; }
inline int B(int k) { return 2 * k; }

}  // namespace

// Sampled orbit, forces and their derivatives, and the spectra of the derivatives: sized once
// per (n, H, N), reused by every Evaluate.
struct HarmonicBalance::Work {
  int n = 0, m = 0, samples = 0;
  Matrix q, dq_dphi, f, df_dq, df_dv;  // n x N (df_*: n*n x N, row d*n + l)
  Vector qj, vj, fj;
  Matrix dq, dv;
  Matrix block, velocity_block;  // m x m scratch for one (d, l) block
  Matrix velocity_jacobian;      // n m x n m: T(df/dv) blocks without D (for Hill's method)
  std::vector<double> re, im;  // tabulated spectrum of one Jacobian block, indices -2H..2H

  void Resize(int dofs, int harmonics, int n_samples) {
    n = dofs;
    m = 2 * harmonics + 1;
    samples = n_samples;
    q.resize(n, samples);
    dq_dphi.resize(n, samples);
    f.resize(n, samples);
    df_dq.resize(n * n, samples);
    df_dv.resize(n * n, samples);
    qj.resize(n);
    vj.resize(n);
    fj.resize(n);
    dq.resize(n, n);
    dv.resize(n, n);
    block.resize(m, m);
    velocity_block.resize(m, m);
    velocity_jacobian.resize(n * m, n * m);
    re.resize(static_cast<size_t>(4 * harmonics + 1));
    im.resize(static_cast<size_t>(4 * harmonics + 1));
  }
};

bool HarmonicBalanceOptions::IsValid(std::string* why) const {
  return CheckField(harmonics >= 1, "harmonics", harmonics, "be >= 1", why) &&
         CheckField(min_harmonics >= 1 && min_harmonics <= harmonics, "min_harmonics",
                    min_harmonics, "lie in [1, harmonics]", why) &&
         CheckField(max_harmonics >= harmonics && max_harmonics <= 4096, "max_harmonics",
                    max_harmonics, "lie in [harmonics, 4096]", why) &&
         CheckField(samples_per_harmonic >= 3, "samples_per_harmonic", samples_per_harmonic,
                    "be >= 3 (below that the Jacobian's spectra alias onto the unknowns)", why) &&
         CheckField(truncation_tolerance > 0.0 && truncation_tolerance < 1e-2,
                    "truncation_tolerance", truncation_tolerance, "lie in (0, 1e-2)", why) &&
         CheckField(hill_harmonics >= 0, "hill_harmonics", hill_harmonics, "be >= 0", why) &&
         CheckField(subharmonic >= 1 && subharmonic <= 16 && subharmonic <= min_harmonics,
                    "subharmonic", subharmonic, "lie in [1, min(16, min_harmonics)]", why);
}

HarmonicBalance::HarmonicBalance(const Oscillator& model, const HarmonicLoad& load,
                                 const HarmonicBalanceOptions& options, Parameter parameter)
    : model_(model),
      load_(load),
      options_(options),
      parameter_(parameter),
      n_(model.num_dofs()),
      work_(std::make_unique<Work>()) {
  RequireValid(options, "HarmonicBalanceOptions");
  RequireArgument(load.mean.size() == n_ && load.amplitude.size() == n_,
                  "HarmonicBalance: the load does not match the model's degrees of freedom");
  RequireArgument(parameter != Parameter::kForcingScale || load.omega > 0.0,
                  "HarmonicBalance: omega = " + FormatValue(load.omega) + " must be > 0");
  mass_ = model.MassMatrix();
  SetHarmonics(options.harmonics);
}

HarmonicBalance::~HarmonicBalance() = default;

void HarmonicBalance::SetHarmonics(int harmonics) {
  RequireArgument(harmonics >= options_.subharmonic,
                  "HarmonicBalance: harmonics must be >= subharmonic (the forcing's harmonic)");
  harmonics_ = harmonics;
  samples_ = SamplesFor(harmonics, options_.samples_per_harmonic);
  auto& fft = ffts_[samples_];
  if (!fft) fft = std::make_unique<RealFft>(samples_);
  work_->Resize(n_, harmonics_, samples_);
}

double HarmonicBalance::OmegaAt(double lambda) const {
  return parameter_ == Parameter::kOmega ? lambda : load_.omega;
}

void HarmonicBalance::SamplePositions(const Vector& u) const {
  Work& w = *work_;
  RealFft& fft = *ffts_.at(samples_);
  auto spectrum = fft.spectrum();
  auto real = fft.real();
  for (int d = 0; d < n_; ++d) {
    const double* c = u.data() + d * w.m;
    std::fill(spectrum.begin(), spectrum.end(), std::complex<double>(0.0, 0.0));
    spectrum[0] = c[0];
    for (int k = 1; k <= harmonics_; ++k) {
      spectrum[static_cast<size_t>(k)] = std::complex<double>(0.5 * c[A(k)], -0.5 * c[B(k)]);
    }
    fft.Backward();
    for (int j = 0; j < samples_; ++j) w.q(d, j) = real[static_cast<size_t>(j)];
  }
}

void HarmonicBalance::Sample(const Vector& u, double omega, bool with_jacobians) const {
  Work& w = *work_;
  RealFft& fft = *ffts_.at(samples_);
  const int m = w.m;
  auto spectrum = fft.spectrum();
  auto real = fft.real();
  for (int d = 0; d < n_; ++d) {
    const double* c = u.data() + d * m;
    for (int derivative = 0; derivative < 2; ++derivative) {
      std::fill(spectrum.begin(), spectrum.end(), std::complex<double>(0.0, 0.0));
      if (derivative == 0) spectrum[0] = c[0];
      for (int k = 1; k <= harmonics_; ++k) {
        const std::complex<double> x(0.5 * c[A(k)], -0.5 * c[B(k)]);
        spectrum[static_cast<size_t>(k)] =
            derivative == 0 ? x : std::complex<double>(0.0, k) * x;
      }
      fft.Backward();
      Matrix& target = derivative == 0 ? w.q : w.dq_dphi;
      for (int j = 0; j < samples_; ++j) target(d, j) = real[static_cast<size_t>(j)];
    }
  }
  for (int j = 0; j < samples_; ++j) {
    w.qj = w.q.col(j);
    w.vj = omega * w.dq_dphi.col(j);
    model_.NaturalForce(w.qj, w.vj, &w.fj, with_jacobians ? &w.dq : nullptr,
                        with_jacobians ? &w.dv : nullptr);
    w.f.col(j) = w.fj;
    if (!with_jacobians) continue;
    for (int d = 0; d < n_; ++d) {
      for (int l = 0; l < n_; ++l) {
        w.df_dq(d * n_ + l, j) = w.dq(d, l);
        w.df_dv(d * n_ + l, j) = w.dv(d, l);
      }
    }
  }
}

double HarmonicBalance::ScaleAt(double lambda) const {
  return parameter_ == Parameter::kForcingScale ? lambda : 1.0;
}

bool HarmonicBalance::Evaluate(const Vector& u, double lambda, Vector* residual,
                               Matrix* jacobian_u, Vector* jacobian_lambda) const {
  const bool omega_parameter = parameter_ == Parameter::kOmega;
  return EvaluateParts(u, OmegaAt(lambda), ScaleAt(lambda), residual, jacobian_u,
                       omega_parameter ? jacobian_lambda : nullptr,
                       omega_parameter ? nullptr : jacobian_lambda);
}

bool HarmonicBalance::EvaluateAt(const Vector& u, double omega, double scale, Vector* residual,
                                 Matrix* jacobian_u, Matrix* jacobian_p) const {
  Vector d_omega, d_scale;
  const bool want = jacobian_p != nullptr;
  if (!EvaluateParts(u, omega, scale, residual, jacobian_u, want ? &d_omega : nullptr,
                     want ? &d_scale : nullptr)) {
    return false;
  }
  if (want) {
    jacobian_p->resize(u.size(), 2);
    jacobian_p->col(0) = d_omega;
    jacobian_p->col(1) = d_scale;
  }
  return true;
}

bool HarmonicBalance::EvaluateParts(const Vector& u, double omega, double scale,
                                    Vector* residual, Matrix* jacobian_u, Vector* d_omega,
                                    Vector* d_scale) const {
  Work& w = *work_;
  const int m = w.m;
  const int size = n_ * m;
  if (u.size() != size || !(omega > 0.0)) return false;
  // The series' base frequency; `omega` below is that (the forcing's over subharmonic).
  const int nu = options_.subharmonic;
  const double forcing_omega = omega;
  omega = forcing_omega / nu;
  Sample(u, omega, jacobian_u != nullptr || d_omega != nullptr);
  RealFft& fft = *ffts_.at(samples_);
  auto spectrum = fft.spectrum();
  auto real = fft.real();
  const double inv_n = 1.0 / samples_;

  // Projects the samples held in fft.real() onto the basis, into out[0..m).
  const auto project = [&](double* out) {
    fft.Forward();
    out[0] = spectrum[0].real() * inv_n;
    for (int k = 1; k <= harmonics_; ++k) {
      out[A(k)] = 2.0 * spectrum[static_cast<size_t>(k)].real() * inv_n;
      out[B(k)] = -2.0 * spectrum[static_cast<size_t>(k)].imag() * inv_n;
    }
  };
  // Linear inertia: M q'' -> -omega^2 k^2 M (a_k, b_k), scaled by factor.
  const auto add_inertia = [&](double* out, int d, double factor) {
    for (int l = 0; l < n_; ++l) {
      const double mass = mass_(d, l);
      if (mass == 0.0) continue;
      const double* c = u.data() + l * m;
      for (int k = 1; k <= harmonics_; ++k) {
        out[A(k)] += factor * k * k * mass * c[A(k)];
        out[B(k)] += factor * k * k * mass * c[B(k)];
      }
    }
  };

  if (residual != nullptr) {
    residual->resize(size);
    for (int d = 0; d < n_; ++d) {
      for (int j = 0; j < samples_; ++j) real[static_cast<size_t>(j)] = w.f(d, j);
      double* r = residual->data() + d * m;
      project(r);
      r[0] -= load_.mean[d];
      r[A(nu)] -= scale * load_.amplitude[d];
      add_inertia(r, d, -omega * omega);
    }
    if (!residual->allFinite()) return false;
  }

  if (d_scale != nullptr) {
    d_scale->setZero(size);
    for (int d = 0; d < n_; ++d) (*d_scale)[d * m + A(nu)] = -load_.amplitude[d];
  }
  if (d_omega != nullptr) {
    d_omega->resize(size);
    for (int d = 0; d < n_; ++d) {
      double* r = d_omega->data() + d * m;
      // d/d omega of f(q, omega q_phi) is (df/dv) q_phi.
      for (int j = 0; j < samples_; ++j) {
        double s = 0.0;
        for (int l = 0; l < n_; ++l) s += w.df_dv(d * n_ + l, j) * w.dq_dphi(l, j);
        real[static_cast<size_t>(j)] = s;
      }
      project(r);
      add_inertia(r, d, -2.0 * omega);
    }
    // That was d/d(base frequency); base = omega / nu.
    if (nu != 1) *d_omega /= nu;
  }

  if (jacobian_u != nullptr) {
    jacobian_u->setZero(size, size);
    const int n_samples = samples_;
    // The discrete Galerkin projection of s(phi) x(phi) is linear in x with a Toeplitz-plus-
    // Hankel matrix in the spectrum of s: exact derivative of the AFT residual, aliasing
    // included (docs/theory.md). The spectrum is tabulated for indices -2H..2H first
    // (periodic in N, Hermitian), so the O(H^2) fill does no index arithmetic.
    const int span = 2 * harmonics_;
    const auto fill_block = [&](const Matrix& samples_of_s, int row, Matrix* t) {
      for (int j = 0; j < n_samples; ++j) real[static_cast<size_t>(j)] = samples_of_s(row, j);
      fft.Forward();
      for (int index = -span; index <= span; ++index) {
        int mm = index % n_samples;
        if (mm < 0) mm += n_samples;
        const std::complex<double> value =
            mm <= n_samples / 2 ? spectrum[static_cast<size_t>(mm)]
                                : std::conj(spectrum[static_cast<size_t>(n_samples - mm)]);
        w.re[static_cast<size_t>(index + span)] = value.real() * inv_n;
        w.im[static_cast<size_t>(index + span)] = value.imag() * inv_n;
      }
      const double* re = w.re.data() + span;  // re[m] = Re S_m, m in [-2H, 2H]
      const double* im = w.im.data() + span;
      Matrix& tb = *t;
      tb(0, 0) = re[0];
      for (int l = 1; l <= harmonics_; ++l) {
        tb(0, A(l)) = re[l];
        tb(0, B(l)) = -im[l];
      }
      for (int k = 1; k <= harmonics_; ++k) {
        tb(A(k), 0) = 2.0 * re[k];
        tb(B(k), 0) = -2.0 * im[k];
        for (int l = 1; l <= harmonics_; ++l) {
          tb(A(k), A(l)) = re[k - l] + re[k + l];
          tb(A(k), B(l)) = -im[k + l] - im[l - k];
          tb(B(k), A(l)) = -im[k + l] - im[k - l];
          tb(B(k), B(l)) = re[k - l] - re[k + l];
        }
      }
    };
    for (int d = 0; d < n_; ++d) {
      for (int l = 0; l < n_; ++l) {
        const int row = d * n_ + l;
        auto target = jacobian_u->block(d * m, l * m, m, m);
        fill_block(w.df_dq, row, &w.block);
        target = w.block;
        fill_block(w.df_dv, row, &w.velocity_block);
        w.velocity_jacobian.block(d * m, l * m, m, m) = w.velocity_block;
        // v = omega D x with D (a_k, b_k) = (k b_k, -k a_k).
        for (int k = 1; k <= harmonics_; ++k) {
          target.col(A(k)) -= omega * k * w.velocity_block.col(B(k));
          target.col(B(k)) += omega * k * w.velocity_block.col(A(k));
        }
        const double mass = mass_(d, l);
        for (int k = 1; k <= harmonics_; ++k) {
          target(A(k), A(k)) -= omega * omega * k * k * mass;
          target(B(k), B(k)) -= omega * omega * k * k * mass;
        }
      }
    }
    if (!jacobian_u->allFinite()) return false;
  }
  return true;
}

double HarmonicBalance::SeriesValue(const Vector& u, int dof, double phi, int derivative) const {
  const int m = 2 * harmonics_ + 1;
  const double* c = u.data() + dof * m;
  double value = derivative == 0 ? c[0] : 0.0;
  for (int k = 1; k <= harmonics_; ++k) {
    const double ck = std::cos(k * phi), sk = std::sin(k * phi);
    const double kp = std::pow(static_cast<double>(k), derivative);
    // d^p/dphi^p of a cos + b sin cycles through (a cos + b sin, -a sin + b cos, ...).
    switch (derivative % 4) {
      case 0: value += kp * (c[A(k)] * ck + c[B(k)] * sk); break;
      case 1: value += kp * (-c[A(k)] * sk + c[B(k)] * ck); break;
      case 2: value += kp * (-c[A(k)] * ck - c[B(k)] * sk); break;
      case 3: value += kp * (c[A(k)] * sk - c[B(k)] * ck); break;
    }
  }
  return value;
}

double HarmonicBalance::Refine(const Vector& u, int dof, double phi, int direction) const {
  // Newton on q' = 0 from the extreme sample, kept within one sample spacing of it.
  const double spacing = 2.0 * std::numbers::pi / samples_;
  const double start = phi;
  const double sample_value = SeriesValue(u, dof, phi);
  for (int iteration = 0; iteration < 20; ++iteration) {
    const double d1 = SeriesValue(u, dof, phi, 1);
    const double d2 = SeriesValue(u, dof, phi, 2);
    if (d2 == 0.0) break;
    const double step = d1 / d2;
    phi -= step;
    if (std::abs(phi - start) > 1.5 * spacing) return sample_value;
    if (std::abs(step) < 1e-15) break;
  }
  const double refined = SeriesValue(u, dof, phi);
  return direction > 0 ? std::max(refined, sample_value) : std::min(refined, sample_value);
}

int HarmonicBalance::num_monitors() const {
  return (model_.num_contacts() > 0 ? 1 : 0) + (options_.hill_harmonics > 0 ? 1 : 0);
}

MonitorKind HarmonicBalance::monitor_kind(int i) const {
  return (model_.num_contacts() > 0 && i == 0) ? MonitorKind::kGrazing : MonitorKind::kStability;
}

void HarmonicBalance::Monitors(const Vector& u, double lambda, Vector* values) const {
  values->resize(num_monitors());
  int next = 0;
  if (model_.num_contacts() > 0) (*values)[next++] = MinGap(u);
  if (options_.hill_harmonics > 0) {
    const auto exponents = FloquetExponents(u, lambda);
    (*values)[next++] = exponents.empty() ? NAN : exponents.front().real();
  }
}

OrbitSummary HarmonicBalance::Summarize(const Vector& u, double lambda) const {
  const double omega = OmegaAt(lambda) / options_.subharmonic;
  Sample(u, omega, false);
  Work& w = *work_;
  OrbitSummary s;
  s.harmonics = harmonics_;
  const double spacing = 2.0 * std::numbers::pi / samples_;
  int j_min = 0, j_max = 0;
  for (int j = 1; j < samples_; ++j) {
    if (w.q(0, j) < w.q(0, j_min)) j_min = j;
    if (w.q(0, j) > w.q(0, j_max)) j_max = j;
  }
  s.eta_min = Refine(u, 0, j_min * spacing, -1);
  s.eta_max = Refine(u, 0, j_max * spacing, +1);
  s.amp_h1 = std::hypot(u[A(1)], u[B(1)]);
  double mean = 0.0;
  for (int j = 0; j < samples_; ++j) mean += w.f(0, j);
  mean /= samples_;
  double variance = 0.0;
  for (int j = 0; j < samples_; ++j) variance += (w.f(0, j) - mean) * (w.f(0, j) - mean);
  s.mean_load = mean;
  s.ft_rms = std::sqrt(variance / samples_);
  s.min_gap = MinGap(u);
  s.truncation_estimate = TruncationEstimate(u);
  return s;
}

double HarmonicBalance::MinGap(const Vector& u) const { return MinGap(u, nullptr, nullptr); }

bool HarmonicBalance::LeastGapAt(const Vector& u, double /*omega*/, double /*scale*/,
                                 double* gap, Vector* gradient_u, Vector* gradient_p) const {
  if (model_.num_contacts() == 0 || u.size() != num_unknowns()) return false;
  double phi = 0.0;
  int contact = 0;
  *gap = MinGap(u, &phi, &contact);
  if (!std::isfinite(*gap)) return false;
  if (gradient_u == nullptr) return true;
  // Envelope theorem: at the minimum d gap / d phi = 0, so the gradient is the gap's gradient
  // at the located phase. The series is in phase, hence no dependence on omega or the scale.
  Vector q(n_), gaps;
  Matrix grad;
  for (int d = 0; d < n_; ++d) q[d] = SeriesValue(u, d, phi);
  model_.Gaps(q, &gaps, &grad);
  const int m = 2 * harmonics_ + 1;
  gradient_u->setZero(num_unknowns());
  for (int d = 0; d < n_; ++d) {
    const double g = grad(contact, d);
    if (g == 0.0) continue;
    double* row = gradient_u->data() + d * m;
    row[0] = g;
    for (int k = 1; k <= harmonics_; ++k) {
      row[A(k)] = g * std::cos(k * phi);
      row[B(k)] = g * std::sin(k * phi);
    }
  }
  gradient_p->setZero(2);
  return true;
}

double HarmonicBalance::MinGap(const Vector& u, double* phase, int* contact) const {
  if (model_.num_contacts() == 0) return INFINITY;
  SamplePositions(u);
  Work& w = *work_;
  const double spacing = 2.0 * std::numbers::pi / samples_;
  double min_gap = INFINITY;
  Vector gap;
  Matrix gradient;
  for (int i = 0; i < model_.num_contacts(); ++i) {
    int best = 0;
    double best_gap = INFINITY;
    for (int j = 0; j < samples_; ++j) {
      w.qj = w.q.col(j);  // into the work vector: no temporary per sample
      model_.Gaps(w.qj, &gap, nullptr);
      if (gap[i] < best_gap) {
        best_gap = gap[i];
        best = j;
      }
    }
    // Newton on d gap / d phi = grad(gap) . q'(phi) = 0 along the series.
    double phi = best * spacing;
    Vector q(n_), dq(n_), d2q(n_);
    for (int iteration = 0; iteration < 20; ++iteration) {
      for (int d = 0; d < n_; ++d) {
        q[d] = SeriesValue(u, d, phi);
        dq[d] = SeriesValue(u, d, phi, 1);
        d2q[d] = SeriesValue(u, d, phi, 2);
      }
      model_.Gaps(q, &gap, &gradient);
      const double d1 = gradient.row(i).dot(dq), d2 = gradient.row(i).dot(d2q);
      if (d2 <= 0.0) break;
      const double step = d1 / d2;
      phi -= step;
      if (std::abs(phi - best * spacing) > 1.5 * spacing || std::abs(step) < 1e-15) break;
    }
    for (int d = 0; d < n_; ++d) q[d] = SeriesValue(u, d, phi);
    model_.Gaps(q, &gap, nullptr);
    const double located = std::min(gap[i], best_gap);
    if (located < min_gap) {
      min_gap = located;
      if (phase != nullptr) *phase = gap[i] <= best_gap ? phi : best * spacing;
      if (contact != nullptr) *contact = i;
    }
  }
  return min_gap;
}

double HarmonicBalance::TruncationEstimate(const Vector& u, double* decay) const {
  const int m = 2 * harmonics_ + 1;
  const int h = harmonics_;
  double estimate = 0.0, worst_decay = 0.0;
  for (int d = 0; d < n_; ++d) {
    const double* c = u.data() + d * m;
    const auto amplitude = [&](int k) { return k >= 1 ? std::hypot(c[A(k)], c[B(k)]) : 0.0; };
    // The largest of two neighbours: orbits with only odd (or even) harmonics stay honest.
    const double top = std::max(amplitude(h), amplitude(h - 1));
    const int mid_k = std::max(1, h / 2);
    const double mid = std::max(amplitude(mid_k), amplitude(mid_k - 1));
    double rho = 1.0;
    if (mid > 0.0 && top > 0.0 && h - mid_k >= 1) rho = std::min(1.0, std::pow(top / mid, 1.0 / (h - mid_k)));
    if (top == 0.0) rho = 0.0;
    estimate = std::max(estimate, top * rho);
    worst_decay = std::max(worst_decay, rho);
  }
  if (decay != nullptr) *decay = worst_decay;
  return estimate;
}

bool HarmonicBalance::Adapt(const Vector& u, double /*lambda*/, AdaptPurpose purpose) {
  if (!options_.adaptive) return false;
  double rho = 1.0;
  const double estimate = TruncationEstimate(u, &rho);
  // An event point is refined like a branch point but never coarsened (it may be the hardest
  // orbit of its segment, and it is located on the segment's discretisation).
  const bool event = purpose == AdaptPurpose::kEventPoint;
  const double tolerance = options_.truncation_tolerance;
  int target = harmonics_;
  if (estimate > tolerance) {
    const int extra = rho < 1.0 ? static_cast<int>(std::ceil(std::log(tolerance / estimate) / std::log(rho)))
                                : harmonics_;
    // Aim a decade below the tolerance, so the next points along the branch fit as well.
    const int margin = rho < 1.0 ? static_cast<int>(std::ceil(std::log(0.1) / std::log(rho))) : 2;
    target = std::max(harmonics_ + extra + margin, harmonics_ + std::max(2, harmonics_ / 4));
  } else if (!event && estimate < 1e-4 * tolerance && rho > 0.0 && rho < 1.0) {
    // Shrink to where the estimate would be a tenth of the tolerance, with hysteresis.
    const int fewer = static_cast<int>(std::floor(std::log(0.1 * tolerance / estimate) / std::log(rho)));
    target = harmonics_ + fewer;
  }
  target = std::clamp(target, options_.min_harmonics, options_.max_harmonics);
  if (std::abs(target - harmonics_) < std::max(2, harmonics_ / 8)) return false;
  SetHarmonics(target);
  return true;
}

Vector HarmonicBalance::Remap(const Vector& v) const {
  const int m_new = 2 * harmonics_ + 1;
  const int m_old = static_cast<int>(v.size()) / n_;
  if (m_old == m_new) return v;
  Vector out = Vector::Zero(n_ * m_new);
  const int common = std::min(m_old, m_new);
  for (int d = 0; d < n_; ++d) out.segment(d * m_new, common) = v.segment(d * m_old, common);
  return out;
}

Vector HarmonicBalance::LinearGuess(const Vector& q_static, double lambda) const {
  RequireArgument(q_static.size() == n_, "LinearGuess: q_static has the wrong size");
  const double omega = OmegaAt(lambda);
  const double scale = ScaleAt(lambda);
  Vector f;
  Matrix k, c;
  model_.NaturalForce(q_static, Vector::Zero(n_), &f, &k, &c);
  const Eigen::MatrixXcd dynamic =
      k.cast<std::complex<double>>() - omega * omega * mass_.cast<std::complex<double>>() +
      std::complex<double>(0.0, omega) * c.cast<std::complex<double>>();
  const Eigen::VectorXcd x =
      dynamic.partialPivLu().solve((scale * load_.amplitude).cast<std::complex<double>>());
  const int m = 2 * harmonics_ + 1;
  Vector u = Vector::Zero(n_ * m);
  for (int d = 0; d < n_; ++d) {
    u[d * m] = q_static[d];
    // Re(X e^{i nu phi}) = Re X cos(nu phi) - Im X sin(nu phi): the forcing's harmonic.
    u[d * m + A(options_.subharmonic)] = x[d].real();
    u[d * m + B(options_.subharmonic)] = -x[d].imag();
  }
  return u;
}

std::vector<std::complex<double>> HarmonicBalance::FloquetExponents(const Vector& u,
                                                                     double lambda) const {
  const double omega = OmegaAt(lambda) / options_.subharmonic;  // the series' base frequency
  Matrix jacobian;
  if (!Evaluate(u, lambda, nullptr, &jacobian, nullptr)) return {};
  const Work& w = *work_;
  const int m = 2 * harmonics_ + 1;
  const int hh = std::min(options_.hill_harmonics, harmonics_);
  const int mh = 2 * hh + 1;
  const int size = n_ * mh;
  // Perturbations e^{mu tau} z(tau) with z periodic: (J + mu D1 + mu^2 D2) z = 0 on the
  // harmonics up to hh, D1 = 2 omega M (x) D + T(df/dv), D2 = M (x) I.
  Matrix d0(size, size), d1 = Matrix::Zero(size, size), d2 = Matrix::Zero(size, size);
  for (int d = 0; d < n_; ++d) {
    for (int l = 0; l < n_; ++l) {
      d0.block(d * mh, l * mh, mh, mh) = jacobian.block(d * m, l * m, mh, mh);
      d1.block(d * mh, l * mh, mh, mh) = w.velocity_jacobian.block(d * m, l * m, mh, mh);
      for (int i = 0; i < mh; ++i) d2(d * mh + i, l * mh + i) = mass_(d, l);
      for (int k = 1; k <= hh; ++k) {
        d1(d * mh + B(k), l * mh + A(k)) -= 2.0 * omega * k * mass_(d, l);
        d1(d * mh + A(k), l * mh + B(k)) += 2.0 * omega * k * mass_(d, l);
      }
    }
  }
  const Eigen::PartialPivLU<Matrix> d2_lu(d2);
  Matrix companion = Matrix::Zero(2 * size, 2 * size);
  companion.topRightCorner(size, size).setIdentity();
  companion.bottomLeftCorner(size, size) = -d2_lu.solve(d0);
  companion.bottomRightCorner(size, size) = -d2_lu.solve(d1);
  const Eigen::EigenSolver<Matrix> eigen(companion, false);
  if (eigen.info() != Eigen::Success) return {};
  std::vector<std::complex<double>> all(eigen.eigenvalues().data(),
                                        eigen.eigenvalues().data() + 2 * size);
  std::sort(all.begin(), all.end(), [](const auto& x, const auto& y) {
    return std::abs(x.imag()) < std::abs(y.imag());
  });
  // Exponents that differ by a multiple of i omega are one multiplier. Near a period doubling
  // a negative multiplier shows as the pair re +- i omega/2, both of the smallest |Im|: keep one.
  std::vector<std::complex<double>> chosen;
  const auto same_multiplier = [&](std::complex<double> a, std::complex<double> b) {
    const double turns = (a.imag() - b.imag()) / omega;
    return std::abs(a.real() - b.real()) <= 1e-6 * (1.0 + std::abs(a.real())) &&
           std::abs(turns - std::round(turns)) < 1e-6 && std::round(turns) != 0.0;
  };
  for (const auto& candidate : all) {
    if (static_cast<int>(chosen.size()) == 2 * n_) break;
    if (std::none_of(chosen.begin(), chosen.end(),
                     [&](const auto& c) { return same_multiplier(candidate, c); })) {
      chosen.push_back(candidate);
    }
  }
  std::sort(chosen.begin(), chosen.end(),
            [](const auto& x, const auto& y) { return x.real() > y.real(); });
  return chosen;
}

}  // namespace hertzcont
