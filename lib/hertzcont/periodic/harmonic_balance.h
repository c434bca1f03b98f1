#pragma once
/// Periodic orbits of an Oscillator under a HarmonicLoad by harmonic balance with alternating
/// frequency-time (AFT): q(tau) = c0 + sum_{k=1..H} a_k cos(k phi) + b_k sin(k phi), phi = omega
/// tau, for each degree of freedom. The residual is the Galerkin projection of
/// M q'' + f(q, q') - g on the basis, f sampled at N points in time. It is a
/// ContinuationProblem in lambda = omega or lambda = forcing scale (sigma).
#include <complex>
#include <map>
#include <memory>
#include <string>
#include <utility>
#include <vector>

#include "hertzcont/continuation/continuation_problem.h"
#include "hertzcont/fourier/real_fft.h"
#include "hertzcont/model/oscillator.h"
#include "hertzcont/periodic/two_parameter.h"

namespace hertzcont {

enum class HillMethod { kShiftInvert, kDense };

struct HarmonicBalanceOptions {
  int harmonics{12};            ///< H at the start
  /// Adaptation never goes below (nor below `harmonics`, if that is smaller: a start asked
  /// for explicitly is kept as the floor). The truncation estimate reads the decay from harmonic H/2
  /// to H; at H = 4 that was too short a run: on sigma = 0.008, zeta = 0.005 a point with an
  /// estimate of 8.7e-10 was 9.1e-9 off in eta_min (H = 128 reference). From H = 6 up the
  /// errors stayed below the estimate there (max 1.9e-10 along that curve).
  int min_harmonics{6};
  /// nor above: an orbit that loses contact converges only algebraically in H (the damping
  /// force switches off in flight), and a dense Newton step costs O(H^3) (shooting is the
  /// method of record there).
  int max_harmonics{128};
  /// Time samples N: the smallest power of two >= samples_per_harmonic * H (and >= 16). The
  /// 3/2-power force is not polynomial, so some aliasing is unavoidable; 4 per harmonic keeps
  /// it below the truncation error of a smooth orbit (aliases come from harmonics >= N - H).
  int samples_per_harmonic{4};
  /// With `adaptive`, the fewer samples per harmonic (>= 3; 0: none) used where the force's
  /// spectrum shows its aliases to be negligible. The retained harmonics' aliases come from
  /// force harmonics >= N - H: that one, read or extrapolated from the force sampled at the
  /// current N, must stay below a tenth of truncation_tolerance (a hundredth to switch to the
  /// fewer samples). Near grazing the force's kink keeps its spectrum high, and N stays at
  /// samples_per_harmonic's. On the benchmark curve: 8 % fewer instructions, the same folds to
  /// 2e-13 (tests/periodic/frequency_response_test.cc).
  int lean_samples_per_harmonic{3};
  /// Adapt H along the branch so that the estimated truncation error stays near the tolerance.
  bool adaptive{true};
  /// Where the contact opens, a damping that acts only in contact
  /// (Oscillator::DampingOnlyInContact) as damping x d/dt of q clamped where the gap closes,
  /// continuous in the orbit. false: the switched force sampled itself, the plain
  /// alternating frequency-time scheme, whose samples jump as the orbit moves (for
  /// comparison; on an impacting orbit its eta_min errs 1.1e-4 at H = 256 against 8.5e-8).
  bool clamped_contact_damping{true};
  /// Target of the truncation estimate: amplitude of the first omitted harmonic, predicted
  /// from the observed geometric decay of the last harmonics. At 1e-9 the benchmark curve's
  /// eta_min, eta_max and ft_rms are within 1.3e-9 of their H = 128 values at every point and
  /// its folds within 1e-13 (tests/periodic/frequency_response_test.cc).
  double truncation_tolerance{1e-9};
  /// The branch's points' own target when only its events are wanted (0: the same): events
  /// (folds, grazing, ...) are still refined to truncation_tolerance, but the path to them
  /// runs at fewer harmonics. `hertzcont jumps` traces at 100 x its tolerance.
  double path_truncation_tolerance{0.0};
  /// Harmonics whose Jacobian coupling the continuation's factorisations keep, one dof only
  /// (0: all). Above them, and above 4 / omega (where 1 - k^2 omega^2 stays far from zero),
  /// each harmonic's rows keep only their own 2 x 2 block (ContinuationProblem::
  /// coupled_unknowns): a factorisation at H = 20 costs one at H = 8, at H = 128 one at 8.
  /// Measured on the benchmark curve and on the rig's in contact loss (H = 128): the chord
  /// steps' contractions are those of the exact factorisation to the printed digit from 6 up;
  /// whole curves at 8 take 3.2 % (benchmark) and 3.4 % (rig) fewer instructions than at 12.
  int coupled_harmonics{8};
  /// Harmonics of the Hill matrix for stability (0: no stability monitor). Capped at H.
  int hill_harmonics{24};
  /// How the Hill matrix's exponents are found: the few nearest zero by shift-invert Arnoldi
  /// (falling back to the whole spectrum when they do not converge), or the whole spectrum
  /// of its companion linearisation (O((4 hill_harmonics)^3): ~4 ms per orbit at 24).
  HillMethod hill_method{HillMethod::kShiftInvert};
  /// The series is in harmonics of omega / subharmonic (2: the period-doubled orbits of a
  /// 1:2 subharmonic resonance); the forcing sits at harmonic `subharmonic`. H, min_harmonics
  /// and hill_harmonics count harmonics of that base frequency.
  int subharmonic{1};
  /// FFTW plans shared with other problems (none: this problem plans its own). A study that
  /// traces many curves gives them one cache and plans each sample count once.
  std::shared_ptr<FftPlans> fft_plans;

  bool IsValid(std::string* why) const;
};

/// The quantities SPEC.md reports for an orbit (response coordinate: degree of freedom 0).
struct OrbitSummary {
  double eta_min{}, eta_max{};  ///< extrema of q[0], located on the Fourier series
  double amp_h1{};              ///< fundamental amplitude of q[0]
  double ft_rms{};              ///< rms of the fluctuating part of f[0] (the contact load)
  double mean_load{};           ///< mean of f[0]; 1 on any periodic orbit of the Hertz model
  double min_gap{};             ///< smallest gap over the orbit (< 0: contact loss)
  double truncation_estimate{}; ///< estimated amplitude of the first omitted harmonic
  int harmonics{};
  int samples{};  ///< time samples N (0: not harmonic balance)
};

class HarmonicBalance final : public ContinuationProblem, public TwoParameterPeriodic {
 public:
  enum class Parameter {
    kOmega,         ///< lambda = omega; load.omega is ignored
    kForcingScale,  ///< lambda scales load.amplitude (sigma for the Hertz load); omega fixed
  };

  /// The model must outlive this object. Throws std::invalid_argument on invalid options or
  /// a load that does not match the model.
  HarmonicBalance(const Oscillator& model, const HarmonicLoad& load,
                  const HarmonicBalanceOptions& options = {}, Parameter parameter = Parameter::kOmega);
  ~HarmonicBalance() override;

  int harmonics() const { return harmonics_; }
  int num_samples() const { return samples_; }
  int num_dofs() const { return n_; }
  /// Sets H and N (0: samples_per_harmonic's count; a point's own is its discretisation);
  /// vectors of the old size can be carried over with Remap().
  void SetHarmonics(int harmonics, int samples = 0);
  /// The time samples N.
  int discretisation() const override { return samples_; }

  int num_unknowns() const override { return n_ * (2 * harmonics_ + 1); }
  /// An FFT pair and the force samples, against the O(H^2) Jacobian fill and O(H^3) LU.
  bool CheapResidual() const override { return true; }
  int coupled_unknowns(double lambda) const override;
  bool Evaluate(const Vector& u, double lambda, Vector* residual, Matrix* jacobian_u,
                Vector* jacobian_lambda) const override;

  /// The residual at (omega, scale) regardless of the continuation parameter.
  bool EvaluateAt(const Vector& u, double omega, double scale, Vector* residual,
                  Matrix* jacobian_u, Matrix* jacobian_p) const override;
  /// Located on the series; its gradient in (omega, scale) is zero (the series is in phase).
  bool LeastGapAt(const Vector& u, double omega, double scale, double* gap, Vector* gradient_u,
                  Vector* gradient_p) const override;
  bool AdaptOrbit(const Vector& u, AdaptPurpose purpose) override { return Adapt(u, 0.0, purpose); }
  Vector RemapOrbit(const Vector& v) const override { return Remap(v); }

  /// Monitors: 0 the smallest gap over the orbit (contacts only), then (when hill_harmonics
  /// > 0) the largest real part of the Floquet exponents and prod (1 + multiplier), which
  /// changes sign at a period doubling.
  int num_monitors() const override;
  MonitorKind monitor_kind(int i) const override;
  void Monitors(const Vector& u, double lambda, Vector* values) const override;

  /// Event points are refined like branch points but never coarsened.
  bool Adapt(const Vector& u, double lambda,
             AdaptPurpose purpose = AdaptPurpose::kBranchPoint) override;
  Vector Remap(const Vector& v) const override;
  bool WouldAdapt(const Vector& u, double lambda) const override;

  /// Harmonics of the linearised response about the static state q_static: a starting guess.
  Vector LinearGuess(const Vector& q_static, double lambda) const;
  /// Frequency and forcing at a given lambda.
  double OmegaAt(double lambda) const;
  double ScaleAt(double lambda) const;
  /// The orbit's summary quantities.
  OrbitSummary Summarize(const Vector& u, double lambda) const;
  /// Floquet exponents by Hill's method: the 2 n eigenvalues of the Hill matrix with the
  /// smallest |Im|, sorted by decreasing real part. Multipliers over the orbit's period are
  /// exp(mu 2 pi subharmonic / omega).
  std::vector<std::complex<double>> FloquetExponents(const Vector& u, double lambda) const;
  /// Times the shift-invert Hill path was tried and fell back to the whole spectrum (a
  /// diagnostic: small Hill matrices go to the whole spectrum directly and are not counted).
  int hill_fallbacks() const { return hill_fallbacks_; }
  /// Estimated truncation error (see truncation_tolerance) and the decay ratio per harmonic.
  double TruncationEstimate(const Vector& u, double* decay = nullptr) const;
  /// Amplitude of the force's harmonic N' - H' on the orbit u (the current discretisation):
  /// the nearest of the aliases a discretisation with H' harmonics and N' samples folds onto
  /// its retained harmonics. Read from the force sampled at the current N, or extrapolated
  /// from two of its harmonics below N / 2 when N' - H' lies beyond (docs/theory.md, section
  /// 6). omega <= 0: unknown (infinite unless the force sampled does not depend on the
  /// velocity). Throws std::invalid_argument unless samples >= 3 harmonics >= 3 and u has
  /// the current size.
  double AliasEstimate(const Vector& u, double omega, int harmonics, int samples) const;
  /// q[dof] and its phi-derivatives at phase phi from the series.
  double SeriesValue(const Vector& u, int dof, double phi, int derivative = 0) const;
  /// The state (q, q') at tau = 0 of the orbit u (at the current H) under frequency omega:
  /// shooting's unknowns.
  Vector StateAtPhaseZero(const Vector& u, double omega) const;

 private:
  struct Work;
  // The harmonics and samples Adapt would choose at u (the current ones when it would keep
  // them).
  std::pair<int, int> AdaptedDiscretisation(const Vector& u, double lambda,
                                            AdaptPurpose purpose) const;
  int AdaptedHarmonics(const Vector& u, AdaptPurpose purpose) const;
  // Fills the q, q' and force samples, and the force Jacobians' samples when asked. With
  // damping_apart, where every gap is positive and the model declares its closed-contact
  // damping, it samples q alone and the force without damping (v = 0), and returns true: the
  // caller adds the damping in the frequency domain. So it does where a contact opens, for a
  // model whose damping acts only in contact (clamped_damping_): Work::clamped then holds q
  // clamped where the gap closes, whose derivative times the damping is the damping force, and
  // Work::clamped_now is set.
  bool Sample(const Vector& u, double omega, bool with_jacobians, bool damping_apart = false) const;
  // Fills the q samples only.
  void SamplePositions(const Vector& u) const;
  // The extreme (direction > 0: greatest) of q_dof near the extreme sample `sample` of the
  // positions sampled last.
  double Refine(const Vector& u, int dof, int sample, int direction) const;
  // FloquetExponents without the cache.
  std::vector<std::complex<double>> HillExponents(const Vector& u, double lambda) const;
  // velocity_jacobian (with jacobian_u): T(df/dv) alone, without the derivative operator,
  // which Hill's method needs. jacobian_harmonics (0: H): the Jacobians only for the
  // harmonics up to it, each degree of freedom's block of size 2 jacobian_harmonics + 1
  // (the same entries as the full Jacobian's leading blocks, which Hill's method truncates to).
  bool EvaluateParts(const Vector& u, double omega, double scale, Vector* residual,
                     Matrix* jacobian_u, Vector* d_omega, Vector* d_scale,
                     Matrix* velocity_jacobian = nullptr, int jacobian_harmonics = 0) const;
  // Smallest gap over the orbit, located on the series (needs positions only), with the phase
  // and the contact where it is reached.
  double MinGap(const Vector& u) const;
  double MinGap(const Vector& u, double* phase, int* contact) const;
  double MinGapOfSamples(const Vector& u, double* phase, int* contact) const;
  // Affine gaps (affine_gaps_): contact i's gap as a Fourier series, into w.gap_series, and at
  // a sample of the positions w.q holds.
  void AffineGapSeries(const Vector& u, int contact) const;
  double AffineGapAtSample(int contact, int sample) const;
  // The contact load's mean and mean square over the period, integrated piecewise between the
  // switches where a contact opens (w.q and w.dq_dphi holding u's samples: Sample without the
  // damping taken apart); false without switches.
  bool LoadMomentsAcrossSwitches(const Vector& u, double omega, double* mean,
                                 double* mean_square) const;

  const Oscillator& model_;
  HarmonicLoad load_;
  HarmonicBalanceOptions options_;
  Parameter parameter_;
  int n_;
  Matrix mass_;
  int harmonics_ = 0;
  int samples_ = 0;
  // Gaps affine in q (Oscillator::AffineGaps): offset + gradient q.
  bool affine_gaps_ = false;
  Vector gap_offset_;
  Matrix gap_gradient_;
  // Oscillator::ClosedContactDamping declared (and gaps affine). The matrix itself is asked
  // for at each evaluation: solvers change a model's damping under it (fold loci in zeta).
  bool closed_damping_ = false;
  // With closed_damping_, one gap and DampingOnlyInContact: the q where that gap closes, and
  // the side (+1: q above it) in contact.
  bool clamped_damping_ = false;
  double contact_position_ = 0.0;
  int contact_side_ = 0;
  std::map<int, std::unique_ptr<RealFft>> ffts_;  // one per N used; planned outside Evaluate
  // Exponents by exact (u, lambda): a point's monitors and its reported multipliers would
  // otherwise solve the same Hill problem twice. (The model must not change under it: the
  // solvers that change a model's damping run without stability.)
  mutable std::map<std::vector<double>, std::vector<std::complex<double>>> exponents_;
  mutable int hill_fallbacks_ = 0;
  // The last alias estimate (WouldAdapt and then Adapt ask for it at the same point): its
  // orbit, omega, the candidate H' and N', the N it was read at, and the value.
  struct AliasMemo {
    Vector u;
    double omega = 0.0;
    int harmonics = 0, samples = 0, read_at = 0;
    double value = 0.0;
  };
  mutable AliasMemo alias_memo_;
  std::unique_ptr<Work> work_;
};

}  // namespace hertzcont
