#include "flexlink/dynamics/discretize.hpp"

#include <unsupported/Eigen/MatrixFunctions>

namespace flexlink {

void zoh_discretisation(const Eigen::MatrixXd& A, const Eigen::MatrixXd& B, double h, Eigen::MatrixXd& phi,
                        Eigen::MatrixXd& gamma) {
  const Eigen::Index n = A.rows(), m = B.cols();
  Eigen::MatrixXd M = Eigen::MatrixXd::Zero(n + m, n + m);
  M.topLeftCorner(n, n) = A * h;
  M.topRightCorner(n, m) = B * h;
  const Eigen::MatrixXd E = M.exp();
  phi = E.topLeftCorner(n, n);
  gamma = E.topRightCorner(n, m);
}

}  // namespace flexlink
