#include "flexlink/control/lqr.hpp"

#include <Eigen/Cholesky>
#include <Eigen/Eigenvalues>
#include <Eigen/LU>
#include <string>
#include <vector>

#include "flexlink/error.hpp"

extern "C" {
// LAPACK: real Schur factorisation with ordering (gfortran ABI: LOGICAL = int, hidden string lengths last).
void dgees_(const char* jobvs, const char* sort, int (*select)(const double*, const double*), const int* n, double* a,
            const int* lda, int* sdim, double* wr, double* wi, double* vs, const int* ldvs, double* work,
            const int* lwork, int* bwork, int* info, std::size_t jobvs_len, std::size_t sort_len);
}

namespace flexlink {
namespace {

int stable(const double* wr, const double*) { return *wr < 0.0 ? 1 : 0; }

void check_square(const Eigen::MatrixXd& M, Eigen::Index n, const char* what) {
  if (M.rows() != n || M.cols() != n)
    throw InputError(std::string("care: ") + what + " is " + std::to_string(M.rows()) + " x " +
                     std::to_string(M.cols()) + ", expected " + std::to_string(n) + " x " + std::to_string(n));
  if (!M.allFinite()) throw InputError(std::string("care: ") + what + " has a non-finite entry");
  if ((M - M.transpose()).cwiseAbs().maxCoeff() > 1e-12 * (1.0 + M.cwiseAbs().maxCoeff()))
    throw InputError(std::string("care: ") + what + " must be symmetric");
}

// X with AcᵀX + XAc = −M (Ac real, stable; M symmetric) by Bartels-Stewart on the complex Schur form Ac = UTUᴴ:
// TᴴY + YT = −UᴴMU, solved column by column by forward substitution, X = UYUᴴ.
Eigen::MatrixXd lyapunov(const Eigen::MatrixXd& Ac, const Eigen::MatrixXd& M) {
  const Eigen::Index n = Ac.rows();
  const Eigen::ComplexSchur<Eigen::MatrixXd> schur(Ac);
  const Eigen::MatrixXcd& U = schur.matrixU();
  const Eigen::MatrixXcd& T = schur.matrixT();
  const Eigen::MatrixXcd N = U.adjoint() * M * U;
  Eigen::MatrixXcd Y = Eigen::MatrixXcd::Zero(n, n);
  const Eigen::MatrixXcd Th = T.adjoint();
  for (Eigen::Index j = 0; j < n; ++j) {
    Eigen::VectorXcd rhs = -N.col(j);
    for (Eigen::Index k = 0; k < j; ++k) rhs -= Y.col(k) * T(k, j);
    Eigen::MatrixXcd L = Th;
    L.diagonal().array() += T(j, j);
    Y.col(j) = L.triangularView<Eigen::Lower>().solve(rhs);
  }
  const Eigen::MatrixXd X = (U * Y * U.adjoint()).real();
  return 0.5 * (X + X.transpose());
}

}  // namespace

Eigen::MatrixXd care(const Eigen::MatrixXd& A, const Eigen::MatrixXd& B, const Eigen::MatrixXd& Q,
                     const Eigen::MatrixXd& R) {
  const Eigen::Index n = A.rows(), m = B.cols();
  if (A.cols() != n || B.rows() != n || n == 0 || m == 0)
    throw InputError("care: A must be n x n and B n x m (A " + std::to_string(A.rows()) + " x " +
                     std::to_string(A.cols()) + ", B " + std::to_string(B.rows()) + " x " + std::to_string(B.cols()) + ")");
  if (!A.allFinite() || !B.allFinite()) throw InputError("care: A or B has a non-finite entry");
  check_square(Q, n, "Q");
  check_square(R, m, "R");
  const Eigen::LLT<Eigen::MatrixXd> r_chol(R);
  if (r_chol.info() != Eigen::Success) throw InputError("care: R must be positive definite");

  Eigen::MatrixXd Z(2 * n, 2 * n);
  Z << A, -B * r_chol.solve(B.transpose()), -Q, -A.transpose();
  const double z_norm = Z.cwiseAbs().maxCoeff();

  const int N = static_cast<int>(2 * n);
  int sdim = 0, info = 0, lwork = -1;
  std::vector<double> wr(N), wi(N), work(1);
  std::vector<int> bwork(N);
  Eigen::MatrixXd U(2 * n, 2 * n);
  dgees_("V", "S", stable, &N, Z.data(), &N, &sdim, wr.data(), wi.data(), U.data(), &N, work.data(), &lwork,
         bwork.data(), &info, 1, 1);  // workspace query
  lwork = static_cast<int>(work[0]);
  work.resize(static_cast<std::size_t>(lwork));
  dgees_("V", "S", stable, &N, Z.data(), &N, &sdim, wr.data(), wi.data(), U.data(), &N, work.data(), &lwork,
         bwork.data(), &info, 1, 1);
  if (info < 0 || (info > 0 && info <= N)) throw SolverError("care: LAPACK dgees failed (info " + std::to_string(info) + ")", 0.0);
  for (int i = 0; i < N; ++i)
    if (std::abs(wr[static_cast<std::size_t>(i)]) <= 1e-10 * z_norm)
      throw InputError("care: the Hamiltonian has an eigenvalue on the imaginary axis (" +
                       std::to_string(wr[static_cast<std::size_t>(i)]) + " + " + std::to_string(wi[static_cast<std::size_t>(i)]) +
                       "j): (A, B) is not stabilisable or (A, Q) not detectable");
  if (sdim != n || info == N + 2)
    throw InputError("care: " + std::to_string(sdim) + " stable eigenvalues of the Hamiltonian for " + std::to_string(n) +
                     " states: (A, B) is not stabilisable or (A, Q) not detectable");
  const Eigen::MatrixXd U11 = U.topLeftCorner(n, n), U21 = U.bottomLeftCorner(n, n);
  const Eigen::FullPivLU<Eigen::MatrixXd> lu(U11.transpose());
  if (!lu.isInvertible()) throw InputError("care: U11 is singular: (A, B) is not stabilisable");
  Eigen::MatrixXd P = lu.solve(U21.transpose()).transpose();  // P = U21 U11⁻¹
  P = 0.5 * (P + P.transpose());
  // Newton (Kleinman) refinement: the Schur vectors of a badly scaled Hamiltonian leave a residual of ~1e-9 of the
  // equation's terms; each step solves (A + BF)ᵀΔ + Δ(A + BF) = −Res(P), F = −R⁻¹BᵀP, and is kept while it helps.
  const Eigen::MatrixXd G = B * r_chol.solve(B.transpose());
  auto residual = [&](const Eigen::MatrixXd& X) { return Eigen::MatrixXd(A.transpose() * X + X * A - X * G * X + Q); };
  Eigen::MatrixXd res = residual(P);
  for (int step = 0; step < 3; ++step) {
    const Eigen::MatrixXd Ac = A - G * P;
    if (Ac.eigenvalues().real().maxCoeff() >= 0.0) break;
    const Eigen::MatrixXd next = P + lyapunov(Ac, res);
    const Eigen::MatrixXd next_res = residual(next);
    if (!(next_res.cwiseAbs().maxCoeff() < res.cwiseAbs().maxCoeff())) break;
    P = next;
    res = next_res;
  }
  return P;
}

Eigen::MatrixXd lqr(const Eigen::MatrixXd& A, const Eigen::MatrixXd& B, const Eigen::MatrixXd& Q,
                    const Eigen::MatrixXd& R) {
  const Eigen::MatrixXd P = care(A, B, Q, R);
  return -R.llt().solve(B.transpose() * P);
}

}  // namespace flexlink
