#include "hertzcont/periodic/two_parameter.h"

#include <Eigen/LU>
#include <cmath>
#include <limits>

#include "hertzcont/core/check.h"

namespace hertzcont {

bool GrazingSystem::Evaluate(const Vector& z, double lambda, Vector* residual,
                             Matrix* jacobian_u, Vector* jacobian_lambda) const {
  const int n = orbit_.num_unknowns();
  if (z.size() != n + 1) return false;
  const Vector u = z.head(n);
  const double omega = z[n];
  const bool jacobians = jacobian_u != nullptr || jacobian_lambda != nullptr;
  if (!orbit_.EvaluateAt(u, omega, lambda, &g_, jacobians ? &g_u_ : nullptr,
                         jacobians ? &g_p_ : nullptr)) {
    return false;
  }
  double gap = 0.0;
  if (!orbit_.LeastGapAt(u, omega, lambda, &gap, jacobians ? &gap_u_ : nullptr,
                         jacobians ? &gap_p_ : nullptr)) {
    return false;
  }
  if (residual != nullptr) {
    residual->resize(n + 1);
    *residual << g_, gap;
  }
  if (jacobian_u != nullptr) {
    jacobian_u->resize(n + 1, n + 1);
    jacobian_u->topLeftCorner(n, n) = g_u_;
    jacobian_u->topRightCorner(n, 1) = g_p_.col(0);
    jacobian_u->bottomLeftCorner(1, n) = gap_u_.transpose();
    (*jacobian_u)(n, n) = gap_p_[0];
  }
  if (jacobian_lambda != nullptr) {
    jacobian_lambda->resize(n + 1);
    *jacobian_lambda << g_p_.col(1), gap_p_[1];
  }
  return true;
}

bool GrazingSystem::Adapt(const Vector& z, double /*lambda*/, AdaptPurpose purpose) {
  return orbit_.AdaptOrbit(z.head(z.size() - 1), purpose);
}

Vector GrazingSystem::Remap(const Vector& v) const {
  const Vector head = orbit_.RemapOrbit(v.head(v.size() - 1));
  Vector out(head.size() + 1);
  out << head, v[v.size() - 1];
  return out;
}

FoldSystem::FoldSystem(TwoParameterPeriodic& orbit, const Vector& null_vector, const Vector& z0,
                       double sigma0)
    : orbit_(orbit) {
  RequireArgument(null_vector.size() == orbit.num_unknowns() && null_vector.norm() > 0.0 &&
                      z0.size() == orbit.num_unknowns() + 1,
                  "FoldSystem: the null vector or start does not match the orbit's unknowns");
  double gap = 0.0;
  has_gap_ = orbit.LeastGapAt(z0.head(z0.size() - 1), z0[z0.size() - 1], sigma0, &gap, nullptr,
                              nullptr);
  // Left and right null vectors are close to each other only for symmetric Jacobians; the
  // right one serves for both at the start, and Adapt() replaces b by the left one.
  c_ = null_vector.normalized();
  b_ = c_;
}

bool FoldSystem::Test(const Matrix& g_u, double* g, Vector* v, Vector* w) const {
  const int n = static_cast<int>(g_u.rows());
  bordered_.resize(n + 1, n + 1);
  bordered_.topLeftCorner(n, n) = g_u;
  bordered_.topRightCorner(n, 1) = b_;
  bordered_.bottomLeftCorner(1, n) = c_.transpose();
  bordered_(n, n) = 0.0;
  const Eigen::PartialPivLU<Matrix> lu(bordered_);
  Vector rhs = Vector::Zero(n + 1);
  rhs[n] = 1.0;
  const Vector right = lu.solve(rhs);
  if (!right.allFinite()) return false;
  *g = right[n];
  *v = right.head(n);
  if (w != nullptr) {
    const Vector left = lu.transpose().solve(rhs);
    if (!left.allFinite()) return false;
    *w = left.head(n);
  }
  return true;
}

bool FoldSystem::Evaluate(const Vector& z, double lambda, Vector* residual, Matrix* jacobian_u,
                          Vector* jacobian_lambda) const {
  const int n = orbit_.num_unknowns();
  if (z.size() != n + 1 || b_.size() != n) return false;
  const Vector u = z.head(n);
  const double omega = z[n];
  const bool jacobians = jacobian_u != nullptr || jacobian_lambda != nullptr;
  if (!orbit_.EvaluateAt(u, omega, lambda, &f_, &f_u_, jacobians ? &f_p_ : nullptr)) return false;
  double g = 0.0;
  Vector v, w;
  if (!Test(f_u_, &g, &v, jacobians ? &w : nullptr)) return false;
  if (residual != nullptr) {
    residual->resize(n + 1);
    *residual << f_, g;
  }
  if (!jacobians) return true;
  // dg/dx = -w^T (d G_u / dx) v for x = (u, omega, s). Since second derivatives commute,
  // w^T G_{u x} v is the derivative along v of w^T G_x: two Jacobians at u +- eps v, central
  // differences (error eps^2 |G'''| + roundoff/eps, about 1e-10 relative at eps ~ 6e-6).
  // Only the Jacobian is approximate, so Newton still converges to the exact fold.
  const double eps = std::cbrt(std::numeric_limits<double>::epsilon()) *
                     (1.0 + u.lpNorm<Eigen::Infinity>()) / v.lpNorm<Eigen::Infinity>();
  Vector row = Vector::Zero(n + 2);
  for (const double sign : {+1.0, -1.0}) {
    if (!orbit_.EvaluateAt(u + sign * eps * v, omega, lambda, nullptr, &shifted_u_, &shifted_p_)) {
      return false;
    }
    row.head(n) += sign * (shifted_u_.transpose() * w);
    row.tail(2) += sign * (shifted_p_.transpose() * w);
  }
  row *= -1.0 / (2.0 * eps);
  if (jacobian_u != nullptr) {
    jacobian_u->resize(n + 1, n + 1);
    jacobian_u->topLeftCorner(n, n) = f_u_;
    jacobian_u->topRightCorner(n, 1) = f_p_.col(0);
    jacobian_u->bottomRows(1) = row.head(n + 1).transpose();
  }
  if (jacobian_lambda != nullptr) {
    jacobian_lambda->resize(n + 1);
    *jacobian_lambda << f_p_.col(1), row[n + 1];
  }
  return true;
}

void FoldSystem::Monitors(const Vector& z, double lambda, Vector* values) const {
  values->resize(num_monitors());
  if (!has_gap_) return;
  double gap = NAN;
  if (!orbit_.LeastGapAt(z.head(z.size() - 1), z[z.size() - 1], lambda, &gap, nullptr, nullptr)) {
    gap = NAN;
  }
  (*values)[0] = gap;
}

bool FoldSystem::Adapt(const Vector& z, double lambda, AdaptPurpose purpose) {
  const int n_old = orbit_.num_unknowns();
  const bool changed = orbit_.AdaptOrbit(z.head(n_old), purpose);
  if (changed) {
    b_ = orbit_.RemapOrbit(b_);
    c_ = orbit_.RemapOrbit(c_);
  }
  const int n = orbit_.num_unknowns();
  const Vector u = changed ? orbit_.RemapOrbit(z.head(n_old)) : Vector(z.head(n));
  Vector f;
  Matrix f_u;
  double g = 0.0;
  Vector v, w;
  if (orbit_.EvaluateAt(u, z[n_old], lambda, nullptr, &f_u, nullptr) && Test(f_u, &g, &v, &w) &&
      v.norm() > 0.0 && w.norm() > 0.0) {
    // The test function vanishes on the same set whatever b and c are, as long as the bordered
    // matrix stays regular; keeping them on the current null vectors keeps it well conditioned.
    c_ = v.normalized();
    b_ = w.normalized();
  }
  return changed;
}

Vector FoldSystem::Remap(const Vector& v) const {
  const Vector head = orbit_.RemapOrbit(v.head(v.size() - 1));
  Vector out(head.size() + 1);
  out << head, v[v.size() - 1];
  return out;
}

}  // namespace hertzcont
