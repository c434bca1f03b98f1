#pragma once
/// Gauss-Legendre quadrature, and panels of it for integrands that are smooth inside an
/// interval but meet algebraic singularities at its ends: the contact load over the part of a
/// period in contact, zero in flight, starts and ends like (tau - tau_switch)^(3/2) and with the
/// damping force's jump, which the uniform samples of a period integrate only to O(1/N).
#include <vector>

namespace hertzcont {

/// Nodes (ascending) and weights of the n-point Gauss-Legendre rule on [-1, 1]: exact for
/// polynomials of degree 2n - 1.
struct QuadratureRule {
  std::vector<double> nodes, weights;
};
/// n in [1, 256]; throws std::invalid_argument otherwise.
QuadratureRule GaussLegendre(int n);

/// Appends to *x and *w the nodes and weights of `panels` equal panels of [a, b], each the
/// rule under the map s = (3t - t^3)/2 of [-1, 1] onto itself. The map's zero slope at the
/// panel's ends turns an end behaviour (x - a)^p into (t + 1)^(2p + 1) times a smooth
/// function: the rule converges as for smooth integrands there too.
void AppendMappedPanels(const QuadratureRule& rule, double a, double b, int panels,
                        std::vector<double>* x, std::vector<double>* w);

}  // namespace hertzcont
