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

namespace {

// The force samples' kernel, one contiguous row: branch-free, so that the compiler
// vectorises it, the square roots included (this file is compiled with -fno-math-errno and
// -fno-trapping-math: the root's argument is clamped at zero, so errno could never be set,
// and nothing reads the exception flags), and cloned for AVX2 at load time. Per sample as
// NaturalForce: open below zero compression, and at zero compression when separating. (A
// per-sample branch around std::sqrt had kept the compiler to one root at a time: 9 % of
// the benchmark curve's time.)
__attribute__((target_clones("avx2", "default"))) void HertzForceKernel(
    const double* __restrict q, const double* __restrict v, double* __restrict f,
    double* __restrict stiffness, double* __restrict damping_out, long count, double damping) {
  // Two loops rather than a test inside one: a conditional store would keep it scalar.
  if (stiffness == nullptr) {
    for (long j = 0; j < count; ++j) {
      const double u = 1.0 + 2.0 * q[j] / 3.0;
      const double compression = u > 0.0 ? u : 0.0;
      const bool open = (u < 0.0) | ((u == 0.0) & (v[j] < 0.0));
      f[j] = compression * std::sqrt(compression) + (open ? 0.0 : damping * v[j]);
    }
    return;
  }
  for (long j = 0; j < count; ++j) {
    const double u = 1.0 + 2.0 * q[j] / 3.0;
    const double compression = u > 0.0 ? u : 0.0;
    const double root = std::sqrt(compression);
    const bool open = (u < 0.0) | ((u == 0.0) & (v[j] < 0.0));
    f[j] = compression * root + (open ? 0.0 : damping * v[j]);
    stiffness[j] = root;
    damping_out[j] = open ? 0.0 : damping;
  }
}

}  // namespace

void HertzContact::NaturalForceSamples(const Matrix& q, const Matrix& v, Matrix* f,
                                       Matrix* df_dq, Matrix* df_dv,
                                       ForceSampleScratch* /*scratch*/) const {
  const bool jacobians = df_dq != nullptr && df_dv != nullptr;
  HertzForceKernel(q.data(), v.data(), f->data(), jacobians ? df_dq->data() : nullptr,
                   jacobians ? df_dv->data() : nullptr, static_cast<long>(q.cols()), 2.0 * zeta_);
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

bool HertzContact::AffineGaps(Vector* offset, Matrix* gradient) const {
  *offset = Vector::Constant(1, 1.0);  // 1 + 2 eta / 3, as Gaps
  *gradient = Matrix::Constant(1, 1, 2.0 / 3.0);
  return true;
}

bool HertzContact::ClosedContactDamping(Matrix* damping) const {
  *damping = Matrix::Constant(1, 1, 2.0 * zeta_);  // NaturalForce's, in contact
  return true;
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
