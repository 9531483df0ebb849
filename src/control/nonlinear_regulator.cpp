// Nonlinear output regulation (6.143)-(6.149): π of (6.147) by harmonic balance along the exosystem, u_d of (6.148)
// on line from the reference state, and the stabilising feedback F of (6.149).
#include "flexlink/control/nonlinear_regulator.hpp"

#include <algorithm>
#include <cmath>
#include <sstream>

#include "flexlink/control/lqr.hpp"
#include "flexlink/dynamics/linearize.hpp"
#include "flexlink/error.hpp"
#include "control/detail/gains.hpp"
#include "control/detail/harmonics.hpp"
#include "control/detail/outputs.hpp"

namespace flexlink {
namespace {

const char* kRegWho = "controller 'nonlinear_regulator': ";

// The Fourier basis (1, cos ω₀t, sin ω₀t, …) and its first two time derivatives at t (2K + 1 each).
void fourier_basis(double omega, double t, int K, Eigen::Ref<Eigen::RowVectorXd> e, Eigen::Ref<Eigen::RowVectorXd> de,
                   Eigen::Ref<Eigen::RowVectorXd> dde) {
  e(0) = 1.0;
  de(0) = dde(0) = 0.0;
  detail::HarmonicSweep h(omega * t);
  for (int m = 1; m <= K; ++m) {
    h.next();
    const double c = h.c, s = h.s, w = m * omega;
    e(2 * m - 1) = c;
    e(2 * m) = s;
    de(2 * m - 1) = -w * s;
    de(2 * m) = w * c;
    dde(2 * m - 1) = -w * w * c;
    dde(2 * m) = -w * w * s;
  }
}

// Generalised force of the equations of motion, f = H (q̈ − q̈₀(q, q̇)) = H q̈ + c + g + D q̇ + K q (+ friction):
// f = Bᵀu on any motion the arm makes under u.
struct Residual {
  const Plant& p;
  const std::unique_ptr<PlantWorkspace> ws;
  Eigen::MatrixXd H;
  Eigen::VectorXd zero, a0;
  explicit Residual(const Plant& plant)
      : p(plant), ws(plant.make_workspace()), H(plant.dofs(), plant.dofs()), zero(Eigen::VectorXd::Zero(plant.joints())), a0(plant.dofs()) {}
  Eigen::VectorXd operator()(const Eigen::VectorXd& q, const Eigen::VectorXd& qd, const Eigen::VectorXd& qdd) {
    p.inertia_matrix(*ws, q, H);
    p.forward_dynamics(*ws, q, qd, zero, a0);
    return H * (qdd - a0);
  }
  // Bᵀ (dofs × joints) at (q, q̇): H times the acceleration of a unit joint torque
  Eigen::MatrixXd input_matrix(const Eigen::VectorXd& q, const Eigen::VectorXd& qd) {
    p.inertia_matrix(*ws, q, H);
    p.forward_dynamics(*ws, q, qd, zero, a0);
    Eigen::MatrixXd Bt(p.dofs(), p.joints());
    Eigen::VectorXd u = zero, a(p.dofs());
    for (int j = 0; j < p.joints(); ++j) {
      u(j) = 1.0;
      p.forward_dynamics(*ws, q, qd, u, a);
      Bt.col(j) = H * (a - a0);
      u(j) = 0.0;
    }
    return Bt;
  }
};

// N with N Bᵀ = 0: the rows of the equations of motion that u does not enter, [−B_δ B_θ⁻¹, I].
Eigen::MatrixXd unactuated_rows(const Eigen::MatrixXd& Bt, int n) {
  const int nq = static_cast<int>(Bt.rows()), nd = nq - n;
  Eigen::MatrixXd N = Eigen::MatrixXd::Zero(nd, nq);
  const Eigen::MatrixXd Btheta = Bt.topRows(n);
  N.leftCols(n) = -Bt.bottomRows(nd) * Btheta.inverse();
  N.rightCols(nd).setIdentity();
  return N;
}

}  // namespace

// ---- RegulatorReference: (6.147) by harmonic balance -----------------------------------------------------------------

RegulatorReference::RegulatorReference(const Plant& model, Exosystem exo, RegulatorOutput output, int degree)
    : exo_(std::move(exo)), degree_(degree) {
  const std::string who = kRegWho;
  joints_ = model.joints();
  dofs_ = model.dofs();
  const int n = joints_, nq = dofs_, nd = nq - n;
  if (exo_.outputs() != n)
    throw InputError(who + "the reference has " + std::to_string(exo_.outputs()) + " outputs for " + std::to_string(n) +
                     (n == 1 ? " joint" : " joints"));
  if (degree_ < 1 || degree_ > 8) throw InputError(who + "the degree of π must be in [1, 8], got " + std::to_string(degree_));
  if (nd < 1) throw InputError(who + "the arm has no deflection coordinates: nothing to regulate beyond the joints");
  // C of (6.143)
  C_ = output == RegulatorOutput::Tip ? detail::tip_output_matrix(model) : detail::encoder_output_matrix(model);
  if ((C_.leftCols(n) - Eigen::MatrixXd::Identity(n, n)).cwiseAbs().maxCoeff() > 1e-12)
    throw InputError(who + "the output's joint part C_θ is not the identity (y = θ + C δ of (6.143) expected)");
  Eigen::MatrixXd Td(nq, nd);  // ∂q/∂δ at fixed y: q = (y − C_δ δ, δ)
  Td.topRows(n) = -C_.rightCols(nd);
  Td.bottomRows(nd).setIdentity();

  K_ = degree_ * exo_.harmonics();
  const int terms = 2 * K_ + 1, M = terms;
  const double P = exo_.period(), w0 = exo_.base_frequency();
  X_ = Eigen::MatrixXd::Zero(nd, terms);
  Residual f(model);
  Eigen::RowVectorXd e(terms), de(terms), dde(terms);
  Eigen::VectorXd y(n), yd(n), ydd(n), q(nq), qd(nq), qdd(nq);
  Eigen::MatrixXd J(nd * M, nd * terms), dfdq(nq, nq), dfdqd(nq, nq);
  Eigen::VectorXd R(nd * M);
  const auto sample = [&](double t) {
    fourier_basis(w0, t, K_, e, de, dde);
    exo_.value(t, 0, y);
    exo_.value(t, 1, yd);
    exo_.value(t, 2, ydd);
    const Eigen::VectorXd d = X_ * e.transpose(), dd = X_ * de.transpose(), ddd = X_ * dde.transpose();
    q << y - C_.rightCols(nd) * d, d;
    qd << yd - C_.rightCols(nd) * dd, dd;
    qdd << ydd - C_.rightCols(nd) * ddd, ddd;
  };
  for (steps_ = 1; steps_ <= 30; ++steps_) {
    for (int j = 0; j < M; ++j) {
      sample(P * j / M);
      const Eigen::MatrixXd N = unactuated_rows(f.input_matrix(q, qd), n);
      R.segment(j * nd, nd) = N * f(q, qd, qdd);
      for (int i = 0; i < nq; ++i) {  // ∂f/∂q, ∂f/∂q̇ by central differences
        const double hq = 1e-6 * (1.0 + std::abs(q(i))), hv = 1e-6 * (1.0 + std::abs(qd(i)));
        Eigen::VectorXd a = q, b = q;
        a(i) += hq;
        b(i) -= hq;
        dfdq.col(i) = (f(a, qd, qdd) - f(b, qd, qdd)) / (2.0 * hq);
        a = qd;
        b = qd;
        a(i) += hv;
        b(i) -= hv;
        dfdqd.col(i) = (f(q, a, qdd) - f(q, b, qdd)) / (2.0 * hv);
      }
      f(q, qd, qdd);  // leaves H(q) in f.H
      const Eigen::MatrixXd A = N * dfdq * Td, B = N * dfdqd * Td, Cm = N * f.H * Td;
      for (int m = 0; m < terms; ++m) J.block(j * nd, m * nd, nd, nd) = A * e(m) + B * de(m) + Cm * dde(m);
    }
    const Eigen::PartialPivLU<Eigen::MatrixXd> lu(J);
    if (!(lu.rcond() > 1e-14))
      throw InputError(who + "the harmonic balance of (6.147) is singular: a zero of the output lies at a harmonic ±jkω₀ "
                             "of the reference (undamped zero dynamics?); change the period or add damping");
    const Eigen::VectorXd step = -lu.solve(R);
    if (!step.allFinite()) throw Error(who + "the Newton step on (6.147) is not finite");
    X_ += Eigen::Map<const Eigen::MatrixXd>(step.data(), nd, terms);
    if (step.cwiseAbs().maxCoeff() <= 1e-13 * std::max(1e-300, X_.cwiseAbs().maxCoeff())) break;
  }
  if (steps_ > 30) throw InputError(who + "Newton's method on (6.147) did not converge in 30 steps (motion too large for π of degree " +
                                    std::to_string(degree_) + "?)");
  // the residual between the collocation times
  residual_ = scale_ = 0.0;
  Eigen::VectorXd g(nq);
  for (int j = 0; j < 8 * M; ++j) {
    sample(P * j / (8.0 * M));
    const Eigen::MatrixXd N = unactuated_rows(f.input_matrix(q, qd), n);
    residual_ = std::max(residual_, (N * f(q, qd, qdd)).cwiseAbs().maxCoeff());
    model.gravity_vector(*f.ws, q, g);
    model.inertia_matrix(*f.ws, q, f.H);
    scale_ = std::max(scale_, (N * (f.H * qdd)).cwiseAbs().maxCoeff() + (N * (model.stiffness_matrix() * q)).cwiseAbs().maxCoeff() +
                                  (N * g).cwiseAbs().maxCoeff());
  }
}

void RegulatorReference::deflection(double t, Eigen::Ref<Eigen::VectorXd> d, Eigen::Ref<Eigen::VectorXd> dd,
                                    Eigen::Ref<Eigen::VectorXd> ddd) const {
  const double w0 = exo_.base_frequency();
  d = X_.col(0);
  dd.setZero();
  ddd.setZero();
  detail::HarmonicSweep h(w0 * t);
  for (int m = 1; m <= K_; ++m) {
    h.next();
    const double c = h.c, s = h.s, w = m * w0;
    d.noalias() += c * X_.col(2 * m - 1) + s * X_.col(2 * m);
    dd.noalias() += w * (c * X_.col(2 * m) - s * X_.col(2 * m - 1));
    ddd.noalias() -= (w * w) * (c * X_.col(2 * m - 1) + s * X_.col(2 * m));
  }
}

void RegulatorReference::state(double t, Eigen::Ref<Eigen::VectorXd> q, Eigen::Ref<Eigen::VectorXd> qd,
                               Eigen::Ref<Eigen::VectorXd> qdd) const {
  const int n = joints_, nd = dofs_ - joints_;
  deflection(t, q.tail(nd), qd.tail(nd), qdd.tail(nd));
  exo_.value(t, 0, q.head(n));
  exo_.value(t, 1, qd.head(n));
  exo_.value(t, 2, qdd.head(n));
  q.head(n).noalias() -= C_.rightCols(nd) * q.tail(nd);
  qd.head(n).noalias() -= C_.rightCols(nd) * qd.tail(nd);
  qdd.head(n).noalias() -= C_.rightCols(nd) * qdd.tail(nd);
}

// ---- NonlinearRegulator (6.148)-(6.149) -------------------------------------------------------------------------------

NonlinearRegulator::NonlinearRegulator(NonlinearRegulatorGains gains) : gains_(std::move(gains)) {
  if (!gains_.reference) throw InputError(std::string(kRegWho) + "needs a reference state (RegulatorReference)");
  detail::check_rate(gains_.rate, kRegWho);
}

ControllerReads NonlinearRegulator::reads() const {
  ControllerReads r;
  if (gains_.feedback == RegulatorFeedback::Lqr) r.full_state = true;
  else r.joint_angles = r.joint_rates = true;
  return r;
}

void NonlinearRegulator::reset(const Plant& plant) {
  const std::string who = kRegWho;
  model_ = gains_.model ? gains_.model.get() : &plant;
  ws_ = WorkspaceHandle(*model_);
  const int n = plant.joints(), nq = plant.dofs();
  if (model_->dofs() != nq || model_->joints() != n || gains_.reference->output_matrix().cols() != nq)
    throw InputError(who + "its model or reference has a different number of coordinates than the arm (" + std::to_string(nq) + ")");
  q_d_ = qdot_d_ = qddot_d_ = a0_ = f_ = Eigen::VectorXd::Zero(nq);
  ud_ = zero_ = Eigen::VectorXd::Zero(n);
  x_ = Eigen::VectorXd::Zero(2 * nq);
  H_ = Eigen::MatrixXd::Zero(nq, nq);
  gains_.reference->state(0.0, q_d_, qdot_d_, qddot_d_);
  {
    Residual f(*model_);
    Bt_inv_ = f.input_matrix(q_d_, qdot_d_).topRows(n).inverse();
  }
  if (gains_.feedback == RegulatorFeedback::JointPd) {
    kp_ = detail::per_joint(gains_.kp, n, who, "kp", false);
    kd_ = detail::per_joint(gains_.kd, n, who, "kd", false);
    return;
  }
  if (gains_.q_weight.size() != 2 * nq || gains_.r_weight.size() != n)
    throw InputError(who + "the LQR weights need " + std::to_string(2 * nq) + " state and " + std::to_string(n) + " input values");
  if ((gains_.q_weight.array() < 0.0).any() || !(gains_.r_weight.array() > 0.0).all())
    throw InputError(who + "the LQR weights must be ≥ 0 (state) and > 0 (input)");
  // linearised about the static equilibrium at the mean joint angles of the reference
  const RegulatorReference& ref = *gains_.reference;
  const Eigen::VectorXd theta_mean =
      ref.exosystem().offset() - ref.output_matrix().rightCols(nq - n) * ref.coefficients().col(0);
  const Linearization lin = linearize(*model_, static_equilibrium(*model_, theta_mean));
  F_ = lqr(lin.A, lin.B, gains_.q_weight.asDiagonal().toDenseMatrix(), gains_.r_weight.asDiagonal().toDenseMatrix());
}

void NonlinearRegulator::nominal_torque(double t) const {
  gains_.reference->state(t, q_d_, qdot_d_, qddot_d_);
  model_->inertia_matrix(*ws_, q_d_, H_);
  model_->forward_dynamics(*ws_, q_d_, qdot_d_, zero_, a0_);
  a0_ = qddot_d_ - a0_;
  f_.noalias() = H_ * a0_;  // = Bᵀu_d on the reference (6.148)
  ud_.noalias() = Bt_inv_ * f_.head(ud_.size());
}

void NonlinearRegulator::update(const Measurement& m, Eigen::Ref<Eigen::VectorXd> tau) {
  // a held torque acts over [t, t + 1/rate): u_d at mid-interval is its average to O(1/rate²) (u_d at t lags by
  // half a sample: 5e-4 rad of tip error at 1 kHz on the De Luca-Panzer move)
  if (gains_.rate > 0.0) {
    nominal_torque(m.t + 0.5 / gains_.rate);
    tau = ud_;
  }
  nominal_torque(m.t);
  if (!(gains_.rate > 0.0)) tau = ud_;
  if (gains_.feedback == RegulatorFeedback::JointPd) {  // the PD-only F of (6.149) on the hub angles
    for (Eigen::Index j = 0; j < tau.size(); ++j) {
      const int jj = static_cast<int>(j);
      tau(j) += kp_(j) * (model_->joint_angle(jj, q_d_) - m.joint_angle(j)) +
                kd_(j) * (model_->joint_rate(jj, q_d_, qdot_d_) - m.joint_rate(j));
    }
    return;
  }
  const Eigen::Index nq = q_d_.size();
  x_.head(nq) = m.q - q_d_;
  x_.tail(nq) = m.qd - qdot_d_;
  tau.noalias() += F_ * x_;  // linearize()'s sign: closed loop A + BF
}

Eigen::VectorXd NonlinearRegulator::feedforward(double t) const {
  nominal_torque(t);
  return ud_;
}

std::string NonlinearRegulator::describe() const {
  const RegulatorReference& r = *gains_.reference;
  std::ostringstream o;
  o.precision(3);
  o << "nonlinear regulator ((6.143)-(6.149): y_d of period " << r.exosystem().period() << " s with "
    << r.exosystem().harmonics() << " harmonics; π of degree " << r.degree() << ", " << 2 * r.harmonics() + 1
    << " Fourier terms per deflection, residual of (6.147) " << r.residual() << " against " << r.residual_scale()
    << " after " << r.newton_steps() << " Newton steps; bounded initial state δ_d(0) = (";
  {
    const Eigen::Index nq = r.output_matrix().cols(), n = r.output_matrix().rows();
    Eigen::VectorXd q(nq), qd(nq), qdd(nq);
    r.state(0.0, q, qd, qdd);
    for (Eigen::Index i = n; i < nq; ++i) o << (i > n ? ", " : "") << q(i);
    o << "), δ̇_d(0) = (";
    for (Eigen::Index i = n; i < nq; ++i) o << (i > n ? ", " : "") << qd(i);
  }
  o << "); F = ";
  if (gains_.feedback == RegulatorFeedback::JointPd)
    o << "joint PD (kp " << (gains_.kp.empty() ? 0.0 : gains_.kp[0]) << ", kd " << (gains_.kd.empty() ? 0.0 : gains_.kd[0]) << ")";
  else
    o << "LQR on the full state";
  if (gains_.model) o << ", on its own model";
  if (gains_.rate > 0.0) o << ", sampled at " << gains_.rate << " Hz";
  o << ")";
  return o.str();
}

}  // namespace flexlink
