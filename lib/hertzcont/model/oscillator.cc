#include "hertzcont/model/oscillator.h"

namespace hertzcont {

Vector HarmonicLoad::At(double tau) const { return mean + amplitude * std::cos(omega * tau); }

void Oscillator::Gaps(const Vector& q, Vector* gap, Matrix* dgap_dq) const {
  if (gap != nullptr) gap->resize(0);
  if (dgap_dq != nullptr) dgap_dq->resize(0, q.size());
}

ContactState Oscillator::StateAt(const Vector& q, const Vector& v) const {
  const int n = num_contacts();
  if (n == 0) return 0;
  Vector gap;
  Matrix gradient;
  Gaps(q, &gap, &gradient);
  ContactState s = 0;
  for (int i = 0; i < n; ++i) {
    const bool open = gap[i] < 0.0 || (gap[i] == 0.0 && gradient.row(i).dot(v) < 0.0);
    if (open) s |= ContactState{1} << i;
  }
  return s;
}

void Oscillator::NaturalForce(const Vector& q, const Vector& v, Vector* f, Matrix* df_dq,
                              Matrix* df_dv) const {
  Force(q, v, StateAt(q, v), f, df_dq, df_dv);
}

void Oscillator::NaturalForceSamples(const Matrix& q, const Matrix& v, Matrix* f, Matrix* df_dq,
                                     Matrix* df_dv, ForceSampleScratch* scratch) const {
  const int n = static_cast<int>(q.rows());
  const bool jacobians = df_dq != nullptr && df_dv != nullptr;
  ForceSampleScratch& s = *scratch;
  s.q.resize(n);
  s.v.resize(n);
  for (int j = 0; j < q.cols(); ++j) {
    s.q = q.col(j);
    s.v = v.col(j);
    NaturalForce(s.q, s.v, &s.f, jacobians ? &s.df_dq : nullptr, jacobians ? &s.df_dv : nullptr);
    f->col(j) = s.f;
    if (!jacobians) continue;
    for (int d = 0; d < n; ++d) {
      for (int l = 0; l < n; ++l) {
        (*df_dq)(d * n + l, j) = s.df_dq(d, l);
        (*df_dv)(d * n + l, j) = s.df_dv(d, l);
      }
    }
  }
}

}  // namespace hertzcont
