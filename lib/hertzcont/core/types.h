#pragma once
/// Linear-algebra vocabulary of hertzcont: Eigen's dynamic double vectors and matrices.
#include <Eigen/Core>

namespace hertzcont {

using Vector = Eigen::VectorXd;
using Matrix = Eigen::MatrixXd;

}  // namespace hertzcont
