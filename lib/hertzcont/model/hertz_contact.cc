#include "hertzcont/model/hertz_contact.h"

#include <cmath>

#include "hertzcont/core/check.h"

namespace hertzcont {

HertzContact::HertzContact(double zeta) : zeta_(zeta) { set_zeta(zeta); }

void HertzContact::set_zeta(double zeta) {
  std::string why;
  RequireArgument(CheckField(std::isfinite(zeta) && zeta >= 0.0, "zeta", zeta,
                             "be finite and >= 0", &why),
                  why);
  zeta_ = zeta;
}

double HertzContact::ElasticForce(double eta) {
  const double u = 1.0 + 2.0 * eta / 3.0;
  return u > 0.0 ? u * std::sqrt(u) : 0.0;
}

double HertzContact::ElasticStiffness(double eta) {
  const double u = 1.0 + 2.0 * eta / 3.0;
  return u > 0.0 ? std::sqrt(u) : 0.0;
}

void HertzContact::Force(const Vector& q, const Vector& v, ContactState s, Vector* f,
                         Matrix* df_dq, Matrix* df_dv) const {
  const bool open = (s & 1u) != 0;
  if (f != nullptr) {
    f->resize(1);
    (*f)[0] = open ? 0.0 : ElasticForce(q[0]) + 2.0 * zeta_ * v[0];
  }
  if (df_dq != nullptr) {
    df_dq->resize(1, 1);
    (*df_dq)(0, 0) = open ? 0.0 : ElasticStiffness(q[0]);
  }
  if (df_dv != nullptr) {
    df_dv->resize(1, 1);
    (*df_dv)(0, 0) = open ? 0.0 : 2.0 * zeta_;
  }
}

void HertzContact::NaturalForce(const Vector& q, const Vector& v, Vector* f, Matrix* df_dq,
                                Matrix* df_dv) const {
  // Open below zero compression, and at zero compression when separating (as StateAt).
  const double gap = 1.0 + 2.0 * q[0] / 3.0;
  const bool open = gap < 0.0 || (gap == 0.0 && v[0] < 0.0);
  Force(q, v, open ? 1u : 0u, f, df_dq, df_dv);
}

void HertzContact::NaturalForceSamples(const Matrix& q, const Matrix& v, Matrix* f,
                                       Matrix* df_dq, Matrix* df_dv,
                                       ForceSampleScratch* /*scratch*/) const {
  // One row of samples, contiguous: whole-array passes, so that the square roots vectorise
  // (a per-sample branch around std::sqrt keeps the compiler to one at a time; this was 9 %
  // of the benchmark curve's time).
  const Eigen::Index count = q.cols();
  const bool jacobians = df_dq != nullptr && df_dv != nullptr;
  const double damping = 2.0 * zeta_;
  const Eigen::Map<const Eigen::ArrayXd> qs(q.data(), count), vs(v.data(), count);
  Eigen::Map<Eigen::ArrayXd> fs(f->data(), count);
  fs = (1.0 + 2.0 * qs / 3.0).max(0.0);  // the compression, zero where open
  if (jacobians) {
    Eigen::Map<Eigen::ArrayXd> stiffness(df_dq->data(), count);
    stiffness = fs.sqrt();
    fs *= stiffness;
  } else {
    fs *= fs.sqrt();
  }
  double* force = f->data();
  double* dv = jacobians ? df_dv->data() : nullptr;
  for (Eigen::Index j = 0; j < count; ++j) {
    // As NaturalForce: open below zero compression, and at zero compression when separating.
    const double u = 1.0 + 2.0 * qs[j] / 3.0;
    const bool open = u < 0.0 || (u == 0.0 && vs[j] < 0.0);
    force[j] += open ? 0.0 : damping * vs[j];
    if (dv != nullptr) dv[j] = open ? 0.0 : damping;
  }
}

bool HertzContact::PowerLaw(ContactState s, PowerLawForce* law) const {
  if ((s & 1u) != 0) return false;
  *law = PowerLawForce{1.0, 1.0, 2.0 / 3.0, 1.5, 2.0 * zeta_};
  return true;
}

void HertzContact::Gaps(const Vector& q, Vector* gap, Matrix* dgap_dq) const {
  if (gap != nullptr) {
    gap->resize(1);
    (*gap)[0] = 1.0 + 2.0 * q[0] / 3.0;
  }
  if (dgap_dq != nullptr) {
    dgap_dq->resize(1, 1);
    (*dgap_dq)(0, 0) = 2.0 / 3.0;
  }
}

double HertzContact::ContactLoad(double eta, double eta_dot) const {
  return eta > kContactLossEta ? ElasticForce(eta) + 2.0 * zeta_ * eta_dot : 0.0;
}

double HertzContact::Hamiltonian(double eta, double eta_dot) {
  const double u = std::max(0.0, 1.0 + 2.0 * eta / 3.0);
  return 0.5 * eta_dot * eta_dot + 0.6 * u * u * std::sqrt(u) - eta;
}

HarmonicLoad HertzContact::Load(double sigma, double omega) {
  return HarmonicLoad{Vector::Constant(1, 1.0), Vector::Constant(1, sigma), omega};
}

}  // namespace hertzcont
