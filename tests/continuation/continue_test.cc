#include "hertzcont/continuation/continue.h"

#include <gtest/gtest.h>

#include <Eigen/LU>
#include <algorithm>
#include <bit>
#include <cmath>
#include <cstdint>
#include <stdexcept>
#include <vector>

#include "hertzcont/model/hertz_contact.h"
#include "hertzcont/periodic/harmonic_balance.h"

namespace hertzcont {
namespace {

// F(x, lambda) = x^3 - x + lambda: an S-shaped branch with folds at x = -+1/sqrt(3),
// lambda = +-2/(3 sqrt(3)), and a monitor x that changes sign at lambda = 0 on the middle part.
class Cubic final : public ContinuationProblem {
 public:
  int num_unknowns() const override { return 1; }
  bool Evaluate(const Vector& u, double lambda, Vector* f, Matrix* ju, Vector* jl) const override {
    const double x = u[0];
    if (f != nullptr) *f = Vector::Constant(1, x * x * x - x + lambda);
    if (ju != nullptr) *ju = Matrix::Constant(1, 1, 3 * x * x - 1);
    if (jl != nullptr) *jl = Vector::Constant(1, 1.0);
    return true;
  }
  int num_monitors() const override { return 1; }
  MonitorKind monitor_kind(int) const override { return MonitorKind::kOther; }
  void Monitors(const Vector& u, double, Vector* values) const override { *values = u; }
};

// The cubic's window: both folds inside, steps short enough to see the middle part.
ContinuationOptions CubicWindow() {
  ContinuationOptions options;
  options.lambda_min = -1.0;
  options.lambda_max = 1.0;
  options.max_step = 0.1;
  return options;
}

TEST(ContinuationOptions, DefaultsAreValid) {
  std::string why;
  EXPECT_TRUE(ContinuationOptions{}.IsValid(&why)) << why;
  ContinuationOptions bad;
  bad.min_step = 1.0;
  EXPECT_FALSE(bad.IsValid(&why));
  EXPECT_EQ(why, "min_step = 1 must lie in (0, initial_step]");
  ContinuationOptions chord;
  chord.chord_contraction = 1.0;
  EXPECT_FALSE(chord.IsValid(&why));
  EXPECT_EQ(why, "chord_contraction = 1 must lie in [0, 1)");
  ContinuationOptions lambda_step;
  lambda_step.max_lambda_step = 0.0;
  EXPECT_FALSE(lambda_step.IsValid(&why));
  EXPECT_EQ(why, "max_lambda_step = 0 must be > 0");
}

TEST(Continue, TracesTheCubicThroughBothFoldsAndLocatesThem) {
  Cubic problem;
  const ContinuationOptions options = CubicWindow();
  const Branch branch = Continue(problem, Vector::Constant(1, 1.3), -1.0, options);
  ASSERT_EQ(branch.summary.termination, ContinuationTermination::kReachedBoundary)
      << branch.summary.BriefReport();
  // Starts on the right, ends on the left boundary of the window, on the lower branch.
  EXPECT_NEAR(branch.points.front().lambda, -1.0, 1e-15);
  EXPECT_NEAR(branch.points.back().lambda, 1.0, 0.0);
  EXPECT_NEAR(branch.points.back().u[0], -1.324717957244746, 1e-10);  // root of x^3 - x + 1
  int folds = 0, crossings = 0;
  const double lambda_fold = 2.0 / (3.0 * std::sqrt(3.0));
  for (const Event& e : branch.events) {
    if (e.type == EventType::kFold) {
      ++folds;
      EXPECT_TRUE(e.located);
      // lambda is stationary at a fold: an arclength bracket of 1e-9 pins it to ~1e-15.
      EXPECT_NEAR(std::abs(e.point.lambda), lambda_fold, 1e-12);
      EXPECT_NEAR(std::abs(e.point.u[0]), 1.0 / std::sqrt(3.0), 1e-8);
      EXPECT_NEAR(e.point.tangent[1], 0.0, 1e-8);
    } else {
      ++crossings;
      EXPECT_EQ(e.monitor, 0);
      EXPECT_NEAR(e.point.u[0], 0.0, 1e-9);
      EXPECT_NEAR(e.point.lambda, 0.0, 1e-9);
    }
  }
  EXPECT_EQ(folds, 2);
  EXPECT_EQ(crossings, 1);  // and no branch point: the orientation keeps its sign at folds
  for (const BranchPoint& p : branch.points) {
    EXPECT_NE(p.orientation, 0);
    EXPECT_EQ(p.orientation, branch.points.front().orientation) << p.lambda;
  }
  // Every point is on the curve.
  for (const BranchPoint& p : branch.points) {
    EXPECT_NEAR(std::pow(p.u[0], 3) - p.u[0] + p.lambda, 0.0, 1e-10);
  }
}

// F(x, lambda) = x (lambda - x): the branches x = 0 and x = lambda cross at the origin, a
// transcritical branch point where det [F_x F_lambda; t^T] changes sign on either branch.
class Transcritical final : public ContinuationProblem {
 public:
  int num_unknowns() const override { return 1; }
  bool Evaluate(const Vector& u, double lambda, Vector* f, Matrix* ju, Vector* jl) const override {
    const double x = u[0];
    if (f != nullptr) *f = Vector::Constant(1, x * (lambda - x));
    if (ju != nullptr) *ju = Matrix::Constant(1, 1, lambda - 2.0 * x);
    if (jl != nullptr) *jl = Vector::Constant(1, x);
    return true;
  }
};

// The same cubic, declared cheap to evaluate without its Jacobian: the corrector takes chord
// steps with the factorisation it holds.
class ChordCubic final : public ContinuationProblem {
 public:
  int num_unknowns() const override { return cubic_.num_unknowns(); }
  bool Evaluate(const Vector& u, double lambda, Vector* f, Matrix* ju, Vector* jl) const override {
    return cubic_.Evaluate(u, lambda, f, ju, jl);
  }
  bool CheapResidual() const override { return true; }
  int num_monitors() const override { return 1; }
  void Monitors(const Vector& u, double lambda, Vector* values) const override {
    cubic_.Monitors(u, lambda, values);
  }

 private:
  Cubic cubic_;
};

// u_0 = lambda with a grazing-kind monitor u_0 - 0.4, in a discretisation that an event point
// refines one level at a time: level L has L + 1 unknowns, the others held at k / 10
// (Remap carries them). Its event point asks for kLevels refinements, more than a
// harmonic-balance segment usually does; the point stays exactly known at every level.
class RefiningLine final : public ContinuationProblem {
 public:
  static constexpr int kLevels = 6;
  int num_unknowns() const override { return level_ + 1; }
  bool Evaluate(const Vector& u, double lambda, Vector* f, Matrix* ju, Vector* jl) const override {
    const int n = num_unknowns();
    if (f != nullptr) {
      f->resize(n);
      (*f)[0] = u[0] - lambda;
      for (int k = 1; k < n; ++k) (*f)[k] = u[k] - 0.1 * k;
    }
    if (ju != nullptr) *ju = Matrix::Identity(n, n);
    if (jl != nullptr) *jl = -Vector::Unit(n, 0);
    return true;
  }
  int num_monitors() const override { return 1; }
  MonitorKind monitor_kind(int) const override { return MonitorKind::kGrazing; }
  void Monitors(const Vector& u, double, Vector* values) const override {
    *values = Vector::Constant(1, u[0] - 0.4);
  }
  bool Adapt(const Vector&, double, AdaptPurpose purpose) override {
    if (purpose != AdaptPurpose::kEventPoint || level_ >= kLevels) return false;
    ++level_;
    return true;
  }
  Vector Remap(const Vector& v) const override {
    Vector out(num_unknowns());
    for (int k = 0; k < out.size(); ++k) out[k] = k < v.size() ? v[k] : 0.1 * k;
    return out;
  }
  int level() const { return level_; }

 private:
  int level_ = 0;
};

TEST(Continue, AnEventThatAsksForManyRefinementsIsStillReported) {
  // The driver refines and locates again until the event point asks for no more. With a
  // bound of three passes the event, located on the third, was dropped once that pass asked
  // for a fourth (a grazing orbit of the paper's rig, whose segment needed 11 -> 128
  // harmonics). The grazing lies at lambda = 0.4 exactly on every level.
  RefiningLine problem;
  ContinuationOptions options;
  options.lambda_min = 0.0;
  options.lambda_max = 1.0;
  options.initial_step = 0.3;
  const Branch branch = Continue(problem, Vector::Zero(1), 0.0, options);
  ASSERT_EQ(branch.summary.termination, ContinuationTermination::kReachedBoundary)
      << branch.summary.BriefReport();
  ASSERT_EQ(branch.events.size(), 1u);
  EXPECT_EQ(branch.events[0].type, EventType::kGrazing);
  EXPECT_TRUE(branch.events[0].located);
  EXPECT_NEAR(branch.events[0].point.lambda, 0.4, 1e-9);  // the event tolerance
  EXPECT_EQ(branch.events[0].point.u.size(), RefiningLine::kLevels + 1);
  EXPECT_EQ(problem.level(), RefiningLine::kLevels);
}

// u = lambda with two test functions: one that jumps at lambda = 0.3 (no root there, as the
// fold test of harmonic balance's two-sheeted branch at the paper's rig's jump-down fold) and
// one with a steep genuine root at lambda = 0.7 (slope 1000, 30 times its segment's mean).
class LineWithAJump final : public ContinuationProblem {
 public:
  int num_unknowns() const override { return 1; }
  bool Evaluate(const Vector& u, double lambda, Vector* f, Matrix* ju, Vector* jl) const override {
    if (f != nullptr) *f = Vector::Constant(1, u[0] - lambda);
    if (ju != nullptr) *ju = Matrix::Constant(1, 1, 1.0);
    if (jl != nullptr) *jl = Vector::Constant(1, -1.0);
    return true;
  }
  int num_monitors() const override { return 2; }
  void Monitors(const Vector& u, double, Vector* values) const override {
    values->resize(2);
    (*values)[0] = u[0] < 0.3 ? -0.5 : 0.5;
    (*values)[1] = std::atan((u[0] - 0.7) / 1e-3);
  }
};

TEST(Continue, ATestFunctionThatJumpsIsNotLocatedWhereASteepRootIs) {
  // The bisection closes in on the jump to a bracket of 1e-9 and more, where a root's values
  // would be of the order of its slope times the bracket: values of +-0.5 there are no root.
  LineWithAJump problem;
  ContinuationOptions options;
  options.lambda_min = 0.0;
  options.lambda_max = 1.0;
  options.max_step = 0.1;
  const Branch branch = Continue(problem, Vector::Zero(1), 0.0, options);
  ASSERT_EQ(branch.summary.termination, ContinuationTermination::kReachedBoundary)
      << branch.summary.BriefReport();
  ASSERT_EQ(branch.events.size(), 2u);
  EXPECT_EQ(branch.events[0].monitor, 0);
  EXPECT_FALSE(branch.events[0].located);
  EXPECT_EQ(branch.events[1].monitor, 1);
  EXPECT_TRUE(branch.events[1].located);
  // The event tolerance is on the arclength, here lambda * sqrt(2).
  EXPECT_NEAR(branch.events[1].point.lambda, 0.7, 1e-9);
}

TEST(Continue, AFoldJustBeforeTheBoundIsNotLandedOver) {
  // A predictor beyond the window's bound is first corrected on the bound itself. With the
  // cubic's upper fold (lambda_f = 2 / (3 sqrt 3)) just inside the bound the upper branch
  // never reaches it: the landing must be refused (its nearest solution lies on the lower
  // branch), the branch must turn at both folds and end on the lower branch, on the bound.
  const double lambda_fold = 2.0 / (3.0 * std::sqrt(3.0));
  for (const double margin : {1e-3, 1e-2, 5e-2}) {
    for (const double max_step : {0.1, 0.5}) {
      Cubic cubic;
      ContinuationOptions options = CubicWindow();
      options.lambda_max = lambda_fold + margin;
      options.max_step = max_step;
      const Branch branch = Continue(cubic, Vector::Constant(1, 1.3), -1.0, options);
      ASSERT_EQ(branch.summary.termination, ContinuationTermination::kReachedBoundary)
          << branch.summary.BriefReport();
      int folds = 0;
      for (const Event& e : branch.events) folds += e.type == EventType::kFold;
      EXPECT_EQ(folds, 2) << margin << " " << max_step;
      const BranchPoint& last = branch.points.back();
      EXPECT_EQ(last.lambda, options.lambda_max);
      EXPECT_LT(last.u[0], -1.0) << margin << " " << max_step;  // the lower branch
      EXPECT_NEAR(std::pow(last.u[0], 3) - last.u[0] + last.lambda, 0.0, 1e-10);
    }
  }
}

TEST(Continue, ChordStepsGiveTheSameFoldsWithFewerFactorisations) {
  ChordCubic problem;
  ContinuationOptions options = CubicWindow();
  const Branch chord = Continue(problem, Vector::Constant(1, 1.3), -1.0, options);
  options.chord_contraction = 0.0;
  const Branch newton = Continue(problem, Vector::Constant(1, 1.3), -1.0, options);
  ASSERT_EQ(chord.summary.termination, ContinuationTermination::kReachedBoundary)
      << chord.summary.BriefReport();
  // Against the closed form, to the same accuracy as Newton's corrector.
  EXPECT_NEAR(chord.points.back().u[0], -1.324717957244746, 1e-10);
  const double lambda_fold = 2.0 / (3.0 * std::sqrt(3.0));
  int folds = 0;
  for (const Event& e : chord.events) {
    if (e.type != EventType::kFold) continue;
    ++folds;
    EXPECT_TRUE(e.located);
    EXPECT_NEAR(std::abs(e.point.lambda), lambda_fold, 1e-12);
    EXPECT_NEAR(std::abs(e.point.u[0]), 1.0 / std::sqrt(3.0), 1e-8);
  }
  EXPECT_EQ(folds, 2);
  // Every point is on the branch (its residual, evaluated afresh, within Newton's tolerance).
  for (const BranchPoint& p : chord.points) {
    const double x = p.u[0];
    EXPECT_LT(std::abs(x * x * x - x + p.lambda), 1e-10) << "lambda = " << p.lambda;
  }
  EXPECT_GT(chord.summary.evaluations, chord.summary.factorisations);
  EXPECT_LT(chord.summary.factorisations, newton.summary.factorisations)
      << chord.summary.BriefReport() << "\n" << newton.summary.BriefReport();
  EXPECT_EQ(newton.summary.evaluations, newton.summary.factorisations);
}

// The benchmark curve (sigma = 0.013, zeta = 0.005, omega in [0.85, 1.1]) by the driver.
Branch BenchmarkCurve(ContinuationProblem& problem, const HarmonicBalance& hb) {
  ContinuationOptions options;
  options.lambda_min = 0.85;
  options.lambda_max = 1.1;
  options.max_lambda_step = 0.025;
  return Continue(problem, hb.LinearGuess(Vector::Zero(1), 0.85), 0.85, options);
}
Branch BenchmarkCurve(HarmonicBalance& problem) { return BenchmarkCurve(problem, problem); }

// Harmonic balance at H = 16 (33 unknowns), kept fixed.
HarmonicBalanceOptions FixedSixteenHarmonics() {
  HarmonicBalanceOptions options;
  options.harmonics = 16;
  options.adaptive = false;
  options.hill_harmonics = 0;
  return options;
}

// The unit null vector of [F_u F_lambda] at (u, lambda), independently of the driver: Eigen's
// full-pivot LU of the Jacobian evaluated afresh, bordered by `border` (null . border > 0).
// Also the residual's inf-norm there.
Vector FreshNullVector(const HarmonicBalance& problem, const Vector& u, double lambda,
                       const Vector& border, double* residual) {
  const int n = static_cast<int>(u.size());
  Vector f, jl;
  Matrix ju;
  EXPECT_TRUE(problem.Evaluate(u, lambda, &f, &ju, &jl));
  *residual = f.lpNorm<Eigen::Infinity>();
  Matrix bordered(n + 1, n + 1);
  bordered.topLeftCorner(n, n) = ju;
  bordered.topRightCorner(n, 1) = jl;
  bordered.row(n) = border.transpose();
  return bordered.fullPivLu().solve(Vector::Unit(n + 1, n)).normalized();
}

// The largest inf-norm distance of the points' tangents from their fresh null vectors, each
// with its lambda component's sign (which marks folds) checked.
double LargestTangentError(const HarmonicBalance& hb, const Branch& branch) {
  double largest = 0.0;
  for (const BranchPoint& p : branch.points) {
    double residual;
    const Vector null = FreshNullVector(hb, p.u, p.lambda, p.tangent, &residual);
    largest = std::max(largest, (null - p.tangent).lpNorm<Eigen::Infinity>());
    EXPECT_GT(null[null.size() - 1] * p.tangent[p.tangent.size() - 1], 0.0) << p.lambda;
  }
  return largest;
}

// The folds' lambdas, by increasing lambda.
std::vector<double> SortedFolds(const Branch& branch) {
  std::vector<double> folds;
  for (const Event& e : branch.events) {
    if (e.type == EventType::kFold) folds.push_back(e.point.lambda);
  }
  std::sort(folds.begin(), folds.end());
  return folds;
}

TEST(Continue, RefinedTangentsAreTheNullVectorsAtThePoints) {
  // Harmonic balance at H = 16 (33 unknowns): after chord steps the driver refines the held
  // factorisation's null vector at each point instead of factorising there, to 1e-6 at the
  // points and 1e-14 inside event location. Each point's tangent must be the unit null
  // vector of [F_u F_lambda] there, computed here by Eigen's full-pivot LU of the Jacobian
  // evaluated afresh; 1e-5 allows the refinement a factor of 10 over its tolerance.
  const HertzContact model(0.005);
  HarmonicBalance problem(model, HertzContact::Load(0.013, 0.0), FixedSixteenHarmonics());
  const Branch branch = BenchmarkCurve(problem);
  ASSERT_EQ(branch.summary.termination, ContinuationTermination::kReachedBoundary)
      << branch.summary.BriefReport();
  ASSERT_GE(problem.num_unknowns(), 30);
  EXPECT_LT(LargestTangentError(problem, branch), 1e-5);
  // Both folds, located where the refined tangents' lambda components vanish: AUTO-07p's
  // values (data/reference/public_checks.json), which H = 16 matches to 5e-13 (docs/validation.md).
  const std::vector<double> folds = SortedFolds(branch);
  ASSERT_EQ(folds.size(), 2u);
  EXPECT_NEAR(folds[0], 0.956378235770, 1e-9);
  EXPECT_NEAR(folds[1], 0.983393310361, 1e-9);
}

TEST(Continue, DecoupledFactorisationsKeepTheTangentsAndFoldsExact) {
  // Harmonic balance at H = 32 (65 unknowns): the factorisations keep harmonics 0..8
  // coupled and reduce the rest to their own 2 x 2 blocks (coupled_harmonics), so every
  // tangent is that approximate null vector refined with the exact Jacobian. Each must still
  // be the fresh null vector (full-pivot LU, as above) to the refinement's tolerance, with
  // its fold sign; the folds must be where the fully coupled run finds them (both stop at a
  // tangent component below fold_tangent_tolerance, 1e-12: measured 1e-15 apart), and the
  // orientation may not flip anywhere (no branch point on this curve).
  const HertzContact model(0.005);
  HarmonicBalanceOptions options = FixedSixteenHarmonics();
  options.harmonics = 32;
  HarmonicBalance decoupled(model, HertzContact::Load(0.013, 0.0), options);
  ASSERT_EQ(decoupled.coupled_unknowns(0.95), 17);
  const Branch branch = BenchmarkCurve(decoupled);
  ASSERT_EQ(branch.summary.termination, ContinuationTermination::kReachedBoundary)
      << branch.summary.BriefReport();
  EXPECT_LT(LargestTangentError(decoupled, branch), 1e-5);
  options.coupled_harmonics = 0;
  HarmonicBalance coupled(model, HertzContact::Load(0.013, 0.0), options);
  ASSERT_EQ(coupled.coupled_unknowns(0.95), coupled.num_unknowns());
  const Branch reference = BenchmarkCurve(coupled);
  const std::vector<double> folds = SortedFolds(branch), expected = SortedFolds(reference);
  ASSERT_EQ(folds.size(), 2u);
  ASSERT_EQ(expected.size(), 2u);
  for (size_t i = 0; i < 2; ++i) EXPECT_NEAR(folds[i], expected[i], 1e-12);
  for (const Event& e : branch.events) EXPECT_EQ(e.type, EventType::kFold);
  for (const BranchPoint& p : branch.points) {
    EXPECT_EQ(p.orientation, branch.points.front().orientation) << p.lambda;
  }
}

// Harmonic balance whose WouldAdapt hint is always wrong: every point would be refined, none
// is (Adapt keeps the discretisation).
class WronglyHinted final : public ContinuationProblem {
 public:
  explicit WronglyHinted(const HarmonicBalance& hb) : hb_(hb) {}
  int num_unknowns() const override { return hb_.num_unknowns(); }
  bool Evaluate(const Vector& u, double lambda, Vector* f, Matrix* ju, Vector* jl) const override {
    return hb_.Evaluate(u, lambda, f, ju, jl);
  }
  bool CheapResidual() const override { return hb_.CheapResidual(); }
  bool WouldAdapt(const Vector&, double) const override { return true; }

 private:
  const HarmonicBalance& hb_;
};

TEST(Continue, AWrongRefinementHintStillGivesEveryPointItsTangent) {
  // The driver skips the tangent at a point that WouldAdapt says will be refined; when Adapt
  // then keeps the discretisation, the tangent must be made after all, to its tolerance as in
  // the test above (1e-5 against a fresh null vector). Without that, the held factorisation's
  // null vector, made a chord step or more away, was 0.09 off. Both folds as without the hint.
  const HertzContact model(0.005);
  const HarmonicBalance hb(model, HertzContact::Load(0.013, 0.0), FixedSixteenHarmonics());
  WronglyHinted problem(hb);
  const Branch branch = BenchmarkCurve(problem, hb);
  ASSERT_EQ(branch.summary.termination, ContinuationTermination::kReachedBoundary)
      << branch.summary.BriefReport();
  EXPECT_LT(LargestTangentError(hb, branch), 1e-5);
  const std::vector<double> folds = SortedFolds(branch);
  ASSERT_EQ(folds.size(), 2u);
  EXPECT_NEAR(folds[0], 0.956378235770, 1e-9);  // as in the test above
  EXPECT_NEAR(folds[1], 0.983393310361, 1e-9);
}

TEST(Continue, FoldEventsLieOnTheBranchWithTheirNullVectors) {
  // The benchmark curve as the frequency response traces it (adaptive H). A fold's point may
  // be extrapolated from the last corrected point of its location along the tangent, and its
  // tangent from the last two (when the secant's last step is short enough for both to be
  // below their tolerances): each fold must still be a zero of the residual, with its tangent
  // the unit null vector of [F_u F_lambda] there (Eigen's full-pivot LU of the Jacobian
  // evaluated afresh) and that null vector's lambda component zero. 1e-11: the corrector's
  // tolerance. Measured: residuals 8e-16; tangents 1.7e-14 off with the extrapolation, 5e-16
  // without (a tangent moved along the curve's own direction instead, 5e-10 off, fails).
  const HertzContact model(0.005);
  HarmonicBalanceOptions hb_options;
  hb_options.hill_harmonics = 0;
  HarmonicBalance problem(model, HertzContact::Load(0.013, 0.0), hb_options);
  const Branch branch = BenchmarkCurve(problem);
  ASSERT_EQ(branch.summary.termination, ContinuationTermination::kReachedBoundary)
      << branch.summary.BriefReport();
  int folds = 0;
  for (const Event& e : branch.events) {
    if (e.type != EventType::kFold) continue;
    ++folds;
    EXPECT_TRUE(e.located);
    const int n = static_cast<int>(e.point.u.size());
    problem.SetHarmonics((n - 1) / 2, e.point.discretisation);
    double residual;
    const Vector null = FreshNullVector(problem, e.point.u, e.point.lambda, e.point.tangent,
                                        &residual);
    EXPECT_LT(residual, 1e-11) << e.point.lambda;
    EXPECT_LT((null - e.point.tangent).lpNorm<Eigen::Infinity>(), 1e-11) << e.point.lambda;
    EXPECT_LT(std::abs(null[n]), 1e-11) << e.point.lambda;
  }
  EXPECT_EQ(folds, 2);
}

TEST(Continue, LocatesTheBranchPointOnBothCrossingBranches) {
  Transcritical problem;
  ContinuationOptions options;
  options.lambda_min = -1.0;
  options.lambda_max = 1.0;
  options.max_step = 0.1;
  for (const double x0 : {0.0, -1.0}) {  // the branch x = 0, then x = lambda
    const Branch branch = Continue(problem, Vector::Constant(1, x0), -1.0, options);
    ASSERT_EQ(branch.summary.termination, ContinuationTermination::kReachedBoundary)
        << branch.summary.BriefReport();
    ASSERT_EQ(branch.events.size(), 1u) << x0;
    const Event& e = branch.events.front();
    EXPECT_EQ(e.type, EventType::kBranchPoint);
    EXPECT_EQ(e.monitor, -2);
    EXPECT_TRUE(e.located);
    // Bisected to an arclength bracket of 1e-9 (lambda within that times t_lambda).
    EXPECT_NEAR(e.point.lambda, 0.0, 1e-9);
    EXPECT_NEAR(e.point.u[0], 0.0, 1e-9);
    EXPECT_EQ(branch.points.front().orientation, -branch.points.back().orientation);
  }
}

// Stops once lambda falls below a bound, and says so.
class StopBelow final : public ContinuationObserver {
 public:
  explicit StopBelow(double bound) : bound_(bound) {}
  bool OnPoint(const BranchPoint& p, int) override { return p.lambda >= bound_; }
  std::string StopReason() const override { return "lambda below the bound"; }

 private:
  double bound_;
};

TEST(Continue, AnObserversStopIsItsOwnTerminationWithItsReason) {
  Cubic problem;
  ContinuationOptions options;
  options.direction = -1;
  StopBelow stop(0.5);
  const Branch branch = Continue(problem, Vector::Constant(1, -1.3), 1.0, options, &stop);
  EXPECT_EQ(branch.summary.termination, ContinuationTermination::kObserverStopped);
  EXPECT_TRUE(branch.summary.ok());
  EXPECT_LT(branch.points.back().lambda, 0.5);
  EXPECT_GE(branch.points[branch.points.size() - 2].lambda, 0.5);
  EXPECT_NE(branch.summary.BriefReport().find("stopped by its observer"), std::string::npos);
  EXPECT_NE(branch.summary.BriefReport().find("lambda below the bound"), std::string::npos);
}

TEST(Continue, DecreasingDirectionAndMaxPoints) {
  Cubic problem;
  ContinuationOptions options;
  options.direction = -1;
  options.max_points = 5;
  const Branch branch = Continue(problem, Vector::Constant(1, -1.3), 1.0, options);
  EXPECT_EQ(branch.summary.termination, ContinuationTermination::kMaxPoints);
  EXPECT_EQ(branch.points.size(), 5u);
  EXPECT_LT(branch.points.back().lambda, 1.0);
}

TEST(Continue, ReportsAnInitialPointThatDoesNotConverge) {
  // x^2 + 1 + lambda = 0 has no real root at lambda = 0.
  class NoRoot final : public ContinuationProblem {
   public:
    int num_unknowns() const override { return 1; }
    bool Evaluate(const Vector& u, double lambda, Vector* f, Matrix* ju,
                  Vector* jl) const override {
      if (f != nullptr) *f = Vector::Constant(1, u[0] * u[0] + 1 + lambda);
      if (ju != nullptr) *ju = Matrix::Constant(1, 1, 2 * u[0]);
      if (jl != nullptr) *jl = Vector::Constant(1, 1.0);
      ++(ju != nullptr ? jacobians : residuals);
      return true;
    }
    mutable int jacobians = 0, residuals = 0;
  } problem;
  const Branch branch = Continue(problem, Vector::Constant(1, 0.5), 0.0);
  EXPECT_EQ(branch.summary.termination, ContinuationTermination::kInitialPointFailed);
  EXPECT_FALSE(branch.summary.ok());
  EXPECT_TRUE(branch.points.empty());
  // The failed Newton's work is in the summary (it had read 0 iterations, 0 evaluations):
  // each iteration evaluated the Jacobian once, as the problem counted, and the start's
  // residual was checked once more.
  EXPECT_GT(problem.jacobians, 1);
  EXPECT_EQ(branch.summary.newton_iterations, problem.jacobians);
  EXPECT_EQ(branch.summary.evaluations, problem.jacobians + problem.residuals);
  EXPECT_EQ(problem.residuals, 1);
  EXPECT_EQ(branch.summary.factorisations, problem.jacobians);
}

TEST(Continue, ARelativeToleranceFollowsABranchWithRelativeNoise) {
  // x = 100 (1 + lambda), its residual carrying noise of 1e-9 |x| (an integrator's relative
  // error, amplified: shooting's far-flying orbits, |eta| ~ 70, had residuals noisy to 3e-8
  // and stalled the corrector at a 1e-9 tolerance). A pseudo-random function of x's bits:
  // Newton's corrections then wander at 1e-7 however close it gets.
  class RelativelyNoisyLine final : public ContinuationProblem {
   public:
    explicit RelativelyNoisyLine(bool relative) : relative_(relative) {}
    int num_unknowns() const override { return 1; }
    bool Evaluate(const Vector& u, double lambda, Vector* f, Matrix* ju,
                  Vector* jl) const override {
      const double x = u[0];
      const uint64_t bits = std::bit_cast<uint64_t>(x) * 0x9E3779B97F4A7C15ull;
      const double noise = 1e-9 * std::abs(x) * (static_cast<double>(bits >> 11) * 0x1p-53 - 0.5);
      if (f != nullptr) *f = Vector::Constant(1, x - 100.0 * (1.0 + lambda) + noise);
      if (ju != nullptr) *ju = Matrix::Constant(1, 1, 1.0);
      if (jl != nullptr) *jl = Vector::Constant(1, -100.0);
      return true;
    }
    double ToleranceScale(const Eigen::Ref<const Vector>& u) const override {
      return relative_ ? u.lpNorm<Eigen::Infinity>() : 1.0;
    }

   private:
    bool relative_;
  };
  ContinuationOptions options;
  options.lambda_min = -0.5;
  options.lambda_max = 1.0;
  options.newton_tolerance = 1e-9;
  options.locate_events = false;
  RelativelyNoisyLine absolute(false), relative(true);
  // An absolute tolerance: Newton's corrections never settle below it, from the start on.
  const Branch stalled = Continue(absolute, Vector::Constant(1, 100.0), 0.0, options);
  EXPECT_EQ(stalled.summary.termination, ContinuationTermination::kInitialPointFailed);
  const Branch traced = Continue(relative, Vector::Constant(1, 100.0), 0.0, options);
  ASSERT_TRUE(traced.summary.ok()) << traced.summary.BriefReport();
  EXPECT_EQ(traced.points.back().lambda, 1.0);
  // Each point within the noise's reach of the line: its correction's bound, 30 tolerances
  // at |x| <= 200.
  for (const BranchPoint& p : traced.points) {
    EXPECT_NEAR(p.u[0], 100.0 * (1.0 + p.lambda), 30 * 1e-9 * 200.0);
  }
}

TEST(Continue, RejectsAWrongSizedStart) {
  Cubic problem;
  EXPECT_THROW(Continue(problem, Vector::Zero(2), 0.0), std::invalid_argument);
}

}  // namespace
}  // namespace hertzcont
