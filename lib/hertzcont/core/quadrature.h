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

/// The end weights e_0..e_(r-1), in units of the spacing, of the trapezoidal rule with
/// Gregory's end corrections of order r: sum_j w_j f(j) with w_j = e_j at the first r points,
/// mirrored at the last r and 1 between, exact for polynomials of degree below r (r too for
/// odd r) on any interval of 2r points or more: O(h^r) for a smooth integrand sampled
/// uniformly on a non-periodic interval. r = 3 gives 3/8, 7/6, 23/24.
/// r in [1, 12]; throws std::invalid_argument otherwise.
std::vector<double> GregoryEndWeights(int r);

}  // namespace hertzcont
