#include "flexlink/control/pole_placement.hpp"

#include <Eigen/Eigenvalues>
#include <Eigen/LU>
#include <Eigen/QR>
#include <Eigen/SVD>
#include <cmath>
#include <sstream>
#include <string>
#include <vector>

#include "flexlink/error.hpp"

namespace flexlink {
namespace {

std::string shown(std::complex<double> z) {
  std::ostringstream o;
  o.precision(6);
  o << z.real();
  if (z.imag() != 0.0) o << (z.imag() > 0 ? " + " : " - ") << std::abs(z.imag()) << "j";
  return o.str();
}

// Greedy matching of `got` to `want`: the largest relative miss.
double worst_miss(const Eigen::VectorXcd& want, Eigen::VectorXcd got) {
  double worst = 0.0;
  std::vector<bool> used(static_cast<std::size_t>(got.size()), false);
  for (Eigen::Index i = 0; i < want.size(); ++i) {
    Eigen::Index best = -1;
    double d = 0.0;
    for (Eigen::Index k = 0; k < got.size(); ++k)
      if (!used[static_cast<std::size_t>(k)] && (best < 0 || std::abs(got(k) - want(i)) < d)) best = k, d = std::abs(got(k) - want(i));
    used[static_cast<std::size_t>(best)] = true;
    worst = std::max(worst, d / std::max(1.0, std::abs(want(i))));
  }
  return worst;
}

}  // namespace

Eigen::MatrixXd place_poles(const Eigen::MatrixXd& A, const Eigen::MatrixXd& B, const Eigen::VectorXcd& requested, int sweeps) {
  using Eigen::Index;
  using Complex = std::complex<double>;
  const Index n = A.rows(), m = B.cols();
  if (A.cols() != n || B.rows() != n || n == 0 || m == 0 || m > n)
    throw InputError("place_poles: A must be n x n and B n x m with m <= n (A " + std::to_string(A.rows()) + " x " +
                     std::to_string(A.cols()) + ", B " + std::to_string(B.rows()) + " x " + std::to_string(B.cols()) + ")");
  if (requested.size() != n)
    throw InputError("place_poles: " + std::to_string(requested.size()) + " poles for " + std::to_string(n) + " states");
  if (!A.allFinite() || !B.allFinite() || !requested.allFinite()) throw InputError("place_poles: a non-finite entry");
  // Conjugates that differ in the last bits (e.g. exponentials of a pair) are made exact.
  Eigen::VectorXcd poles = requested;
  for (Index j = 0; j < n; ++j)
    for (Index k = j + 1; k < n; ++k)
      if (poles(j).imag() > 0.0 && std::abs(poles(k) - std::conj(poles(j))) <= 1e-13 * std::abs(poles(j))) poles(k) = std::conj(poles(j));

  // Conjugate pairs: partner[j] is the index of λ̄_j (j itself for a real pole).
  std::vector<Index> partner(static_cast<std::size_t>(n), -1);
  for (Index j = 0; j < n; ++j) {
    if (partner[static_cast<std::size_t>(j)] >= 0) continue;
    if (poles(j).imag() == 0.0) { partner[static_cast<std::size_t>(j)] = j; continue; }
    for (Index k = j + 1; k < n && partner[static_cast<std::size_t>(j)] < 0; ++k)
      if (partner[static_cast<std::size_t>(k)] < 0 && poles(k) == std::conj(poles(j))) partner[static_cast<std::size_t>(j)] = k, partner[static_cast<std::size_t>(k)] = j;
    if (partner[static_cast<std::size_t>(j)] < 0)
      throw InputError("place_poles: the pole " + shown(poles(j)) + " has no conjugate in the set");
  }
  for (Index j = 0; j < n; ++j)
    if ((poles.array() == poles(j)).count() > m)
      throw InputError("place_poles: the pole " + shown(poles(j)) + " is repeated more often than there are inputs (" +
                       std::to_string(m) + ")");

  // B = [U0 U1] [Z; 0].
  const Eigen::HouseholderQR<Eigen::MatrixXd> qr(B);
  const Eigen::MatrixXd Q = qr.householderQ();
  const Eigen::MatrixXd Z = qr.matrixQR().topRows(m).triangularView<Eigen::Upper>();
  const double b_norm = B.norm();
  for (Index i = 0; i < m; ++i)
    if (std::abs(Z(i, i)) <= 1e-12 * b_norm) throw InputError("place_poles: B must have full column rank");
  const Eigen::MatrixXd U0 = Q.leftCols(m), U1 = Q.rightCols(n - m);

  // Controllability (PBH): σ_min [A − λI, B] > 0 at every eigenvalue of A.
  const Eigen::VectorXcd open = A.eigenvalues();
  const double scale = A.norm() + b_norm;
  for (Index i = 0; i < n; ++i) {
    Eigen::MatrixXcd pbh(n, n + m);
    pbh << A.cast<Complex>() - open(i) * Eigen::MatrixXcd::Identity(n, n), B.cast<Complex>();
    const Eigen::JacobiSVD<Eigen::MatrixXcd> svd(pbh);
    if (svd.singularValues()(n - 1) <= 1e-10 * scale)
      throw InputError("place_poles: the pair (A, B) is not controllable: the mode at " + shown(open(i)) +
                       " cannot be moved by the inputs");
  }

  // Admissible eigenvector spaces S_j = ker U1ᵀ(A − λ_j I) (n × m each).
  std::vector<Eigen::MatrixXcd> S(static_cast<std::size_t>(n));
  for (Index j = 0; j < n; ++j) {
    if (m == n) { S[static_cast<std::size_t>(j)] = Eigen::MatrixXcd::Identity(n, n); continue; }
    const Eigen::MatrixXcd Mj = (U1.transpose() * (A.cast<Complex>() - poles(j) * Eigen::MatrixXcd::Identity(n, n))).adjoint();
    const Eigen::HouseholderQR<Eigen::MatrixXcd> qj(Mj);  // n × (n − m); its range's complement is the kernel
    const Eigen::MatrixXcd Qj = qj.householderQ();
    S[static_cast<std::size_t>(j)] = Qj.rightCols(m);
  }
  // Start: a different column of S_j for each repetition of a pole; conjugates conjugate.
  Eigen::MatrixXcd X(n, n);
  for (Index j = 0; j < n; ++j) {
    const Index p = partner[static_cast<std::size_t>(j)];
    if (p < j) { X.col(j) = X.col(p).conjugate(); continue; }
    const Index repeat = (poles.head(j).array() == poles(j)).count();
    X.col(j) = S[static_cast<std::size_t>(j)].col(repeat % m).normalized();
  }
  // KNV method 0 sweeps (only where an eigenvector has freedom, m > 1).
  for (int sweep = 0; m > 1 && sweep < sweeps; ++sweep) {
    double change = 0.0;
    for (Index j = 0; j < n; ++j) {
      const Index p = partner[static_cast<std::size_t>(j)];
      if (p < j) continue;
      Eigen::MatrixXcd others(n, n - 1);
      others << X.leftCols(j), X.rightCols(n - 1 - j);
      const Eigen::HouseholderQR<Eigen::MatrixXcd> qo(others);
      const Eigen::MatrixXcd Qo = qo.householderQ();
      const Eigen::VectorXcd y = Qo.col(n - 1);  // orthogonal to every other eigenvector
      const Eigen::MatrixXcd& Sj = S[static_cast<std::size_t>(j)];
      const Eigen::VectorXcd x = Sj * (Sj.adjoint() * y);
      if (x.norm() < 1e-12) continue;
      const Eigen::VectorXcd xn = x.normalized();
      change = std::max(change, 1.0 - std::abs(xn.dot(X.col(j))));
      X.col(j) = xn;
      if (p != j) X.col(p) = xn.conjugate();
    }
    if (change < 1e-12) break;
  }
  // A + BF = X Λ X⁻¹  ⇒  F = Z⁻¹ U0ᵀ (X Λ X⁻¹ − A).
  const Eigen::PartialPivLU<Eigen::MatrixXcd> xlu(X);
  const Eigen::MatrixXd M = (X * poles.asDiagonal() * xlu.inverse()).real();
  const Eigen::MatrixXd F = Z.triangularView<Eigen::Upper>().solve(U0.transpose() * (M - A));
  const double miss = worst_miss(poles, (A + B * F).eigenvalues());
  if (!(miss <= 1e-6))
    throw SolverError("place_poles: the closed loop misses the requested poles by " + std::to_string(miss) +
                      " (relative): the request is too ill-conditioned for these inputs", 0.0);
  return F;
}

}  // namespace flexlink
