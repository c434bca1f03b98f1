#include "hertzcont/periodic/multiple_shooting.h"

#include <Eigen/Eigenvalues>
#include <algorithm>
#include <cmath>
#include <numbers>
#include <string>

#include "hertzcont/core/check.h"

namespace hertzcont {

MultipleShooting::MultipleShooting(const Oscillator& model, const HarmonicLoad& load,
                                   int segments, const ShootingOptions& options,
                                   Shooting::Parameter parameter)
    : single_(model, load, options, parameter),
      segments_(segments),
      n_(model.num_dofs()),
      options_(options) {
  std::string why;
  RequireArgument(CheckField(segments >= 1 && segments <= 64, "segments", segments,
                             "lie in [1, 64]", &why),
                  why);
}

double MultipleShooting::SegmentTime(int i, double omega, double* d_omega) const {
  const double period = options_.periods * 2.0 * std::numbers::pi / omega;
  const double fraction = static_cast<double>(i) / segments_;
  *d_omega = -fraction * period / omega;
  return options_.section_time + fraction * period;
}

bool MultipleShooting::Evaluate(const Vector& u, double lambda, Vector* residual,
                                Matrix* jacobian_u, Vector* jacobian_lambda) const {
  const int n2 = 2 * n_, size = num_unknowns();
  if (u.size() != size) return false;
  const double omega = single_.OmegaAt(lambda), scale = single_.ScaleAt(lambda);
  const int column = single_.parameter() == Shooting::Parameter::kOmega ? 0 : 1;
  if (residual != nullptr) residual->resize(size);
  if (jacobian_u != nullptr) jacobian_u->setZero(size, size);
  if (jacobian_lambda != nullptr) jacobian_lambda->resize(size);
  for (int i = 0; i < segments_; ++i) {
    double d_start = 0.0, d_end = 0.0;
    const double t_start = SegmentTime(i, omega, &d_start);
    const double t_end = SegmentTime(i + 1, omega, &d_end);
    const int next = (i + 1) % segments_;
    const ShootingFlow flow =
        single_.FlowBetween(u.segment(i * n2, n2), omega, scale, t_start, t_end, d_start, d_end);
    if (!flow.ok) return false;
    if (residual != nullptr) residual->segment(i * n2, n2) = flow.end - u.segment(next * n2, n2);
    if (jacobian_u != nullptr) {
      jacobian_u->block(i * n2, i * n2, n2, n2) += flow.monodromy;
      jacobian_u->block(i * n2, next * n2, n2, n2) -= Matrix::Identity(n2, n2);
    }
    if (jacobian_lambda != nullptr) {
      jacobian_lambda->segment(i * n2, n2) = flow.load_sensitivity.col(column);
    }
  }
  return true;
}

void MultipleShooting::Monitors(const Vector& u, double lambda, Vector* values) const {
  single_.Monitors(u.head(2 * n_), lambda, values);
}

std::vector<std::complex<double>> MultipleShooting::FloquetMultipliers(const Vector& u,
                                                                       double lambda) const {
  const int n2 = 2 * n_;
  const double omega = single_.OmegaAt(lambda), scale = single_.ScaleAt(lambda);
  Matrix product = Matrix::Identity(n2, n2);
  for (int i = 0; i < segments_; ++i) {
    double d_start = 0.0, d_end = 0.0;
    const ShootingFlow flow =
        single_.FlowBetween(u.segment(i * n2, n2), omega, scale, SegmentTime(i, omega, &d_start),
                            SegmentTime(i + 1, omega, &d_end), 0.0, 0.0);
    if (!flow.ok) return {};
    product = flow.monodromy * product;
  }
  const Eigen::EigenSolver<Matrix> eigen(product, false);
  std::vector<std::complex<double>> m(eigen.eigenvalues().data(),
                                      eigen.eigenvalues().data() + n2);
  std::sort(m.begin(), m.end(), [](const auto& a, const auto& b) { return std::abs(a) > std::abs(b); });
  return m;
}

Vector MultipleShooting::Spread(const Vector& x0, double lambda) const {
  const int n2 = 2 * n_;
  RequireArgument(x0.size() == n2, "MultipleShooting::Spread: x0 must have size 2 n");
  const double omega = single_.OmegaAt(lambda), scale = single_.ScaleAt(lambda);
  Vector u(num_unknowns());
  u.head(n2) = x0;
  for (int i = 1; i < segments_; ++i) {
    double d = 0.0;
    const ShootingFlow flow = single_.FlowBetween(
        u.segment((i - 1) * n2, n2), omega, scale, SegmentTime(i - 1, omega, &d),
        SegmentTime(i, omega, &d), 0.0, 0.0);
    u.segment(i * n2, n2) = flow.ok ? flow.end : Vector::Constant(n2, NAN);
  }
  return u;
}

}  // namespace hertzcont
