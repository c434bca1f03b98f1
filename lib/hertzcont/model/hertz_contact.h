#pragma once
/// The sphere-plane Hertz contact oscillator of the paper (eq. 4/29), one degree of freedom eta:
///   eta'' + 2 zeta eta' + (1 + 2 eta/3)^{3/2} = 1 + sigma cos(omega tau)   while eta > -3/2,
/// and eta'' = 1 + sigma cos(omega tau) in flight (eta < -3/2): no elastic and no damping force.
#include "hertzcont/model/oscillator.h"

namespace hertzcont {

/// eta at which the sphere loses contact (zero compression).
inline constexpr double kContactLossEta = -1.5;

class HertzContact final : public Oscillator {
 public:
  /// zeta: total equivalent viscous damping ratio (>= 0). Throws std::invalid_argument otherwise.
  explicit HertzContact(double zeta);

  double zeta() const { return zeta_; }
  /// Changes zeta (>= 0; throws std::invalid_argument otherwise), for families in the damping:
  /// the solvers hold the model by reference. The force is affine in zeta.
  void set_zeta(double zeta);

  int num_dofs() const override { return 1; }
  Matrix MassMatrix() const override { return Matrix::Identity(1, 1); }
  void Force(const Vector& q, const Vector& v, ContactState s, Vector* f, Matrix* df_dq,
             Matrix* df_dv) const override;
  int num_contacts() const override { return 1; }
  /// gap = 1 + 2 eta / 3: the compression over the static one, (z0 + z)/z0.
  void Gaps(const Vector& q, Vector* gap, Matrix* dgap_dq) const override;
  bool AffineGaps(Vector* offset, Matrix* gradient) const override;
  bool ClosedContactDamping(Matrix* damping) const override;
  bool DampingOnlyInContact() const override { return true; }  // SPEC.md: none in flight
  bool IsForceFree(ContactState s) const override { return (s & 1u) != 0; }
  void NaturalForce(const Vector& q, const Vector& v, Vector* f, Matrix* df_dq,
                    Matrix* df_dv) const override;
  void NaturalForceSamples(const Matrix& q, const Matrix& v, Matrix* f, Matrix* df_dq,
                           Matrix* df_dv, ForceSampleScratch* scratch) const override;
  /// In contact: (1 + 2 eta/3)^{3/2} + 2 zeta eta'.
  bool PowerLaw(ContactState s, PowerLawForce* law) const override;

  /// Elastic force F(eta) = max(0, 1 + 2 eta/3)^{3/2}.
  static double ElasticForce(double eta);
  /// dF/deta = max(0, 1 + 2 eta/3)^{1/2}.
  static double ElasticStiffness(double eta);
  /// Normalised transmitted contact load f = F(eta) + 2 zeta eta' in contact, 0 in flight.
  double ContactLoad(double eta, double eta_dot) const;
  /// Free-vibration energy H = eta'^2/2 + 3/5 (1 + 2 eta/3)^{5/2} - eta (paper eq. 8), in contact.
  static double Hamiltonian(double eta, double eta_dot);

  /// The load 1 + sigma cos(omega tau) of SPEC.md.
  static HarmonicLoad Load(double sigma, double omega);

 private:
  double zeta_;
};

}  // namespace hertzcont
