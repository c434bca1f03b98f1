#include "hertzcont/periodic/harmonic_balance.h"

#include <Eigen/Eigenvalues>
#include <Eigen/LU>
#include <algorithm>
#include <array>
#include <cmath>
#include <cstring>
#include <numbers>
#include <span>

#include "hertzcont/core/check.h"
#include "hertzcont/core/quadrature.h"

namespace hertzcont {
namespace {

int SamplesFor(int harmonics, int per_harmonic) {
  int n = 16;
  while (n < per_harmonic * harmonics) n *= 2;
  return n;
}

// Newton on the series' derivative stops after a step below this: it converges
// quadratically, so the phase is then within ~1e-18 and the extremum's value, stationary in
// the phase, exact to rounding (a stop at 1e-15 had cost one or two more series evaluations
// per extremum, at every point's monitor and summary).
constexpr double kExtremumPhaseStep = 1e-9;

// Row `row` of an n x N (column-major) sample matrix from, or into, an FFT's contiguous
// buffer of N samples. One degree of freedom's row is contiguous: a memcpy then (the strided
// element loops had run scalar, 3 % of the benchmark curve's instructions).
void RowFromSamples(std::span<const double> from, int row, Matrix* to) {
  const Eigen::Index n = to->cols();
  if (to->rows() == 1) {
    std::memcpy(to->data(), from.data(), sizeof(double) * static_cast<size_t>(n));
    return;
  }
  for (Eigen::Index j = 0; j < n; ++j) (*to)(row, j) = from[static_cast<size_t>(j)];
}

void RowIntoSamples(const Matrix& from, int row, std::span<double> to) {
  const Eigen::Index n = from.cols();
  if (from.rows() == 1) {
    std::memcpy(to.data(), from.data(), sizeof(double) * static_cast<size_t>(n));
    return;
  }
  for (Eigen::Index j = 0; j < n; ++j) to[static_cast<size_t>(j)] = from(row, j);
}

// Where the parabola through three equally spaced samples (before, at, after the extreme
// sample) is stationary, in spacings from the middle one: Newton then starts within about
// spacing^3 of the extremum instead of within half a spacing, and needs one series
// evaluation less. 0 when the middle sample is not the extreme of the three.
double VertexOffset(double before, double at, double after) {
  const double curvature = before - 2.0 * at + after;
  const double offset = curvature != 0.0 ? 0.5 * (before - after) / curvature : 0.0;
  return std::abs(offset) <= 0.5 ? offset : 0.0;
}

// Alias limits (lean_samples_per_harmonic), as fractions of truncation_tolerance.
constexpr double kAliasKeep = 1e-1, kAliasSwitch = 1e-2;

// Index of the coefficient: c0 -> 0, a_k -> 2k - 1, b_k -> 2k.
inline int A(int k) { return 2 * k - 1; }
inline int B(int k) { return 2 * k; }

}  // namespace

// Sampled orbit, forces and their derivatives, and the spectra of the derivatives: sized once
// per (n, H, N), reused by every Evaluate.
struct HarmonicBalance::Work {
  int n = 0, m = 0, samples = 0;
  Matrix q, dq_dphi, v, f, df_dq, df_dv;  // n x N (df_*: n*n x N, row d*n + l)
  Matrix damping;  // Oscillator::ClosedContactDamping's, when Sample took it apart
  // q clamped where the contact opens (1 x N), and whether the last Sample filled it.
  Matrix clamped;
  bool clamped_now = false;
  Vector clamped_harmonics;  // its projection (m)
  Vector qj;  // one sample's positions (MinGap)
  // MinGap's Newton on the least gap: the series and its phase derivatives, the gaps and
  // their gradient at one phase.
  Vector jet_q, jet_dq, jet_d2q, gaps;
  Matrix gap_gradient;
  Vector gap_series;  // an affine gap's Fourier coefficients (MinGap)
  ForceSampleScratch force_scratch;
  // Tabulated spectra of one (d, l) block of df/dq (re, im) and df/dv (vre, vim), -2H..2H.
  std::vector<double> re, im, vre, vim;

  void Resize(int dofs, int harmonics, int n_samples) {
    n = dofs;
    m = 2 * harmonics + 1;
    samples = n_samples;
    q.resize(n, samples);
    dq_dphi.resize(n, samples);
    v.resize(n, samples);
    f.resize(n, samples);
    clamped.resize(n, samples);
    clamped_harmonics.resize(m);
    df_dq.resize(n * n, samples);
    df_dv.resize(n * n, samples);
    qj.resize(n);
    jet_q.resize(n);
    jet_dq.resize(n);
    jet_d2q.resize(n);
    gap_series.resize(m);
    for (auto* table : {&re, &im, &vre, &vim}) table->resize(static_cast<size_t>(4 * harmonics + 1));
  }
};

bool HarmonicBalanceOptions::IsValid(std::string* why) const {
  return CheckField(harmonics >= 1, "harmonics", harmonics, "be >= 1", why) &&
         CheckField(min_harmonics >= 1, "min_harmonics", min_harmonics, "be >= 1", why) &&
         CheckField(max_harmonics >= harmonics && max_harmonics <= 4096, "max_harmonics",
                    max_harmonics, "lie in [harmonics, 4096]", why) &&
         CheckField(samples_per_harmonic >= 3, "samples_per_harmonic", samples_per_harmonic,
                    "be >= 3 (below that the Jacobian's spectra alias onto the unknowns)", why) &&
         CheckField(
             lean_samples_per_harmonic == 0 || (lean_samples_per_harmonic >= 3 &&
                                                lean_samples_per_harmonic <= samples_per_harmonic),
             "lean_samples_per_harmonic", lean_samples_per_harmonic,
             "be 0 or lie in [3, samples_per_harmonic]", why) &&
         CheckField(truncation_tolerance > 0.0 && truncation_tolerance < 1e-2,
                    "truncation_tolerance", truncation_tolerance, "lie in (0, 1e-2)", why) &&
         CheckField(path_truncation_tolerance == 0.0 ||
                        (path_truncation_tolerance >= truncation_tolerance &&
                         path_truncation_tolerance < 1e-2),
                    "path_truncation_tolerance", path_truncation_tolerance,
                    "be 0 or lie in [truncation_tolerance, 1e-2)", why) &&
         CheckField(coupled_harmonics >= 0, "coupled_harmonics", coupled_harmonics, "be >= 0",
                    why) &&
         CheckField(hill_harmonics >= 0, "hill_harmonics", hill_harmonics, "be >= 0", why) &&
         CheckField(subharmonic >= 1 && subharmonic <= 16 &&
                        subharmonic <= std::min(min_harmonics, harmonics),
                    "subharmonic", subharmonic, "lie in [1, min(16, min_harmonics, harmonics)]",
                    why);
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
  affine_gaps_ = model.num_contacts() > 0 && model.AffineGaps(&gap_offset_, &gap_gradient_) &&
                 gap_offset_.size() == model.num_contacts() &&
                 gap_gradient_.rows() == model.num_contacts() && gap_gradient_.cols() == n_;
  Matrix damping;
  // Single-dof models only (the one that declares it is the Hertz contact): the gap test in
  // Sample reads the extremes of q alone.
  closed_damping_ = n_ == 1 && affine_gaps_ && model.ClosedContactDamping(&damping) &&
                    damping.rows() == n_ && damping.cols() == n_;
  // Where the contact opens the damping force C v [gap > 0] jumps; sampled, it moves the
  // residual by a jump each time a sample crosses the switch, and harmonic balance's branch
  // broke off in contact loss (sigma = 0.4, zeta = 0.02: no orbit reachable by Newton for
  // omega in (0.69965, 0.70014) at 128 harmonics, whatever N). The same force is C d/dt of q
  // clamped where the gap closes (its time derivative is v in contact and zero in flight), a
  // continuous function whose sampled projection moves continuously with the orbit.
  if (options.clamped_contact_damping && closed_damping_ && gap_offset_.size() == 1 &&
      gap_gradient_(0, 0) != 0.0 && model.DampingOnlyInContact()) {
    clamped_damping_ = true;
    contact_position_ = -gap_offset_[0] / gap_gradient_(0, 0);
    contact_side_ = gap_gradient_(0, 0) > 0.0 ? 1 : -1;
  }
  RequireArgument(load.mean.size() == n_ && load.amplitude.size() == n_,
                  "HarmonicBalance: the load does not match the model's degrees of freedom");
  RequireArgument(parameter != Parameter::kForcingScale || load.omega > 0.0,
                  "HarmonicBalance: omega = " + FormatValue(load.omega) + " must be > 0");
  mass_ = model.MassMatrix();
  SetHarmonics(options.harmonics);
}

HarmonicBalance::~HarmonicBalance() = default;

void HarmonicBalance::SetHarmonics(int harmonics, int samples) {
  RequireArgument(harmonics >= options_.subharmonic,
                  "HarmonicBalance: harmonics must be >= subharmonic (the forcing's harmonic)");
  // The Jacobian's spectra reach index 2 H, which must not alias onto the unknowns.
  if (samples != 0 && samples < 3 * harmonics) {  // the message only when it is needed
    RequireArgument(false, "HarmonicBalance: samples = " + std::to_string(samples) +
                               " must be 0 or >= " + std::to_string(3 * harmonics) +
                               " (3 per harmonic)");
  }
  harmonics_ = harmonics;
  samples_ = samples > 0 ? samples : SamplesFor(harmonics, options_.samples_per_harmonic);
  auto& fft = ffts_[samples_];
  if (!fft) fft = std::make_unique<RealFft>(samples_, options_.fft_plans.get());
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
    RowFromSamples(real, d, &w.q);
  }
}

bool HarmonicBalance::Sample(const Vector& u, double omega, bool with_jacobians,
                             bool damping_apart) const {
  Work& w = *work_;
  w.clamped_now = false;
  RealFft& fft = *ffts_.at(samples_);
  const int m = w.m;
  auto spectrum = fft.spectrum();
  auto real = fft.real();
  if (damping_apart && closed_damping_) {
    // Where every contact is closed the force is f(q, 0) + C v, and C v, a trigonometric
    // polynomial of degree H < N / 2, projects exactly: the caller adds C omega D u, and the
    // q' transform and the damping's samples are saved (a third of a residual's FFTs).
    SamplePositions(u);
    // One dof (closed_damping_): each gap, offset + g q, is least at q's least or largest
    // sample (vectorised reductions over the contiguous row, as a vector: Eigen reduces a
    // row of a matrix element by element, 1.6 % of the benchmark curve's instructions; a loop
    // with an early exit had cost a fifth of the residual it saved).
    const Eigen::Map<const Vector> positions(w.q.data(), samples_);
    const double q_min = positions.minCoeff(), q_max = positions.maxCoeff();
    bool closed = true;
    for (int i = 0; i < gap_offset_.size() && closed; ++i) {
      const double g = gap_gradient_(i, 0);
      closed = gap_offset_[i] + g * (g > 0.0 ? q_min : q_max) > 0.0;
    }
    if ((closed || clamped_damping_) && model_.ClosedContactDamping(&w.damping)) {
      w.v.setZero();
      // v = 0: the force without damping, and df/dv the damping where the contact is closed
      // (zero in flight), the clamped term's derivative.
      model_.NaturalForceSamples(w.q, w.v, &w.f, with_jacobians ? &w.df_dq : nullptr,
                                 with_jacobians ? &w.df_dv : nullptr, &w.force_scratch);
      if (!closed) {
        const double* q = w.q.data();
        double* c = w.clamped.data();
        if (contact_side_ > 0) {
          for (int j = 0; j < samples_; ++j) c[j] = std::max(q[j], contact_position_);
        } else {
          for (int j = 0; j < samples_; ++j) c[j] = std::min(q[j], contact_position_);
        }
        w.clamped_now = true;
      }
      return true;
    }
  }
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
      RowFromSamples(real, d, &target);
    }
  }
  w.v.noalias() = omega * w.dq_dphi;
  model_.NaturalForceSamples(w.q, w.v, &w.f, with_jacobians ? &w.df_dq : nullptr,
                             with_jacobians ? &w.df_dv : nullptr, &w.force_scratch);
  return false;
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

namespace {

// Rows 1..h of the Jacobian's columns A(c) and B(c) (see EvaluateParts). The tables are
// Hermitian, Im S_(-i) = -Im S_i exactly: with c - k written as -(k - c) every access runs
// forward in k (the same numbers: a + (-b) is a - b), and with restrict pointers in a
// function of its own the compiler vectorises the loop.
__attribute__((target_clones("avx2", "default"))) void FillColumnPair(
    double* __restrict ca, double* __restrict cb, const double* __restrict sr,
    const double* __restrict si, const double* __restrict vr, const double* __restrict vi,
    int c, int h, double wc) {
  for (int k = 1; k <= h; ++k) {
    ca[2 * k - 1] = sr[k - c] + sr[k + c] + wc * (vi[k + c] - vi[k - c]);
    ca[2 * k] = -si[k + c] - si[k - c] - wc * (vr[k - c] - vr[k + c]);
    cb[2 * k - 1] = -si[k + c] + si[k - c] + wc * (vr[k - c] + vr[k + c]);
    cb[2 * k] = sr[k - c] - sr[k + c] - wc * (vi[k + c] + vi[k - c]);
  }
}

}  // namespace

bool HarmonicBalance::EvaluateParts(const Vector& u, double omega, double scale,
                                    Vector* residual, Matrix* jacobian_u, Vector* d_omega,
                                    Vector* d_scale, Matrix* velocity_jacobian,
                                    int jacobian_harmonics) const {
  Work& w = *work_;
  const int m = w.m;
  const int size = n_ * m;
  if (u.size() != size || !(omega > 0.0)) return false;
  // The series' base frequency; `omega` below is that (the forcing's over subharmonic).
  const int nu = options_.subharmonic;
  const double forcing_omega = omega;
  omega = forcing_omega / nu;
  const bool damping_apart =
      Sample(u, omega, jacobian_u != nullptr || d_omega != nullptr, velocity_jacobian == nullptr);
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

  // The damping taken apart (Sample): C D u, times omega, with D (a_k, b_k) = (k b_k, -k a_k);
  // where a contact opens, C D of the clamped q's projection.
  const bool clamped = damping_apart && w.clamped_now;
  if (clamped && (residual != nullptr || d_omega != nullptr)) {  // the Jacobian reads V alone
    RowIntoSamples(w.clamped, 0, real);
    project(w.clamped_harmonics.data());
  }
  const double* damped = clamped ? w.clamped_harmonics.data() : u.data();
  const auto add_damping = [&](double* out, int d, double factor) {
    for (int l = 0; l < n_; ++l) {
      const double damping = w.damping(d, l);
      if (damping == 0.0) continue;
      const double* c = damped + l * m;
      for (int k = 1; k <= harmonics_; ++k) {
        out[A(k)] += factor * damping * k * c[B(k)];
        out[B(k)] -= factor * damping * k * c[A(k)];
      }
    }
  };

  if (residual != nullptr) {
    residual->resize(size);
    for (int d = 0; d < n_; ++d) {
      RowIntoSamples(w.f, d, real);
      double* r = residual->data() + d * m;
      project(r);
      r[0] -= load_.mean[d];
      r[A(nu)] -= scale * load_.amplitude[d];
      add_inertia(r, d, -omega * omega);
      if (damping_apart) add_damping(r, d, omega);
    }
    if (!AllFinite(*residual)) return false;
  }

  if (d_scale != nullptr) {
    d_scale->setZero(size);
    for (int d = 0; d < n_; ++d) (*d_scale)[d * m + A(nu)] = -load_.amplitude[d];
  }
  if (d_omega != nullptr) {
    d_omega->resize(size);
    for (int d = 0; d < n_; ++d) {
      double* r = d_omega->data() + d * m;
      if (damping_apart) {  // f(q, 0) does not depend on omega
        std::fill(r, r + m, 0.0);
        add_damping(r, d, 1.0);
        add_inertia(r, d, -2.0 * omega);
        continue;
      }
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
    // h: the harmonics the Jacobian is filled for (all of them but for Hill's method), mj its
    // block size; the spectra still come from the whole orbit.
    const int h = jacobian_harmonics > 0 ? std::min(jacobian_harmonics, harmonics_) : harmonics_;
    const int mj = 2 * h + 1;
    jacobian_u->resize(n_ * mj, n_ * mj);
    if (velocity_jacobian != nullptr) velocity_jacobian->resize(n_ * mj, n_ * mj);
    const int n_samples = samples_;
    // The discrete Galerkin projection of s(phi) x(phi) is linear in x with a Toeplitz-plus-
    // Hankel matrix T(s) in the spectrum of s: exact derivative of the AFT residual, aliasing
    // included (docs/theory.md). Spectra are tabulated for indices -2H..2H first (periodic
    // in N, Hermitian), so the O(H^2) fill does no index arithmetic.
    const int span = 2 * harmonics_;
    const auto tabulate = [&](const Matrix& samples_of_s, int row, double* re, double* im) {
      RowIntoSamples(samples_of_s, row, real);
      fft.Forward();
      // 2H < N (at least 3 samples per harmonic), so index i needs no reduction mod N, and
      // -i is i's conjugate (no integer division per entry: it had been a tenth of a
      // Jacobian at H = 33).
      re[span] = spectrum[0].real() * inv_n;
      im[span] = spectrum[0].imag() * inv_n;
      for (int index = 1; index <= span; ++index) {
        const std::complex<double> value =
            index <= n_samples / 2 ? spectrum[static_cast<size_t>(index)]
                                   : std::conj(spectrum[static_cast<size_t>(n_samples - index)]);
        re[span + index] = re[span - index] = value.real() * inv_n;
        im[span + index] = value.imag() * inv_n;
        im[span - index] = -im[span + index];
      }
    };
    for (int d = 0; d < n_; ++d) {
      for (int l = 0; l < n_; ++l) {
        const int row = d * n_ + l;
        tabulate(w.df_dq, row, w.re.data(), w.im.data());
        if (damping_apart && !clamped) {
          // Closed contact with the damping taken apart (Sample): df/dv is the constant C,
          // whose spectrum is C at index 0 alone. Its transform saved (2 % of a curve).
          std::fill(w.vre.begin(), w.vre.end(), 0.0);
          std::fill(w.vim.begin(), w.vim.end(), 0.0);
          w.vre[static_cast<size_t>(span)] = w.damping(d, l);
        } else {
          tabulate(w.df_dv, row, w.vre.data(), w.vim.data());
        }
        const double* sr = w.re.data() + span;  // sr[i] = Re S_i, i in [-2H, 2H]; S = df/dq
        const double* si = w.im.data() + span;
        const double* vr = w.vre.data() + span;  // the same for V = df/dv
        const double* vi = w.vim.data() + span;
        const double mass = mass_(d, l);
        // Every entry below is at most two S terms, omega h times two V terms and the mass
        // term in size: a finite bound on them makes the block finite, without an O(H^2) check
        // of the matrix (an eighth of the Jacobian's time at H = 33). The sums of |entries|
        // carry a NaN or an infinity of the tables through.
        double sum_s = 0.0, sum_v = 0.0;
        for (int i = 0; i <= 2 * span; ++i) {
          sum_s += std::abs(w.re[static_cast<size_t>(i)]) + std::abs(w.im[static_cast<size_t>(i)]);
          sum_v += std::abs(w.vre[static_cast<size_t>(i)]) + std::abs(w.vim[static_cast<size_t>(i)]);
        }
        const double wh = omega * h;
        if (!(2.0 * sum_s + 2.0 * wh * sum_v + wh * wh * std::abs(mass) < 1e300)) return false;
        // J = T(S) + omega T(V) D - omega^2 k^2 M, with v = omega D x, D (a_k, b_k) =
        // (k b_k, -k a_k): column A(c) takes -omega c T(V) column B(c), column B(c) takes
        // +omega c T(V) column A(c). One pass, column by column (Eigen is column-major).
        auto block = jacobian_u->block(d * mj, l * mj, mj, mj);
        double* col0 = &block(0, 0);
        col0[0] = sr[0];
        for (int k = 1; k <= h; ++k) {
          col0[A(k)] = 2.0 * sr[k];
          col0[B(k)] = -2.0 * si[k];
        }
        for (int c = 1; c <= h; ++c) {
          double* ca = &block(0, A(c));
          double* cb = &block(0, B(c));
          const double wc = clamped ? 0.0 : omega * c;
          ca[0] = sr[c] + wc * vi[c];
          cb[0] = -si[c] + wc * vr[c];
          FillColumnPair(ca, cb, sr, si, vr, vi, c, h, wc);
          ca[A(c)] -= omega * omega * c * c * mass;
          cb[B(c)] -= omega * omega * c * c * mass;
        }
        if (clamped) {
          // omega D T(V) (the clamped q's derivative) instead of omega T(V) D: D acts on the
          // rows, (D y)_A(k) = k y_B(k), (D y)_B(k) = -k y_A(k), of T(V)'s columns. The two
          // differ by the commutator, T(V') with V' the switch's delta functions: the damping
          // force's jumps moving with the switching instants.
          for (int k = 1; k <= h; ++k) {
            const double wk = omega * k;
            col0[A(k)] -= 2.0 * wk * vi[k];
            col0[B(k)] -= 2.0 * wk * vr[k];
          }
          for (int c = 1; c <= h; ++c) {
            double* ca = &block(0, A(c));
            double* cb = &block(0, B(c));
            for (int k = 1; k <= h; ++k) {
              const double wk = omega * k;
              ca[A(k)] -= wk * (vi[k + c] + vi[k - c]);
              ca[B(k)] -= wk * (vr[k - c] + vr[k + c]);
              cb[A(k)] += wk * (vr[k - c] - vr[k + c]);
              cb[B(k)] += wk * (vi[k + c] - vi[k - c]);
            }
          }
        }
        if (velocity_jacobian == nullptr) continue;
        auto t = velocity_jacobian->block(d * mj, l * mj, mj, mj);
        t(0, 0) = vr[0];
        for (int k = 1; k <= h; ++k) {
          t(A(k), 0) = 2.0 * vr[k];
          t(B(k), 0) = -2.0 * vi[k];
        }
        for (int c = 1; c <= h; ++c) {
          t(0, A(c)) = vr[c];
          t(0, B(c)) = -vi[c];
          for (int k = 1; k <= h; ++k) {
            t(A(k), A(c)) = vr[k - c] + vr[k + c];
            t(B(k), A(c)) = -vi[k + c] - vi[k - c];
            t(A(k), B(c)) = -vi[k + c] - vi[c - k];
            t(B(k), B(c)) = vr[k - c] - vr[k + c];
          }
        }
      }
    }
  }
  return true;
}

namespace {

// q, dq/dphi and d2q/dphi2 of one degree of freedom's series (coefficients c) at phi.
// cos(k phi) and sin(k phi) come by rotation, one sincos per call instead of one per
// harmonic: the extrema and the least gap are located by Newton on the series at every point,
// where the sincos calls had been a tenth of the whole curve's time. The rotation's rounding
// (about k ulp) is far below any truncation error.
// (Written out in doubles: std::complex's operator* goes through __muldc3 for its NaN rules.)
struct Rotation {
  double cos_step, sin_step, c, s;  // (c, s) = (cos k phi, sin k phi), starting at k = 1
  explicit Rotation(double phi)
      : cos_step(std::cos(phi)), sin_step(std::sin(phi)), c(cos_step), s(sin_step) {}
  void Next() {
    const double c_next = c * cos_step - s * sin_step;
    s = s * cos_step + c * sin_step;
    c = c_next;
  }
};

void SeriesJet(const double* c, int harmonics, double phi, double jet[3]) {
  Rotation e(phi);
  double v = c[0], d1 = 0.0, d2 = 0.0;
  for (int k = 1; k <= harmonics; ++k, e.Next()) {
    const double a = c[A(k)], b = c[B(k)], ck = e.c, sk = e.s;
    v += a * ck + b * sk;
    d1 += k * (b * ck - a * sk);
    d2 -= k * k * (a * ck + b * sk);
  }
  jet[0] = v;
  jet[1] = d1;
  jet[2] = d2;
}

// y <- (A^-1)^steps y, normalised after each step, for A upper Hessenberg (overwritten by its
// factors): Gaussian elimination with pivoting between adjacent rows, O(m^2) where a general
// LU (Eigen's complex PartialPivLU) had cost more than the eigenvectors it replaced. A pivot
// below `floor` (A singular to rounding: the shift is an eigenvalue) is set to `floor`, as
// inverse iteration wants. False on a non-finite result.
bool HessenbergInverseIteration(Eigen::MatrixXcd* a, int steps, double floor, Eigen::VectorXcd* y) {
  Eigen::MatrixXcd& h = *a;
  const Eigen::Index m = h.rows();
  std::vector<bool> swapped(static_cast<size_t>(m), false);
  std::vector<std::complex<double>> multiplier(static_cast<size_t>(m), 0.0);
  for (Eigen::Index k = 0; k + 1 < m; ++k) {
    if (std::abs(h(k + 1, k)) > std::abs(h(k, k))) {
      for (Eigen::Index j = k; j < m; ++j) std::swap(h(k, j), h(k + 1, j));
      swapped[static_cast<size_t>(k)] = true;
    }
    if (std::abs(h(k, k)) < floor) h(k, k) = floor;
    const std::complex<double> l = h(k + 1, k) / h(k, k);
    multiplier[static_cast<size_t>(k)] = l;
    for (Eigen::Index j = k + 1; j < m; ++j) h(k + 1, j) -= l * h(k, j);
  }
  if (std::abs(h(m - 1, m - 1)) < floor) h(m - 1, m - 1) = floor;
  Eigen::VectorXcd& x = *y;
  for (int step = 0; step < steps; ++step) {
    for (Eigen::Index k = 0; k + 1 < m; ++k) {
      if (swapped[static_cast<size_t>(k)]) std::swap(x[k], x[k + 1]);
      x[k + 1] -= multiplier[static_cast<size_t>(k)] * x[k];
    }
    for (Eigen::Index i = m - 1; i >= 0; --i) {
      std::complex<double> sum = x[i];
      for (Eigen::Index j = i + 1; j < m; ++j) sum -= h(i, j) * x[j];
      x[i] = sum / h(i, i);
    }
    const double norm = x.norm();
    if (!std::isfinite(norm) || norm == 0.0) return false;
    x /= norm;
  }
  return true;
}

// The `count` eigenvalues mu of the quadratic problem (D0 + mu D1 + mu^2 D2) z = 0 nearest a
// real shift sigma, by Arnoldi on the shift-inverted companion operator: with
// P = D0 + sigma D1 + sigma^2 D2, (C - sigma)^-1 [x; y] = [a; x + sigma a],
// a = -P^-1 (D2 y + (D1 + sigma D2) x), whose eigenvalues are 1 / (mu - sigma). The Floquet
// exponents of Hill's method lie nearest zero (|Im| <= omega/2, Re ~ -zeta) and the
// truncation's copies and artefacts at distance omega and more, so a short Krylov space
// resolves them: ~0.2 ms against ~4 ms for the companion's whole spectrum at 24 harmonics.
// sigma = omega/10 keeps P regular at a fold (an exponent at zero). False when a wanted
// value has not converged (Ritz residual) or P is singular: the caller solves densely.
bool NearestHillExponents(const Matrix& d0, const Matrix& d1, const Matrix& d2, double omega,
                          int count, std::vector<std::complex<double>>* nearest,
                          bool* attempted) {
  const int s = static_cast<int>(d0.rows());
  const int dim = 2 * s;
  *attempted = false;
  // Six vectors per wanted value: with two degrees of freedom (eight wanted) four per value
  // left the farthest ones short of the residual test at every other point.
  const int krylov = std::min(dim, std::max(30, 6 * count));
  if (krylov < count + 2 || krylov == dim) return false;  // small: the dense path is as cheap
  *attempted = true;
  const double sigma = 0.1 * omega;
  const Matrix p = d0 + sigma * d1 + sigma * sigma * d2;
  const Eigen::PartialPivLU<Matrix> lu(p);
  if (!(lu.matrixLU().diagonal().cwiseAbs().minCoeff() > 0.0)) return false;
  const Matrix d1_shifted = d1 + sigma * d2;
  Matrix v(dim, krylov + 1);
  Matrix h = Matrix::Zero(krylov + 1, krylov);
  // A fixed start: the same orbit gives the same exponents on every run.
  for (int i = 0; i < dim; ++i) v(i, 0) = 1.0 + 0.5 * std::sin(1.7 * i + 0.3);
  v.col(0).normalize();
  Vector w(dim), a(s), coefficients(krylov);
  int m = krylov;
  for (int j = 0; j < krylov; ++j) {
    const auto x = v.col(j).head(s), y = v.col(j).tail(s);
    a.noalias() = -lu.solve(d2 * y + d1_shifted * x);
    w.head(s) = a;
    w.tail(s) = x + sigma * a;
    // Classical Gram-Schmidt, twice: orthogonal to rounding.
    for (int pass = 0; pass < 2; ++pass) {
      coefficients.head(j + 1).noalias() = v.leftCols(j + 1).transpose() * w;
      w.noalias() -= v.leftCols(j + 1) * coefficients.head(j + 1);
      h.col(j).head(j + 1) += coefficients.head(j + 1);
    }
    h(j + 1, j) = w.norm();
    if (!std::isfinite(h(j + 1, j))) return false;
    if (h(j + 1, j) <= 1e-14 * h.col(j).head(j + 1).norm()) {  // an invariant subspace
      m = j + 1;
      break;
    }
    v.col(j + 1) = w / h(j + 1, j);
  }
  // Eigenvalues only: the residual test below needs one component of just `count` Ritz
  // vectors, which inverse iteration on the Hessenberg matrix gives for O(m^2) each, while
  // the Schur vectors and the back-substitution for all m vectors had been half of the Ritz
  // problem's cost.
  const Matrix hm = h.topLeftCorner(m, m);
  const Eigen::EigenSolver<Matrix> eigen(hm, /*computeEigenvectors=*/false);
  if (eigen.info() != Eigen::Success) return false;
  std::vector<std::complex<double>> ritz(eigen.eigenvalues().begin(), eigen.eigenvalues().end());
  std::sort(ritz.begin(), ritz.end(),
            [](const auto& x, const auto& y) { return std::abs(x) > std::abs(y); });
  if (static_cast<int>(ritz.size()) < count) return false;
  nearest->clear();
  const double beta = m < krylov ? 0.0 : h(m, m - 1);
  const double scale = hm.cwiseAbs().maxCoeff();
  Eigen::MatrixXcd shifted(m, m);
  Eigen::VectorXcd y(m);
  for (int k = 0; k < count; ++k) {
    const std::complex<double> theta = ritz[static_cast<size_t>(k)];
    // The Ritz vector y by two steps of inverse iteration: theta is an eigenvalue of H to
    // rounding, so from any start each step leaves the other eigenvectors' parts at about eps
    // over their gaps.
    shifted = hm.cast<std::complex<double>>();
    shifted.diagonal().array() -= theta;
    y.setOnes();
    if (!HessenbergInverseIteration(&shifted, 2, 1e-15 * scale, &y)) return false;
    // |A x - theta x| = beta |y_m| for the Ritz pair; mu = sigma + 1/theta moves by about
    // that over |theta|^2.
    const double residual = beta * std::abs(y[m - 1]);
    const std::complex<double> mu = sigma + 1.0 / theta;
    if (!(residual <= 1e-12 * std::norm(theta) * std::max(1.0, std::abs(mu)))) return false;
    nearest->push_back(mu);
  }
  return true;
}

}  // namespace

Vector HarmonicBalance::StateAtPhaseZero(const Vector& u, double omega) const {
  Vector x(2 * n_);
  for (int d = 0; d < n_; ++d) {
    x[d] = SeriesValue(u, d, 0.0);
    // dq/dtau = (omega / subharmonic) dq/dphi: the series is in harmonics of that frequency.
    x[n_ + d] = omega / options_.subharmonic * SeriesValue(u, d, 0.0, 1);
  }
  return x;
}

double HarmonicBalance::SeriesValue(const Vector& u, int dof, double phi, int derivative) const {
  const int m = 2 * harmonics_ + 1;
  const double* c = u.data() + dof * m;
  if (derivative <= 2) {
    double jet[3];
    SeriesJet(c, harmonics_, phi, jet);
    return jet[derivative];
  }
  double value = 0.0;
  Rotation e(phi);
  for (int k = 1; k <= harmonics_; ++k, e.Next()) {
    const double ck = e.c, sk = e.s;
    double kp = 1.0;
    for (int p = 0; p < derivative; ++p) kp *= k;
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

double HarmonicBalance::Refine(const Vector& u, int dof, int sample, int direction) const {
  // Newton on q' = 0 from the extreme sample (the parabola's vertex through it and its
  // neighbours), kept within one sample spacing of it.
  const Work& w = *work_;
  const double spacing = 2.0 * std::numbers::pi / samples_;
  const double start = sample * spacing;
  const double sample_value = w.q(dof, sample);
  const double offset = VertexOffset(w.q(dof, (sample + samples_ - 1) % samples_), sample_value,
                                     w.q(dof, (sample + 1) % samples_));
  double phi = start + offset * spacing;
  const double* c = u.data() + dof * (2 * harmonics_ + 1);
  double jet[3];
  for (int iteration = 0; iteration < 20; ++iteration) {
    SeriesJet(c, harmonics_, phi, jet);
    const double d1 = jet[1], d2 = jet[2];
    if (d2 == 0.0) break;
    const double step = d1 / d2;
    phi -= step;
    if (std::abs(phi - start) > 1.5 * spacing) return sample_value;
    if (std::abs(step) < kExtremumPhaseStep) {
      // The value after the step from the jet before it (Taylor, to q''' step^3 / 6): one
      // series evaluation less.
      const double refined = jet[0] - 0.5 * d1 * step;
      return direction > 0 ? std::max(refined, sample_value) : std::min(refined, sample_value);
    }
  }
  const double refined = SeriesValue(u, dof, phi);
  return direction > 0 ? std::max(refined, sample_value) : std::min(refined, sample_value);
}

int HarmonicBalance::num_monitors() const {
  return (model_.num_contacts() > 0 ? 1 : 0) + (options_.hill_harmonics > 0 ? 2 : 0);
}

MonitorKind HarmonicBalance::monitor_kind(int i) const {
  if (model_.num_contacts() > 0 && i == 0) return MonitorKind::kGrazing;
  return i == num_monitors() - 1 ? MonitorKind::kPeriodDoubling : MonitorKind::kStability;
}

void HarmonicBalance::Monitors(const Vector& u, double lambda, Vector* values) const {
  values->resize(num_monitors());
  int next = 0;
  if (model_.num_contacts() > 0) (*values)[next++] = MinGap(u);
  if (options_.hill_harmonics > 0) {
    const auto exponents = FloquetExponents(u, lambda);
    (*values)[next++] = exponents.empty() ? NAN : exponents.front().real();
    // prod (1 + rho_i) over the multipliers rho = exp(mu T): it changes sign where a real
    // multiplier passes -1 and heads for zero as a complex pair closes on -1 (|1 + rho|^2),
    // so the step guard slows down before a period doubling. The largest real part stays at
    // -zeta all along that approach (the pair keeps its modulus): a narrow 1:2 tongue had
    // been stepped over.
    const double period = 2.0 * std::numbers::pi * options_.subharmonic / OmegaAt(lambda);
    std::complex<double> product = 1.0;
    for (const auto& mu : exponents) product *= 1.0 + std::exp(mu * period);
    (*values)[next++] = exponents.empty() ? NAN : product.real();
  }
}

OrbitSummary HarmonicBalance::Summarize(const Vector& u, double lambda) const {
  const double omega = OmegaAt(lambda) / options_.subharmonic;
  Sample(u, omega, false);
  Work& w = *work_;
  OrbitSummary s;
  s.harmonics = harmonics_;
  s.samples = samples_;
  int j_min = 0, j_max = 0;
  for (int j = 1; j < samples_; ++j) {
    if (w.q(0, j) < w.q(0, j_min)) j_min = j;
    if (w.q(0, j) > w.q(0, j_max)) j_max = j;
  }
  s.eta_min = Refine(u, 0, j_min, -1);
  s.eta_max = Refine(u, 0, j_max, +1);
  s.amp_h1 = std::hypot(u[A(1)], u[B(1)]);
  if (affine_gaps_ && n_ == 1) {
    // One degree of freedom and gaps affine in it: each gap is least where q is least (or,
    // for a negative gradient, greatest), both just located.
    s.min_gap = INFINITY;
    for (int i = 0; i < model_.num_contacts(); ++i) {
      const double g = gap_gradient_(i, 0);
      s.min_gap = std::min(s.min_gap, gap_offset_[i] + g * (g >= 0.0 ? s.eta_min : s.eta_max));
    }
  } else {
    s.min_gap = model_.num_contacts() > 0 ? MinGapOfSamples(u, nullptr, nullptr) : INFINITY;
  }
  // Where every contact stays closed the load is smooth: its samples' mean is spectrally
  // accurate (and the switches' scan, 2 % of the benchmark curve, is skipped).
  double mean = 0.0, mean_square = 0.0;
  if (s.min_gap <= 0.0 && LoadMomentsAcrossSwitches(u, omega, &mean, &mean_square)) {
    s.mean_load = mean;
    s.ft_rms = std::sqrt(std::max(mean_square - mean * mean, 0.0));
  } else {
    for (int j = 0; j < samples_; ++j) mean += w.f(0, j);
    mean /= samples_;
    double variance = 0.0;
    for (int j = 0; j < samples_; ++j) variance += (w.f(0, j) - mean) * (w.f(0, j) - mean);
    s.mean_load = mean;
    s.ft_rms = std::sqrt(variance / samples_);
  }
  s.truncation_estimate = TruncationEstimate(u);
  return s;
}

void HarmonicBalance::AffineGapSeries(const Vector& u, int contact) const {
  Work& w = *work_;
  const int m = 2 * harmonics_ + 1;
  w.gap_series.setZero();
  for (int d = 0; d < n_; ++d) w.gap_series += gap_gradient_(contact, d) * u.segment(d * m, m);
  w.gap_series[0] += gap_offset_[contact];
}

double HarmonicBalance::AffineGapAtSample(int contact, int sample) const {
  double value = gap_offset_[contact];
  for (int d = 0; d < n_; ++d) value += gap_gradient_(contact, d) * work_->q(d, sample);
  return value;
}

bool HarmonicBalance::LoadMomentsAcrossSwitches(const Vector& u, double omega, double* mean,
                                                double* mean_square) const {
  // The uniform samples' mean is spectrally accurate for a smooth periodic load, but where a
  // contact opens the load jumps (the damping force, 2 zeta eta' at impact) and starts like
  // (phi - phi_switch)^(3/2): the samples' error is then O(1/N), 2e-5 in ft_rms at H = 128 to
  // 512 on an impacting orbit of sigma = 0.018, zeta = 0.005, where the orbit itself had
  // converged to 1e-8. Here the period is cut at the switches (the affine gaps' zeros, on
  // their series) and each piece integrated by mapped Gauss-Legendre panels: the series' own
  // accuracy.
  if (!affine_gaps_ || model_.num_contacts() == 0) return false;
  Work& w = *work_;
  const double period = 2.0 * std::numbers::pi, spacing = period / samples_;
  std::vector<double> switches;
  for (int i = 0; i < model_.num_contacts(); ++i) {
    AffineGapSeries(u, i);
    for (int j = 0; j < samples_; ++j) {
      const double g0 = AffineGapAtSample(i, j), g1 = AffineGapAtSample(i, (j + 1) % samples_);
      if ((g0 > 0.0) == (g1 > 0.0)) continue;
      // Newton on the series, kept inside the samples' bracket by bisection.
      double lo = j * spacing, hi = lo + spacing;
      double phi = lo + spacing * g0 / (g0 - g1);
      for (int iteration = 0; iteration < 60; ++iteration) {
        double jet[3];
        SeriesJet(w.gap_series.data(), harmonics_, phi, jet);
        ((jet[0] > 0.0) == (g0 > 0.0) ? lo : hi) = phi;
        const double step = jet[1] != 0.0 ? jet[0] / jet[1] : NAN;
        // 1e-13 in phase moves the load's integral by (its jump)^2 x 1e-13 at most. (Tested
        // before the bracket: an iterate on the root is also an end of it.)
        if (std::abs(step) <= 1e-13) {
          phi -= step;
          break;
        }
        const double next = phi - step;
        phi = next > lo && next < hi ? next : 0.5 * (lo + hi);
      }
      switches.push_back(phi);
    }
  }
  if (switches.empty()) return false;
  std::sort(switches.begin(), switches.end());
  // The series and its derivative at a phase, interpolated from their samples (w.q and
  // w.dq_dphi): they are trigonometric polynomials of degree H <= N/3, which 12-point Lagrange
  // interpolation on the uniform grid reproduces to about (2 pi H/N)^12/12! of their top
  // harmonics (1e-5 of those at N = 3H, 5e-7 at 4H; in contact loss they are ~1e-7). The
  // series evaluated at each node had cost O(H) a node, 28 % of a bouncing curve.
  constexpr int kStencil = 12;
  // 1 / prod_(k != i) (i - k) for the points 0..11.
  static const std::array<double, kStencil> kDenominator = [] {
    std::array<double, kStencil> d{};
    for (int i = 0; i < kStencil; ++i) {
      double product = 1.0;
      for (int k = 0; k < kStencil; ++k) {
        if (k != i) product *= i - k;
      }
      d[static_cast<size_t>(i)] = 1.0 / product;
    }
    return d;
  }();
  const auto interpolate = [&](double phi, double* q_at, double* v_at) {
    double lagrange[kStencil], left[kStencil], right[kStencil];
    int index[kStencil];
    const double position = phi / spacing;
    const double cell = std::floor(position);
    const int first = static_cast<int>(cell) - kStencil / 2 + 1;
    const double t = position - cell + kStencil / 2 - 1;  // in [5, 6): the stencil's middle
    // L_i(t) = prod_(m < i) (t - m) prod_(m > i) (t - m) / prod_(m != i) (i - m).
    left[0] = right[kStencil - 1] = 1.0;
    for (int i = 1; i < kStencil; ++i) left[i] = left[i - 1] * (t - (i - 1));
    for (int i = kStencil - 2; i >= 0; --i) right[i] = right[i + 1] * (t - (i + 1));
    for (int i = 0; i < kStencil; ++i) {
      lagrange[i] = left[i] * right[i] * kDenominator[static_cast<size_t>(i)];
    }
    // The stencil's samples, wrapped around the period only near its ends.
    const bool inside = first >= 0 && first + kStencil <= samples_;
    for (int i = 0; i < kStencil; ++i) {
      index[i] = inside ? first + i : ((first + i) % samples_ + samples_) % samples_;
    }
    for (int d = 0; d < n_; ++d) {
      double value = 0.0, slope = 0.0;
      for (int i = 0; i < kStencil; ++i) {
        value += lagrange[i] * w.q(d, index[i]);
        slope += lagrange[i] * w.dq_dphi(d, index[i]);
      }
      q_at[d] = value;
      v_at[d] = omega * slope;
    }
  };
  // Gauss nodes, twelve per three periods of the H-th harmonic, near the switches (all of a
  // short piece): with the summed middles, ft_rms within 4e-12 of ten nodes per period
  // throughout on the rig's impacting orbits, 1.6e-10 of twelve over a bouncing curve (Gauss
  // throughout at this density: 2e-11 and 7e-10). A piece in flight, where the model's force
  // vanishes (Oscillator::IsForceFree), adds nothing.
  constexpr double kWavesPerPanel = 3.0;
  static const QuadratureRule rule = GaussLegendre(12);
  // Samples kept between a switch and the summed middle of its piece, and the end
  // corrections' order: their error is about h^r f^(r) at the middle's ends, where
  // f^(r) ~ (k h)^(3/2 - r) at k samples from the switch: h^(3/2) k^(-13/2) for r = 8, 1.4e-10
  // at k = 12 and N = 512 (h = 0.012).
  constexpr int kMargin = 12, kGregoryOrder = 8;
  static const std::vector<double> gregory = GregoryEndWeights(kGregoryOrder);
  double sampled_sum = 0.0, sampled_square = 0.0;
  std::vector<double> phase, weight;
  Vector q_middle(n_), v_middle(n_);
  for (size_t k = 0; k < switches.size(); ++k) {
    const double a = switches[k];
    const double b = k + 1 < switches.size() ? switches[k + 1] : switches[0] + period;
    if (!(b > a)) continue;
    interpolate(0.5 * (a + b), q_middle.data(), v_middle.data());
    const ContactState middle = model_.StateAt(q_middle, v_middle);
    if (model_.IsForceFree(middle)) {
      // In flight at its middle, and at every sample inside it (a closing between two samples
      // would have left its switches unseen, and its load in this piece).
      bool flight = true;
      for (int j = static_cast<int>(std::ceil(a / spacing));
           flight && j <= static_cast<int>(std::floor(b / spacing)); ++j) {
        const int sample = j % samples_;
        for (int i = 0; i < model_.num_contacts() && flight; ++i) {
          flight = (AffineGapAtSample(i, sample) < 0.0) == (((middle >> i) & 1u) != 0);
        }
      }
      if (flight) continue;
    }
    const auto gauss = [&](double from, double to) {
      const int panels = std::max(
          1, static_cast<int>(std::ceil((to - from) * harmonics_ / (kWavesPerPanel * period))));
      AppendMappedPanels(rule, from, to, panels, &phase, &weight);
    };
    // The piece's middle, kMargin samples or more from either switch, is smooth: its samples
    // of the load are summed by the trapezoidal rule with Gregory's end corrections; only the
    // ends, where the load starts like (phi - phi_switch)^(3/2), take Gauss nodes.
    const int first = static_cast<int>(std::ceil(a / spacing)) + kMargin;
    const int last = static_cast<int>(std::floor(b / spacing)) - kMargin;
    if (last - first < 2 * kGregoryOrder) {
      gauss(a, b);
      continue;
    }
    gauss(a, first * spacing);
    gauss(last * spacing, b);
    for (int j = first; j <= last; ++j) {
      const int from_end = std::min(j - first, last - j);
      const double factor = from_end < kGregoryOrder ? gregory[static_cast<size_t>(from_end)] : 1.0;
      const double load = w.f(0, j % samples_);
      sampled_sum += factor * spacing * load;
      sampled_square += factor * spacing * load * load;
    }
  }
  const Eigen::Index count = static_cast<Eigen::Index>(phase.size());
  Matrix q(n_, count), v(n_, count), f(n_, count);
  for (Eigen::Index j = 0; j < count; ++j) {
    interpolate(phase[static_cast<size_t>(j)], &q(0, j), &v(0, j));  // column j: contiguous
  }
  model_.NaturalForceSamples(q, v, &f, nullptr, nullptr, &w.force_scratch);
  double sum = 0.0, sum_square = 0.0;
  for (Eigen::Index j = 0; j < count; ++j) {
    sum += weight[static_cast<size_t>(j)] * f(0, j);
    sum_square += weight[static_cast<size_t>(j)] * f(0, j) * f(0, j);
  }
  *mean = (sum + sampled_sum) / period;
  *mean_square = (sum_square + sampled_square) / period;
  return std::isfinite(*mean) && std::isfinite(*mean_square);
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
    Rotation e(phi);
    for (int k = 1; k <= harmonics_; ++k, e.Next()) {
      row[A(k)] = g * e.c;
      row[B(k)] = g * e.s;
    }
  }
  gradient_p->setZero(2);
  return true;
}

double HarmonicBalance::MinGap(const Vector& u, double* phase, int* contact) const {
  if (model_.num_contacts() == 0) return INFINITY;
  SamplePositions(u);
  return MinGapOfSamples(u, phase, contact);
}

// The least gap of the orbit whose positions w.q holds (sampled from u), in the work's
// buffers: monitors and summaries ask at every point, and had allocated five vectors each.
double HarmonicBalance::MinGapOfSamples(const Vector& u, double* phase, int* contact) const {
  Work& w = *work_;
  const double spacing = 2.0 * std::numbers::pi / samples_;
  const int m = 2 * harmonics_ + 1;
  double min_gap = INFINITY;
  const bool affine = affine_gaps_;  // a local: loop-invariant to the compiler
  for (int i = 0; i < model_.num_contacts(); ++i) {
    // Gap i along the orbit: at a sample (positions in w.q), and its value and first two
    // phase derivatives at phi. Affine gaps, offset_i + sum_d G_id q_d(phi), are a Fourier
    // series themselves: no model call per sample or iteration.
    if (affine) AffineGapSeries(u, i);
    const auto sample_gap = [&](int j) {
      if (affine) return AffineGapAtSample(i, j);
      w.qj = w.q.col(j);  // into the work vector: no temporary per sample
      model_.Gaps(w.qj, &w.gaps, nullptr);
      return w.gaps[i];
    };
    const auto gap_jet = [&](double phi, double jet[3]) {
      if (affine) {
        SeriesJet(w.gap_series.data(), harmonics_, phi, jet);
        return;
      }
      for (int d = 0; d < n_; ++d) {
        double q_jet[3];
        SeriesJet(u.data() + d * m, harmonics_, phi, q_jet);
        w.jet_q[d] = q_jet[0];
        w.jet_dq[d] = q_jet[1];
        w.jet_d2q[d] = q_jet[2];
      }
      model_.Gaps(w.jet_q, &w.gaps, &w.gap_gradient);
      jet[0] = w.gaps[i];
      jet[1] = w.gap_gradient.row(i).dot(w.jet_dq);
      jet[2] = w.gap_gradient.row(i).dot(w.jet_d2q);
    };
    int best = 0;
    double best_gap = INFINITY;
    if (affine && n_ == 1) {
      // One dof: the gap's least sample is q's least (or, for a negative gradient, largest),
      // found by Eigen's index reduction over the contiguous row, without the gap's lambda
      // per sample (the loop below had been 1 % of the benchmark curve's instructions). The
      // same sample, but where two samples' gaps tie to rounding and their q do not.
      const Eigen::Map<const Vector> q(w.q.data(), samples_);
      const double g = gap_gradient_(i, 0);
      Eigen::Index j = 0;
      if (g >= 0.0) {
        q.minCoeff(&j);
      } else {
        q.maxCoeff(&j);
      }
      best = static_cast<int>(j);
      best_gap = sample_gap(best);
    } else {
      for (int j = 0; j < samples_; ++j) {
        const double value = sample_gap(j);
        if (value < best_gap) {
          best_gap = value;
          best = j;
        }
      }
    }
    // Newton on d gap / d phi = 0 along the series, from the parabola's vertex through the
    // least sample and its neighbours; the value after a last step below kExtremumPhaseStep
    // from the jet before it (as in Refine).
    double phi = (best + VertexOffset(sample_gap((best + samples_ - 1) % samples_), best_gap,
                                      sample_gap((best + 1) % samples_))) *
                 spacing;
    double jet[3];
    bool converged = false;
    for (int iteration = 0; iteration < 20; ++iteration) {
      gap_jet(phi, jet);
      if (jet[2] <= 0.0) break;
      const double step = jet[1] / jet[2];
      phi -= step;
      if (std::abs(phi - best * spacing) > 1.5 * spacing) break;
      if (std::abs(step) < kExtremumPhaseStep) {
        jet[0] -= 0.5 * jet[1] * step;
        converged = true;
        break;
      }
    }
    if (!converged) gap_jet(phi, jet);
    const double located = std::min(jet[0], best_gap);
    if (located < min_gap) {
      min_gap = located;
      if (phase != nullptr) *phase = jet[0] <= best_gap ? phi : best * spacing;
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
    // sqrt, not hypot (20 ns a call here against 3; 1 % of a curve's time): harmonics'
    // amplitudes lie far from overflow.
    const auto amplitude = [&](int k) {
      return k >= 1 ? std::sqrt(c[A(k)] * c[A(k)] + c[B(k)] * c[B(k)]) : 0.0;
    };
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

double HarmonicBalance::AliasEstimate(const Vector& u, double omega, int harmonics,
                                      int samples) const {
  // The messages only when they are needed: adaptation asks at every point.
  if (u.size() != num_unknowns()) {
    RequireArgument(false, "AliasEstimate: u has size " + std::to_string(u.size()) +
                               ", the problem " + std::to_string(num_unknowns()) + " unknowns");
  }
  if (harmonics < 1 || samples < 3 * harmonics) {
    RequireArgument(false, "AliasEstimate: samples = " + std::to_string(samples) +
                               " must be >= " + std::to_string(3 * std::max(harmonics, 1)) +
                               " (3 per harmonic)");
  }
  Work& w = *work_;
  const bool without_velocity = Sample(u, omega > 0.0 ? omega : 1.0, false, true);
  if (!without_velocity && !(omega > 0.0)) return INFINITY;
  // An open contact: the clamped q's kinks alias as well, which the force's spectrum alone
  // does not show (the switched force's jumps had kept N at the safe count there).
  if (w.clamped_now) return INFINITY;
  RealFft& fft = *ffts_.at(samples_);
  auto spectrum = fft.spectrum();
  auto real = fft.real();
  const double scale = 2.0 / samples_;
  const auto amplitude = [&](int k) { return scale * std::abs(spectrum[static_cast<size_t>(k)]); };
  // Neighbours in pairs: orbits with only odd (or only even) harmonics stay honest.
  const auto pair = [&](int k) { return std::max(amplitude(k), amplitude(k - 1)); };
  const int source = samples - harmonics;
  // Extrapolation reads two harmonics above H: `top` a little below N / 2, where the value
  // computed with N samples is aliased by harmonic N - top, about r^6 of it (12 % at the
  // benchmark curve's hardest orbit), and `low` eight below.
  const int top = samples_ / 2 - 3;
  const int low = std::max(harmonics_ + 2, top - 8);
  if (source + 1 > samples_ / 2 - 1 && top <= low) return INFINITY;
  double estimate = 0.0;
  for (int d = 0; d < n_; ++d) {
    RowIntoSamples(w.f, d, real);
    fft.Forward();
    double value;
    if (source + 1 <= samples_ / 2 - 1) {
      value = std::max(pair(source), pair(source + 1));
    } else {
      // As C k^(-5/2) r^k, the Hertz force's own decay (its 3/2-power branch point lies off
      // the real axis): 8 % high at the benchmark curve's hardest orbit, where a geometric
      // extrapolation was 2.9x low. Fitted at two harmonics, the form errs high for every
      // decay C k^b r^k with b > -5/2 (docs/theory.md).
      const auto scaled = [&](int k) { return pair(k) * std::pow(k, 2.5); };
      const double high_value = scaled(top), low_value = scaled(low);
      double rho = 1.0;
      if (low_value > 0.0) rho = std::min(1.0, std::pow(high_value / low_value, 1.0 / (top - low)));
      value = pair(top) * std::pow(static_cast<double>(top) / source, 2.5) *
              std::pow(rho, source - top);
    }
    estimate = std::max(estimate, value);
  }
  return std::isfinite(estimate) ? estimate : INFINITY;
}

int HarmonicBalance::coupled_unknowns(double lambda) const {
  if (n_ != 1 || options_.coupled_harmonics == 0) return num_unknowns();
  // Harmonic k's diagonal is about 1 - (k omega / subharmonic)^2: decoupled only where that
  // is at least 15 in magnitude, far above the force's coupling (dF/deta's harmonics, O(1)).
  const double base = OmegaAt(lambda) / options_.subharmonic;
  const double guard = base > 0.0 ? std::ceil(4.0 / base) : INFINITY;
  const double kept = std::max(static_cast<double>(options_.coupled_harmonics), guard);
  if (!(kept < harmonics_)) return num_unknowns();
  return 2 * static_cast<int>(kept) + 1;
}

bool HarmonicBalance::Adapt(const Vector& u, double lambda, AdaptPurpose purpose) {
  const auto [harmonics, samples] = AdaptedDiscretisation(u, lambda, purpose);
  if (harmonics == harmonics_ && samples == samples_) return false;
  SetHarmonics(harmonics, samples);
  return true;
}

bool HarmonicBalance::WouldAdapt(const Vector& u, double lambda) const {
  return AdaptedDiscretisation(u, lambda, AdaptPurpose::kBranchPoint) !=
         std::make_pair(harmonics_, samples_);
}

std::pair<int, int> HarmonicBalance::AdaptedDiscretisation(const Vector& u, double lambda,
                                                           AdaptPurpose purpose) const {
  if (!options_.adaptive) return {harmonics_, samples_};
  const int harmonics = AdaptedHarmonics(u, purpose);
  const int safe = SamplesFor(harmonics, options_.samples_per_harmonic);
  const int lean = options_.lean_samples_per_harmonic > 0
                       ? SamplesFor(harmonics, options_.lean_samples_per_harmonic)
                       : safe;
  if (lean >= safe) return {harmonics, safe};
  const double omega = parameter_ == Parameter::kOmega ? lambda : load_.omega;
  AliasMemo& memo = alias_memo_;
  if (!(memo.omega == omega && memo.harmonics == harmonics && memo.samples == lean &&
        memo.read_at == samples_ && memo.u.size() == u.size() && memo.u == u)) {
    memo = AliasMemo{u, omega, harmonics, lean, samples_, AliasEstimate(u, omega, harmonics, lean)};
  }
  const double alias = memo.value;
  // Keeping the lean count asks for less than switching to it: no back and forth.
  const double limit =
      (samples_ == lean ? kAliasKeep : kAliasSwitch) * options_.truncation_tolerance;
  int samples = alias <= limit ? lean : safe;
  // An event point is never coarsened (see AdaptedHarmonics).
  if (purpose == AdaptPurpose::kEventPoint) samples = std::max(samples, samples_);
  return {harmonics, samples};
}

int HarmonicBalance::AdaptedHarmonics(const Vector& u, AdaptPurpose purpose) const {
  if (!options_.adaptive) return harmonics_;
  double rho = 1.0;
  const double estimate = TruncationEstimate(u, &rho);
  // An event point is refined like a branch point but never coarsened (it may be the hardest
  // orbit of its segment, and it is located on the segment's discretisation).
  const bool event = purpose == AdaptPurpose::kEventPoint;
  // Nor where the contact opens: the estimate (the first omitted harmonic) understates an
  // algebraic tail, and at the looser path tolerance harmonic balance's branch at sigma =
  // 0.018, zeta = 0.005 folded twice within 1.7e-4 deep in contact loss (eta_min = -4.64),
  // where the exact branch folds once: jumps reported the second fold as its jump up.
  // (The series' amplitudes summed bound its swing: within that of the mean no orbit opens, and
  // the least gap's Newton is saved at most points.)
  const auto opens = [&] {
    if (!clamped_damping_) return false;
    double swing = 0.0;
    for (int k = 1; k <= harmonics_; ++k) swing += std::sqrt(u[A(k)] * u[A(k)] + u[B(k)] * u[B(k)]);
    return contact_side_ * (u[0] - contact_position_) <= swing && MinGap(u) < 0.0;
  };
  const bool loose = !event && options_.path_truncation_tolerance != 0.0 && !opens();
  const double tolerance =
      loose ? options_.path_truncation_tolerance : options_.truncation_tolerance;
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
  // A start below min_harmonics (asked for explicitly) is the floor instead.
  target = std::clamp(target, std::min(options_.min_harmonics, options_.harmonics),
                      options_.max_harmonics);
  return std::abs(target - harmonics_) < std::max(2, harmonics_ / 8) ? harmonics_ : target;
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
  std::vector<double> key(u.data(), u.data() + u.size());
  key.push_back(lambda);
  if (const auto found = exponents_.find(key); found != exponents_.end()) return found->second;
  std::vector<std::complex<double>> exponents = HillExponents(u, lambda);
  constexpr size_t kMaxKept = 2048;
  if (exponents_.size() >= kMaxKept) exponents_.clear();
  exponents_.emplace(std::move(key), exponents);
  return exponents;
}

std::vector<std::complex<double>> HarmonicBalance::HillExponents(const Vector& u,
                                                                 double lambda) const {
  const double omega = OmegaAt(lambda) / options_.subharmonic;  // the series' base frequency
  const int hh = std::min(options_.hill_harmonics, harmonics_);
  const int mh = 2 * hh + 1;
  const int size = n_ * mh;
  // Only the truncation's blocks: at H = 128 the whole Jacobian (twice 257 x 257 per dof
  // pair) had cost more than the eigenproblem.
  Matrix jacobian, velocity_jacobian;
  if (!EvaluateParts(u, OmegaAt(lambda), ScaleAt(lambda), nullptr, &jacobian, nullptr, nullptr,
                     &velocity_jacobian, hh)) {
    return {};
  }
  // Perturbations e^{mu tau} z(tau) with z periodic: (J + mu D1 + mu^2 D2) z = 0 on the
  // harmonics up to hh, D1 = 2 omega M (x) D + T(df/dv), D2 = M (x) I.
  // The truncated Jacobians are J and T(df/dv) on those harmonics already.
  const Matrix d0 = std::move(jacobian);
  Matrix d1 = std::move(velocity_jacobian), d2 = Matrix::Zero(size, size);
  for (int d = 0; d < n_; ++d) {
    for (int l = 0; l < n_; ++l) {
      for (int i = 0; i < mh; ++i) d2(d * mh + i, l * mh + i) = mass_(d, l);
      for (int k = 1; k <= hh; ++k) {
        d1(d * mh + B(k), l * mh + A(k)) -= 2.0 * omega * k * mass_(d, l);
        d1(d * mh + A(k), l * mh + B(k)) += 2.0 * omega * k * mass_(d, l);
      }
    }
  }
  const int wanted = 2 * n_;
  // Exponents that differ by a multiple of i omega are one multiplier. Near a period doubling
  // a negative multiplier shows as the pair re +- i omega/2, both of the smallest |Im|: keep one.
  const auto same_multiplier = [&](std::complex<double> a, std::complex<double> b) {
    const double turns = (a.imag() - b.imag()) / omega;
    return std::abs(a.real() - b.real()) <= 1e-6 * (1.0 + std::abs(a.real())) &&
           std::abs(turns - std::round(turns)) < 1e-6 && std::round(turns) != 0.0;
  };
  const auto select = [&](std::vector<std::complex<double>> all) {
    std::sort(all.begin(), all.end(), [](const auto& x, const auto& y) {
      return std::abs(x.imag()) < std::abs(y.imag());
    });
    std::vector<std::complex<double>> chosen;
    for (const auto& candidate : all) {
      if (static_cast<int>(chosen.size()) == wanted) break;
      if (std::none_of(chosen.begin(), chosen.end(),
                       [&](const auto& c) { return same_multiplier(candidate, c); })) {
        chosen.push_back(candidate);
      }
    }
    std::sort(chosen.begin(), chosen.end(),
              [](const auto& x, const auto& y) { return x.real() > y.real(); });
    return chosen;
  };
  if (options_.hill_method == HillMethod::kShiftInvert) {
    std::vector<std::complex<double>> nearest;
    bool attempted = false;
    if (NearestHillExponents(d0, d1, d2, omega, 2 * wanted, &nearest, &attempted)) {
      std::vector<std::complex<double>> chosen = select(nearest);
      // The representatives (|Im| <= omega/2) of every multiplier must be among them.
      const bool complete =
          static_cast<int>(chosen.size()) == wanted &&
          std::all_of(chosen.begin(), chosen.end(), [&](const auto& mu) {
            return std::abs(mu.imag()) <= 0.5 * omega * (1.0 + 1e-6);
          });
      if (complete) return chosen;
    }
    if (attempted) ++hill_fallbacks_;
  }
  const Eigen::PartialPivLU<Matrix> d2_lu(d2);
  Matrix companion = Matrix::Zero(2 * size, 2 * size);
  companion.topRightCorner(size, size).setIdentity();
  companion.bottomLeftCorner(size, size) = -d2_lu.solve(d0);
  companion.bottomRightCorner(size, size) = -d2_lu.solve(d1);
  const Eigen::EigenSolver<Matrix> eigen(companion, false);
  if (eigen.info() != Eigen::Success) return {};
  return select(std::vector<std::complex<double>>(eigen.eigenvalues().data(),
                                                  eigen.eigenvalues().data() + 2 * size));
}

}  // namespace hertzcont
