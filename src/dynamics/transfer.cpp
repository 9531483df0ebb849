#include "flexlink/dynamics/transfer.hpp"

#include <Eigen/Eigenvalues>
#include <Eigen/LU>
#include <cmath>
#include <cstdio>

#include "flexlink/error.hpp"
#include "flexlink/parse.hpp"
#include "flexlink/format.hpp"

namespace flexlink {

std::complex<double> TransferFunction::operator()(std::complex<double> s) const {
  std::complex<double> g = gain;
  for (const auto& z : zeros) g *= s - z;
  for (const auto& p : poles) g /= s - p;
  return g;
}

TransferFunction transfer_function(const LinearSystem& sys, double max_zero) {
  const int n = static_cast<int>(sys.A.rows());
  TransferFunction tf;
  Eigen::EigenSolver<Eigen::MatrixXd> es(sys.A, false);
  for (int i = 0; i < n; ++i) tf.poles.push_back(es.eigenvalues()(i));
  // Markov parameters c A^k b: the first one that is not zero relative to |c| |A^k b| is the gain and
  // fixes the relative degree.
  Eigen::VectorXd v = sys.b;
  int relative_degree = n + 1;  // no non-zero Markov parameter: G ≡ 0
  for (int k = 0; k < n; ++k) {
    const double m = sys.c.dot(v);
    if (std::abs(m) > 1e-9 * sys.c.norm() * v.norm()) {
      tf.gain = m;
      relative_degree = k + 1;
      break;
    }
    v = sys.A * v;
  }
  // Rosenbrock pencil: zeros are the finite λ with [A − λI, b; c, 0] singular.
  Eigen::MatrixXd P = Eigen::MatrixXd::Zero(n + 1, n + 1), E = Eigen::MatrixXd::Zero(n + 1, n + 1);
  P.topLeftCorner(n, n) = sys.A;
  P.topRightCorner(n, 1) = sys.b;
  P.bottomLeftCorner(1, n) = sys.c;
  E.topLeftCorner(n, n).setIdentity();
  Eigen::GeneralizedEigenSolver<Eigen::MatrixXd> ges(P, E, false);
  // A minimal SISO system has exactly n − r finite zeros; the other pencil eigenvalues are infinite but
  // come out of QZ as huge finite numbers, so keep the n − r smallest.
  std::vector<std::complex<double>> finite;
  for (int i = 0; i < n + 1; ++i) {
    const double beta = ges.betas()(i);
    if (beta != 0.0) finite.push_back(ges.alphas()(i) / beta);
  }
  std::sort(finite.begin(), finite.end(), [](auto a, auto b) { return std::abs(a) < std::abs(b); });
  const int expected = std::max(0, n - relative_degree);
  for (int i = 0; i < expected && i < static_cast<int>(finite.size()); ++i)
    if (std::abs(finite[i]) <= max_zero) tf.zeros.push_back(finite[i]);
  return tf;
}

TransferOutput parse_transfer_output(const std::string& text, double length) {
  TransferOutput out;
  if (text == "hub") return out;
  if (text == "tip") {
    out.kind = TransferOutput::Kind::Tip;
    out.x = length;
    return out;
  }
  if (text.rfind("point:", 0) == 0) {
    out.kind = TransferOutput::Kind::Point;
    const std::string num = text.substr(6);
    const ParsedReal r = parse_real(num);
    out.x = r.value;
    if (r.status != NumberStatus::Ok)
      throw InputError("transfer output '" + text + "': X must be a number (point:X, X in metres)");
    if (!(out.x > 0.0) || out.x > length)
      throw InputError("transfer output '" + text + "': X = " + num + " m must lie in (0, " + format_number(length, 10) + "] (the link)");
    return out;
  }
  throw InputError("transfer output '" + text + "': expected hub, tip or point:X");
}

namespace {
// Output row on q: hub angle θ + φ'(0)ᵀδ, or θ + φ(x)ᵀδ/x for a point (tip: x = ℓ).
Eigen::RowVectorXd output_row(const OneLinkPlant& plant, const TransferOutput& out) {
  const ModalBasis& b = plant.basis(0);
  const int n = b.size();
  Eigen::RowVectorXd c = Eigen::RowVectorXd::Zero(n + 1);
  c(0) = 1.0;
  if (out.kind == TransferOutput::Kind::Hub) {
    c.tail(n) = b.shape(0.0, 1).transpose();
  } else {
    const double x = out.kind == TransferOutput::Kind::Tip ? b.length() : out.x;
    c.tail(n) = b.shape(x, 0).transpose() / x;
  }
  return c;
}
}  // namespace

LinearSystem torque_system(const OneLinkPlant& plant, const TransferOutput& output) {
  const LinearLinkModel& lm = plant.linear_model();
  const int nq = static_cast<int>(lm.M.rows());
  const Eigen::LLT<Eigen::MatrixXd> llt(lm.M);
  LinearSystem sys;
  sys.A = Eigen::MatrixXd::Zero(2 * nq, 2 * nq);
  sys.A.topRightCorner(nq, nq).setIdentity();
  sys.A.bottomLeftCorner(nq, nq) = -llt.solve(lm.K);
  sys.A.bottomRightCorner(nq, nq) = -llt.solve(lm.D);
  sys.b = Eigen::VectorXd::Zero(2 * nq);
  sys.b.tail(nq) = llt.solve(lm.B);
  sys.c = Eigen::RowVectorXd::Zero(2 * nq);
  sys.c.head(nq) = output_row(plant, output);
  return sys;
}

TransferFunction motor_angle_transfer(const OneLinkPlant& plant, double x) {
  const LinearLinkModel& lm = plant.linear_model();
  const int n = static_cast<int>(lm.M.rows()) - 1;
  const ModalBasis& basis = plant.basis(0);
  if (basis.shape(0.0, 1).norm() > 1e-12)
    throw InputError("motor-angle transfer needs a basis clamped in the hub frame (constrained, fem, polynomial, lumped)");
  const Eigen::MatrixXd Mdd = lm.M.bottomRightCorner(n, n), K = lm.K.bottomRightCorner(n, n),
                        D = lm.D.bottomRightCorner(n, n);
  const Eigen::VectorXd Mdt = lm.M.bottomLeftCorner(n, 1);
  const Eigen::RowVectorXd c = basis.shape(x, 0).transpose() / x;
  // G(s) = 1 − s² c (M s² + D s + K)⁻¹ M_δθ: state (δ, δ̇, θ_m, θ̇_m) with input θ̈_m.
  const Eigen::LLT<Eigen::MatrixXd> llt(Mdd);
  LinearSystem sys;
  const int nx = 2 * n + 2;
  sys.A = Eigen::MatrixXd::Zero(nx, nx);
  sys.A.block(0, n, n, n).setIdentity();
  sys.A.block(n, 0, n, n) = -llt.solve(K);
  sys.A.block(n, n, n, n) = -llt.solve(D);
  sys.A(2 * n, 2 * n + 1) = 1.0;
  sys.b = Eigen::VectorXd::Zero(nx);
  sys.b.segment(n, n) = -llt.solve(Mdt);
  sys.b(2 * n + 1) = 1.0;
  sys.c = Eigen::RowVectorXd::Zero(nx);
  sys.c.head(n) = c;
  sys.c(2 * n) = 1.0;
  TransferFunction tf = transfer_function(sys);
  // θ_i/θ_m = (θ_i/θ̈_m)·s²: remove the double pole at 0 that the acceleration input brought in.
  for (int k = 0; k < 2; ++k) {
    auto it = std::min_element(tf.poles.begin(), tf.poles.end(),
                               [](auto a, auto b) { return std::abs(a) < std::abs(b); });
    tf.poles.erase(it);
  }
  return tf;
}

double distributed_response(const BeamParameters& p, const TransferOutput& output, double omega) {
  if (!(omega > 0.0)) throw InputError("distributed_response: ω must be > 0");
  if (p.base != BeamBase::Hub || p.tip != BeamTip::Loaded)
    throw InputError("distributed_response: needs the hub (unconstrained) boundary conditions");
  // At s = jω, β⁴ = ρω²/EI is real: the boundary matrix of the free problem, forced in its hub row by
  // J_0 s² Y'(0) − EI Y''(0) = U ⇔ −EI β² (D2 + ĵ_0 λ³ D1)(0) = U (that row is scaled by 1/(1 + ĵ_0 λ³)).
  const double l = p.length, beta = std::pow(p.linear_density * omega * omega / p.flexural_rigidity, 0.25);
  const double lam = beta * l, j0 = p.hub_inertia / (p.linear_density * l * l * l) * lam * lam * lam;
  const Eigen::Matrix4d M = beam_boundary_matrix(p, lam);
  Eigen::Vector4d rhs = Eigen::Vector4d::Zero();
  rhs(1) = -1.0 / (p.flexural_rigidity * beta * beta * (1.0 + j0));
  const Eigen::Vector4d a = M.fullPivLu().solve(rhs);
  if (output.kind == TransferOutput::Kind::Hub) return beta * a.dot(beam_basis_row(1, 0.0, lam));
  const double x = output.kind == TransferOutput::Kind::Tip ? l : output.x;
  return a.dot(beam_basis_row(0, beta * x, lam)) / x;
}

}  // namespace flexlink
